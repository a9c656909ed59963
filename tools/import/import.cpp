#include "import/import.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "FaultCommand.h"
#include "config/fields.hpp"
#include "Record.h"
#include "VehicleEvent.h"
#include "config/schema.hpp"
#include "labels/labels.hpp"
#include "dynamics/rotor_fault.hpp"
#include "logs/dataflash.hpp"
#include "logs/ulog.hpp"
#include "recording/recording.hpp"

namespace rotorguard::import {
namespace {

constexpr double kGapPeriods = 2.5;  // a step longer than this many median periods is a gap

std::string base_name(const std::string& path) { return std::filesystem::path(path).filename().string(); }

double pwm_to_unit(double pwm, double lo, double hi) { return std::clamp((pwm - lo) / (hi - lo), 0.0, 1.0); }

// Steps longer than kGapPeriods median periods, as gaps rows.
void mark_gaps(ImportedLog& log) {
  log.median_rate_hz = median_rate(log.imu);
  if (log.median_rate_hz <= 0.0) return;
  const double limit_ns = kGapPeriods * 1e9 / log.median_rate_hz;
  for (std::size_t i = 1; i < log.imu.size(); ++i) {
    const double step = double(log.imu[i].stamp_ns - log.imu[i - 1].stamp_ns);
    if (step > limit_ns) {
      log.gaps.push_back({log.imu[i - 1].stamp_ns, log.imu[i].stamp_ns,
                          fmt::format("log gap: {:.1f} ms without an IMU sample", step * 1e-6)});
    }
  }
  log.meta["imu_rate_hz"] = fmt::format("{:.2f}", log.median_rate_hz);
}

void keep_problems(ImportedLog& log, const std::vector<std::string>& problems) {
  for (std::size_t i = 0; i < problems.size(); ++i) log.meta[fmt::format("reader_note_{}", i + 1)] = problems[i];
}

// IMU samples must go forward in time: a stamp not after the one before is dropped and counted.
void drop_backwards(ImportedLog& log) {
  std::size_t kept = 0, dropped = 0;
  for (std::size_t i = 0; i < log.imu.size(); ++i) {
    if (kept > 0 && log.imu[i].stamp_ns <= log.imu[kept - 1].stamp_ns) {
      ++dropped;
      continue;
    }
    log.imu[kept++] = log.imu[i];
  }
  log.imu.resize(kept);
  if (dropped > 0) log.meta["imu_samples_not_after_the_one_before"] = std::to_string(dropped);
}

// One sensor's samples (a gyro's or an accelerometer's), each with its stamp.
struct BatchSample {
  std::uint64_t t_ns;
  std::array<double, 3> v;
};

// The gyro's samples with the accelerometer's interpolated at their stamps
// (two sensors, two clocks: ArduPilot's batch sampler, PX4's sensor_gyro and
// sensor_accel); a gyro sample without accelerometer samples either side
// within 2 of its periods is left out.
std::vector<ImuRow> merge_at_gyro(const std::vector<BatchSample>& gyro, const std::vector<BatchSample>& accel) {
  std::vector<ImuRow> out;
  std::size_t a = 0;
  for (std::size_t g = 0; g < gyro.size(); ++g) {
    const std::uint64_t t = gyro[g].t_ns;
    while (a + 1 < accel.size() && accel[a + 1].t_ns <= t) ++a;
    if (a + 1 >= accel.size() || accel[a].t_ns > t) continue;
    const BatchSample &lo = accel[a], &hi = accel[a + 1];
    const std::uint64_t period = g > 0 ? t - gyro[g - 1].t_ns : hi.t_ns - lo.t_ns;
    if (hi.t_ns - lo.t_ns > 2 * std::max<std::uint64_t>(period, 1)) continue;  // between two batches
    const double w = hi.t_ns == lo.t_ns ? 0.0 : double(t - lo.t_ns) / double(hi.t_ns - lo.t_ns);
    ImuRow r;
    r.stamp_ns = t;
    for (int k = 0; k < 3; ++k) {
      r.gyro[std::size_t(k)] = gyro[g].v[std::size_t(k)];
      r.force[std::size_t(k)] = lo.v[std::size_t(k)] + w * (hi.v[std::size_t(k)] - lo.v[std::size_t(k)]);
    }
    out.push_back(r);
  }
  return out;
}

}  // namespace

double median_rate(const std::vector<ImuRow>& imu) {
  if (imu.size() < 2) return 0.0;
  std::vector<std::uint64_t> d;
  d.reserve(imu.size() - 1);
  for (std::size_t i = 1; i < imu.size(); ++i) d.push_back(imu[i].stamp_ns - imu[i - 1].stamp_ns);
  std::nth_element(d.begin(), d.begin() + std::ptrdiff_t(d.size() / 2), d.end());
  const std::uint64_t m = d[d.size() / 2];
  return m == 0 ? 0.0 : 1e9 / double(m);
}

ImportedLog from_ulog(const std::string& path) {
  const logs::Ulog u = logs::read_ulog(path);
  ImportedLog log;
  log.file = base_name(path);
  log.format = "ulog";
  const auto field = [&](const logs::UlogTopic& t, const std::string& name) -> const logs::UlogField& {
    const int k = t.format->field(name);
    if (k < 0) throw std::runtime_error(fmt::format("{}: {} has no field {}", path, t.name, name));
    return t.format->fields[std::size_t(k)];
  };
  const auto three = [&](const logs::UlogTopic& t, const std::string& a, const std::string& b, const std::string& c) {
    return std::array<const logs::UlogField*, 3>{&field(t, a), &field(t, b), &field(t, c)};
  };
  const auto has = [&](const char* name) {
    const logs::UlogTopic* t = u.topic(name);
    return t && t->count() > 0 ? t : nullptr;
  };
  // The IMU: sensor_combined; else vehicle_imu (delta angle and velocity over
  // their intervals); else sensor_gyro with sensor_accel interpolated at its
  // stamps (logged at full rate with SDLOG_PROFILE's high-rate or debug bits).
  std::string imu_topic;
  if (const logs::UlogTopic* sc = has("sensor_combined")) {
    const auto g = three(*sc, "gyro_rad[0]", "gyro_rad[1]", "gyro_rad[2]");
    const auto a = three(*sc, "accelerometer_m_s2[0]", "accelerometer_m_s2[1]", "accelerometer_m_s2[2]");
    log.imu.reserve(sc->count());
    for (std::size_t i = 0; i < sc->count(); ++i) {
      ImuRow r;
      r.stamp_ns = sc->timestamp_us(i) * 1000;
      for (int k = 0; k < 3; ++k) r.gyro[std::size_t(k)] = sc->value(i, *g[k]), r.force[std::size_t(k)] = sc->value(i, *a[k]);
      log.imu.push_back(r);
    }
    imu_topic = "sensor_combined";
  } else if (const logs::UlogTopic* vi = has("vehicle_imu")) {
    const auto da = three(*vi, "delta_angle[0]", "delta_angle[1]", "delta_angle[2]");
    const auto dv = three(*vi, "delta_velocity[0]", "delta_velocity[1]", "delta_velocity[2]");
    const logs::UlogField &ts = field(*vi, "timestamp_sample"), &adt = field(*vi, "delta_angle_dt"),
                          &vdt = field(*vi, "delta_velocity_dt");
    for (std::size_t i = 0; i < vi->count(); ++i) {
      const double ta = vi->value(i, adt) * 1e-6, tv = vi->value(i, vdt) * 1e-6;
      if (!(ta > 0) || !(tv > 0)) continue;  // no interval: no rate
      ImuRow r;
      r.stamp_ns = static_cast<std::uint64_t>(vi->value(i, ts)) * 1000;
      for (int k = 0; k < 3; ++k) r.gyro[std::size_t(k)] = vi->value(i, *da[k]) / ta, r.force[std::size_t(k)] = vi->value(i, *dv[k]) / tv;
      log.imu.push_back(r);
    }
    imu_topic = "vehicle_imu (delta angle and velocity over their intervals)";
  } else if (has("sensor_gyro") && has("sensor_accel")) {
    const auto samples = [&](const logs::UlogTopic& t) {
      const auto xyz = three(t, "x", "y", "z");
      const logs::UlogField& ts = field(t, t.format->field("timestamp_sample") >= 0 ? "timestamp_sample" : "timestamp");
      std::vector<BatchSample> out;
      for (std::size_t i = 0; i < t.count(); ++i)
        out.push_back({static_cast<std::uint64_t>(t.value(i, ts)) * 1000, {t.value(i, *xyz[0]), t.value(i, *xyz[1]), t.value(i, *xyz[2])}});
      std::stable_sort(out.begin(), out.end(), [](const BatchSample& a, const BatchSample& b) { return a.t_ns < b.t_ns; });
      return out;
    };
    log.imu = merge_at_gyro(samples(*u.topic("sensor_gyro")), samples(*u.topic("sensor_accel")));
    imu_topic = "sensor_gyro, sensor_accel interpolated at its stamps";
  }
  if (log.imu.empty()) {
    throw std::runtime_error(path + ": no IMU samples: neither sensor_combined, vehicle_imu nor sensor_gyro with "
                             "sensor_accel is logged");
  }
  drop_backwards(log);
  if (const logs::UlogTopic* ao = u.topic("actuator_outputs"); ao && ao->count() > 0) {
    const logs::UlogField* o[4] = {&field(*ao, "output[0]"), &field(*ao, "output[1]"), &field(*ao, "output[2]"),
                                   &field(*ao, "output[3]")};
    for (std::size_t i = 0; i < ao->count(); ++i) {
      CommandRow c;
      c.stamp_ns = ao->timestamp_us(i) * 1000;
      for (int k = 0; k < 4; ++k) c.u[std::size_t(k)] = pwm_to_unit(ao->value(i, *o[k]), 1000, 2000);
      log.commands.push_back(c);
    }
    log.meta["motor_commands"] = "actuator_outputs output[0..3], PWM 1000-2000 us as 0-1";
  }
  if (const logs::UlogTopic* am = u.topic("actuator_motors"); log.commands.empty() && am && am->count() > 0) {
    const logs::UlogField* o[4] = {&field(*am, "control[0]"), &field(*am, "control[1]"), &field(*am, "control[2]"),
                                   &field(*am, "control[3]")};
    // Stamped with the gyro sample each answers (timestamp_sample), as
    // rotorguard-inference pairs PX4's live actuator_motors with the IMU.
    const logs::UlogField* sample = am->format->field("timestamp_sample") >= 0 ? &field(*am, "timestamp_sample") : nullptr;
    for (std::size_t i = 0; i < am->count(); ++i) {
      CommandRow c;
      const double at_us = sample ? am->value(i, *sample) : 0.0;
      c.stamp_ns = (at_us > 0 ? static_cast<std::uint64_t>(at_us) : am->timestamp_us(i)) * 1000;
      for (int k = 0; k < 4; ++k) c.u[std::size_t(k)] = am->value(i, *o[k]);
      log.commands.push_back(c);
    }
    log.meta["motor_commands"] = sample ? "actuator_motors control[0..3], 0-1, at timestamp_sample"
                                        : "actuator_motors control[0..3], 0-1";
  }
  // What rotorguard-export --format ulog adds: the ground truth and the detections.
  if (const logs::UlogTopic* t = u.topic("rotorguard_truth"); t && t->count() > 0) {
    const logs::UlogField &c = field(*t, "condition"), &r = field(*t, "rotor"), &v = field(*t, "severity");
    // Each rotor's own state, in ULogs exported since it is (older ones: from the label).
    const bool per_rotor = t->format->field("rotor_effectiveness[3]") >= 0;
    const logs::UlogField* rc[4] = {};
    const logs::UlogField* re[4] = {};
    for (int k = 0; per_rotor && k < 4; ++k) {
      rc[k] = &field(*t, fmt::format("rotor_conditions[{}]", k));
      re[k] = &field(*t, fmt::format("rotor_effectiveness[{}]", k));
    }
    for (std::size_t i = 0; i < t->count(); ++i) {
      TruthRow row{t->timestamp_us(i) * 1000, int(t->value(i, c)), int(t->value(i, r)), t->value(i, v)};
      row.per_rotor = per_rotor;
      for (std::size_t k = 0; per_rotor && k < 4; ++k) {
        row.conditions[k] = int(t->value(i, *rc[k]));
        row.effectiveness[k] = t->value(i, *re[k]);
      }
      log.truth.push_back(row);
    }
    log.meta["ground_truth"] = "rotorguard_truth";
    // The flight's label from it: the first faulty sample's condition, rotor
    // and time, the highest severity.
    Label l;
    for (const TruthRow& r : log.truth) {
      if (r.condition == 0) continue;
      if (l.nominal) l.nominal = false, l.condition = r.condition, l.rotor = r.rotor, l.onset_s = 1e-9 * double(r.stamp_ns);
      l.severity = std::max(l.severity, r.severity);
    }
    log.label = l;
  }
  if (const logs::UlogTopic* t = u.topic("rotorguard_detection"); t && t->count() > 0) {
    const char* names[] = {"seq", "condition", "rotor", "state", "alarm_condition", "alarm_rotor", "classes", "margin", "latency_ns"};
    const logs::UlogField* f[9];
    for (int k = 0; k < 9; ++k) f[k] = &field(*t, names[k]);
    const logs::UlogField* p[21];
    for (int k = 0; k < 21; ++k) p[k] = &field(*t, fmt::format("probabilities[{}]", k));
    for (std::size_t i = 0; i < t->count(); ++i) {
      DetectionRow d;
      d.stamp_ns = t->timestamp_us(i) * 1000;
      d.seq = static_cast<std::uint64_t>(t->value(i, *f[0]));
      d.condition = int(t->value(i, *f[1])), d.rotor = int(t->value(i, *f[2])), d.state = int(t->value(i, *f[3]));
      d.alarm_condition = int(t->value(i, *f[4])), d.alarm_rotor = int(t->value(i, *f[5]));
      d.classes = int(t->value(i, *f[6]));
      d.margin = static_cast<float>(t->value(i, *f[7]));
      d.latency_ns = static_cast<std::uint64_t>(t->value(i, *f[8]));
      for (int k = 0; k < 21; ++k) d.probabilities[std::size_t(k)] = static_cast<float>(t->value(i, *p[k]));
      log.detections.push_back(d);
    }
  }
  // The flight phase and arming as the autopilot saw them, its messages.
  if (const logs::UlogTopic* t = u.topic("vehicle_land_detected"); t && t->count() > 0) {
    const logs::UlogField& landed = field(*t, "landed");
    int was = -1;
    for (std::size_t i = 0; i < t->count(); ++i) {
      const int now = t->value(i, landed) != 0 ? 1 : 0;
      if (now == was) continue;
      const std::uint64_t at = t->timestamp_us(i) * 1000;
      if (was < 0) log.events.push_back({at, "spawned", now ? "landed" : "airborne"});
      else log.events.push_back({at, now ? "landed" : "took_off", "PX4 vehicle_land_detected"});
      was = now;
    }
    log.meta["flight_phase"] = "vehicle_land_detected (landed)";
  }
  if (const logs::UlogTopic* t = u.topic("vehicle_status"); t && t->count() > 0 && t->format->field("arming_state") >= 0) {
    const logs::UlogField& arming = field(*t, "arming_state");
    int was = -1;
    for (std::size_t i = 0; i < t->count(); ++i) {
      const int now = t->value(i, arming) == 2 ? 1 : 0;  // ARMING_STATE_ARMED
      if (now != was && !(was < 0 && now == 0)) {
        log.events.push_back({t->timestamp_us(i) * 1000, now ? "armed" : "disarmed", "PX4 vehicle_status"});
      }
      was = now;
    }
  }
  for (const logs::UlogString& s : u.strings) {
    log.events.push_back({s.timestamp_us * 1000, "message", fmt::format("[{}] {}", s.level, s.text)});
  }
  std::stable_sort(log.events.begin(), log.events.end(),
                   [](const EventRow& a, const EventRow& b) { return a.stamp_ns < b.stamp_ns; });
  mark_gaps(log);
  for (const logs::UlogDropout& d : u.dropouts) {
    log.gaps.push_back({d.timestamp_us * 1000, d.timestamp_us * 1000 + std::uint64_t(d.duration_ms) * 1'000'000,
                        fmt::format("log dropout: the logger lost {} ms (byte {})", d.duration_ms, d.offset)});
  }
  for (const char* k : {"ver_sw", "ver_sw_release", "ver_hw", "sys_name", "sys_os_name"})
    if (u.info.count(k)) log.meta[std::string("firmware_") + k] = u.info.at(k);
  for (const char* p : {"SYS_AUTOSTART", "IMU_INTEG_RATE", "IMU_GYRO_CUTOFF", "IMU_ACCEL_CUTOFF", "IMU_GYRO_RATEMAX"})
    if (const auto v = u.parameter(p)) log.meta[std::string("param_") + p] = fmt::format("{:g}", *v);
  log.meta["imu_topic"] = imu_topic;
  log.meta["airframe"] = u.parameter("SYS_AUTOSTART") ? fmt::format("PX4 SYS_AUTOSTART {:g}", *u.parameter("SYS_AUTOSTART"))
                                                      : "PX4";
  log.meta["pipeline"] = fmt::format("PX4 {}, IMU_INTEG_RATE {}, IMU_GYRO_CUTOFF {} Hz", imu_topic,
                                     u.parameter("IMU_INTEG_RATE") ? fmt::format("{:g}", *u.parameter("IMU_INTEG_RATE")) : "?",
                                     u.parameter("IMU_GYRO_CUTOFF") ? fmt::format("{:g}", *u.parameter("IMU_GYRO_CUTOFF")) : "?");
  keep_problems(log, u.problems);
  return log;
}

namespace {

// ArduPilot's IMU messages of one instance into log.imu.
void read_imu_messages(ImportedLog& log, const logs::DfSeries* imu, bool by_column, const std::string& path,
                       int imu_instance) {
  if (!imu || imu->count() == 0) throw std::runtime_error(path + ": no IMU messages");
  const char* cols[6] = {"GyrX", "GyrY", "GyrZ", "AccX", "AccY", "AccZ"};
  int c[6];
  for (int k = 0; k < 6; ++k) {
    c[k] = imu->format->column(cols[k]);
    if (c[k] < 0) throw std::runtime_error(fmt::format("{}: IMU has no column {}", path, cols[k]));
  }
  const int inst = by_column ? imu->format->column("I") : -1;
  for (std::size_t i = 0; i < imu->count(); ++i) {
    if (inst >= 0 && int(imu->value(i, inst)) != imu_instance) continue;
    ImuRow r;
    r.stamp_ns = imu->time_us(i) * 1000;
    for (int k = 0; k < 3; ++k) r.gyro[std::size_t(k)] = imu->value(i, c[k]), r.force[std::size_t(k)] = imu->value(i, c[3 + k]);
    log.imu.push_back(r);
  }
  if (log.imu.empty()) throw std::runtime_error(fmt::format("{}: no IMU messages of instance {}", path, imu_instance));
}

// The batch sampler's samples of one sensor (ISBH type 0 accelerometer, 1
// gyro) of one instance: ISBH N announces smp_cnt samples from SampleUS at
// smp_rate, raw int16 / mul in SI units; its ISBD messages (the same N,
// chunk seqno) carry 32 samples each of x, y, z.
std::vector<BatchSample> batch_samples(const logs::Dataflash& d, const std::string& path, int type, int instance) {
  const logs::DfSeries* h = d.find("ISBH");
  const logs::DfSeries* b = d.find("ISBD");
  std::vector<BatchSample> out;
  if (!h || !b) return out;
  const auto col = [&](const logs::DfSeries& s, const char* name) {
    const int c = s.format->column(name);
    if (c < 0) throw std::runtime_error(fmt::format("{}: {} has no column {}", path, s.format->name, name));
    return c;
  };
  const int hn = col(*h, "N"), ht = col(*h, "type"), hi = col(*h, "instance"), hm = col(*h, "mul"),
            hc = col(*h, "smp_cnt"), hs = col(*h, "SampleUS"), hr = col(*h, "smp_rate");
  const int bn = col(*b, "N"), bs = col(*b, "seqno"), bx = col(*b, "x"), by = col(*b, "y"), bz = col(*b, "z");
  std::map<int, std::vector<std::size_t>> chunks;  // ISBD messages by N, in file order
  for (std::size_t i = 0; i < b->count(); ++i) chunks[int(b->value(i, bn))].push_back(i);
  for (std::size_t i = 0; i < h->count(); ++i) {
    if (int(h->value(i, ht)) != type || int(h->value(i, hi)) != instance) continue;
    const double mul = h->value(i, hm), rate = h->value(i, hr);
    const auto count = static_cast<std::size_t>(h->value(i, hc));
    const auto t0 = static_cast<std::uint64_t>(h->value(i, hs));
    if (!(mul > 0) || !(rate > 0)) continue;
    std::vector<BatchSample> batch(count);
    std::vector<bool> have(count, false);
    for (std::size_t m : chunks[int(h->value(i, hn))]) {
      const auto seqno = static_cast<std::size_t>(b->value(m, bs));
      for (int k = 0; k < 32; ++k) {
        const std::size_t j = seqno * 32 + std::size_t(k);
        if (j >= count) break;
        batch[j].t_ns = t0 * 1000 + static_cast<std::uint64_t>(std::llround(1e9 * double(j) / rate));
        batch[j].v = {b->element(m, bx, k) / mul, b->element(m, by, k) / mul, b->element(m, bz, k) / mul};
        have[j] = true;
      }
    }
    for (std::size_t j = 0; j < count; ++j)
      if (have[j]) out.push_back(batch[j]);
  }
  std::stable_sort(out.begin(), out.end(), [](const BatchSample& a, const BatchSample& b) { return a.t_ns < b.t_ns; });
  return out;
}

// The batch sampler's gyro samples with the accelerometer's interpolated at
// their stamps (the two sensors' batches have their own clocks); a gyro
// sample without accelerometer samples either side within 2 of its periods
// is left out.
std::vector<ImuRow> batch_imu(const logs::Dataflash& d, const std::string& path, int instance) {
  const std::vector<BatchSample> gyro = batch_samples(d, path, 1, instance);
  const std::vector<BatchSample> accel = batch_samples(d, path, 0, instance);
  if (gyro.empty() || accel.empty()) {
    throw std::runtime_error(fmt::format("{}: no batch-sampler gyro and accelerometer samples of instance {} (ISBH/ISBD; "
                                         "ArduPilot logs them with INS_LOG_BAT_MASK set)",
                                         path, instance));
  }
  return merge_at_gyro(gyro, accel);
}

}  // namespace

ImportedLog from_dataflash(const std::string& path, int imu_instance, bool batch) {
  const logs::Dataflash d = logs::read_dataflash(path);
  ImportedLog log;
  log.file = base_name(path);
  log.format = "dataflash";
  if (batch) {
    log.imu = batch_imu(d, path, imu_instance);
    if (log.imu.empty()) throw std::runtime_error(fmt::format("{}: no batch-sampler sample with both sensors", path));
    log.meta["imu_topic"] = fmt::format("ISBH/ISBD batch sampler, instance {} (the accelerometer interpolated at the gyro's stamps)", imu_instance);
  }
  // ArduPilot 4.1 and later: one IMU type with an instance column I; before,
  // IMU, IMU2, IMU3.
  const logs::DfSeries* imu = d.find("IMU");
  bool by_column = imu && imu->format->column("I") >= 0;
  if (!by_column && imu_instance > 0) imu = d.find(fmt::format("IMU{}", imu_instance + 1));
  if (!batch) read_imu_messages(log, imu, by_column, path, imu_instance);
  drop_backwards(log);
  if (const logs::DfSeries* rc = d.find("RCOU"); rc && rc->count() > 0) {
    int m[4];
    for (int k = 0; k < 4; ++k) m[k] = rc->format->column(fmt::format("C{}", k + 1));
    if (std::all_of(m, m + 4, [](int x) { return x >= 0; })) {
      for (std::size_t i = 0; i < rc->count(); ++i) {
        CommandRow r;
        r.stamp_ns = rc->time_us(i) * 1000;
        for (int k = 0; k < 4; ++k) r.u[std::size_t(k)] = pwm_to_unit(rc->value(i, m[k]), 1000, 2000);
        log.commands.push_back(r);
      }
      log.meta["motor_commands"] = "RCOU C1..C4, PWM 1000-2000 us as 0-1";
    }
  }
  mark_gaps(log);
  // ArduPilot's events (EV Id: 10 ARMED, 11 DISARMED, 18 LAND_COMPLETE, 28
  // NOT_LANDED) and messages. Copter starts landed: a first NOT_LANDED
  // says the log began on the ground.
  if (const logs::DfSeries* ev = d.find("EV"); ev && ev->count() > 0 && ev->format->column("Id") >= 0) {
    const int id = ev->format->column("Id");
    bool phase_known = false;
    for (std::size_t i = 0; i < ev->count(); ++i) {
      const int e = static_cast<int>(ev->value(i, id));
      const std::uint64_t at = ev->time_us(i) * 1000;
      if (e == 10 || e == 11) log.events.push_back({at, e == 10 ? "armed" : "disarmed", "ArduPilot EV"});
      if (e != 18 && e != 28) continue;
      if (!phase_known && e == 28 && !log.imu.empty()) log.events.push_back({log.imu.front().stamp_ns, "spawned", "landed"});
      log.events.push_back({at, e == 18 ? "landed" : "took_off", "ArduPilot EV"});
      phase_known = true;
    }
    if (phase_known) log.meta["flight_phase"] = "EV LAND_COMPLETE / NOT_LANDED";
  }
  // Arming from ARM (ArmState; ArduPilot 4.1 on) where EV did not say it.
  const bool ev_armed = std::any_of(log.events.begin(), log.events.end(),
                                    [](const EventRow& e) { return e.kind == "armed" || e.kind == "disarmed"; });
  if (const logs::DfSeries* arm = d.find("ARM"); !ev_armed && arm && arm->format->column("ArmState") >= 0) {
    const int state = arm->format->column("ArmState");
    for (std::size_t i = 0; i < arm->count(); ++i) {
      log.events.push_back({arm->time_us(i) * 1000, arm->value(i, state) != 0 ? "armed" : "disarmed", "ArduPilot ARM"});
    }
  }
  for (const logs::DfText& m : d.messages) log.events.push_back({m.time_us * 1000, "message", m.text});
  std::stable_sort(log.events.begin(), log.events.end(),
                   [](const EventRow& a, const EventRow& b) { return a.stamp_ns < b.stamp_ns; });
  if (!d.messages.empty()) log.meta["firmware"] = d.messages.front().text;
  for (const char* p : {"FRAME_CLASS", "FRAME_TYPE", "INS_GYRO_FILTER", "INS_ACCEL_FILTER", "INS_FAST_SAMPLE",
                        "SCHED_LOOP_RATE", "INS_LOG_BAT_MASK"})
    if (const auto v = d.parameter(p)) log.meta[std::string("param_") + p] = fmt::format("{:g}", *v);
  if (!batch) log.meta["imu_topic"] = by_column ? fmt::format("IMU instance {}", imu_instance) : imu->format->name;
  if (!batch && d.find("ISBH") && d.find("ISBH")->count() > 0) {
    log.meta["reader_note_batch"] = "the log has batch-sampler IMU data (ISBH/ISBD): --dataflash-imu batch reads it";
  }
  log.meta["airframe"] = "ArduPilot";
  log.meta["pipeline"] = fmt::format("ArduPilot IMU log, INS_GYRO_FILTER {} Hz",
                                     d.parameter("INS_GYRO_FILTER") ? fmt::format("{:g}", *d.parameter("INS_GYRO_FILTER")) : "?");
  keep_problems(log, d.problems);
  return log;
}

CsvMap parse_csv_map(const std::string& spec) {
  CsvMap m;
  std::stringstream ss(spec);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    const std::size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size()) {
      throw std::runtime_error("--columns: '" + item + "' is not KEY=VALUE");
    }
    const std::string k = item.substr(0, eq), v = item.substr(eq + 1);
    const char* axes[3] = {"x", "y", "z"};
    bool known = true;
    if (k == "time") {
      m.time = v;
    } else if (k == "time_unit") {
      if (v != "s" && v != "ms" && v != "us" && v != "ns") throw std::runtime_error("--columns: time_unit " + v + " is not s, ms, us or ns");
      m.time_unit = v;
    } else if (k == "frame") {
      if (v != "frd" && v != "flu") throw std::runtime_error("--columns: frame " + v + " is not frd or flu");
      m.frame = v;
    } else if (k == "motor_min" || k == "motor_max") {
      char* end = nullptr;
      const double x = std::strtod(v.c_str(), &end);
      if (*end != '\0' || !std::isfinite(x)) throw std::runtime_error("--columns: " + k + " " + v + " is not a number");
      (k == "motor_min" ? m.motor_min : m.motor_max) = x;
    } else {
      known = false;
      for (int i = 0; i < 3; ++i) {
        if (k == std::string("gyro_") + axes[i]) m.gyro[std::size_t(i)] = v, known = true;
        if (k == std::string("accel_") + axes[i]) m.accel[std::size_t(i)] = v, known = true;
      }
      for (int i = 0; i < 4; ++i)
        if (k == fmt::format("motor_{}", i + 1)) m.motors[std::size_t(i)] = v, known = true;
    }
    if (!known) {
      throw std::runtime_error("--columns: unknown key '" + k +
                               "' (time, time_unit, gyro_x..z, accel_x..z, motor_1..4, frame, motor_min, motor_max)");
    }
  }
  if (!(m.motor_max > m.motor_min)) throw std::runtime_error("--columns: motor_max must exceed motor_min");
  return m;
}

