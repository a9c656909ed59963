#include "monitor/monitor.hpp"

#include <algorithm>
#include <cmath>

#include "labels/labels.hpp"

namespace rotorguard::monitor {

std::string rotors_text(const std::array<int, 4>& conditions, const std::array<float, 4>& effectiveness) {
  static constexpr char kLetter[6] = {0, 's', 'a', 'd', 'l', 'f'};
  std::string out;
  for (std::size_t r = 0; r < 4; ++r) {
    if (r) out += ' ';
    const float e = effectiveness[r];
    out += std::isfinite(e) ? std::to_string(std::lround(std::clamp(e, 0.0f, 1.0f) * 100.0f)) : std::string("?");
    const int c = conditions[r];
    if (c >= 1 && c <= 5) out += kLetter[c];
  }
  return out;
}

std::string label_text(int condition, int rotor) {
  if (condition == 0) return "hover";
  return "rotor " + std::to_string(rotor) + " " + labels::condition_name(condition);
}

namespace {

double ms(std::uint64_t ns) { return 1e-6 * double(ns); }
double s(std::uint64_t ns) { return 1e-9 * double(ns); }

}  // namespace

Vehicle& Monitor::vehicle(std::uint32_t id, std::int64_t now_ns) {
  auto [it, fresh] = vehicles_.try_emplace(id);
  Vehicle& v = it->second;
  if (fresh) {
    v.id = id;
    emit({{"event", "vehicle"}, {"vehicle", id}});
  }
  v.last_heard_ns = now_ns;
  v.silent = false;
  return v;
}

const TruthIn* Monitor::truth_at(const Vehicle& v, std::uint64_t stamp_ns) {
  const TruthIn* t = nullptr;
  for (const TruthIn& c : v.truth_changes) {
    if (c.stamp_ns > stamp_ns) break;
    t = &c;
  }
  return t;
}

void Monitor::on_truth(const TruthIn& t, std::int64_t now_ns) {
  Vehicle& v = vehicle(t.vehicle, now_ns);
  v.truth_stamp_ns = std::max(v.truth_stamp_ns, t.stamp_ns);
  const bool changed = !v.any_truth || v.truth_changes.back().condition != t.condition ||
                       v.truth_changes.back().rotor != t.rotor;
  v.any_truth = true;
  if (changed && t.stamp_ns >= (v.truth_changes.empty() ? 0 : v.truth_changes.back().stamp_ns)) {
    if (!v.faults.empty() && v.faults.back().end_ns == 0) {
      v.faults.back().end_ns = t.stamp_ns;
      emit({{"event", "fault_end"}, {"vehicle", v.id}, {"stamp_s", s(t.stamp_ns)},
            {"label", label_text(v.faults.back().condition, v.faults.back().rotor)}});
    }
    v.truth_changes.push_back(t);
    if (t.condition != 0) {
      Fault f;
      f.condition = t.condition, f.rotor = t.rotor, f.severity = t.severity, f.onset_ns = t.stamp_ns;
      v.faults.push_back(f);
      emit({{"event", "fault"}, {"vehicle", v.id}, {"stamp_s", s(t.stamp_ns)}, {"label", label_text(t.condition, t.rotor)},
            {"condition", labels::condition_name(t.condition)}, {"rotor", t.rotor}, {"severity", t.severity}});
    }
  }
  while (!v.pending.empty() && v.pending.front().stamp_ns <= v.truth_stamp_ns) {
    judge(v, v.pending.front());
    v.pending.pop_front();
  }
}

void Monitor::judge(Vehicle& v, const DetectionIn& raise) {
  if (v.landing_reaction_ns && raise.stamp_ns > v.landing_reaction_ns) {
    ++v.alarms_after_reaction;
    return;
  }
  const TruthIn* t = truth_at(v, raise.stamp_ns);
  const std::string named = label_text(raise.alarm_condition, raise.alarm_rotor);
  if (!t || t->condition == 0) {
    ++v.false_alarms;
    emit({{"event", "false_alarm"}, {"vehicle", v.id}, {"stamp_s", s(raise.stamp_ns)}, {"label", named}});
    return;
  }
  Fault* f = nullptr;
  for (Fault& c : v.faults) {
    if (c.onset_ns <= raise.stamp_ns && (c.end_ns == 0 || c.end_ns > raise.stamp_ns)) f = &c;
  }
  if (f && f->condition == raise.alarm_condition && f->rotor == raise.alarm_rotor) {
    if (!f->caught) {
      f->caught = true;
      f->caught_ns = raise.stamp_ns;
      emit({{"event", "caught"}, {"vehicle", v.id}, {"stamp_s", s(raise.stamp_ns)}, {"label", named},
            {"onset_s", s(f->onset_ns)}, {"latency_ms", f->latency_ms()}});
    }
    return;
  }
  ++v.misnamed;
  nlohmann::json e{{"event", "misnamed"}, {"vehicle", v.id}, {"stamp_s", s(raise.stamp_ns)}, {"label", named},
                   {"truth", label_text(t->condition, t->rotor)}, {"same_rotor", raise.alarm_rotor == t->rotor}};
  misnamed_.push_back(e);
  emit(e);
}

void Monitor::on_detection(const DetectionIn& d, std::int64_t now_ns) {
  Vehicle& v = vehicle(d.vehicle, now_ns);
  ++v.detections;
  const double lat = ms(d.latency_ns);
  v.latency_sum_ms += lat;
  v.latency_max_ms = std::max(v.latency_max_ms, lat);
  v.last = d;
  v.any_detection = true;
  if (d.state == 2) {
    if (!v.in_alarm || v.alarm_condition != d.alarm_condition || v.alarm_rotor != d.alarm_rotor) {
      v.in_alarm = true;
      v.alarm_condition = d.alarm_condition, v.alarm_rotor = d.alarm_rotor;
      ++v.alarms;
      emit({{"event", "alarm"}, {"vehicle", v.id}, {"stamp_s", s(d.stamp_ns)},
            {"label", label_text(d.alarm_condition, d.alarm_rotor)}, {"margin", d.margin},
            {"rotors", rotors_text(d.rotor_conditions, d.rotor_effectiveness)}});
      if (v.truth_stamp_ns >= d.stamp_ns) {
        judge(v, d);
      } else {
        v.pending.push_back(d);
      }
    }
  } else if (v.in_alarm) {
    v.in_alarm = false;
    emit({{"event", "clear"}, {"vehicle", v.id}, {"stamp_s", s(d.stamp_ns)},
          {"label", label_text(v.alarm_condition, v.alarm_rotor)}});
  }
}

void Monitor::on_imu(std::uint32_t id, std::uint64_t seq, std::int64_t now_ns) {
  Vehicle& v = vehicle(id, now_ns);
  ++v.imu;
  if (v.any_imu && seq > v.last_imu_seq + 1) v.imu_lost += seq - v.last_imu_seq - 1;
  if (!v.any_imu || seq > v.last_imu_seq) v.last_imu_seq = seq;
  v.any_imu = true;
}

void Monitor::on_fault_status(std::uint32_t id, std::uint16_t motor_failure_mask, std::int64_t now_ns) {
  Vehicle& v = vehicle(id, now_ns);
  v.px4_mask = motor_failure_mask;
  v.any_fault_status = true;
}

void Monitor::on_health(const HealthIn& h) {
  health_[h.instance] = h;
  emit({{"event", "health"}, {"instance", h.instance}, {"samples_in", h.samples_in}, {"detections", h.detections},
        {"dropped", h.dropped()}, {"dropped_ring_full", h.dropped_ring_full}, {"dropped_non_finite", h.dropped_non_finite},
        {"dropped_implausible", h.dropped_implausible}, {"dropped_duplicate", h.dropped_duplicate},
        {"dropped_out_of_order", h.dropped_out_of_order}, {"dropped_no_slot", h.dropped_no_slot},
        {"window_resets", h.window_resets}, {"lost_upstream", h.lost_upstream}, {"vehicles", h.vehicles}, {"ring_high_water", h.ring_high_water},
        {"ring_capacity", h.ring_capacity}, {"latency_p50_us", h.latency_p50_us}, {"latency_p99_us", h.latency_p99_us},
        {"cnn_us_per_sample", h.cnn_us_per_sample}});
}

void Monitor::tick(std::int64_t now_ns, bool final) {
  const double dt = last_tick_ns_ > 0 ? 1e-9 * double(now_ns - last_tick_ns_) : 0.0;
  for (auto& [id, v] : vehicles_) {
    if (dt > 0 && !final) {  // the final tick keeps the last rates
      v.imu_hz = double(v.imu - v.imu_mark) / dt;
      v.detection_hz = double(v.detections - v.detection_mark) / dt;
    }
    v.imu_mark = v.imu, v.detection_mark = v.detections;
    if (!v.silent && now_ns - v.last_heard_ns > silence_ns_) {
      v.silent = true;
      if (v.ended) ++silent_after_end_;
      else emit({{"event", "silent"}, {"vehicle", id}});
    }
    if (final) {
      while (!v.pending.empty()) {
        judge(v, v.pending.front());
        v.pending.pop_front();
      }
    }
  }
  last_tick_ns_ = now_ns;
}

void Monitor::on_vehicle_event(std::uint32_t id, int kind, std::uint64_t stamp_ns, std::int64_t now_ns,
                               const std::string& detail) {
  if (kind == kEventReaction || kind == kEventReactionReleased) {
    Vehicle& v = vehicle(id, now_ns);
    // The controller's words (controller_node.cpp): "rotor_lost rotor 2", "gentle rotor 2" land.
    const bool lands = kind == kEventReaction && (detail.rfind("rotor_lost", 0) == 0 || detail.rfind("gentle", 0) == 0);
    if (lands && !v.landing_reaction_ns) v.landing_reaction_ns = stamp_ns;
    reactions_.push_back({{"vehicle", id}, {"stamp_s", s(stamp_ns)}, {"detail", detail},
                          {"released", kind == kEventReactionReleased}});
    emit({{"event", kind == kEventReaction ? "reaction" : "reaction_released"},
          {"vehicle", id},
          {"stamp_s", s(stamp_ns)},
          {"detail", detail}});
    return;
  }
  if (kind == kEventLanded) {
    auto it = vehicles_.find(id);
    if (it != vehicles_.end() && it->second.landing_reaction_ns && stamp_ns > it->second.landing_reaction_ns &&
        !it->second.landed_after_reaction) {
      it->second.landed_after_reaction = true;
      emit({{"event", "landed_after_reaction"}, {"vehicle", id}, {"stamp_s", s(stamp_ns)}});
    }
    return;
  }
  if (kind != kEventCrashed && kind != kEventFinished && kind != kEventSimFailed) return;
  auto [it, fresh] = vehicles_.try_emplace(id);
  Vehicle& v = it->second;
  if (fresh) {  // an event before any sample (a late monitor): it has ended without being heard
    v.id = id;
    v.last_heard_ns = now_ns;
  }
  if (v.ended) return;
  v.ended = true;
  v.how_ended = kind == kEventCrashed ? "crashed" : kind == kEventSimFailed ? "sim failed" : "finished";
  v.ended_ns = stamp_ns;
  // Its streams end with it: a deadline it had missed is no longer a stall.
  for (auto k = stalled_.begin(); k != stalled_.end();) k = k->second == id ? stalled_.erase(k) : std::next(k);
  emit({{"event", "ended"}, {"vehicle", id}, {"how", v.how_ended}, {"stamp_s", s(stamp_ns)}});
  if (!run_ended_ &&
      std::all_of(vehicles_.begin(), vehicles_.end(), [](const auto& kv) { return kv.second.ended; })) {
    run_ended_ = true;
    emit({{"event", "run_ended"}, {"vehicles", vehicles_.size()}});
  }
}

void Monitor::on_liveliness(const std::string& topic, const std::string& writer, int alive_change,
                            int not_alive_change, int alive, int not_alive) {
  if (not_alive_change > 0 && run_ended_) {
    ++gone_after_end_;  // its process stopped with the run
  } else if (not_alive_change > 0) {
    ++not_alive_;
    emit({{"event", "not_alive"}, {"topic", topic}, {"writer", writer}, {"alive", alive}, {"not_alive", not_alive}});
  } else if (alive_change > 0 && not_alive_change < 0) {
    ++alive_again_;
    emit({{"event", "alive_again"}, {"topic", topic}, {"writer", writer}, {"alive", alive}, {"not_alive", not_alive}});
  }
}

void Monitor::on_deadline(const std::string& topic, std::uint32_t vehicle) {
  const auto it = vehicles_.find(vehicle);
  if (run_ended_ || (it != vehicles_.end() && it->second.ended)) {
    ++deadlines_after_end_;  // the end of its streams
    return;
  }
  if (!stalled_.insert({topic, vehicle}).second) return;  // said once, until it resumes
  ++deadlines_;
  emit({{"event", "deadline"}, {"topic", topic}, {"vehicle", vehicle}});
}

void Monitor::resume(const std::string& topic, std::uint32_t vehicle) {
  if (stalled_.erase({topic, vehicle}) == 0) return;
  emit({{"event", "resumed"}, {"topic", topic}, {"vehicle", vehicle}});
}

nlohmann::json Monitor::summary() const {
  nlohmann::json faults = nlohmann::json::array();
  std::vector<double> latencies;
  std::uint64_t detections = 0, alarms = 0, false_alarms = 0, misnamed = 0, imu = 0, lost = 0;
  double lat_sum = 0, lat_max = 0;
  for (const auto& [id, v] : vehicles_) {
    detections += v.detections, alarms += v.alarms, false_alarms += v.false_alarms, misnamed += v.misnamed;
    imu += v.imu, lost += v.imu_lost;
    lat_sum += v.latency_sum_ms, lat_max = std::max(lat_max, v.latency_max_ms);
    for (const Fault& f : v.faults) {
      nlohmann::json j{{"vehicle", id},          {"label", label_text(f.condition, f.rotor)},
                       {"condition", labels::condition_name(f.condition)}, {"rotor", f.rotor},
                       {"severity", f.severity}, {"onset_s", s(f.onset_ns)}, {"caught", f.caught}};
      if (f.caught) {
        j["latency_ms"] = f.latency_ms();
        latencies.push_back(f.latency_ms());
      }
      faults.push_back(j);
    }
  }
  std::sort(latencies.begin(), latencies.end());
  const std::size_t n = latencies.size();
  const double median = n == 0 ? 0.0 : n % 2 ? latencies[n / 2] : 0.5 * (latencies[n / 2 - 1] + latencies[n / 2]);
  nlohmann::json health = nlohmann::json::array();
  for (const auto& [id, h] : health_) {
    health.push_back({{"instance", id}, {"samples_in", h.samples_in}, {"detections", h.detections},
                      {"dropped", h.dropped()}, {"ring_high_water", h.ring_high_water},
                      {"latency_p50_us", h.latency_p50_us}, {"latency_p99_us", h.latency_p99_us}});
  }
  const std::size_t caught = latencies.size();
  std::size_t finished = 0, crashed = 0, failed = 0, landed = 0, after_reaction = 0;
  for (const auto& [id, v] : vehicles_) {
    if (v.ended) (v.how_ended == "crashed" ? crashed : v.how_ended == "sim failed" ? failed : finished) += 1;
    landed += v.landed_after_reaction ? 1 : 0;
    after_reaction += v.alarms_after_reaction;
  }
  nlohmann::json j{{"vehicles", vehicles_.size()},
                   {"ended", {{"finished", finished}, {"crashed", crashed}, {"sim_failed", failed}, {"run_ended", run_ended_}}},
                   {"detections", detections},
                   {"alarms", alarms},
                   {"faults", faults},
                   {"faults_caught", caught},
                   {"faults_missed", faults.size() - caught},
                   {"false_alarms", false_alarms},
                   {"misnamed_alarms", misnamed},
                   {"misnamed_wrong_rotor", std::count_if(misnamed_.begin(), misnamed_.end(), [](const nlohmann::json& e) {
                      return !e["same_rotor"].get<bool>();
                    })},
                   {"misnamed", misnamed_},
                   {"reactions", reactions_},
                   {"landed_after_reaction", landed},
                   {"alarms_after_landing_reaction", after_reaction},
                   {"imu_samples", imu},
                   {"imu_lost", lost},
                   {"publish_latency_ms", {{"mean", detections ? lat_sum / double(detections) : 0.0}, {"max", lat_max}}},
                   {"health", health},
                   {"qos", {{"not_alive", not_alive_}, {"alive_again", alive_again_}, {"deadlines_missed", deadlines_},
                            {"stalled_now", stalled_.size()},
                            {"after_end", {{"writers_gone", gone_after_end_}, {"deadlines", deadlines_after_end_},
                                           {"silent", silent_after_end_}}}}}};
  if (caught) {
    j["catch_latency_ms"] = {{"median", median}, {"max", latencies.back()}};
  }
  return j;
}

}  // namespace rotorguard::monitor
