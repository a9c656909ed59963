#include "evaluate/scores.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <stdexcept>
#include <unordered_map>

#include "labels/labels.hpp"

namespace rotorguard::evaluate {

// A 6-class model's (six): truth and predicted are conditions, and one p_
// column per condition.
// A model with per-rotor heads (rotors not null): then each rotor's predicted
// condition and remaining effectiveness (condition_rotor_1 .. 4,
// effectiveness_rotor_1 .. 4).
void write_predictions(const std::string& path, const std::vector<WindowPrediction>& preds,
                       const EvalOptions& options, const std::vector<RotorWindow>* rotors) {
  const bool six = options.six_classes;
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::trunc);
    f << std::setprecision(9);  // a float's probabilities read back exactly (rotorguard-eval --scores)
    f << "flight,stamp_ns,truth,predicted,margin";
    if (six) {
      for (int c = 0; c < labels::kConditions; ++c) f << ",p_" << labels::condition_name(c);
    } else {
      for (int l = 0; l < dataset::kLabels; ++l) f << ",p_" << dataset::label_name(l);
    }
    if (rotors) {
      for (int r = 1; r <= 4; ++r) f << ",condition_rotor_" << r;
      for (int r = 1; r <= 4; ++r) f << ",effectiveness_rotor_" << r;
    }
    f << '\n';
    for (std::size_t i = 0; i < preds.size(); ++i) {
      const auto& p = preds[i];
      const int predicted =
          predicted_label(p.probabilities, options.min_fault_probability, options.min_fault_probability_for, options.condition_weight);
      if (six) {
        f << p.flight << ',' << p.stamp_ns << ",\"" << labels::condition_name(labels::condition_of(p.truth)) << "\",\""
          << labels::condition_name(labels::condition_of(predicted)) << "\"," << margin(p.probabilities);
        f << ',' << p.probabilities[0];
        for (int c = 1; c < labels::kConditions; ++c) f << ',' << p.probabilities[labels::label_of(1, c)];
      } else {
        f << p.flight << ',' << p.stamp_ns << ",\"" << dataset::label_name(p.truth) << "\",\""
          << dataset::label_name(predicted) << "\"," << margin(p.probabilities);
        for (float v : p.probabilities) f << ',' << v;
      }
      if (rotors) {
        const RotorWindow& w = (*rotors)[i];
        for (std::uint8_t c : w.condition) f << ",\"" << labels::condition_name(c) << '"';
        for (float e : w.effectiveness) f << ',' << e;
      }
      f << '\n';
    }
    if (!f.flush()) throw std::runtime_error(path + ": cannot write");
  }
  std::filesystem::rename(tmp, path);
}

// One CSV line's cells; double quotes group a cell and are dropped (an escaped
// "" inside one is dropped too: the cells read here are numbers and names).
namespace {

std::vector<std::string> csv_cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (const char ch : line) {
    if (ch == '"') {
      quoted = !quoted;
    } else if (ch == ',' && !quoted) {
      out.emplace_back();
    } else if (ch != '\r') {
      out.back() += ch;
    }
  }
  return out;
}

}  // namespace

