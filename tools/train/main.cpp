// rotorguard-train: trains the CNN on a recording's IMU windows (train/run.hpp).
#include "config/print_schema.hpp"
#include "train/run.hpp"
#include "train/train_config.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{train::train_about()};
  util::CommonOptions common;
  util::add_common_options(app, common);
  train::TrainRequest request;
  train::add_train_options(app, request);
  for (int i = 0; i < argc; ++i) request.command_line += (i ? " " : "") + std::string(argv[i]);
  config::add_print_schema(app, "rotorguard-train", {train::train_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("train", common.log_level);
    request.stop = &util::install_stop_signals();
    return train::run_train(request);
  });
}
