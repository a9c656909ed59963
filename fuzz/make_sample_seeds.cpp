// Writes fuzz_samples' seed corpus: one serialized sample of every IDL type,
// prefixed with the byte that selects its decoder, into DIR (fuzz/corpus/
// fuzz_samples). Sequences hold two elements, so that the fuzzer starts from
// their lengths. Regenerate after an IDL change:
//   build-san/fuzz/make_sample_seeds fuzz/corpus/fuzz_samples
#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdio>
#include <fstream>
#include <string>

#include "dds/types.hpp"
#include "dds/foreign_types.hpp"

namespace {

template <class T>
void write(const std::string& dir, int selector, const char* name, T sample) {
  typename rotorguard::dds::TypeTraits<T>::PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&sample)());
  if (!type.serialize(&sample, &payload)) {
    std::fprintf(stderr, "cannot serialize %s\n", name);
    std::exit(1);
  }
  std::ofstream out(dir + "/" + name, std::ios::binary);
  const char s = static_cast<char>(selector);
  out.write(&s, 1);
  out.write(reinterpret_cast<const char*>(payload.data), payload.length);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: make_sample_seeds DIR\n");
    return 2;
  }
  const std::string dir = argv[1];
  rotorguard::ImuSample imu;
  imu.vehicle_id(7), imu.stamp_ns(2'000'000), imu.seq(1), imu.gyro({0.1, -0.2, 0.3}),
      imu.specific_force({0.0, 0.0, -9.81});
  rotorguard::ImuBatch batch;
  batch.plant_id(1), batch.step(1), batch.imu({imu, imu});
  rotorguard::VehicleState state;
  state.vehicle_id(7), state.stamp_ns(4'000'000);
  rotorguard::MotorCommand cmd;
  cmd.vehicle_id(7), cmd.command({0.5, 0.5, 0.5, 0.5});
  rotorguard::Waypoint wp;
  rotorguard::Mission mission;
  mission.vehicle_id(7), mission.waypoints({wp, wp});
  rotorguard::StateBatch states;
  states.plant_id(1), states.states({state, state});
  rotorguard::CommandBatch commands;
  commands.commands({cmd, cmd});
  rotorguard::GroundTruth truth;
  truth.vehicle_id(7);
  rotorguard::RecordBatch record;
  record.plant_id(1), record.imu({imu, imu}), record.truth({truth, truth}), record.states({state}),
      record.commands({cmd});
  rotorguard::FlightInfo flight;
  flight.vehicle_id(7), flight.model("iris"), flight.tag("seed");
  rotorguard::Gust gust;
  rotorguard::WindCommand wind;
  wind.vehicle_id(7), wind.gusts({gust, gust});
  rotorguard::ScenarioManifest manifest;
  manifest.name("seed");
  rotorguard::VehicleEvent event;
  event.vehicle_id(7), event.detail("seed");
  rotorguard::GainCommand gains;
  gains.vehicle_id(7), gains.name("paper_table1");
  rotorguard::Detection det;
  det.vehicle_id(7), det.classes(21);
  rotorguard::InferenceHealth health;
  health.instance_id(1), health.vehicle_ids("1-16,40");
  write(dir, 0, "imu", imu);
  write(dir, 1, "imu_batch", batch);
  write(dir, 2, "state", state);
  write(dir, 3, "motor_command", cmd);
  write(dir, 4, "mission", mission);
  write(dir, 5, "setpoint", rotorguard::Setpoint{});
  write(dir, 6, "vehicle_event", event);
  write(dir, 7, "state_batch", states);
  write(dir, 8, "ground_truth", truth);
  write(dir, 9, "fault_command", rotorguard::FaultCommand{});
  write(dir, 10, "gain_command", gains);
  write(dir, 11, "command_batch", commands);
  write(dir, 12, "record_batch", record);
  write(dir, 13, "flight_info", flight);
  write(dir, 14, "wind_command", wind);
  write(dir, 15, "scenario_manifest", manifest);
  write(dir, 16, "detection", det);
  write(dir, 17, "inference_health", health);
  write(dir, 18, "filtered_imu", imu);
  px4_msgs::msg::dds_::SensorCombined_ combined;
  combined.timestamp(1'234'567), combined.gyro_rad({0.1f, -0.2f, 0.3f}), combined.accelerometer_m_s2({0.f, 0.f, -9.81f});
  write(dir, 20, "px4_sensor_combined", combined);
  px4_msgs::msg::dds_::VehicleImu_ vimu;
  vimu.timestamp(1'234'567), vimu.timestamp_sample(1'234'000), vimu.delta_angle_dt(4000), vimu.delta_velocity_dt(4000);
  write(dir, 21, "px4_vehicle_imu", vimu);
  px4_msgs::msg::dds_::VehicleLandDetected_ land;
  land.timestamp(1'234'567), land.landed(true);
  write(dir, 22, "px4_vehicle_land_detected", land);
  sensor_msgs::msg::dds_::Imu_ ap;
  ap.header().frame_id("base_link");
  write(dir, 23, "ap_imu", ap);
  px4_msgs::msg::dds_::ActuatorMotors_ motors;
  motors.timestamp(1'234'867), motors.timestamp_sample(1'234'567);
  motors.control({0.5f, 0.5f, 0.5f, 0.5f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f, 0.f});
  write(dir, 24, "px4_actuator_motors", motors);
  return 0;
}
