// rotorguard-fit on a flight rotorguard-campaign flew: a vehicle of known
// parameters (the Iris with its thrust constant, motor lags, inertia, IMU noise
// and propeller imbalances all changed) flies one nominal 40 s random-waypoint
// flight through the real services; rotorguard-fit, from the recording alone
// and the Iris as its base, recovers each within the tolerance stated here.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "dynamics/vehicle.hpp"
#include "dynamics/vehicle_family.hpp"
#include "fleet.hpp"
#include "process.hpp"

namespace rotorguard::testing {
namespace {

TEST(Fit, RecoversTheParametersOfTheVehicleThatFlewANominalCampaignFlight) {
  TempDir dir;
  dynamics::VehicleParams truth = dynamics::load_vehicle(source("config/vehicles/iris.yaml"));
  truth.name = "known";
  truth.thrust_constant = 6.4e-6;
  truth.motor_tau_up = 0.02;
  truth.motor_tau_down = 0.04;
  truth.inertia = Eigen::Vector3d(0.036, 0.033, 0.062);
  truth.imu.gyro_noise_density *= 2.0;
  truth.imu.accel_noise_density *= 1.5;
  const double imbalances[4] = {0.30, 0.36, 0.26, 0.40};
  double ms = 0;
  for (int i = 0; i < 4; ++i) truth.rotors[std::size_t(i)].imbalance = imbalances[i], ms += imbalances[i] * imbalances[i] / 4;
  const std::string vehicle = dir.file("known.yaml", dynamics::vehicle_yaml(truth, ""));
  const std::string spec = dir.file(
      "spec.yaml", "name: fit\nflights: 1\nduration: 40.0\nvehicle: " + vehicle +
                       "\nlabels: {hover: 1, stabilize: 0, abrupt: 0, destabilize: 0, loss_signal: 0, failure: 0}\n"
                       "payload: [0.0, 0.0]\nmission: {kinds: {hover: 0, random: 1}, speed: [2.0, 3.0], waypoints: 8}\n");
  const std::string rec = dir.path("flight.sqlite");
  {
    Fleet fleet(dir, 61);
    Child& c = fleet.start("rotorguard-campaign", {"--preset", spec, "--seed", "3", "--out", rec, "--no-progress",
                   "--work-dir", dir.path("work")}, "campaign");
    const ExitStatus s = c.wait(std::chrono::seconds(240));
    ASSERT_EQ(s.code, 0) << c.log();
  }
  const std::string out = dir.path("fitted.yaml"), report = dir.path("report.txt");
  Child fit({bin("rotorguard-fit"), rec, "--vehicle", source("config/vehicles/iris.yaml"), "--out", out, "--report", report},
            dir.path("fit.log"));
  const ExitStatus s = fit.wait(std::chrono::seconds(120));
  ASSERT_EQ(s.code, 0) << fit.log();
  const std::string log = fit.log();
  std::printf("%s", log.c_str());
  const dynamics::VehicleParams got = dynamics::load_vehicle(out);
  const auto within = [&](const char* what, double value, double want, double tolerance) {
    EXPECT_NEAR(value / want, 1.0, tolerance) << what << ": " << value << " for " << want << "\n" << log;
  };
  within("thrust constant", got.thrust_constant, truth.thrust_constant, 0.03);
  within("motor lag up", got.motor_tau_up, truth.motor_tau_up, 0.25);
  within("motor lag down", got.motor_tau_down, truth.motor_tau_down, 0.25);
  within("inertia x", got.inertia.x(), truth.inertia.x(), 0.2);
  within("inertia y", got.inertia.y(), truth.inertia.y(), 0.2);
  within("gyro noise density", got.imu.gyro_noise_density, truth.imu.gyro_noise_density, 0.15);
  within("accel noise density", got.imu.accel_noise_density, truth.imu.accel_noise_density, 0.15);
  // Rotors 1 and 2 (and 3 and 4) turn one way at nearly one speed: their lines
  // add by their relative phase (fit.hpp), 27% below the RMS in this flight.
  within("imbalance (RMS of the four)", got.rotors[0].imbalance, std::sqrt(ms), 0.35);
  // What a flight cannot tell stays the base's.
  EXPECT_EQ(got.mass, dynamics::VehicleParams::iris().mass);
  EXPECT_EQ(got.max_rotor_speed, truth.max_rotor_speed);
  EXPECT_NE(log.find("not identified from a flight"), std::string::npos) << log;

  // The same flight as a PX4 ULog (rotorguard-export): fitted from the log
  // itself, imported on the way, the same vehicle within float32's rounding.
  const std::string ulg = dir.path("flight.ulg");
  Child exp({bin("rotorguard-export"), "--in", rec, "--format", "ulog", "--out", ulg}, dir.path("export.log"));
  ASSERT_EQ(exp.wait(std::chrono::seconds(60)).code, 0) << exp.log();
  const std::string from_log = dir.path("from-log.yaml");
  Child fit_log({bin("rotorguard-fit"), ulg, "--vehicle", source("config/vehicles/iris.yaml"), "--mass", "1.5", "--out",
                 from_log},
                dir.path("fit-log.log"));
  ASSERT_EQ(fit_log.wait(std::chrono::seconds(120)).code, 0) << fit_log.log();
  const dynamics::VehicleParams again = dynamics::load_vehicle(from_log);
  EXPECT_NEAR(again.thrust_constant / got.thrust_constant, 1.0, 0.01) << fit_log.log();
  EXPECT_NEAR(again.motor_tau_up / got.motor_tau_up, 1.0, 0.1) << fit_log.log();
  EXPECT_NEAR(again.inertia.x() / got.inertia.x(), 1.0, 0.05) << fit_log.log();
  EXPECT_NEAR(again.imu.gyro_noise_density / got.imu.gyro_noise_density, 1.0, 0.05) << fit_log.log();
}

// A file that is not the ULog its name says is refused with the importer's
// reason and offset, and nothing is written.
TEST(Fit, ABrokenLogIsRefusedAndNothingWritten) {
  TempDir dir;
  const std::string log = dir.file("flight.ulg", "ULog");
  Child fit({bin("rotorguard-fit"), log, "--out", dir.path("x.yaml")}, dir.path("fit.log"));
  const ExitStatus s = fit.wait(std::chrono::seconds(30));
  EXPECT_EQ(s.code, 1) << fit.log();
  EXPECT_NE(fit.log().find("flight.ulg"), std::string::npos) << fit.log();
  EXPECT_NE(fit.log().find("byte 0"), std::string::npos) << fit.log();
  EXPECT_FALSE(std::filesystem::exists(dir.path("x.yaml")));
}

}  // namespace
}  // namespace rotorguard::testing