ImportedLog from_csv(const std::string& path, const CsvMap& map) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file, no header");
  const auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::string cell;
    std::stringstream ss(s);
    while (std::getline(ss, cell, ',')) {
      while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
      while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
      if (cell.size() >= 2 && cell.front() == '"' && cell.back() == '"') cell = cell.substr(1, cell.size() - 2);
      out.push_back(cell);
    }
    return out;
  };
  const std::vector<std::string> header = split(line);
  const auto index = [&](const std::string& name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) throw std::runtime_error(fmt::format("{}:1: no column '{}' in the header", path, name));
    return std::size_t(it - header.begin());
  };
  const std::size_t t = index(map.time);
  std::array<std::size_t, 6> x{};
  for (int i = 0; i < 3; ++i) x[std::size_t(i)] = index(map.gyro[std::size_t(i)]), x[std::size_t(3 + i)] = index(map.accel[std::size_t(i)]);
  const bool motors = std::all_of(map.motors.begin(), map.motors.end(), [](const std::string& s) { return !s.empty(); });
  std::array<std::size_t, 4> mcol{};
  if (motors)
    for (int i = 0; i < 4; ++i) mcol[std::size_t(i)] = index(map.motors[std::size_t(i)]);
  const double scale = map.time_unit == "s" ? 1e9 : map.time_unit == "ms" ? 1e6 : map.time_unit == "us" ? 1e3 : 1.0;
  const double flu = map.frame == "flu" ? -1.0 : 1.0;
  ImportedLog log;
  log.file = base_name(path);
  log.format = "csv";
  std::size_t row = 1;
  const auto number = [&](const std::vector<std::string>& cells, std::size_t k, const std::string& name) {
    if (k >= cells.size()) throw std::runtime_error(fmt::format("{}:{}: no value for column '{}'", path, row, name));
    char* end = nullptr;
    const double v = std::strtod(cells[k].c_str(), &end);
    if (cells[k].empty() || *end != '\0' || !std::isfinite(v)) {
      throw std::runtime_error(fmt::format("{}:{}: column '{}': '{}' is not a finite number", path, row, name, cells[k]));
    }
    return v;
  };
  while (std::getline(in, line)) {
    ++row;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> cells = split(line);
    const double ts = number(cells, t, map.time) * scale;
    if (ts < 0 || ts > 1.8e19) throw std::runtime_error(fmt::format("{}:{}: time {} out of range", path, row, cells[t]));
    ImuRow r;
    r.stamp_ns = static_cast<std::uint64_t>(std::llround(ts));
    for (int i = 0; i < 3; ++i) {
      const double sign = i == 0 ? 1.0 : flu;  // FLU -> FRD: y and z negated
      r.gyro[std::size_t(i)] = sign * number(cells, x[std::size_t(i)], map.gyro[std::size_t(i)]);
      r.force[std::size_t(i)] = sign * number(cells, x[std::size_t(3 + i)], map.accel[std::size_t(i)]);
    }
    log.imu.push_back(r);
    if (motors) {
      CommandRow c;
      c.stamp_ns = r.stamp_ns;
      for (int i = 0; i < 4; ++i)
        c.u[std::size_t(i)] = pwm_to_unit(number(cells, mcol[std::size_t(i)], map.motors[std::size_t(i)]), map.motor_min, map.motor_max);
      log.commands.push_back(c);
    }
  }
  if (log.imu.size() < 2) throw std::runtime_error(path + ": fewer than two IMU rows");
  drop_backwards(log);
  mark_gaps(log);
  log.meta["imu_topic"] = "csv columns " + map.gyro[0] + ".." + map.accel[2] + " (" + map.frame + ")";
  log.meta["airframe"] = "unknown (csv)";
  log.meta["pipeline"] = "as logged (csv)";
  return log;
}

