#include "dynamics/vehicle.hpp"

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
  return p;
}

Schema vehicle_schema() {
  const VehicleParams d = VehicleParams::iris();
  auto vec = [](const Eigen::Vector3d& v) {
    YAML::Node n;
    for (int i = 0; i < 3; ++i) n.push_back(v[i]);
    return n;
  };
  Schema rotor = Schema::Map("one rotor")
                     .required("position", Schema::Vector(3, "m", -10, 10, "hub position, body FRD"))
                     .required("direction", Schema::Enum({"ccw", "cw"}, "spin seen from above"))
                     .optional("imbalance", Schema::Number("N", 0, 100, "residual propeller imbalance force at hover speed"),
                               YAML::Node(0.0));
  Schema imu = Schema::Map("IMU noise (PX4 Gazebo IMU plugin parameters)")
                   .optional("gyro_noise_density", Schema::Number("rad/s/sqrt(Hz)", 0, 1),
                             YAML::Node(d.imu.gyro_noise_density))
                   .optional("gyro_random_walk", Schema::Number("rad/s^2/sqrt(Hz)", 0, 1),
                             YAML::Node(d.imu.gyro_random_walk))
                   .optional("accel_noise_density", Schema::Number("m/s^2/sqrt(Hz)", 0, 10),
                             YAML::Node(d.imu.accel_noise_density))
                   .optional("accel_random_walk", Schema::Number("m/s^3/sqrt(Hz)", 0, 10),
                             YAML::Node(d.imu.accel_random_walk))
                   .optional("pipeline", Schema::Path(true, "the autopilot's IMU pipeline profile (config/imu/*.yaml); "
                                                            "none: the truth point-sampled at the plant's imu_rate"));
  return Schema::Map("quadrotor vehicle")
      .required("name", Schema::String("vehicle model name"))
      .required("mass", Schema::Number("kg", 0.01, 1000, "total mass"))
      .required("inertia", Schema::Vector(3, "kg m^2", 1e-6, 1000, "diagonal inertia Ixx Iyy Izz, body FRD"))
      .required("rotors", Schema::List(rotor, 4, 4, "rotors 1..4 in PX4 quad-X order"))
      .required("thrust_constant", Schema::Number("N s^2", 1e-9, 1, "thrust = k omega^2"))
      .required("moment_constant", Schema::Number("m", 0, 1, "drag torque = km thrust"))
      .required("motor_tau_up", Schema::Number("s", 1e-4, 1, "motor time constant, speeding up"))
      .required("motor_tau_down", Schema::Number("s", 1e-4, 1, "motor time constant, slowing down"))
      .required("max_rotor_speed", Schema::Number("rad/s", 1, 1e5, "rotor speed at command 1"))
      .optional("linear_drag", Schema::Vector(3, "N s/m", 0, 100, "body drag F = -c v_body"),
                vec(d.linear_drag))
      .optional("crash_speed", Schema::Number("m/s", 0.01, 100, "touchdown speed that is a crash"),
                YAML::Node(d.crash_speed))
      .optional("crash_tilt", Schema::Number("rad", 0.01, 3.2, "touchdown tilt that is a crash"),
                YAML::Node(d.crash_tilt))
      .optional("imu", imu, YAML::Node(YAML::NodeType::Map));
}

VehicleParams load_vehicle(const std::string& path) {
  const config::Document doc = config::load(path, vehicle_schema());
  const YAML::Node& r = doc.root;
  auto vec3 = [](const YAML::Node& n) {
    return Eigen::Vector3d(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
  };
  VehicleParams p;
  p.name = r["name"].as<std::string>();
  p.mass = r["mass"].as<double>();
  p.inertia = vec3(r["inertia"]);
  for (int i = 0; i < kRotors; ++i) {
    const YAML::Node rn = r["rotors"][i];
    p.rotors[i].position = vec3(rn["position"]);
    p.rotors[i].direction = rn["direction"].as<std::string>() == "ccw" ? +1 : -1;
    p.rotors[i].imbalance = rn["imbalance"].as<double>();
  }
  p.thrust_constant = r["thrust_constant"].as<double>();
  p.moment_constant = r["moment_constant"].as<double>();
  p.motor_tau_up = r["motor_tau_up"].as<double>();
  p.motor_tau_down = r["motor_tau_down"].as<double>();
  p.max_rotor_speed = r["max_rotor_speed"].as<double>();
  p.linear_drag = vec3(r["linear_drag"]);
  p.crash_speed = r["crash_speed"].as<double>();
  p.crash_tilt = r["crash_tilt"].as<double>();
  const YAML::Node imu = r["imu"];
  p.imu.gyro_noise_density = imu["gyro_noise_density"].as<double>();
  p.imu.gyro_random_walk = imu["gyro_random_walk"].as<double>();
  p.imu.accel_noise_density = imu["accel_noise_density"].as<double>();
  p.imu.accel_random_walk = imu["accel_random_walk"].as<double>();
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
