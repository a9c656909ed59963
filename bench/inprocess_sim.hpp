// Plant plus controller in one process, no DDS: the reference speed that the
// lockstep-over-DDS figures are compared against. Same per-step work as the
// services do (integrate, sample IMU, control every vehicle), minus transport.
#pragma once

#include <chrono>
#include <map>
#include <memory>
#include <vector>

#include "control/cascade.hpp"
#include "control/mission.hpp"
#include "plant/plant.hpp"

namespace rotorguard::bench {

class InProcessSim : public plant::PlantOutput {
 public:
  InProcessSim(int vehicles, double duration_s, const control::MissionConfig& mission = {}) {
    cfg_.duration_s = duration_s;
    for (int i = 0; i < vehicles; ++i) {
      plant::VehicleSpec v;
      v.id = static_cast<std::uint32_t>(i + 1);
      v.start_position = {4.0 * (i / 4), 4.0 * (i % 4), 0.0};
      cfg_.vehicles.push_back(v);
    }
    plant_ = std::make_unique<plant::Plant>(cfg_, *this);
    for (const auto& v : cfg_.vehicles) {
      controllers_.push_back(std::make_unique<control::CascadedController>(v.params, control::ControllerGains{}));
      planners_.push_back(std::make_unique<control::MissionPlanner>(mission, v.start_position));
    }
    states_.resize(cfg_.vehicles.size());
  }

  // Flies the whole duration; returns wall seconds.
  double run() {
    const auto t0 = std::chrono::steady_clock::now();
    plant_->start();
    while (!plant_->duration_elapsed()) {
      const double t = static_cast<double>(plant_->now_ns()) * 1e-9;
      const double dt = static_cast<double>(plant_->control_period_ns()) * 1e-9;
      for (std::size_t i = 0; i < plant_->size(); ++i) {
        if (!plant_->flying(i)) continue;
        plant_->set_command(i, controllers_[i]->update(states_[i], planners_[i]->setpoint(t), dt));
      }
      plant_->step();
    }
    plant_->finish();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }

  void on_imu(std::uint32_t, std::uint64_t, std::uint64_t, const dynamics::ImuReading& r, const dynamics::FaultLabel&) override {
    imu_checksum_ += r.gyro.x();
    ++imu_samples_;
  }
  void on_state(std::uint32_t id, std::uint64_t, const dynamics::RigidBodyState& s) override {
    states_[id - 1] = s;
  }
  void on_event(std::uint32_t, std::uint64_t, plant::EventKind, double, const std::string&) override {}

  std::uint64_t imu_samples() const { return imu_samples_; }
  const dynamics::RigidBodyState& state(std::size_t i) const { return states_[i]; }
  plant::Plant& plant() { return *plant_; }

 private:
  plant::PlantConfig cfg_;
  std::unique_ptr<plant::Plant> plant_;
  std::vector<std::unique_ptr<control::CascadedController>> controllers_;
  std::vector<std::unique_ptr<control::MissionPlanner>> planners_;
  std::vector<dynamics::RigidBodyState> states_;
  std::uint64_t imu_samples_ = 0;
  double imu_checksum_ = 0;
};

}  // namespace rotorguard::bench
