// Gains schema and loader (see gains.hpp; paper Tables 1 and 2, PX4 defaults).
#include "control/gains.hpp"

#include "config/fields.hpp"

#include <cmath>

namespace rotorguard::control {
namespace {

using config::Schema;
using G = ControllerGains;

// A PID block {p, i, d, integrator_limit} at `path`, bound to the PidGains
// `ref` names; `with_d` false leaves d out (PI loops).
template <class Ref>
void pid_fields(config::Fields<G>& f, const std::string& path, Ref ref, const std::string& out, const std::string& in,
                double max_gain, double max_limit, bool with_d, const std::string& doc) {
  f.section(path, doc);
  f.bind<double>(path + ".p", Schema::Number(out + "/(" + in + ")", 0.0, max_gain, "proportional gain"),
                 [ref](G& g) -> double& { return ref(g).p; });
  f.bind<double>(path + ".i", Schema::Number(out + "/(" + in + " s)", 0.0, max_gain, "integral gain"),
                 [ref](G& g) -> double& { return ref(g).i; });
  if (with_d) {
    f.bind<double>(path + ".d", Schema::Number(out + "/(" + in + "/s)", 0.0, max_gain, "derivative gain"),
                   [ref](G& g) -> double& { return ref(g).d; });
  }
  f.bind<double>(path + ".integrator_limit", Schema::Number(out, 0.0, max_limit, "bound of the integral term"),
                 [ref](G& g) -> double& { return ref(g).integrator_limit; });
}

// Every key of a gains file, bound to its field (its default: ControllerGains').
const config::Fields<G>& gains_fields() {
  static const config::Fields<G> fields = [] {
    const std::string tn = "1";  // normalised torque, dimensionless (gains.hpp)
    config::Fields<G> f("rotorguard controller gains (control/gains.hpp)");
    f.bind("name", Schema::String("name of the gain set, for logs"), &G::name);
    f.section("attitude", "outer P loops on roll/pitch (paper Table 1 rows 1, 3)");
    f.bind("attitude.roll_p", Schema::Number("1/s", 0.0, 100.0, "roll rate setpoint per rad of roll error"), &G::roll_p);
    f.bind("attitude.pitch_p", Schema::Number("1/s", 0.0, 100.0, "pitch rate setpoint per rad of pitch error"),
           &G::pitch_p);
    f.bind("attitude.max_rate", Schema::Number("rad/s", 0.1, 20.0, "roll/pitch rate setpoint limit"),
           &G::max_roll_pitch_rate);
    f.section("rate", "inner PI loops on roll/pitch rate (paper Table 1 rows 2, 4)");
    pid_fields(f, "rate.roll", [](G& g) -> PidGains& { return g.roll_rate; }, tn, "rad/s", 10.0, 1.0, false,
               "roll rate PI");
    pid_fields(f, "rate.pitch", [](G& g) -> PidGains& { return g.pitch_rate; }, tn, "rad/s", 10.0, 1.0, false,
               "pitch rate PI");
    pid_fields(f, "yaw", [](G& g) -> PidGains& { return g.yaw; }, tn, "rad", 100.0, 20.0, true,
               "yaw angle PID to normalised yaw torque (paper Table 1 row 5)");
    f.bind("torque_unit_angular_accel",
           Schema::Vector(3, "rad/s^2", 1e-3, 1e5, "alpha_ref per body axis: 1 normalised torque = I*alpha_ref"),
           &G::torque_unit_angular_accel);
    f.section("position", "position and velocity loops (PX4 defaults, acceleration units)");
    f.bind("position.horizontal_p", Schema::Number("1/s", 0.0, 10.0, "MPC_XY_P"), &G::horizontal_position_p);
    f.bind("position.vertical_p", Schema::Number("1/s", 0.0, 10.0, "MPC_Z_P"), &G::vertical_position_p);
    pid_fields(f, "position.horizontal_velocity", [](G& g) -> PidGains& { return g.horizontal_velocity; }, "m/s^2",
               "m/s", 20.0, 10.0, true, "MPC_XY_VEL_{P,I,D}_ACC");
    pid_fields(f, "position.vertical_velocity", [](G& g) -> PidGains& { return g.vertical_velocity; }, "m/s^2", "m/s",
               20.0, 10.0, true, "MPC_Z_VEL_{P,I,D}_ACC");
    f.section("limits", "velocity, tilt and thrust limits");
    f.bind("limits.max_horizontal_speed", Schema::Number("m/s", 0.1, 30.0, "MPC_XY_VEL_MAX"), &G::max_horizontal_speed);
    f.bind("limits.max_speed_up", Schema::Number("m/s", 0.1, 10.0, "MPC_Z_VEL_MAX_UP"), &G::max_speed_up);
    f.bind("limits.max_speed_down", Schema::Number("m/s", 0.1, 10.0, "MPC_Z_VEL_MAX_DN"), &G::max_speed_down);
    f.bind("limits.max_tilt", Schema::Number("rad", 0.05, 1.4, "tilt limit of the thrust vector"), &G::max_tilt);
    f.bind("limits.thrust_min", Schema::Number("1", 0.0, 1.0, "min collective, fraction of total max thrust"),
           &G::thrust_min);
    f.bind("limits.thrust_max", Schema::Number("1", 0.0, 1.0, "max collective, fraction of total max thrust"),
           &G::thrust_max);
    return f;
  }();
  return fields;
}

}  // namespace

config::Schema gains_schema() { return gains_fields().schema(); }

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
  const ControllerGains g = gains_fields().load(r);
  const YAML::Node lim = r["limits"];
  if (g.thrust_min >= g.thrust_max) {
    throw doc.error_at(lim && lim["thrust_min"] ? lim["thrust_min"] : r, "limits.thrust_min",
                       "must be below limits.thrust_max");
  }
  return g;
}

config::FileSchema gains_file_schema() { return {"gain set", "config/gains/*.yaml", gains_schema}; }

}  // namespace rotorguard::control
