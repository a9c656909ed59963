// rotorguard-monitor's text: the table it redraws in place, one line per
// event, and the summary at exit, from the bookkeeping alone (no DDS).
#pragma once

#include <nlohmann/json.hpp>

#include <deque>
#include <string>

#include "monitor/monitor.hpp"

namespace rotorguard::monitor {

// ANSI colours, or none (not a terminal).
struct Style {
  bool color = false;
  const char* red() const { return color ? "\033[1;31m" : ""; }
  const char* green() const { return color ? "\033[32m" : ""; }
  const char* yellow() const { return color ? "\033[33m" : ""; }
  const char* dim() const { return color ? "\033[2m" : ""; }
  const char* bold() const { return color ? "\033[1m" : ""; }
  const char* off() const { return color ? "\033[0m" : ""; }
};

// "warming up", "nominal", "ALARM", "grounded" (DetectionState's numbers).
const char* state_text(int state);
// One event as a line for the event list ("" for the kinds that have none).
std::string event_line(const nlohmann::json& e);
// The table: every vehicle (at most max_rows), each inference instance, the latest events.
std::string render(const Monitor& m, const std::deque<std::string>& events, const Style& st, int domain,
                   double elapsed_s, int max_rows);
// The summary (Monitor::summary()) as text.
std::string summary_text(const nlohmann::json& s);

}  // namespace rotorguard::monitor
