// Gains schema and loader (see gains.hpp; paper Tables 1 and 2, PX4 defaults).
#include "control/gains.hpp"

#include <cmath>

namespace rotorguard::control {
namespace {

using config::Schema;

YAML::Node vector_node(const Eigen::Vector3d& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) n.push_back(v[i]);
  return n;
}

// A PID block {p, i, d, integrator_limit}; `with_d` false leaves d out (PI loops).
Schema pid_schema(const PidGains& def, const std::string& out, const std::string& in,
                  double max_gain, double max_limit, bool with_d, const std::string& doc) {
  Schema s = Schema::Map(doc);
  s.optional("p", Schema::Number(out + "/(" + in + ")", 0.0, max_gain, "proportional gain"),
             YAML::Node(def.p));
  s.optional("i", Schema::Number(out + "/(" + in + " s)", 0.0, max_gain, "integral gain"),
             YAML::Node(def.i));
  if (with_d) {
    s.optional("d", Schema::Number(out + "/(" + in + "/s)", 0.0, max_gain, "derivative gain"),
               YAML::Node(def.d));
  }
  s.optional("integrator_limit",
             Schema::Number(out, 0.0, max_limit, "bound of the integral term"),
             YAML::Node(def.integrator_limit));
  return s;
}

// Reads a validated key; the fallback covers a schema implementation that does not
// fill defaults into absent sub-maps.
double number(const YAML::Node& map, const char* key, double fallback) {
  if (!map || !map.IsMap() || !map[key]) return fallback;
  return map[key].as<double>();
}

PidGains pid(const YAML::Node& map, const PidGains& def) {
  return {number(map, "p", def.p), number(map, "i", def.i), number(map, "d", def.d),
          number(map, "integrator_limit", def.integrator_limit)};
}

}  // namespace

config::Schema gains_schema() {
  const ControllerGains d;
  const std::string tn = "1";  // normalised torque, dimensionless (gains.hpp)

  Schema attitude = Schema::Map("outer P loops on roll/pitch (paper Table 1 rows 1, 3)");
  attitude.optional("roll_p", Schema::Number("1/s", 0.0, 100.0, "roll rate setpoint per rad of roll error"),
                    YAML::Node(d.roll_p));
  attitude.optional("pitch_p", Schema::Number("1/s", 0.0, 100.0, "pitch rate setpoint per rad of pitch error"),
                    YAML::Node(d.pitch_p));
  attitude.optional("max_rate", Schema::Number("rad/s", 0.1, 20.0, "roll/pitch rate setpoint limit"),
                    YAML::Node(d.max_roll_pitch_rate));

  Schema rate = Schema::Map("inner PI loops on roll/pitch rate (paper Table 1 rows 2, 4)");
  rate.optional("roll", pid_schema(d.roll_rate, tn, "rad/s", 10.0, 1.0, false, "roll rate PI"),
                YAML::Node(YAML::NodeType::Map));
  rate.optional("pitch", pid_schema(d.pitch_rate, tn, "rad/s", 10.0, 1.0, false, "pitch rate PI"),
                YAML::Node(YAML::NodeType::Map));

  Schema position = Schema::Map("position and velocity loops (PX4 defaults, acceleration units)");
  position.optional("horizontal_p", Schema::Number("1/s", 0.0, 10.0, "MPC_XY_P"),
                    YAML::Node(d.horizontal_position_p));
  position.optional("vertical_p", Schema::Number("1/s", 0.0, 10.0, "MPC_Z_P"),
                    YAML::Node(d.vertical_position_p));
  position.optional("horizontal_velocity",
                    pid_schema(d.horizontal_velocity, "m/s^2", "m/s", 20.0, 10.0, true,
                               "MPC_XY_VEL_{P,I,D}_ACC"),
                    YAML::Node(YAML::NodeType::Map));
  position.optional("vertical_velocity",
                    pid_schema(d.vertical_velocity, "m/s^2", "m/s", 20.0, 10.0, true,
                               "MPC_Z_VEL_{P,I,D}_ACC"),
                    YAML::Node(YAML::NodeType::Map));

  Schema limits = Schema::Map("velocity, tilt and thrust limits");
  limits.optional("max_horizontal_speed", Schema::Number("m/s", 0.1, 30.0, "MPC_XY_VEL_MAX"),
                  YAML::Node(d.max_horizontal_speed));
  limits.optional("max_speed_up", Schema::Number("m/s", 0.1, 10.0, "MPC_Z_VEL_MAX_UP"),
                  YAML::Node(d.max_speed_up));
  limits.optional("max_speed_down", Schema::Number("m/s", 0.1, 10.0, "MPC_Z_VEL_MAX_DN"),
                  YAML::Node(d.max_speed_down));
  limits.optional("max_tilt", Schema::Number("rad", 0.05, 1.4, "tilt limit of the thrust vector"),
                  YAML::Node(d.max_tilt));
  limits.optional("thrust_min", Schema::Number("1", 0.0, 1.0, "min collective, fraction of total max thrust"),
                  YAML::Node(d.thrust_min));
  limits.optional("thrust_max", Schema::Number("1", 0.0, 1.0, "max collective, fraction of total max thrust"),
                  YAML::Node(d.thrust_max));

  Schema root = Schema::Map("rotorguard controller gains (control/gains.hpp)");
  root.optional("name", Schema::String("name of the gain set, for logs"), YAML::Node(d.name));
  root.optional("attitude", attitude, YAML::Node(YAML::NodeType::Map));
  root.optional("rate", rate, YAML::Node(YAML::NodeType::Map));
  root.optional("yaw", pid_schema(d.yaw, tn, "rad", 100.0, 20.0, true,
                                  "yaw angle PID to normalised yaw torque (paper Table 1 row 5)"),
                YAML::Node(YAML::NodeType::Map));
  root.optional("torque_unit_angular_accel",
                Schema::Vector(3, "rad/s^2", 1e-3, 1e5,
                               "alpha_ref per body axis: 1 normalised torque = I*alpha_ref"),
                vector_node(d.torque_unit_angular_accel));
  root.optional("position", position, YAML::Node(YAML::NodeType::Map));
  root.optional("limits", limits, YAML::Node(YAML::NodeType::Map));
  return root;
}