namespace {
// A label as the labels file gives it: a fault (the word nominal is read
// apart), at full severity unless it says.
Label label_file_defaults() {
  Label d;
  d.nominal = false;
  d.severity = 1.0;
  return d;
}

const config::Fields<Label>& label_fields() {
  using config::Schema;
  static const config::Fields<Label> f = [] {
    config::Fields<Label> b("one log's label: under the log's file name, this map (or the word nominal)",
                            label_file_defaults());
    b.choice_required("condition",
                      {{"stabilize", 1}, {"abrupt", 2}, {"destabilize", 3}, {"loss_signal", 4}, {"failure", 5}},
                      "the fault", &Label::condition);
    b.bind_required("rotor",
                    Schema::Integer(1, 4, "the faulty rotor (quad-X: 1 front right, 2 rear left, 3 front left, "
                                          "4 rear right)"),
                    &Label::rotor);
    b.bind("severity", Schema::Number("1", 0, 1, "the condition's severity"), &Label::severity);
    b.bind_required("onset", Schema::Number("s", 0, 1e7, "in the log's clock"), &Label::onset_s);
    return b;
  }();
  return f;
}
}  // namespace

config::Schema label_schema() { return label_fields().schema(); }

config::FileSchema labels_file_schema() { return {"labels file, one entry per log file name", "--labels FILE", label_schema}; }

