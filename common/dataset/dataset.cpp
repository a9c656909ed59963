#include "dataset/dataset.hpp"

#include <cstdlib>
#include <SQLiteCpp/SQLiteCpp.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <random>
#include <stdexcept>

#include "labels/holds.hpp"
#include "dynamics/rotor_fault.hpp"
#include "recording/recording.hpp"
#include "recording/streams.hpp"
#include "recording/catalog.hpp"

namespace rotorguard::dataset {

int label_of_name(const std::string& path, std::uint32_t flight, const std::string& name) {
  for (int l = 0; l < kLabels; ++l) {
    if (label_name(l) == name) return l;
  }
  throw std::runtime_error(path + ": flight " + std::to_string(flight) + " has the unknown label '" + name + "'");
}

namespace {

// Uniform in [0, 1) from the top 53 bits: the same on every standard library.
double unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

}  // namespace

namespace {

std::map<std::uint32_t, Flight> read_flights(SQLite::Database& db, const std::string& path, double& imu_rate_hz) {
  std::map<std::uint32_t, Flight> flights;
  for (const recording::FlightRow& r : recording::flight_rows(db)) {
    Flight f;
    f.id = r.flight;
    f.label = label_of_name(path, f.id, r.label);
    f.crashed = r.outcome == "crashed";
    f.flown_s = r.end_s.value_or(0.0);
    f.turbulence_w20 = r.turbulence_w20.value_or(0.0);
    if (r.imu_rate_hz) imu_rate_hz = *r.imu_rate_hz;
    f.onset_s = std::numeric_limits<double>::quiet_NaN();
    flights.emplace(f.id, std::move(f));
  }
  for (const std::uint32_t id : recording::unlabelled_flights(db)) {
    if (const auto it = flights.find(id); it != flights.end()) it->second.labelled = false;
  }
  for (const recording::EventRow& e : recording::events_of(db, {"spawned", "took_off", "landed", "crashed"})) {
    auto it = flights.find(e.flight);
    if (it == flights.end()) continue;
    if (const auto airborne = labels::phase_of_event(e.kind, e.detail)) {
      it->second.phases.emplace_back(e.stamp_ns, *airborne);
    }
  }
  for (const auto& [id, fault] : recording::first_faults(db)) {
    auto it = flights.find(id);
    if (it == flights.end()) continue;
    it->second.onset_s = fault.onset_s;
    it->second.severity = fault.severity;
  }
  return flights;
}

}  // namespace

Recording load_flights(const std::string& path) {
  auto db = recording::open_recording(path);
  Recording r;
  r.path = path;
  for (auto& [id, f] : read_flights(*db, path, r.imu_rate_hz)) r.flights.push_back(std::move(f));
  return r;
}

std::vector<std::string> channel_names(const WindowSpec& spec) {
  std::vector<std::string> n{"gyro_x", "gyro_y", "gyro_z", "accel_x", "accel_y", "accel_z"};
  if (spec.vibration_products) {
    n.insert(n.end(), {"d_gyro_z*d_accel_x", "d_gyro_z*d_accel_y", "d_gyro_x*d_accel_z", "d_gyro_y*d_accel_z"});
  }
  if (spec.motor_commands) n.insert(n.end(), {"u1", "u2", "u3", "u4"});
  return n;
}

void set_channels_from_names(WindowSpec& spec, const std::vector<std::string>& names, const std::string& what) {
  for (const bool products : {false, true}) {
    for (const bool motors : {false, true}) {
      WindowSpec s = spec;
      s.vibration_products = products;
      s.motor_commands = motors;
      if (channel_names(s) == names) {
        spec = s;
        return;
      }
    }
  }
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
  throw std::runtime_error(what + ": input channels [" + list +
                           "] are not the IMU's six, optionally followed by the vibration products and u1..u4");
}

namespace {

// Appends the vibration products of the flight's newest sample, whose six IMU
// channels were just appended; the previous sample starts `channels` floats
// before them (none at the first sample: the differences are 0).
void append_vibration_products(std::vector<float>& samples, int channels) {
  const std::size_t at = samples.size() - 6;
  const float* x = &samples[at];
  const float* prev = at >= static_cast<std::size_t>(channels) ? x - channels : x;
  float p[4];
  vibration_products(x, prev, p);
  samples.insert(samples.end(), p, p + 4);
}

}  // namespace

Recording load(const std::string& path, const WindowSpec& spec) {
  auto db = recording::open_recording(path);
  // A memory map and a larger page cache: the IMU-label join reads the whole file.
  db->exec("PRAGMA mmap_size=" + std::to_string(std::int64_t{1} << 40));
  db->exec("PRAGMA cache_size=-65536");
  Recording r;
  r.path = path;
  r.channels = spec.channels();
  std::map<std::uint32_t, Flight> flights = read_flights(*db, path, r.imu_rate_hz);
  // Each flight's commands: read with its IMU samples from a compact file; in
  // one pass beforehand from a rows one (which has no index to look a
  // flight up by when its recorder was killed).
  const bool compact = recording::encoding_of(*db) == recording::Encoding::kCompact;
  std::map<std::uint32_t, std::vector<recording::CommandRow>> all_commands;
  if (spec.motor_commands && !compact) {
    recording::scan_commands(*db, [&](std::uint32_t id, const std::vector<recording::CommandRow>& rows) {
      all_commands[id] = rows;
    });
  }
  std::vector<recording::CommandRow> commands;
  recording::scan_imu(*db, [&](std::uint32_t id, const std::vector<recording::ImuRow>& imu,
                               const std::vector<const recording::TruthRow*>& truth) {
    auto it = flights.find(id);
    if (it == flights.end()) {
      throw std::runtime_error(path + ": IMU samples of flight " + std::to_string(id) + ", which has no flights row");
    }
    Flight* f = &it->second;
    const std::vector<recording::CommandRow>* cmds = nullptr;
    if (spec.motor_commands && compact) {
      commands = recording::read_commands(*db, id);
      cmds = &commands;
    } else if (spec.motor_commands) {
      const auto c = all_commands.find(id);
      if (c != all_commands.end()) cmds = &c->second;
    }
    std::size_t next_command = 0;
    std::array<float, 4> held{};
    f->stamp_ns.reserve(f->stamp_ns.size() + imu.size());
    f->samples.reserve(f->samples.size() + imu.size() * static_cast<std::size_t>(r.channels));
    f->truth.reserve(f->truth.size() + imu.size());
    f->rotors.reserve(f->rotors.size() + imu.size());
    for (std::size_t i = 0; i < imu.size(); ++i) {
      if (!truth[i]) continue;  // an IMU sample without its ground truth is no training sample
      const recording::TruthRow& t = *truth[i];
      const bool known = t.condition >= 0 && t.condition <= static_cast<int>(dynamics::FaultCondition::kFailure);
      if (!known || (t.condition != static_cast<int>(dynamics::FaultCondition::kHover) && (t.rotor < 1 || t.rotor > 4))) {
        throw std::runtime_error(path + ": flight " + std::to_string(id) + ": invalid ground truth '" +
                                 (known ? dynamics::condition_name(static_cast<dynamics::FaultCondition>(t.condition))
                                        : "?") +
                                 "' on rotor " + std::to_string(t.rotor) + " at seq " + std::to_string(t.seq));
      }
      const std::uint64_t stamp = imu[i].stamp_ns;
      f->stamp_ns.push_back(stamp);
      for (std::size_t k = 0; k < 6; ++k) f->samples.push_back(static_cast<float>(imu[i].v[k]));
      if (spec.vibration_products) append_vibration_products(f->samples, r.channels);
      if (spec.motor_commands) {
        while (cmds && next_command < cmds->size() && (*cmds)[next_command].stamp_ns <= stamp) {
          for (std::size_t k = 0; k < 4; ++k) held[k] = static_cast<float>((*cmds)[next_command].u[k]);
          ++next_command;
        }
        f->samples.insert(f->samples.end(), held.begin(), held.end());
      }
      f->truth.push_back(static_cast<std::uint8_t>(label_of(t.rotor, t.condition)));
      cnn::RotorTruth rt;
      for (std::size_t k = 0; k < 4; ++k) {
        const int c = t.conditions[k];
        rt.condition[k] = static_cast<std::uint8_t>(c >= 0 && c < kConditions ? c : 0);
        rt.effectiveness[k] = cnn::RotorTruth::quantise(t.effectiveness[k]);
      }
      f->rotors.push_back(rt);
    }
  });
  for (auto& [id, fl] : flights) {
    if (!fl.truth.empty()) r.flights.push_back(std::move(fl));
  }
  if (r.flights.empty()) throw std::runtime_error(path + ": no IMU samples");
  return r;
}

void split(Recording& r, const SplitSpec& spec) {
  std::map<int, std::vector<Flight*>> by_label;
  for (Flight& f : r.flights) by_label[f.label].push_back(&f);
  std::mt19937_64 rng(spec.seed);
  for (auto& [label, list] : by_label) {
    for (std::size_t i = list.size(); i > 1; --i) {
      std::swap(list[i - 1], list[static_cast<std::size_t>(unit(rng) * static_cast<double>(i))]);
    }
    // Train and validation by rounded shares, test the rest; with three or more
    // flights at least one in validation and one in test (taken from train).
    const auto n = list.size();
    auto n_train = static_cast<std::size_t>(std::llround(spec.train * static_cast<double>(n)));
    auto n_val = static_cast<std::size_t>(std::llround(spec.validation * static_cast<double>(n)));
    n_train = std::min(n_train, n);
    n_val = std::min(n_val, n - n_train);
    if (n >= 3) {
      if (spec.validation > 0 && n_val == 0) {
        n_val = 1;
        n_train -= n_train + n_val > n ? 1 : 0;
      }
      if (spec.train + spec.validation < 1 && n_train + n_val == n) --n_train;
    }
    const std::size_t n_test = n - n_train - n_val;
    for (std::size_t i = 0; i < n; ++i) {
      list[i]->split = i < n_test ? Split::kTest : i < n_test + n_val ? Split::kValidation : Split::kTrain;
    }
  }
}

Normalisation normalisation(const Recording& r) {
  const int c = r.channels;
  std::vector<double> sum(c, 0.0), sq(c, 0.0);
  std::vector<std::size_t> count(c, 0);
  std::size_t n = 0;
  for (const Flight& f : r.flights) {
    if (f.split != Split::kTrain) continue;
    const std::size_t samples = f.truth.size();
    for (std::size_t s = 0; s < samples; ++s) {
      for (int k = 0; k < c; ++k) {
        const double v = f.samples[s * c + k];
        if (!std::isfinite(v)) continue;
        sum[k] += v;
        sq[k] += v * v;
        ++count[k];
      }
    }
    n += samples;
  }
  if (n == 0) throw std::runtime_error(r.path + ": no training flights to compute the normalisation on");
  Normalisation out;
  for (int k = 0; k < c; ++k) {
    const double m = static_cast<double>(std::max<std::size_t>(count[k], 1));
    const double mean = sum[k] / m;
    const double var = std::max(0.0, sq[k] / m - mean * mean);
    out.mean.push_back(static_cast<float>(mean));
    out.stddev.push_back(static_cast<float>(std::max(std::sqrt(var), 1e-6)));
  }
  return out;
}

namespace {

// Calls item(f, s) for each sample s of the `which` flights that ends an item:
// from sample `first` on, every stride samples (hover_stride for nominal ones,
// and onset_stride in the onset_span samples from the onset on),
// after recording the item's label, flight and stamp in w.
template <class Item>
void select(const Recording& r, Split which, const WindowSpec& spec, long first, Windows& w, Item item) {
  for (const Flight& f : r.flights) {
    if (f.split != which) continue;
    const auto n = static_cast<long>(f.truth.size());
    long onset = n;
    if (spec.onset_stride > 0) {
      onset = static_cast<long>(std::find_if(f.truth.begin(), f.truth.end(), [](std::uint8_t t) { return t != 0; }) -
                                f.truth.begin());
    }
    long next_hover = first, next = first;
    for (long s = first; s < n; ++s) {
      const bool hover = f.truth[s] == 0;
      const bool dense = s >= onset && s < onset + spec.onset_span && (s - onset) % spec.onset_stride == 0;
      if (!dense && s < (hover ? next_hover : next)) continue;
      next = s + spec.stride;
      next_hover = s + spec.hover_stride;
      w.y.push_back(f.truth[s]);
      if (!f.rotors.empty()) w.rotors.push_back(f.rotors[std::size_t(s)]);
      w.flight.push_back(f.id);
      w.stamp_ns.push_back(f.stamp_ns[s]);
      item(f, static_cast<std::size_t>(s));
    }
  }
}

}  // namespace

Windows windows(const Recording& r, Split which, const WindowSpec& spec, const Normalisation& norm) {
  Windows w;
  const int c = r.channels;
  if (spec.rows) {
    w.channels = 1;
    w.window = c;
    select(r, which, spec, 0, w, [&](const Flight& f, std::size_t s) {
      for (int k = 0; k < c; ++k) {
        const float v = f.samples[s * c + k];
        w.x.push_back(std::isfinite(v) ? (v - norm.mean[k]) / norm.stddev[k] : 0.0f);
      }
    });
    return w;
  }
  const int T = spec.window;
  w.channels = c;
  w.window = T;
  // Sized once: grown window by window, the data (tens of GB for a long window
  // at a small stride) would pass through twice its size while it moves.
  const std::size_t n = window_ends(r, which, spec).size();
  w.x.reserve(n * static_cast<std::size_t>(c) * T);
  w.y.reserve(n), w.flight.reserve(n), w.stamp_ns.reserve(n);
  select(r, which, spec, T - 1, w, [&](const Flight& f, std::size_t s) {
    const std::size_t base = w.x.size();
    w.x.resize(base + static_cast<std::size_t>(c) * T);
    window_at(r, f, s, T, norm, w.x.data() + base);
  });
  return w;
}

void window_at(const Recording& r, const Flight& f, std::size_t s, int window, const Normalisation& norm, float* out) {
  const int c = r.channels;
  for (int t = 0; t < window; ++t) {
    const std::size_t sample = s - static_cast<std::size_t>(window - 1) + static_cast<std::size_t>(t);
    for (int k = 0; k < c; ++k) {
      out[static_cast<std::size_t>(k) * window + t] = (f.samples[sample * c + k] - norm.mean[k]) / norm.stddev[k];
    }
  }
}

Windows window_index(const Recording& r, Split which, const WindowSpec& spec, std::vector<WindowEnd>& ends) {
  if (spec.rows) throw std::invalid_argument("window_index: row mode has no windows to index");
  Windows w;
  w.channels = r.channels;
  w.window = spec.window;
  ends.clear();
  select(r, which, spec, spec.window - 1, w, [&](const Flight& f, std::size_t s) {
    ends.push_back({static_cast<std::size_t>(&f - r.flights.data()), s});
  });
  return w;
}

std::vector<WindowEnd> window_ends(const Recording& r, Split which, const WindowSpec& spec) {
  std::vector<WindowEnd> ends;
  Windows w;  // select() fills its labels, flights and stamps; no data
  select(r, which, spec, spec.rows ? 0 : spec.window - 1, w, [&](const Flight& f, std::size_t s) {
    ends.push_back({static_cast<std::size_t>(&f - r.flights.data()), s});
  });
  return ends;
}

std::string fingerprint(const Recording& r) {
  uLong crc = crc32(0L, Z_NULL, 0);
  for (const Flight& f : r.flights) {
    crc = crc32(crc, reinterpret_cast<const Bytef*>(&f.id), sizeof f.id);
    crc = crc32(crc, reinterpret_cast<const Bytef*>(f.samples.data()),
                static_cast<uInt>(f.samples.size() * sizeof(float)));
    crc = crc32(crc, f.truth.data(), static_cast<uInt>(f.truth.size()));
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "crc32:%08lx/%zu-flights", crc, r.flights.size());
  return buf;
}

}  // namespace rotorguard::dataset