ControllerGains load_gains(const std::string& path) {
  const config::Document doc = config::load(path, gains_schema());
  return gains_from(doc.root, doc.file);
}

ControllerGains parse_gains(const std::string& yaml_text, const std::string& origin) {
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw config::ConfigError(origin, e.mark.line + 1, "", e.msg);
  }
  return gains_from(config::validate(node, gains_schema(), origin), origin);
}

ControllerGains gains_from(const YAML::Node& r, const std::string& file) {
  const config::Document doc{r, file};
  const ControllerGains d;
  ControllerGains g;
  if (r["name"]) g.name = r["name"].as<std::string>();

  const YAML::Node att = r["attitude"];
  g.roll_p = number(att, "roll_p", d.roll_p);
  g.pitch_p = number(att, "pitch_p", d.pitch_p);
  g.max_roll_pitch_rate = number(att, "max_rate", d.max_roll_pitch_rate);

  const YAML::Node rate = r["rate"];
  g.roll_rate = pid(rate ? rate["roll"] : YAML::Node(), d.roll_rate);
  g.pitch_rate = pid(rate ? rate["pitch"] : YAML::Node(), d.pitch_rate);
  g.yaw = pid(r["yaw"], d.yaw);

  if (const YAML::Node a = r["torque_unit_angular_accel"]) {
    for (int i = 0; i < 3; ++i) g.torque_unit_angular_accel[i] = a[i].as<double>();
  }

  const YAML::Node pos = r["position"];
  g.horizontal_position_p = number(pos, "horizontal_p", d.horizontal_position_p);
  g.vertical_position_p = number(pos, "vertical_p", d.vertical_position_p);
  g.horizontal_velocity = pid(pos ? pos["horizontal_velocity"] : YAML::Node(), d.horizontal_velocity);
  g.vertical_velocity = pid(pos ? pos["vertical_velocity"] : YAML::Node(), d.vertical_velocity);

  const YAML::Node lim = r["limits"];
  g.max_horizontal_speed = number(lim, "max_horizontal_speed", d.max_horizontal_speed);
  g.max_speed_up = number(lim, "max_speed_up", d.max_speed_up);
  g.max_speed_down = number(lim, "max_speed_down", d.max_speed_down);
  g.max_tilt = number(lim, "max_tilt", d.max_tilt);
  g.thrust_min = number(lim, "thrust_min", d.thrust_min);
  g.thrust_max = number(lim, "thrust_max", d.thrust_max);
  if (g.thrust_min >= g.thrust_max) {
    throw doc.error_at(lim["thrust_min"] ? lim["thrust_min"] : r, "limits.thrust_min",
                       "must be below limits.thrust_max");
  }
  return g;
}

config::FileSchema gains_file_schema() { return {"gain set", "config/gains/*.yaml", gains_schema}; }

}  // namespace rotorguard::control
