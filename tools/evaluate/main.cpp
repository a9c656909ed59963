// rotorguard-eval: a trained model (or another classifier's predictions) on a
// recording's flights: metrics.json and an HTML report (evaluate/run.hpp).
#include "config/print_schema.hpp"
#include "evaluate/run.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{evaluate::eval_about()};
  util::CommonOptions common;
  util::add_common_options(app, common);
  evaluate::EvalRequest request;
  evaluate::add_eval_options(app, request);
  for (int i = 0; i < argc; ++i) request.command_line += (i ? " " : "") + std::string(argv[i]);
  config::add_print_schema(app, "rotorguard-eval", {});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("eval", common.log_level);
    return evaluate::run_eval(request);
  });
}
