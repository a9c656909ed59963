// A simple LiPo battery for the export columns (voltage, current): open-circuit
// voltage linear in state of charge, an internal resistance (voltage sags with
// current), and the current the rotors draw from momentum theory:
//   P_rotor = T^1.5 / sqrt(2 rho A) / FM,   P_electric = sum P_rotor / eta
// (k w^2 with the PX4 moment constant is a yaw-torque model, not a power model).
// Defaults: the Iris's 3S 5.1 Ah pack, 10-inch propellers.
#pragma once

#include <Eigen/Core>

namespace rotorguard::dynamics {

struct BatteryParams {
  int cells = 3;
  double capacity_ah = 5.1;             // [Ah]
  double internal_resistance = 0.03;    // [ohm], whole pack
  double cell_full = 4.2, cell_empty = 3.5;  // open-circuit cell voltage at 100% and 0% [V]
  double rotor_radius = 0.127;          // [m]
  double figure_of_merit = 0.6;         // rotor efficiency against ideal momentum theory
  double drive_efficiency = 0.8;        // motor and ESC
  double idle_current = 0.5;            // avionics [A]
};

class Battery {
 public:
  explicit Battery(const BatteryParams& p = {}) : p_(p) {}
  // Draws the power for rotor thrusts T [N] over dt; updates voltage and current.
  void step(const Eigen::Vector4d& thrust, double dt) noexcept;
  double voltage() const noexcept { return voltage_; }
  double current() const noexcept { return current_; }
  double state_of_charge() const noexcept { return soc_; }
  double open_circuit_voltage() const noexcept;

 private:
  BatteryParams p_;
  double soc_ = 1.0;
  double current_ = 0.0;
  double voltage_ = 12.6;
};

}  // namespace rotorguard::dynamics
