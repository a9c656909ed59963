#include "dynamics/vehicle_sim.hpp"

#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <utility>

namespace rotorguard::dynamics {
namespace {

void check(int flag, const char* what) {
  if (flag < 0) throw std::runtime_error(std::string("CVODE ") + what + " failed (flag " + std::to_string(flag) + ")");
}

// CVODE's own words: an error is kept for the exception that reports it (and
// from there a plant's SIM_FAILED event), instead of CVODE's print to stderr;
// a warning is printed as CVODE prints it.
void keep_cvode_error(int code, const char* module, const char* function, char* msg, void* data) {
  if (code < 0) {
    *static_cast<std::string*>(data) = std::string(function) + ": " + msg;
  } else {
    std::fprintf(stderr, "\n[%s WARNING]  %s\n  %s\n\n", module, function, msg);
  }
}

// Level attitude with the same heading as q.
Eigen::Quaterniond level_with_yaw(const Eigen::Quaterniond& q) {
  const double yaw = yaw_of(q.normalized());
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
}

double tilt_of(const Eigen::Quaterniond& q) {
  const double c = q.normalized().toRotationMatrix()(2, 2);
  return std::acos(std::clamp(c, -1.0, 1.0));
}

}  // namespace

VehicleSimulator::VehicleSimulator(const VehicleParams& params, const RigidBodyState& initial, double t0,
                                   const IntegratorTolerances& tol, ImbalanceModel imbalance)
    : model_(params, imbalance), state_(initial), t_(t0) {
  inputs_.pinned_to_ground = state_.phase == Phase::kLanded;
  check(SUNContext_Create(nullptr, &ctx_), "SUNContext_Create");
  y_ = N_VNew_Serial(kStateSize, ctx_);
  abstol_ = N_VNew_Serial(kStateSize, ctx_);
  if (!y_ || !abstol_) throw std::runtime_error("CVODE: cannot allocate state vectors");
  QuadrotorModel::pack(state_, N_VGetArrayPointer(y_));
  double* a = N_VGetArrayPointer(abstol_);
  for (int k = 0; k < kStateSize; ++k) a[k] = tol.atol_position;
  for (int k = 0; k < 4; ++k) a[idx::kQuat + k] = tol.atol_quaternion;
  for (int k = 0; k < kRotors; ++k) a[idx::kRotor + k] = tol.atol_rotor;
  for (int k = 0; k < kRotors; ++k) a[idx::kAngle + k] = tol.atol_angle;

  cvode_ = CVodeCreate(CV_ADAMS, ctx_);
  if (!cvode_) throw std::runtime_error("CVODE: CVodeCreate failed");
  check(CVodeSetErrHandlerFn(cvode_, &keep_cvode_error, &cvode_error_), "CVodeSetErrHandlerFn");
  check(CVodeInit(cvode_, &VehicleSimulator::rhs, t0, y_), "CVodeInit");
  check(CVodeSetUserData(cvode_, this), "CVodeSetUserData");
  check(CVodeSVtolerances(cvode_, tol.rtol, abstol_), "CVodeSVtolerances");
  nls_ = SUNNonlinSol_FixedPoint(y_, 0, ctx_);
  if (!nls_) throw std::runtime_error("CVODE: cannot create fixed-point solver");
  check(CVodeSetNonlinearSolver(cvode_, nls_), "CVodeSetNonlinearSolver");
  check(CVodeSetMaxNumSteps(cvode_, 20000), "CVodeSetMaxNumSteps");
  check(CVodeRootInit(cvode_, 1, &VehicleSimulator::root), "CVodeRootInit");
  int direction = +1;  // only rising crossings: z going down through 0, thrust rising past weight
  check(CVodeSetRootDirection(cvode_, &direction), "CVodeSetRootDirection");
  check(CVodeSetNoInactiveRootWarn(cvode_), "CVodeSetNoInactiveRootWarn");
}

VehicleSimulator::~VehicleSimulator() {
  if (cvode_) CVodeFree(&cvode_);
  if (nls_) SUNNonlinSolFree(nls_);
  if (abstol_) N_VDestroy(abstol_);
  if (y_) N_VDestroy(y_);
  if (ctx_) SUNContext_Free(&ctx_);
}

int VehicleSimulator::rhs(double t, N_Vector y, N_Vector ydot, void* user) noexcept {
  auto* self = static_cast<VehicleSimulator*>(user);
  self->model_.derivatives(t, N_VGetArrayPointer(y), self->inputs_, N_VGetArrayPointer(ydot));
  return 0;
}

int VehicleSimulator::root(double t, N_Vector yv, double* g, void* user) noexcept {
  auto* self = static_cast<VehicleSimulator*>(user);
  const double* y = N_VGetArrayPointer(yv);
  if (self->inputs_.pinned_to_ground) {
    // Lift-off: vertical component of thrust exceeds the weight.
    const Eigen::Quaterniond q(y[idx::kQuat], y[idx::kQuat + 1], y[idx::kQuat + 2], y[idx::kQuat + 3]);
    const double up = self->model_.rotor_thrusts(t, y, self->inputs_).sum() * q.normalized().toRotationMatrix()(2, 2);
    g[0] = up - self->model_.params().mass * kGravity;
  } else {
    g[0] = y[idx::kPos + 2];  // z (down): crosses 0 upwards at touchdown
  }
  return 0;
}

void VehicleSimulator::set_command(const MotorCommands& u, double dt) noexcept {
  inputs_.command = u;
  if (faults_.empty()) return;
  for (int i = 0; i < kRotors; ++i) {
    if (faults_.signal_lost(i, t_, dt)) inputs_.command[i] = 0.0;
  }
}

void VehicleSimulator::set_faults(FaultSchedule faults) {
  faults_ = std::move(faults);
  inputs_.faults = faults_.empty() ? nullptr : &faults_;
}

void VehicleSimulator::advance_to(double t) {
  if (crashed() || t <= t_) return;
  // A fault onset or end that steps the dynamics: integrate up to it and
  // restart the multistep method there (CVodeReInit only at real jumps).
  while (!crashed()) {
    const std::optional<double> jump = faults_.next_jump(t_, t);
    if (!jump || *jump >= t) break;
    integrate_to(*jump, *jump);
    if (!crashed()) reinit(t_);
  }
  // Past t up to where the inputs are held, unless a fault jumps before that:
  // a step that ends on the jump evaluates the faulty right-hand side there,
  // and the samples before it must not see that (they stop where they are).
  const double stop = hold_until_ > t && !faults_.next_jump(t_, hold_until_) ? hold_until_ : t;
  integrate_to(t, stop);
}

void VehicleSimulator::integrate_to(double t, double stop) {
  if (crashed() || t <= t_) return;
  check(CVodeSetStopTime(cvode_, stop), "CVodeSetStopTime");
  while (t_ < t && !crashed()) {
    double reached = t_;
    const int flag = CVode(cvode_, t, y_, &reached, CV_NORMAL);
    if (flag < 0) {
      throw std::runtime_error("CVODE CVode failed (flag " + std::to_string(flag) + ") at t=" + std::to_string(t_) +
                               " s" + (cvode_error_.empty() ? std::string() : ": " + cvode_error_));
    }
    t_ = reached;
    sync_state();
    if (flag == CV_ROOT_RETURN) {
      on_root(t_);
      if (!crashed()) check(CVodeSetStopTime(cvode_, stop), "CVodeSetStopTime");
    }
  }
  t_ = crashed() ? t_ : t;
}

void VehicleSimulator::on_root(double t) {
  double* y = N_VGetArrayPointer(y_);
  if (inputs_.pinned_to_ground) {
    inputs_.pinned_to_ground = false;
    state_.phase = Phase::kAirborne;
    events_.push_back({ContactEvent::Kind::kTookOff, t, 0.0, tilt_of(state_.attitude)});
    reinit(t);
    return;
  }
  const double impact = y[idx::kVel + 2];
  const double tilt = tilt_of(state_.attitude);
  const VehicleParams& p = model_.params();
  if (impact > p.crash_speed || tilt > p.crash_tilt) {
    state_.phase = Phase::kCrashed;
    events_.push_back({ContactEvent::Kind::kCrashed, t, impact, tilt});
    return;
  }
  // Soft touchdown: the legs take the load; the body comes to rest level.
  state_.position.z() = 0.0;
  state_.velocity.setZero();
  state_.angular_velocity.setZero();
  state_.attitude = level_with_yaw(state_.attitude);
  state_.phase = Phase::kLanded;
  QuadrotorModel::pack(state_, y);
  inputs_.pinned_to_ground = true;
  events_.push_back({ContactEvent::Kind::kLanded, t, impact, tilt});
  reinit(t);
}

void VehicleSimulator::reinit(double t) {
  check(CVodeReInit(cvode_, t, y_), "CVodeReInit");
}

void VehicleSimulator::sync_state() noexcept {
  const Phase phase = state_.phase;
  QuadrotorModel::unpack(N_VGetArrayPointer(y_), state_);
  state_.attitude.normalize();
  state_.phase = phase;
}

void VehicleSimulator::imu_truth(Eigen::Vector3d& rates, Eigen::Vector3d& specific_force) const noexcept {
  double ydot[kStateSize];
  double y[kStateSize];
  QuadrotorModel::pack(state_, y);
  Eigen::Vector3d accel;
  model_.derivatives(t_, y, inputs_, ydot, &accel);
  const Eigen::Matrix3d R = state_.attitude.toRotationMatrix();
  specific_force = R.transpose() * (accel - Eigen::Vector3d(0, 0, kGravity));
  rates = state_.angular_velocity;
  if (inputs_.pinned_to_ground) return;  // held: no response
  Eigen::Vector3d vib_rates, vib_force;
  model_.imbalance_response(y, vib_rates, vib_force);
  rates += vib_rates;
  specific_force += vib_force;
}

Eigen::Vector3d VehicleSimulator::specific_force() const noexcept {
  Eigen::Vector3d rates, force;
  imu_truth(rates, force);
  return force;
}

double VehicleSimulator::raw_quaternion_norm() const noexcept {
  const double* y = N_VGetArrayPointer(y_);
  return std::sqrt(y[idx::kQuat] * y[idx::kQuat] + y[idx::kQuat + 1] * y[idx::kQuat + 1] +
                   y[idx::kQuat + 2] * y[idx::kQuat + 2] + y[idx::kQuat + 3] * y[idx::kQuat + 3]);
}

long VehicleSimulator::cvode_steps() const noexcept {
  long n = 0;
  CVodeGetNumSteps(cvode_, &n);
  return n;
}

}  // namespace rotorguard::dynamics
