// The PX4 SITL Iris (docs/architecture.md), built by hand for the control tests so they do
// not depend on the dynamics library's VehicleParams::iris() or YAML loader.
#pragma once

#include "dynamics/vehicle.hpp"

namespace rotorguard::control::test {

inline dynamics::VehicleParams iris_params() {
  dynamics::VehicleParams v;
  v.name = "iris";
  v.mass = 1.5;
  v.inertia = {0.029125, 0.029125, 0.055225};
  v.rotors[0] = {{+0.13, +0.22, 0.0}, +1};  // 1 front-right CCW
  v.rotors[1] = {{-0.13, -0.20, 0.0}, +1};  // 2 rear-left CCW
  v.rotors[2] = {{+0.13, -0.22, 0.0}, -1};  // 3 front-left CW
  v.rotors[3] = {{-0.13, +0.20, 0.0}, -1};  // 4 rear-right CW
  v.thrust_constant = 5.84e-6;
  v.moment_constant = 0.06;
  v.motor_tau_up = 0.0125;
  v.motor_tau_down = 0.025;
  v.max_rotor_speed = 1100.0;
  return v;
}

}  // namespace rotorguard::control::test
