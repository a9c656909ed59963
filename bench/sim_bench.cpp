// Google Benchmark: in-process simulation speed (plant + controller, no DDS) at
// the default rates (250 Hz control, 500 Hz IMU), as a multiple of real time.
#include <benchmark/benchmark.h>

#include "inprocess_sim.hpp"
#include "config/print_schema.hpp"

namespace {

void BM_InProcessFlight(benchmark::State& st) {
  const int vehicles = static_cast<int>(st.range(0));
  const double duration = 10.0;
  double wall = 0;
  for (auto _ : st) {
    rotorguard::bench::InProcessSim sim(vehicles, duration);
    wall += sim.run();
    benchmark::DoNotOptimize(sim.imu_samples());
  }
  const double sim_s = duration * static_cast<double>(st.iterations());
  st.counters["x_realtime"] = sim_s / wall;  // for all vehicles together
  st.counters["vehicle_x_realtime"] = vehicles * sim_s / wall;
  st.counters["us_per_vehicle_step"] = 1e6 * wall / (vehicles * sim_s * 250.0);
}
BENCHMARK(BM_InProcessFlight)->Arg(1)->Arg(16)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  if (rotorguard::config::print_schema_requested(argc, argv, "rotorguard-bench-sim", {})) return 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