std::map<std::string, Label> load_labels(const std::string& path) {
  using config::Schema;
  const config::Document doc = config::load(path, Schema::Any("labels, by log file name"));
  if (!doc.root.IsMap()) throw config::ConfigError(path, doc.root.Mark().line + 1, "", "expected a map of file names");
  const Schema entry = label_schema();
  std::map<std::string, Label> out;
  for (const auto& kv : doc.root) {
    const std::string file = kv.first.as<std::string>();
    if (kv.second.IsScalar() && kv.second.as<std::string>() == "nominal") {
      out[file] = Label{};
      continue;
    }
    if (kv.second.IsScalar()) {
      throw config::ConfigError(path, kv.second.Mark().line + 1, file, "expected 'nominal' or a map of the fault");
    }
    out[file] = label_fields().load(config::validate(kv.second, entry, path, file));
  }
  return out;
}

std::size_t resample(ImportedLog& log, double rate_hz) {
  log.truth.clear();  // a per-sample truth is the logged samples'; the label stays
  if (!(rate_hz > 0.0) || log.imu.size() < 2) return 0;
  const double period = 1e9 / rate_hz;
  std::vector<ImuRow> out;
  std::size_t made = 0, j = 0, dropped_in_gaps = 0;
  const double limit = log.median_rate_hz > 0 ? kGapPeriods * 1e9 / log.median_rate_hz : 1e300;
  const std::uint64_t t0 = log.imu.front().stamp_ns, t1 = log.imu.back().stamp_ns;
  for (std::uint64_t k = 0;; ++k) {
    const double t = double(t0) + double(k) * period;
    if (t > double(t1)) break;
    while (j + 1 < log.imu.size() && double(log.imu[j + 1].stamp_ns) < t) ++j;
    const ImuRow& a = log.imu[j];
    const ImuRow& b = log.imu[std::min(j + 1, log.imu.size() - 1)];
    if (double(b.stamp_ns - a.stamp_ns) > limit) {
      ++dropped_in_gaps;  // no sample is made up across a gap
      continue;
    }
    ImuRow r;
    r.stamp_ns = static_cast<std::uint64_t>(std::llround(t));
    const double span = double(b.stamp_ns - a.stamp_ns);
    const double f = span > 0 ? (t - double(a.stamp_ns)) / span : 0.0;
    for (std::size_t i = 0; i < 3; ++i) {
      r.gyro[i] = a.gyro[i] + f * (b.gyro[i] - a.gyro[i]);
      r.force[i] = a.force[i] + f * (b.force[i] - a.force[i]);
    }
    if (r.stamp_ns != a.stamp_ns && r.stamp_ns != b.stamp_ns) ++made;
    out.push_back(r);
  }
  log.meta["resampled"] = fmt::format(
      "{} logged samples at a median {:.2f} Hz onto {} at {:.2f} Hz by linear interpolation ({} not at a logged "
      "stamp); none across the {} gap(s), {} grid points left out there",
      log.imu.size(), log.median_rate_hz, out.size(), rate_hz, made, log.gaps.size(), dropped_in_gaps);
  log.imu = std::move(out);
  log.median_rate_hz = rate_hz;
  log.meta["imu_rate_hz"] = fmt::format("{:.2f}", rate_hz);
  return made;
}

