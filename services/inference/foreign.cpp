#include "inference/foreign.hpp"

#include "model/model_file.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace rotorguard::inference {
namespace {

bool ends_with(std::string_view s, std::string_view tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string hz(double rate) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", rate);
  return b;
}

// The campaign presets (config/campaigns/) of each source, with their IMU
// rates: the pipelines the shipped models are trained on.
// A campaign preset (config/campaigns/) and the model preset trained on it (config/models/).
struct Preset {
  Source source;
  const char* name;
  double imu_rate_hz;
  const char* model;
};
constexpr Preset kPresets[] = {
    {Source::kRotorguard, "default", 500.0, "default"},
    {Source::kPx4, "px4", 250.0, "px4-250"},
    {Source::kPx4, "px4-100", 100.0, "px4-100"},
    {Source::kArdupilot, "ardupilot", 1000.0 / 6.0, "ardupilot"},
};

}  // namespace

Source parse_source(const std::string& text, const std::string& origin) {
  if (text == "rotorguard") return Source::kRotorguard;
  if (text == "px4") return Source::kPx4;
  if (text == "ardupilot") return Source::kArdupilot;
  throw std::invalid_argument(origin + ": '" + text + "' is not a source: rotorguard, px4 or ardupilot");
}

const char* to_string(Source s) noexcept {
  switch (s) {
    case Source::kPx4: return "px4";
    case Source::kArdupilot: return "ardupilot";
    default: return "rotorguard";
  }
}

void flu_to_frd(const double flu[3], double frd[3]) noexcept {
  frd[0] = flu[0];
  frd[1] = -flu[1];
  frd[2] = -flu[2];
}

BodyFrame frame_of(std::string_view frame_id) noexcept {
  return ends_with(frame_id, "_ned") || ends_with(frame_id, "_frd") ? BodyFrame::kFrd : BodyFrame::kFlu;
}

void to_imu(const Px4SensorCombined& in, ImuIn& out) noexcept {
  out.stamp_ns = in.timestamp_us * 1000;
  for (int i = 0; i < 3; ++i) out.gyro[i] = in.gyro_rad[i], out.force[i] = in.accelerometer_m_s2[i];
  out.clipped = static_cast<std::uint8_t>((in.gyro_clipping & 7) << kGyroClippedShift |
                                          (in.accelerometer_clipping & 7) << kAccelClippedShift);
}

void to_imu(const Px4VehicleImu& in, ImuIn& out) noexcept {
  out.stamp_ns = in.timestamp_sample_us * 1000;
  // No period, no rate: NaN (dropped as non-finite), never a division by 0.
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double angle_dt = 1e-6 * in.delta_angle_dt_us, velocity_dt = 1e-6 * in.delta_velocity_dt_us;
  for (int i = 0; i < 3; ++i) {
    out.gyro[i] = in.delta_angle_dt_us ? double(in.delta_angle[i]) / angle_dt : nan;
    out.force[i] = in.delta_velocity_dt_us ? double(in.delta_velocity[i]) / velocity_dt : nan;
  }
  out.clipped = static_cast<std::uint8_t>((in.delta_angle_clipping & 7) << kGyroClippedShift |
                                          (in.delta_velocity_clipping & 7) << kAccelClippedShift);
}

void to_imu(const RosImu& in, ImuIn& out) noexcept {
  out.stamp_ns = in.sec < 0 ? 0 : std::uint64_t(in.sec) * 1'000'000'000ull + in.nanosec;
  if (in.frame == BodyFrame::kFlu) {
    flu_to_frd(in.angular_velocity, out.gyro);
    flu_to_frd(in.linear_acceleration, out.force);
  } else {
    std::copy(in.angular_velocity, in.angular_velocity + 3, out.gyro);
    std::copy(in.linear_acceleration, in.linear_acceleration + 3, out.force);
  }
  out.clipped = 0;  // sensor_msgs/Imu has no clipping flags
}

std::string foreign_topic(const std::string& ns, const std::string& suffix) {
  return ns.empty() ? "rt/" + suffix : "rt/" + ns + "/" + suffix;
}

