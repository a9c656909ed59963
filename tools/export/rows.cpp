#include "export/rows.hpp"

#include <map>
#include <stdexcept>

#include "export/exporter.hpp"

namespace rotorguard::exporter {

namespace {

bool is_feature(const std::string& name) { return name != "flight" && name != "time" && name != "rotors_condition"; }

}  // namespace

std::vector<std::string> paper_features() {
  std::vector<std::string> out;
  for (const std::string& n : column_names(Schema::kPaper)) {
    if (is_feature(n)) out.push_back(n);
  }
  return out;
}

dataset::Recording load_paper_rows(const std::string& path) {
  dataset::Recording r = dataset::load_flights(path);
  std::vector<int> features;
  const std::vector<std::string> names = column_names(Schema::kPaper);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (is_feature(names[i])) features.push_back(static_cast<int>(i));
  }
  r.channels = static_cast<int>(features.size());
  std::map<std::uint32_t, dataset::Flight*> by_id;
  for (dataset::Flight& f : r.flights) by_id[f.id] = &f;
  Options o;
  o.in = path;
  o.schema = Schema::kPaper;
  dataset::Flight* f = nullptr;
  std::string label;
  int label_index = -1;
  visit_rows(o, [&](const NumericRow& row) {
    const auto id = static_cast<std::uint32_t>(row.flight);
    if (!f || f->id != id) {
      const auto it = by_id.find(id);
      if (it == by_id.end()) {
        throw std::runtime_error(path + ": IMU rows of flight " + std::to_string(id) + ", which has no flights row");
      }
      f = it->second;
    }
    if (row.label.empty()) {
      throw std::runtime_error(path + ": flight " + std::to_string(id) + " has an IMU row without ground truth");
    }
    if (label_index < 0 || row.label != label) {
      label.assign(row.label);
      label_index = dataset::label_of_name(path, id, label);
    }
    f->stamp_ns.push_back(static_cast<std::uint64_t>(row.stamp_ns));
    for (int k : features) f->samples.push_back(static_cast<float>(row.values[k]));
    f->truth.push_back(static_cast<std::uint8_t>(label_index));
  });
  std::vector<dataset::Flight> kept;
  for (dataset::Flight& fl : r.flights) {
    if (!fl.truth.empty()) kept.push_back(std::move(fl));
  }
  r.flights = std::move(kept);
  if (r.flights.empty()) throw std::runtime_error(path + ": no IMU rows");
  return r;
}

}  // namespace rotorguard::exporter