void write_recording(const std::string& out, const std::vector<ImportedLog>& logs, const std::string& command,
                     recording::Encoding encoding) {
  if (std::filesystem::exists(out)) throw std::runtime_error(out + ": exists; a recording is never overwritten");
  recording::RecordingWriter w(out, "rotorguard-import", false, encoding);
  try {
    w.set_meta("import_command", command);
    for (std::size_t n = 0; n < logs.size(); ++n) {
      const ImportedLog& log = logs[n];
      const auto id = static_cast<std::uint32_t>(n + 1);
      const double duration = 1e-9 * double(log.imu.back().stamp_ns - log.imu.front().stamp_ns);
      rotorguard::FlightInfo f;
      f.vehicle_id(id);
      f.plant_id(0);
      f.model(log.meta.count("airframe") ? log.meta.at("airframe") : log.format);
      f.duration(duration);
      f.imu_rate(log.median_rate_hz);
      f.control_rate(0.0);
      f.tag("imported from " + log.file + " (" + log.format + ")");
      w.add(f);
      const Label label = log.label.value_or(Label{});
      const std::uint64_t onset_ns = static_cast<std::uint64_t>(std::llround(label.onset_s * 1e9));
      if (!label.nominal) {
        rotorguard::FaultCommand fc;
        fc.vehicle_id(id);
        fc.event_id(0);
        fc.condition(static_cast<rotorguard::FaultCondition>(label.condition));
        fc.rotor(static_cast<std::uint8_t>(label.rotor));
        fc.severity(label.severity);
        fc.onset_ns(onset_ns);
        w.add(fc);
      }
      for (const auto& [k, v] : log.meta) w.set_meta(fmt::format("flight {} {}", id, k), v);
      w.set_meta(fmt::format("flight {} file", id), log.file);
      w.set_meta(fmt::format("flight {} labelled", id), log.label ? "yes" : "no (every sample hover)");
      // The IMU and its ground truth in batches, the commands beside them.
      // A rotorguard ULog's truth is each sample's while the samples are the
      // logged ones (not resampled).
      const bool per_sample = !log.truth.empty() && log.truth.size() == log.imu.size();
      constexpr std::size_t kBatch = 2000;
      std::size_t next_command = 0;
      for (std::size_t i = 0; i < log.imu.size(); i += kBatch) {
        rotorguard::RecordBatch b;
        b.plant_id(0);
        b.step(i / kBatch + 1);
        const std::size_t end = std::min(log.imu.size(), i + kBatch);
        b.stamp_ns(log.imu[end - 1].stamp_ns);
        for (std::size_t k = i; k < end; ++k) {
          const ImuRow& r = log.imu[k];
          rotorguard::ImuSample s;
          s.vehicle_id(id);
          s.stamp_ns(r.stamp_ns);
          s.seq(k);
          s.gyro({r.gyro[0], r.gyro[1], r.gyro[2]});
          s.specific_force({r.force[0], r.force[1], r.force[2]});
          b.imu().push_back(s);
          rotorguard::GroundTruth g;
          g.vehicle_id(id);
          g.stamp_ns(r.stamp_ns);
          g.seq(k);
          if (per_sample) {
            const TruthRow& t = log.truth[k];
            g.condition(static_cast<rotorguard::FaultCondition>(t.condition));
            g.rotor(static_cast<std::uint8_t>(t.rotor));
            g.severity(t.severity);
          } else {
            const bool faulty = !label.nominal && r.stamp_ns >= onset_ns;
            g.condition(static_cast<rotorguard::FaultCondition>(faulty ? label.condition : 0));
            g.rotor(static_cast<std::uint8_t>(faulty ? label.rotor : 0));
            g.severity(faulty ? label.severity : 0.0);
          }
          if (per_sample && log.truth[k].per_rotor) {
            const TruthRow& t = log.truth[k];
            for (std::size_t i = 0; i < 4; ++i) {
              const int c = t.conditions[i];
              g.rotor_conditions()[i] = static_cast<rotorguard::FaultCondition>(c >= 0 && c <= 5 ? c : 0);
              g.rotor_effectiveness()[i] = std::clamp(t.effectiveness[i], 0.0, 1.0);
            }
          } else {
            // Every rotor's state from the label: its rotor's condition, the rest nominal.
            for (std::size_t i = 0; i < 4; ++i) {
              const bool on = g.condition() != rotorguard::CONDITION_HOVER && g.rotor() == i + 1;
              g.rotor_conditions()[i] = on ? g.condition() : rotorguard::CONDITION_HOVER;
              g.rotor_effectiveness()[i] =
                  on ? rotorguard::dynamics::remaining_effectiveness(
                           static_cast<rotorguard::dynamics::FaultCondition>(g.condition()), g.severity())
                     : 1.0;
            }
          }
          b.truth().push_back(g);
        }
        while (next_command < log.commands.size() && log.commands[next_command].stamp_ns <= b.stamp_ns()) {
          const CommandRow& c = log.commands[next_command++];
          rotorguard::MotorCommand m;
          m.vehicle_id(id);
          m.stamp_ns(c.stamp_ns);
          m.command({c.u[0], c.u[1], c.u[2], c.u[3]});
          b.commands().push_back(m);
        }
        w.add(b);
        w.commit();
      }
      for (const EventRow& e : log.events) w.add_log_event(id, e.stamp_ns, e.kind, e.detail);
      for (const DetectionRow& d : log.detections) {
        rotorguard::Detection x;
        x.vehicle_id(id);
        x.stamp_ns(d.stamp_ns);
        x.seq(d.seq);
        x.condition(static_cast<rotorguard::FaultCondition>(d.condition));
        x.rotor(static_cast<std::uint8_t>(d.rotor));
        x.classes(static_cast<std::uint8_t>(d.classes));
        std::copy(d.probabilities.begin(), d.probabilities.end(), x.probabilities().begin());
        x.margin(d.margin);
        x.state(static_cast<rotorguard::DetectionState>(d.state));
        x.alarm_condition(static_cast<rotorguard::FaultCondition>(d.alarm_condition));
        x.alarm_rotor(static_cast<std::uint8_t>(d.alarm_rotor));
        x.latency_ns(d.latency_ns);
        w.add(x);
      }
      // The flight ends where the log does (the log's clock, as the onset).
      rotorguard::VehicleEvent end;
      end.vehicle_id(id);
      end.stamp_ns(log.imu.back().stamp_ns);
      end.kind(rotorguard::EVENT_FINISHED);
      end.detail("end of " + log.file);
      w.add(end);
      // The log's gaps: no seq is missing (the samples are numbered as logged),
      // the time is.
      for (const GapRow& g : log.gaps) {
        const auto next = std::lower_bound(log.imu.begin(), log.imu.end(), g.after_ns,
                                           [](const ImuRow& r, std::uint64_t t) { return r.stamp_ns < t; });
        const auto seq = static_cast<std::uint64_t>(next - log.imu.begin());
        w.add_gap(id, seq, seq - 1, g.before_ns, next == log.imu.end() ? g.after_ns : next->stamp_ns, g.why);
      }
      w.commit();
    }
    w.close();
  } catch (...) {
    w.abandon();
    throw;
  }
}

}  // namespace rotorguard::import
