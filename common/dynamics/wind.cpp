#include "dynamics/wind.hpp"

#include "config/fields.hpp"

#include <algorithm>
#include <cmath>

namespace rotorguard::dynamics {

namespace {
constexpr double kFt = 0.3048;
constexpr double kPi = 3.14159265358979323846;

// Where a wind blowing FROM `direction` (clockwise from north) moves the air: the
// opposite way, horizontal in NED.
Eigen::Vector3d blowing_from(double direction, double speed) noexcept {
  return {-speed * std::cos(direction), -speed * std::sin(direction), 0.0};
}
}  // namespace

Eigen::Vector3d gust_velocity(const std::vector<WindParams::Gust>& gusts, double t) noexcept {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const WindParams::Gust& g : gusts) {
    if (!(g.duration > 0) || t < g.onset || t > g.onset + g.duration) continue;
    const double shape = 0.5 * (1.0 - std::cos(2.0 * kPi * (t - g.onset) / g.duration));
    sum += shape * blowing_from(g.direction, g.amplitude);
    sum.z() += shape * g.down;
  }
  return sum;
}

namespace {

// A wind's keys, bound to WindParams' fields (their defaults); the gusts are
// read by wind_from().
const config::Fields<WindParams>& wind_fields() {
  static const config::Fields<WindParams> fields = [] {
    using config::Schema;
    const Schema gust =
        Schema::Map("one discrete gust, MIL-F-8785C 1-cosine in time")
            .required("onset", Schema::Number("s", 0.0, 1e7, "simulation time the gust starts"))
            .required("duration", Schema::Number("s", 0.05, 600.0, "from onset back to zero; peak at half of it"))
            .required("amplitude", Schema::Number("m/s", 0.0, 40.0, "horizontal peak"))
            .optional("direction",
                      Schema::Number("rad", -7.0, 7.0, "blowing from, clockwise from north; default: the wind's"))
            .optional("down", Schema::Number("m/s", -20.0, 20.0, "vertical peak, positive down (NED)"), YAML::Node(0.0));
    config::Fields<WindParams> f("steady wind, discrete gusts and Dryden turbulence (MIL-F-8785C)");
    f.bind("speed", Schema::Number("m/s", 0.0, 40.0, "mean wind"), &WindParams::speed);
    f.bind("direction", Schema::Number("rad", -7.0, 7.0, "blowing from, clockwise from north"), &WindParams::direction);
    f.bind("turbulence_w20", Schema::Number("m/s", 0.0, 40.0, "wind at 20 ft for the turbulence intensity; 0 = none"),
           &WindParams::turbulence_w20);
    f.declare("gusts", Schema::List(gust, 0, 256, "discrete gusts"));
    return f;
  }();
  return fields;
}

}  // namespace

config::Schema wind_schema() { return wind_fields().schema(); }

WindParams wind_from(const YAML::Node& n) {
  WindParams p = wind_fields().load(n);
  if (const YAML::Node gusts = n["gusts"]) {
    for (const YAML::Node& g : gusts) {
      WindParams::Gust gust;
      gust.onset = g["onset"].as<double>();
      gust.duration = g["duration"].as<double>();
      gust.amplitude = g["amplitude"].as<double>();
      gust.direction = g["direction"] ? g["direction"].as<double>() : p.direction;
      gust.down = g["down"].as<double>();
      p.gusts.push_back(gust);
    }
  }
  return p;
}

DrydenTurbulence::DrydenTurbulence(const WindParams& params, std::uint64_t seed) : p_(params), rng_(seed) {}

void DrydenTurbulence::set_params(const WindParams& params) { p_ = params; }

void DrydenTurbulence::scales(double altitude, double w20, double& L_u, double& L_w, double& sigma_u,
                              double& sigma_w) noexcept {
  const double h = std::clamp(altitude / kFt, 10.0, 1000.0);  // the form holds from 10 to 1000 ft
  const double k = 0.177 + 0.000823 * h;
  L_w = h * kFt;
  L_u = h / std::pow(k, 1.2) * kFt;
  sigma_w = 0.1 * w20;
  sigma_u = sigma_w / std::pow(k, 0.4);
}

Eigen::Vector3d DrydenTurbulence::step(double dt, double altitude, double airspeed) noexcept {
  t_ += dt;
  // The mean wind blows from `direction`: it moves the air along -(c, s).
  const double c = std::cos(p_.direction), s = std::sin(p_.direction);
  const Eigen::Vector3d steady = Eigen::Vector3d(-p_.speed * c, -p_.speed * s, 0.0) + gust_velocity(p_.gusts, t_);
  if (p_.turbulence_w20 <= 0) return steady;
  double L_u, L_w, s_u, s_w;
  scales(altitude, p_.turbulence_w20, L_u, L_w, s_u, s_w);
  const double V = std::max({airspeed, p_.speed, 1.0});
  // u: first order, Phi(w) = s^2 (2T/pi) / (1 + T^2 w^2): exact discretisation
  // of the Gauss-Markov process with variance s^2 and time constant T.
  const double Tu = L_u / V;
  const double a = std::exp(-dt / Tu);
  u_ = a * u_ + s_u * std::sqrt(1.0 - a * a) * normal_(rng_);
  // v, w: Phi(w) = s^2 (T/pi) (1 + 3 T^2 w^2) / (1 + T^2 w^2)^2, realised as
  // H(s) = s sqrt(T/pi) (1 + sqrt3 T s) / (1 + T s)^2 on white noise of
  // one-sided density 1 (variance pi/dt per sample): two first-order stages
  // z1, z2 and y = K (sqrt3 z1 + (1 - sqrt3) z2).
  auto second_order = [&](double L, double sigma, double& z1, double& z2) {
    const double T = L / V;
    const double K = sigma * std::sqrt(T / kPi);
    const double n = std::sqrt(kPi / dt) * normal_(rng_);
    const double b = std::exp(-dt / T);
    // The first stage responds exactly to the input held over dt; the second
    // takes its input (z1) as the mean of its values at both ends of the step.
    const double z1_new = b * z1 + (1.0 - b) * n;
    z2 = b * z2 + (1.0 - b) * 0.5 * (z1 + z1_new);
    z1 = z1_new;
    return K * (std::sqrt(3.0) * z1 + (1.0 - std::sqrt(3.0)) * z2);
  };
  const double v = second_order(L_u, s_u, v1_, v2_);
  const double w = second_order(L_w, s_w, w1_, w2_);
  // u along the mean wind's direction of travel -(c, s), v to its right (s, -c)
  // (north-east-down: right is clockwise), w down.
  const Eigen::Vector3d turbulence(-u_ * c + v * s, -u_ * s - v * c, w);
  return steady + turbulence;
}

}  // namespace rotorguard::dynamics