std::optional<std::string> topic_namespace(const std::string& topic, const std::string& suffix) {
  const std::string head = "rt/";
  if (topic.size() < head.size() + suffix.size() || topic.compare(0, head.size(), head) != 0 ||
      !ends_with(topic, suffix)) {
    return std::nullopt;
  }
  if (topic.size() == head.size() + suffix.size()) return std::string();
  // "rt/<ns>/<suffix>": a non-empty namespace and the slash before the suffix.
  const std::size_t ns_end = topic.size() - suffix.size();
  if (ns_end < head.size() + 2 || topic[ns_end - 1] != '/') return std::nullopt;
  std::string ns = topic.substr(head.size(), ns_end - 1 - head.size());
  if (ns.front() == '/' || ns.back() == '/' || ns.find("//") != std::string::npos) return std::nullopt;
  return ns;
}

VehicleNamespaces VehicleNamespaces::parse(const std::string& list, std::uint32_t default_id,
                                           const std::string& origin) {
  VehicleNamespaces v(default_id);
  v.listed_ = true;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::size_t eq = item.find('=');
    const auto bad = [&](const std::string& why) {
      throw std::invalid_argument(origin + ": '" + item + "': " + why +
                                  " (expected NAMESPACE=ID,..., e.g. uav_1=1,uav_2=2; =ID for the topic without one)");
    };
    if (eq == std::string::npos) bad("no '='");
    const std::string ns = item.substr(0, eq), id_text = item.substr(eq + 1);
    if (id_text.empty() || id_text.size() > 9 ||
        !std::all_of(id_text.begin(), id_text.end(), [](unsigned char c) { return std::isdigit(c); })) {
      bad("the id is not a number");
    }
    if (!ns.empty() && !topic_namespace(foreign_topic(ns, "x"), "x")) bad("not a namespace");
    const auto id = static_cast<std::uint32_t>(std::stoul(id_text));
    if (v.ids_.count(ns)) bad("namespace given twice");
    if (!v.taken_.insert(id).second) bad("id given twice");
    v.ids_[ns] = id;
  }
  if (v.ids_.empty()) throw std::invalid_argument(origin + ": no namespace listed");
  return v;
}

std::optional<VehicleNamespaces::Assignment> VehicleNamespaces::assign(const std::string& ns) {
  const auto it = ids_.find(ns);
  if (it != ids_.end()) return Assignment{it->second, false, true};
  if (listed_) return std::nullopt;
  // The id the name asks for: its trailing integer, or default_id for none.
  std::optional<std::uint32_t> wanted;
  if (ns.empty()) {
    wanted = default_id_;
  } else {
    std::size_t digits = ns.size();
    while (digits > 0 && std::isdigit(static_cast<unsigned char>(ns[digits - 1]))) --digits;
    const std::size_t n = ns.size() - digits;
    if (n > 0 && n <= 9) wanted = static_cast<std::uint32_t>(std::stoul(ns.substr(digits)));
  }
  Assignment a;
  a.fresh = true;
  if (wanted && !taken_.count(*wanted)) {
    a.id = *wanted;
  } else {
    a.preferred = false;
    a.id = 1;
    while (taken_.count(a.id)) ++a.id;
  }
  taken_.insert(a.id);
  ids_[ns] = a.id;
  return a;
}

void RateEstimator::add(std::uint64_t stamp_ns) {
  if (ready() || (!stamps_.empty() && stamp_ns <= stamps_.back())) return;
  stamps_.push_back(stamp_ns);
}

double RateEstimator::rate_hz() const {
  constexpr std::size_t kSpan = 4;
  if (stamps_.size() <= kSpan) return 0;
  {
    // Lost samples: nine steps in ten near a whole number of the short step.
    std::vector<std::uint64_t> steps;
    for (std::size_t i = 1; i < stamps_.size(); ++i) steps.push_back(stamps_[i] - stamps_[i - 1]);
    std::vector<std::uint64_t> sorted = steps;
    std::sort(sorted.begin(), sorted.end());
    const double q = double(sorted[sorted.size() / 4]);
    std::size_t near = 0, multiples = 0;
    double sum = 0;
    for (std::uint64_t s : steps) {
      if (q <= 0) break;
      const double r = double(s) / q, n = std::max(1.0, std::round(r));
      if (std::abs(r - n) > 0.25) continue;
      ++near;
      multiples += n > 1;
      sum += double(s) / n;
    }
    if (multiples > 0 && 10 * near >= 9 * steps.size()) return 1e9 * double(near) / sum;
  }
  std::vector<std::uint64_t> spans;
  for (std::size_t i = kSpan; i < stamps_.size(); ++i) spans.push_back(stamps_[i] - stamps_[i - kSpan]);
  std::sort(spans.begin(), spans.end());
  const std::size_t n = spans.size();
  const double median = n % 2 ? double(spans[n / 2]) : 0.5 * (double(spans[n / 2 - 1]) + double(spans[n / 2]));
  return median > 0 ? 1e9 * double(kSpan) / median : 0;
}

