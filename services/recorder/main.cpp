// rotorguard-recorder: records a run into one SQLite file (recorder_node.hpp;
// its command line in cli.hpp).
#include "config/print_schema.hpp"
#include "recorder/cli.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{recorder::recorder_about()};
  util::CommonOptions common;
  util::add_common_options(app, common);
  recorder::RecorderCommandLine cl;
  recorder::add_recorder_options(app, cl);
  config::add_print_schema(app, "rotorguard-recorder", {});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("recorder", common.log_level);
    auto& stop = util::install_stop_signals();
    recorder::RecorderNode node(recorder::resolve(cl));
    return recorder::report(node.run(stop));
  });
}
