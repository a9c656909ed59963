// rotorguard-plant: integrates the vehicles of a plant YAML and serves them
// over DDS (plant_node.hpp; its command line in cli.hpp).
#include "config/print_schema.hpp"
#include "dynamics/imu_pipeline_params.hpp"
#include "dynamics/vehicle.hpp"
#include "plant/cli.hpp"
#include "util/app.hpp"

using namespace rotorguard;

int main(int argc, char** argv) {
  CLI::App app{plant::plant_about()};
  util::CommonOptions common;
  util::add_common_options(app, common);
  plant::PlantCommandLine cl;
  plant::add_plant_options(app, cl);
  config::add_print_schema(app, "rotorguard-plant",
                           {plant::plant_file_schema(), dynamics::vehicle_file_schema(), dynamics::imu_pipeline_file_schema()});
  return util::run_main(app, argc, argv, [&] {
    util::init_logging("plant", common.log_level);
    auto& stop = util::install_stop_signals();
    const plant::PlantConfig config = plant::resolve(cl);
    plant::PlantNode node(config, cl.options);
    return plant::report(node.run(stop));
  });
}
