// rotorguard-inference: the live fault detector (inference_node.hpp; its
// command line in cli.hpp).
#include "config/print_schema.hpp"
#include "inference/cli.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{inference::inference_about()};
  util::CommonOptions common;
  util::add_common_options(app, common);
  inference::InferenceCommandLine cl;
  inference::add_inference_options(app, cl);
  config::add_print_schema(app, "rotorguard-inference", {});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("inference", common.log_level);
    const inference::InferenceOptions o = inference::resolve(app, cl);
    auto& stop = util::install_stop_signals();
    inference::InferenceNode node(o);
    inference::log_summary(node.run(stop), node, o);
    return 0;
  });
}
