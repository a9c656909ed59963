// Reads the JSON-lines files rotorguard-echo --out writes.
#pragma once

#include <nlohmann/json.hpp>

#include <fstream>
#include <string>

namespace rotorguard::testing {

template <class F>
void each_line(const std::string& path, F f) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty()) f(nlohmann::json::parse(line));
  }
}

}  // namespace rotorguard::testing