bool rates_match(double model_hz, double stream_hz, double tolerance) noexcept {
  return stream_hz > 0 && std::abs(model_hz - stream_hz) <= tolerance * stream_hz;
}

int choose_model(const std::vector<ModelCandidate>& candidates, double stream_hz, double tolerance) noexcept {
  int best = -1;
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    if (!rates_match(candidates[i].imu_rate_hz, stream_hz, tolerance)) continue;
    if (best < 0 || std::abs(candidates[i].imu_rate_hz - stream_hz) <
                        std::abs(candidates[std::size_t(best)].imu_rate_hz - stream_hz)) {
      best = static_cast<int>(i);
    }
  }
  return best;
}

double default_rate_hz(Source source) noexcept {
  for (const Preset& p : kPresets) {
    if (p.source == source) return p.imu_rate_hz;  // the first of each source is its standard one
  }
  return 500.0;
}

std::vector<ModelCandidate> shipped_models(Source source, const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<ModelCandidate> out;
  std::error_code ec;
  if (source == Source::kRotorguard || !fs::is_directory(dir, ec)) return out;
  const std::string name = to_string(source);
  std::vector<std::string> paths;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string file = e.path().filename().string();
    if (e.path().extension() != ".rgm") continue;
    if (file == name + ".rgm" || file.rfind(name + "-", 0) == 0) paths.push_back(e.path().string());
  }
  std::sort(paths.begin(), paths.end());
  for (const std::string& p : paths) out.push_back({p, model::load(p).imu_rate_hz});
  return out;
}

std::string model_remedy(Source source, double stream_hz, const std::vector<ModelCandidate>& shipped,
                         double tolerance) {
  const int fit = choose_model(shipped, stream_hz, tolerance);
  if (fit >= 0) {
    const ModelCandidate& m = shipped[std::size_t(fit)];
    return "run the shipped model for " + hz(m.imu_rate_hz) + " Hz instead: --model " + m.path;
  }
  std::string text;
  if (!shipped.empty()) {
    text = "no shipped model is for " + hz(stream_hz) + " Hz (";
    for (std::size_t i = 0; i < shipped.size(); ++i)
      text += (i ? ", " : "") + shipped[i].path + " " + hz(shipped[i].imu_rate_hz) + " Hz";
    text += "); ";
  }
  // The campaign preset of this pipeline at this rate, else a copy of the
  // source's preset at the stream's rate.
  const Preset* preset = nullptr;
  const Preset* own = nullptr;
  for (const Preset& p : kPresets) {
    if (p.source != source) continue;
    if (!own) own = &p;
    if (rates_match(p.imu_rate_hz, stream_hz, tolerance)) preset = &p;
  }
  if (preset) {
    const std::string p = preset->name, m = preset->model;
    return text + "make one: rotorguard-campaign --preset " + p + " --seed 1 --out " + p +
           ".sqlite, then rotorguard-train --data " + p + ".sqlite --preset " + m + " --out " + m +
           ".rgm, and run it with --model " + m + ".rgm";
  }
  const std::string p = own ? own->name : "default";
  const std::string m = own ? own->model : "default";
  return text + "make one at " + hz(stream_hz) + " Hz: copy config/campaigns/" + p +
         ".yaml with imu_rate: " + hz(stream_hz) + " (and its IMU pipeline's output rate), then "
         "rotorguard-campaign --preset COPY.yaml --seed 1 --out rec.sqlite, rotorguard-train --data rec.sqlite "
         "--preset " + m + " (its window and strides in samples) --out model.rgm, and run it with --model model.rgm";
}

}  // namespace rotorguard::inference