// --scores: another classifier's window predictions, keyed by flight and the
// stamp of an IMU sample of that flight; the truth is the recording's at that
// sample. The flights the file names become the evaluated ones (kTest).
std::vector<WindowPrediction> read_scores(const std::string& path, dataset::Recording& rec) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty; expected a header flight,stamp_ns,p_<label>,..");
  if (line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);  // a UTF-8 byte order mark (spreadsheets write one)
  const std::vector<std::string> header = csv_cells(line);
  for (std::size_t i = 0; i < header.size(); ++i) {
    for (std::size_t k = 0; k < i; ++k) {
      if (header[k] == header[i]) throw std::runtime_error(path + ":1: column '" + header[i] + "' twice");
    }
  }
  int flight_col = -1, stamp_col = -1;
  std::array<int, dataset::kLabels> p_col;
  p_col.fill(-1);
  for (int i = 0; i < static_cast<int>(header.size()); ++i) {
    const std::string& h = header[i];
    if (h == "flight") flight_col = i;
    if (h == "stamp_ns") stamp_col = i;
    if (h.rfind("p_", 0) != 0) continue;
    int label = -1;
    for (int l = 0; l < dataset::kLabels; ++l) {
      if (h.substr(2) == dataset::label_name(l)) label = l;
    }
    if (label < 0) throw std::runtime_error(path + ":1: column '" + h + "': no such label");
    p_col[label] = i;
  }
  if (flight_col < 0 || stamp_col < 0) throw std::runtime_error(path + ":1: the header needs columns flight and stamp_ns");
  for (int l = 0; l < dataset::kLabels; ++l) {
    if (p_col[l] < 0) throw std::runtime_error(path + ":1: no column 'p_" + std::string(dataset::label_name(l)) + "'");
  }
  std::unordered_map<std::uint32_t, std::size_t> index;
  for (std::size_t i = 0; i < rec.flights.size(); ++i) index[rec.flights[i].id] = i;
  std::vector<bool> named(rec.flights.size(), false);
  std::vector<WindowPrediction> preds;
  for (std::size_t n = 2; std::getline(in, line); ++n) {
    if (line.empty() || line == "\r") continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    const std::vector<std::string> cells = csv_cells(line);
    if (cells.size() != header.size()) {
      throw std::runtime_error(where + std::to_string(cells.size()) + " cells, the header has " +
                               std::to_string(header.size()));
    }
    const auto integer = [&](int col) {
      const std::string& c = cells[col];
      char* end = nullptr;
      errno = 0;
      const unsigned long long v = std::strtoull(c.c_str(), &end, 10);
      if (c.empty() || c[0] == '-' || *end != '\0' || errno != 0) {
        throw std::runtime_error(where + header[col] + ": '" + c + "' is not a non-negative integer");
      }
      return v;
    };
    const unsigned long long id = integer(flight_col);
    const auto it = index.find(static_cast<std::uint32_t>(id));
    if (id > 0xffffffffull || it == index.end()) {
      throw std::runtime_error(where + "flight " + cells[flight_col] + " is not in " + rec.path);
    }
    const dataset::Flight& f = rec.flights[it->second];
    WindowPrediction p;
    p.flight = f.id;
    p.stamp_ns = integer(stamp_col);
    const auto at = std::lower_bound(f.stamp_ns.begin(), f.stamp_ns.end(), p.stamp_ns);
    if (at == f.stamp_ns.end() || *at != p.stamp_ns) {
      throw std::runtime_error(where + "flight " + std::to_string(f.id) + " has no IMU sample at stamp_ns " +
                               cells[stamp_col]);
    }
    p.truth = f.truth[static_cast<std::size_t>(at - f.stamp_ns.begin())];
    for (int l = 0; l < dataset::kLabels; ++l) {
      const std::string& c = cells[p_col[l]];
      char* end = nullptr;
      const float v = std::strtof(c.c_str(), &end);
      if (c.empty() || *end != '\0' || !std::isfinite(v) || v < 0) {
        throw std::runtime_error(where + header[p_col[l]] + ": '" + c + "' is not a probability (finite, >= 0)");
      }
      p.probabilities[l] = v;
    }
    named[it->second] = true;
    preds.push_back(p);
  }
  if (preds.empty()) throw std::runtime_error(path + ": no predictions after the header");
  std::stable_sort(preds.begin(), preds.end(), [](const auto& a, const auto& b) {
    return a.flight != b.flight ? a.flight < b.flight : a.stamp_ns < b.stamp_ns;
  });
  for (std::size_t i = 1; i < preds.size(); ++i) {
    if (preds[i].flight == preds[i - 1].flight && preds[i].stamp_ns == preds[i - 1].stamp_ns) {
      throw std::runtime_error(path + ": flight " + std::to_string(preds[i].flight) + ", stamp_ns " +
                               std::to_string(preds[i].stamp_ns) + " twice");
    }
  }
  for (std::size_t i = 0; i < rec.flights.size(); ++i) {
    rec.flights[i].split = named[i] ? dataset::Split::kTest : dataset::Split::kTrain;
  }
  return preds;
}

}  // namespace rotorguard::evaluate
