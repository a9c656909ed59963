#include "model/model_file.hpp"

#include <zlib.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace rotorguard::model {

namespace {

constexpr char kMagic[8] = {'R', 'G', 'M', 'O', 'D', 'E', 'L', '\0'};

static_assert(sizeof(float) == 4, "float32 parameters");

template <class T>
void put(std::string& out, T v) {  // little-endian on every host
  for (std::size_t i = 0; i < sizeof(T); ++i) out.push_back(static_cast<char>((static_cast<std::uint64_t>(v) >> (8 * i)) & 0xff));
}

template <class T>
T get(const std::string& in, std::size_t at) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(in[at + i])) << (8 * i);
  return static_cast<T>(v);
}

std::uint32_t crc_of(const std::string& bytes, std::size_t n) {
  return static_cast<std::uint32_t>(crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(bytes.data()),
                                          static_cast<uInt>(n)));
}

using Shapes = std::vector<std::pair<std::string, std::vector<int>>>;

nlohmann::json shapes_json(const Shapes& shapes) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [name, shape] : shapes) out.push_back({{"name", name}, {"shape", shape}});
  return out;
}

Shapes shapes_of(const nlohmann::json& j) {
  Shapes out;
  for (const auto& p : j) out.emplace_back(p.at("name").get<std::string>(), p.at("shape").get<std::vector<int>>());
  return out;
}

std::uint64_t values_of(const Shapes& shapes) {
  std::uint64_t total = 0;
  for (const auto& [name, shape] : shapes) {
    std::uint64_t n = 1;
    for (int d : shape) n *= static_cast<std::uint64_t>(d);
    total += n;
  }
  return total;
}

nlohmann::json header_of(const ModelFile& m) {
  nlohmann::json h = {{"architecture", m.architecture},
          {"input", {{"kind", m.input_kind}, {"channels", m.channels}, {"channel_names", m.channel_names}, {"window", m.window},
                     {"imu_rate_hz", m.imu_rate_hz}}},
          {"classes", m.class_names},
          {"normalisation", {{"mean", m.mean}, {"stddev", m.stddev}}},
          {"training", m.training},
          {"parameters", shapes_json(m.parameter_shapes)}};
  nlohmann::json own = nlohmann::json::object();
  for (std::size_t c = 0; c < m.min_fault_probability_for.size(); ++c) {
    if (m.min_fault_probability_for[c] >= 0.0) own[labels::kFaultConditionKeys[c]] = m.min_fault_probability_for[c];
  }
  nlohmann::json weight = nlohmann::json::object();
  for (std::size_t c = 0; c < m.condition_weight.size(); ++c) {
    if (m.condition_weight[c] != 1.0) weight[labels::kFaultConditionKeys[c]] = m.condition_weight[c];
  }
  if (m.rotor_heads > 0) h["heads"] = {{"rotors", m.rotor_heads}};
  if (m.min_fault_probability > 0.0 || !own.empty() || !weight.empty()) {
    h["decision"] = {{"min_fault_probability", m.min_fault_probability}};
  }
  if (!own.empty()) h["decision"]["for"] = own;
  if (!weight.empty()) h["decision"]["weight_for"] = weight;
  if (!m.members.empty()) {
    nlohmann::json members = nlohmann::json::array();
    for (const ModelMember& mm : m.members) {
      members.push_back(
          {{"architecture", mm.architecture}, {"training", mm.training}, {"parameters", shapes_json(mm.parameter_shapes)}});
    }
    h["members"] = members;
  }
  return h;
}

}  // namespace

void save(const std::string& path, const ModelFile& m) {
  const std::string header = header_of(m).dump(1);
  std::string out(kMagic, sizeof kMagic);
  put<std::uint32_t>(out, m.members.empty() ? kModelFormat : kEnsembleModelFormat);
  put<std::uint64_t>(out, header.size());
  out += header;
  std::uint64_t count = m.parameters.size();
  for (const ModelMember& mm : m.members) count += mm.parameters.size();
  put<std::uint64_t>(out, count);
  const auto put_all = [&](const std::vector<float>& values) {
    for (float f : values) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, 4);
      put<std::uint32_t>(out, bits);
    }
  };
  put_all(m.parameters);
  for (const ModelMember& mm : m.members) put_all(mm.parameters);
  put<std::uint32_t>(out, crc_of(out, out.size()));
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw std::runtime_error(path + ": cannot write the model");
    f.write(out.data(), static_cast<std::streamsize>(out.size()));
    if (!f.flush()) throw std::runtime_error(path + ": cannot write the model");
  }
  std::filesystem::rename(tmp, path);
}

