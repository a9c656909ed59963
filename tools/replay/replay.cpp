#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <thread>

#include "dds/foreign_types.hpp"
#include "dds/types.hpp"
#include "replay/replay.hpp"

namespace rotorguard::replay {

int run_replay(const ReplayRequest& r, const std::atomic<bool>& stop) {
  if (r.fast && r.as == "px4") {
    throw std::runtime_error("--fast needs a reliable topic: PX4's sensor_combined is best effort and would lose "
                             "what a reader cannot take; use --speed");
  }
  const std::vector<Flight> fl = load_flights(r);
  const std::vector<Due> due = schedule(fl, r.as == "px4");
  dds::ParticipantOptions po = r.po;
  dds::resolve_domain(po);
  dds::Participant participant(po);
  const bool px4 = r.as == "px4";
  std::vector<dds::Writer<px4_msgs::msg::dds_::SensorCombined_>> px4_writers;
  std::vector<dds::Writer<px4_msgs::msg::dds_::VehicleLandDetected_>> land_writers;
  dds::Writer<rotorguard::ImuSample> imu_writer;
  dds::Writer<rotorguard::VehicleEvent> event_writer;
  std::size_t phase_reports = 0;
  for (const Flight& f : fl) phase_reports += f.phases.size();
  std::vector<std::string> topics;
  if (px4) {
    for (const Flight& f : fl) {
      topics.push_back(fl.size() == 1 ? "rt/fmu/out/sensor_combined"
                                      : "rt/uav_" + std::to_string(f.id) + "/fmu/out/sensor_combined");
      px4_writers.push_back(participant.writer_absolute<px4_msgs::msg::dds_::SensorCombined_>(topics.back(), dds::profile::kReplayPx4Writer));
      if (!f.phases.empty()) {
        const std::string land = fl.size() == 1 ? "rt/fmu/out/vehicle_land_detected"
                                                : "rt/uav_" + std::to_string(f.id) + "/fmu/out/vehicle_land_detected";
        land_writers.push_back(participant.writer_absolute<px4_msgs::msg::dds_::VehicleLandDetected_>(land, dds::profile::kReplayPx4Writer));
      } else {
        land_writers.emplace_back();
      }
    }
  } else {
    imu_writer = participant.writer<rotorguard::ImuSample>(dds::stream::kImu, dds::profile::kStreamWriter);
    topics.push_back(participant.topic_name(dds::stream::kImu));
    if (phase_reports > 0) event_writer = participant.writer<rotorguard::VehicleEvent>(dds::stream::kVehicleEvent, dds::profile::kLatchedWriter);
  }
  const auto matched = [&] {
    int least = px4 ? 1 << 30 : imu_writer.matched();
    for (auto& w : px4_writers) least = std::min(least, w.matched());
    return least;
  };
  std::string names;
  for (const auto& t : topics) names += (names.empty() ? "" : ", ") + t;
  if (r.readers > 0) {
    spdlog::info("waiting up to {:.0f} s for {} reader(s) of {}", r.wait_s, r.readers, names);
    if (!dds::wait_until([&] { return matched() >= r.readers || stop.load(); },
                         std::chrono::milliseconds(static_cast<long long>(r.wait_s * 1000)))) {
      spdlog::error("no {} reader(s) of {} within {:.0f} s", r.readers, names, r.wait_s);
      return 1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the readers' side of the match
  }
  std::size_t total = 0;
  for (const Flight& f : fl) total += f.imu.size();
  spdlog::info("replaying {} IMU samples of {} flight(s) from {} on {} {}", total, fl.size(), r.src, names,
               r.fast ? "as fast as the readers take them" : fmt::format("at {}x real time", r.speed));
  spdlog::info(phase_reports > 0 ? "and their flight phase ({} report(s)) on {}" : "no flight phase in the source{}{}",
               phase_reports > 0 ? std::to_string(phase_reports) : "",
               phase_reports > 0 ? (px4 ? "[rt/uav_<id>]/fmu/out/vehicle_land_detected" : participant.topic_name(dds::stream::kVehicleEvent))
                                 : "");
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t written = 0, refused = 0;
  for (const Due& d : due) {
    if (stop.load()) break;
    if (!r.fast) {
      std::this_thread::sleep_until(t0 + std::chrono::nanoseconds(static_cast<long long>(double(d.at_ns) / r.speed)));
    }
    if (d.phase) {
      const auto& [stamp_ns, airborne] = fl[d.flight].phases[d.sample];
      if (px4) {
        px4_msgs::msg::dds_::VehicleLandDetected_ m;
        m.timestamp(std::max(stamp_ns, fl[d.flight].imu.front().stamp_ns + d.at_ns) / 1000);
        m.landed(!airborne);
        m.maybe_landed(!airborne);
        m.ground_contact(!airborne);
        land_writers[d.flight].write(m);
      } else {
        rotorguard::VehicleEvent e;
        e.vehicle_id(fl[d.flight].id);
        e.stamp_ns(stamp_ns);
        e.kind(airborne ? rotorguard::EVENT_TOOK_OFF : rotorguard::EVENT_LANDED);
        event_writer.write(e);
      }
      continue;
    }
    const import::ImuRow& r = fl[d.flight].imu[d.sample];
    bool ok = false;
    if (px4) {
      px4_msgs::msg::dds_::SensorCombined_ s;
      s.timestamp(r.stamp_ns / 1000);
      s.gyro_rad({float(r.gyro[0]), float(r.gyro[1]), float(r.gyro[2])});
      s.accelerometer_m_s2({float(r.force[0]), float(r.force[1]), float(r.force[2])});
      const std::uint64_t prev = d.sample > 0 ? fl[d.flight].imu[d.sample - 1].stamp_ns : r.stamp_ns;
      s.gyro_integral_dt(static_cast<std::uint32_t>((r.stamp_ns - prev) / 1000));
      s.accelerometer_integral_dt(s.gyro_integral_dt());
      ok = px4_writers[d.flight].write(s);
    } else {
      rotorguard::ImuSample s;
      s.vehicle_id(fl[d.flight].id);
      s.stamp_ns(r.stamp_ns);
      s.seq(d.sample);
      s.gyro({r.gyro[0], r.gyro[1], r.gyro[2]});
      s.specific_force({r.force[0], r.force[1], r.force[2]});
      ok = imu_writer.write(s);
    }
    ok ? ++written : ++refused;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!px4) imu_writer.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0));
  if (event_writer) event_writer.wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  spdlog::info("replayed {} of {} samples in {:.2f} s ({:.0f} samples/s){}", written, total, wall,
               wall > 0 ? double(written) / wall : 0.0,
               refused ? fmt::format("; DDS refused {}", refused) : std::string());
  return stop.load() ? 130 : 0;
}

}  // namespace rotorguard::replay
