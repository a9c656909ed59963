// One vehicle integrated by SUNDIALS CVODE (Adams, fixed-point iteration), with
// ground contact handled as events rather than a stiff spring:
//  - airborne, CVODE root-finds z = 0 (touchdown). Faster than crash_speed or
//    tilted more than crash_tilt is a crash and ends the flight; otherwise the
//    vehicle lands: it is pinned level (yaw kept), motors keep spinning.
//  - landed, CVODE root-finds the instant the rotors' vertical thrust exceeds the
//    weight (lift-off) and releases the body.
// Inputs are held between calls to set_command(); CVodeReInit happens only at
// those real jumps (touchdown, lift-off), not at every control step.
#pragma once

#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>

#include <string>
#include <utility>
#include <vector>

#include "dynamics/quadrotor.hpp"

namespace rotorguard::dynamics {

struct ContactEvent {
  enum class Kind { kTookOff, kLanded, kCrashed } kind;
  double t;             // [s]
  double impact_speed;  // vertical speed at touchdown [m/s]; 0 for take-off
  double tilt;          // tilt at touchdown [rad]
};

struct IntegratorTolerances {
  double rtol = 1e-6;
  double atol_position = 1e-6;  // [m]; velocity and rates use the same figure in SI
  double atol_quaternion = 1e-8;
  double atol_rotor = 1e-4;     // [rad/s]
  double atol_angle = 1e-2;     // propeller angle [rad]: only the phase of a ripple
};

class VehicleSimulator {
 public:
  VehicleSimulator(const VehicleParams& params, const RigidBodyState& initial, double t0,
                   const IntegratorTolerances& tol = {}, ImbalanceModel imbalance = ImbalanceModel::kClosedForm);
  ~VehicleSimulator();
  VehicleSimulator(const VehicleSimulator&) = delete;
  VehicleSimulator& operator=(const VehicleSimulator&) = delete;

  void set_command(const MotorCommands& u) noexcept { inputs_.command = u; }
  // The command of one control step of dt as the ESCs receive it: a rotor whose
  // signal is lost (loss_signal fault) gets none for this step.
  void set_command(const MotorCommands& u, double dt) noexcept;
  // Rotor faults of this vehicle (replaces any before).
  void set_faults(FaultSchedule faults);
  FaultLabel label(double t) const noexcept { return faults_.label(t); }
  void set_external_force(const Eigen::Vector3d& f_world) noexcept { inputs_.external_force = f_world; }
  // Air velocity around the vehicle (mean wind plus gust), world NED [m/s].
  void set_wind(const Eigen::Vector3d& wind_world) noexcept { inputs_.wind = wind_world; }
  const Eigen::Vector3d& wind() const noexcept { return inputs_.wind; }
  const MotorCommands& command() const noexcept { return inputs_.command; }

  // Integrates to t >= time(). Stops early, at the impact, when the vehicle
  // crashes. Throws std::runtime_error if CVODE fails.
  void advance_to(double t);
  // The inputs (command, wind, force) stay as they are until t: advance_to()
  // to a time before it lets CVODE step past that time and interpolates the
  // state there (its dense output) instead of stopping, so that the IMU's
  // samples within a control step cost no integrator step of their own.
  // Until this is called (or once t has passed), every advance_to() stops
  // the integrator at its time.
  void hold_inputs_until(double t) noexcept { hold_until_ = t; }

  double time() const noexcept { return t_; }
  const RigidBodyState& state() const noexcept { return state_; }
  // True specific force (a - g) in body FRD at time() [m/s^2], the
  // propellers' residual imbalance included (ImbalanceModel).
  Eigen::Vector3d specific_force() const noexcept;
  // What the IMU samples at time(): the true body rates [rad/s] (the state's,
  // plus the residual imbalance's response where it is in closed form) and
  // specific_force(), the right-hand side evaluated once for both.
  void imu_truth(Eigen::Vector3d& rates, Eigen::Vector3d& specific_force) const noexcept;
  bool crashed() const noexcept { return state_.phase == Phase::kCrashed; }
  // Rotor thrusts at time() with faults [N].
  Eigen::Vector4d rotor_thrusts() const noexcept {
    double y[kStateSize];
    QuadrotorModel::pack(state_, y);
    return model_.rotor_thrusts(t_, y, inputs_);
  }

  // Contact events since the last call.
  std::vector<ContactEvent> take_events() { return std::exchange(events_, {}); }

  const QuadrotorModel& model() const noexcept { return model_; }
  long cvode_steps() const noexcept;
  // |q| of the integrated state vector before normalisation (for tests).
  double raw_quaternion_norm() const noexcept;

 private:
  static int rhs(double t, N_Vector y, N_Vector ydot, void* user) noexcept;
  static int root(double t, N_Vector y, double* g, void* user) noexcept;
  void integrate_to(double t, double stop);
  void on_root(double t);
  void reinit(double t);
  void sync_state() noexcept;

  QuadrotorModel model_;
  QuadrotorInputs inputs_;
  RigidBodyState state_;
  double t_;
  double hold_until_ = 0.0;
  SUNContext ctx_ = nullptr;
  N_Vector y_ = nullptr;
  N_Vector abstol_ = nullptr;
  SUNNonlinearSolver nls_ = nullptr;
  void* cvode_ = nullptr;
  std::string cvode_error_;  // CVODE's last error message (its error handler's)
  std::vector<ContactEvent> events_;
  FaultSchedule faults_;
};

}  // namespace rotorguard::dynamics