ModelFile load(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": no such model file");
  std::stringstream ss;
  ss << f.rdbuf();
  const std::string in = ss.str();
  auto fail = [&](const std::string& what) { return std::runtime_error(path + ": " + what); };
  if (in.size() < 8 || std::memcmp(in.data(), kMagic, 8) != 0) throw fail("not a rotorguard model (bad magic)");
  if (in.size() < 20) throw fail("truncated (" + std::to_string(in.size()) + " bytes, no header)");
  const auto version = get<std::uint32_t>(in, 8);
  if (version != kModelFormat && version != kEnsembleModelFormat) {
    throw fail("model format version " + std::to_string(version) + "; this build reads versions " +
               std::to_string(kModelFormat) + " and " + std::to_string(kEnsembleModelFormat));
  }
  const auto hlen = get<std::uint64_t>(in, 12);
  if (hlen > in.size() || 20 + hlen + 8 > in.size()) throw fail("truncated (header of " + std::to_string(hlen) + " bytes)");
  const auto count = get<std::uint64_t>(in, 20 + hlen);
  const std::uint64_t expected = 28 + hlen + 4 * count + 4;
  if (count > in.size() || in.size() < expected) {
    throw fail("truncated (" + std::to_string(in.size()) + " of " + std::to_string(expected) + " bytes)");
  }
  if (in.size() > expected) throw fail("trailing bytes after the checksum (" + std::to_string(in.size() - expected) + ")");
  const auto stored = get<std::uint32_t>(in, expected - 4);
  if (stored != crc_of(in, expected - 4)) throw fail("corrupted (CRC-32 mismatch)");
  ModelFile m;
  try {
    const nlohmann::json h = nlohmann::json::parse(in.substr(20, hlen));
    m.architecture = h.at("architecture");
    const auto& input = h.at("input");
    m.input_kind = input.value("kind", std::string(kImuWindow));
    m.channels = input.at("channels").get<int>();
    m.channel_names = input.at("channel_names").get<std::vector<std::string>>();
    m.window = input.at("window").get<int>();
    m.imu_rate_hz = input.at("imu_rate_hz").get<double>();
    m.class_names = h.at("classes").get<std::vector<std::string>>();
    m.mean = h.at("normalisation").at("mean").get<std::vector<float>>();
    m.stddev = h.at("normalisation").at("stddev").get<std::vector<float>>();
    m.training = h.at("training");
    m.parameter_shapes = shapes_of(h.at("parameters"));
    if (h.contains("heads")) m.rotor_heads = h.at("heads").at("rotors").get<int>();
    if (h.contains("decision")) {
      const nlohmann::json& d = h.at("decision");
      m.min_fault_probability = d.at("min_fault_probability").get<double>();
      // decision.<key>: a value per fault condition, by its name.
      const auto per_condition = [&](const char* key, std::array<double, 5>& out) {
        if (!d.contains(key)) return;
        for (const auto& [name, value] : d.at(key).items()) {
          const int c = labels::fault_condition_index(name);
          if (c < 0) throw fail(std::string("decision.") + key + " names no fault condition: " + name);
          out[static_cast<std::size_t>(c)] = value.get<double>();
        }
      };
      per_condition("for", m.min_fault_probability_for);
      per_condition("weight_for", m.condition_weight);
    }
    if (h.contains("members") != (version == kEnsembleModelFormat)) {
      throw fail(version == kEnsembleModelFormat ? "format version 2 (an ensemble) without members"
                                                 : "members in a format version 1 file");
    }
    if (h.contains("members")) {
      for (const auto& j : h.at("members")) {
        ModelMember mm;
        mm.architecture = j.at("architecture");
        mm.training = j.at("training");
        mm.parameter_shapes = shapes_of(j.at("parameters"));
        m.members.push_back(std::move(mm));
      }
      if (m.members.empty()) throw fail("an ensemble without members");
    }
  } catch (const nlohmann::json::exception& e) {
    throw fail(std::string("bad header: ") + e.what());
  }
  std::uint64_t declared = values_of(m.parameter_shapes);
  for (const ModelMember& mm : m.members) declared += values_of(mm.parameter_shapes);
  if (declared != count) {
    throw fail("the header's parameter shapes hold " + std::to_string(declared) + " values, the file " +
               std::to_string(count));
  }
  if (static_cast<int>(m.mean.size()) != m.channels || static_cast<int>(m.stddev.size()) != m.channels ||
      static_cast<int>(m.channel_names.size()) != m.channels) {
    throw fail("normalisation or channel names do not match its " + std::to_string(m.channels) + " input channels");
  }
  if (m.class_names.empty() || m.window <= 0 || m.imu_rate_hz <= 0) throw fail("no classes, window or rate");
  if (m.rotor_heads != 0 && m.rotor_heads != 4) throw fail("heads.rotors is " + std::to_string(m.rotor_heads) + ", not 0 or 4");
  for (std::size_t c = 0; c < m.min_fault_probability_for.size(); ++c) {
    const double v = m.min_fault_probability_for[c];
    if (v >= 0.0 && !(v < 1.0)) throw fail(std::string("decision.for.") + labels::kFaultConditionKeys[c] + " is not in [0, 1)");
  }
  for (std::size_t c = 0; c < m.condition_weight.size(); ++c) {
    const double v = m.condition_weight[c];
    if (!(v >= 0.001 && v <= 1000.0)) {
      throw fail(std::string("decision.weight_for.") + labels::kFaultConditionKeys[c] + " is not in [0.001, 1000]");
    }
  }
  if (!(m.min_fault_probability >= 0.0 && m.min_fault_probability < 1.0)) {
    throw fail("decision.min_fault_probability " + std::to_string(m.min_fault_probability) + " is not in [0, 1)");
  }
  if (m.input_kind != kImuWindow && m.input_kind != kPaperRows) {
    throw fail("input kind '" + m.input_kind + "' is neither " + kImuWindow + " nor " + kPaperRows);
  }
  if (m.input_kind == kPaperRows && m.window != 1) throw fail("a paper_rows model has a window of 1 row");
  std::uint64_t at = 28 + hlen;
  const auto take = [&](std::vector<float>& values, std::uint64_t n) {
    values.resize(n);
    for (std::uint64_t i = 0; i < n; ++i, at += 4) {
      const auto bits = get<std::uint32_t>(in, at);
      std::memcpy(&values[i], &bits, 4);
    }
  };
  take(m.parameters, values_of(m.parameter_shapes));
  for (ModelMember& mm : m.members) take(mm.parameters, values_of(mm.parameter_shapes));
  return m;
}

}  // namespace rotorguard::model
