#include "dynamics/vehicle.hpp"

#include "config/fields.hpp"

#include <cmath>

namespace rotorguard::dynamics {

using config::Schema;

VehicleParams VehicleParams::iris() {
  VehicleParams p;
  // PX4 quad-X: 1 front-right CCW, 2 rear-left CCW, 3 front-left CW, 4 rear-right CW;
  // residual propeller imbalance as config/vehicles/iris.yaml explains.
  p.rotors[0] = {{0.13, 0.22, 0.0}, +1, 0.30};
  p.rotors[1] = {{-0.13, -0.20, 0.0}, +1, 0.38};
  p.rotors[2] = {{0.13, -0.22, 0.0}, -1, 0.26};
  p.rotors[3] = {{-0.13, 0.20, 0.0}, -1, 0.34};
  p.angular_drag = {0.0, 0.0, 6.4e-4};  // as config/vehicles/iris.yaml explains
  return p;
}

namespace {

using P = VehicleParams;

// The vehicle file's keys, bound to VehicleParams' fields (their defaults:
// its initialisers); the rotors and the IMU pipeline file are read by the loader.
const config::Fields<P>& vehicle_fields() {
  static const config::Fields<P> fields = [] {
    Schema rotor = Schema::Map("one rotor")
                       .required("position", Schema::Vector(3, "m", -10, 10, "hub position, body FRD"))
                       .required("direction", Schema::Enum({"ccw", "cw"}, "spin seen from above"))
                       .optional("imbalance", Schema::Number("N", 0, 100, "residual propeller imbalance force at hover speed"),
                                 YAML::Node(0.0));
    config::Fields<P> f("quadrotor vehicle");
    f.bind_required("name", Schema::String("vehicle model name"), &P::name);
    f.bind_required("mass", Schema::Number("kg", 0.01, 1000, "total mass"), &P::mass);
    f.bind_required("inertia", Schema::Vector(3, "kg m^2", 1e-6, 1000, "diagonal inertia Ixx Iyy Izz, body FRD"),
                    &P::inertia);
    f.require("rotors", Schema::List(rotor, 4, 4, "rotors 1..4 in PX4 quad-X order"));
    f.bind_required("thrust_constant", Schema::Number("N s^2", 1e-9, 1, "thrust = k omega^2"), &P::thrust_constant);
    f.bind_required("moment_constant", Schema::Number("m", 0, 1, "drag torque = km thrust"), &P::moment_constant);
    f.bind_required("motor_tau_up", Schema::Number("s", 1e-4, 1, "motor time constant, speeding up"), &P::motor_tau_up);
    f.bind_required("motor_tau_down", Schema::Number("s", 1e-4, 1, "motor time constant, slowing down"),
                    &P::motor_tau_down);
    f.bind_required("max_rotor_speed", Schema::Number("rad/s", 1, 1e5, "rotor speed at command 1"), &P::max_rotor_speed);
    f.bind("linear_drag", Schema::Vector(3, "N s/m", 0, 100, "body drag F = -c v_body"), &P::linear_drag);
    f.bind("angular_drag", Schema::Vector(3, "N m s^2", 0, 1, "rotational drag torque = -c w|w| per body axis"),
           &P::angular_drag);
    f.bind("crash_speed", Schema::Number("m/s", 0.01, 100, "touchdown speed that is a crash"), &P::crash_speed);
    f.bind("crash_tilt", Schema::Number("rad", 0.01, 3.2, "touchdown tilt that is a crash"), &P::crash_tilt);
    f.section("imu", "IMU noise (PX4 Gazebo IMU plugin parameters)");
    f.bind<double>("imu.gyro_noise_density", Schema::Number("rad/s/sqrt(Hz)", 0, 1),
                   [](P& p) -> double& { return p.imu.gyro_noise_density; });
    f.bind<double>("imu.gyro_random_walk", Schema::Number("rad/s^2/sqrt(Hz)", 0, 1),
                   [](P& p) -> double& { return p.imu.gyro_random_walk; });
    f.bind<double>("imu.accel_noise_density", Schema::Number("m/s^2/sqrt(Hz)", 0, 10),
                   [](P& p) -> double& { return p.imu.accel_noise_density; });
    f.bind<double>("imu.accel_random_walk", Schema::Number("m/s^3/sqrt(Hz)", 0, 10),
                   [](P& p) -> double& { return p.imu.accel_random_walk; });
    f.bind<double>("imu.gyro_range", Schema::Number("rad/s", 1, 1000, "each gyro axis saturates here (2000 deg/s)"),
                   [](P& p) -> double& { return p.imu.gyro_range; });
    f.bind<double>("imu.accel_range", Schema::Number("m/s^2", 1, 10000, "each accelerometer axis saturates here (16 g)"),
                   [](P& p) -> double& { return p.imu.accel_range; });
    f.declare("imu.pipeline", Schema::Path(true, "the autopilot's IMU pipeline profile (config/imu/*.yaml); "
                                                 "none: the truth point-sampled at the plant's imu_rate"));
    return f;
  }();
  return fields;
}

}  // namespace

Schema vehicle_schema() { return vehicle_fields().schema(); }

VehicleParams load_vehicle(const std::string& path) {
  const config::Document doc = config::load(path, vehicle_schema());
  const YAML::Node& r = doc.root;
  VehicleParams p = vehicle_fields().load(r);
  for (int i = 0; i < kRotors; ++i) {
    const YAML::Node rn = r["rotors"][i];
    p.rotors[i].position = Eigen::Vector3d(rn["position"][0].as<double>(), rn["position"][1].as<double>(),
                                           rn["position"][2].as<double>());
    p.rotors[i].direction = rn["direction"].as<std::string>() == "ccw" ? +1 : -1;
    p.rotors[i].imbalance = rn["imbalance"].as<double>();
  }
  const YAML::Node imu = r["imu"];
  if (imu["pipeline"]) p.imu_pipeline = load_imu_pipeline(imu["pipeline"].as<std::string>());
  // A quad must be able to lift itself: otherwise every flight is a silent failure.
  if (p.max_thrust_per_rotor() * kRotors <= p.mass * kGravity) {
    throw doc.error_at(r["max_rotor_speed"], "max_rotor_speed",
                       "4 rotors at max speed cannot lift the vehicle's weight");
  }
  return p;
}

config::FileSchema vehicle_file_schema() { return {"vehicle file", "config/vehicles/*.yaml", vehicle_schema}; }

}  // namespace rotorguard::dynamics
