// The one progress bar of rotorguard's tools (campaign, train): on a terminal
// a bar redrawn in place on stderr, as wide as the terminal leaves room for
// (5 to 30 characters), its line ended before anything else is printed; in a
// log (stderr not a terminal) a line each time the fraction passes another
// step (or none), so that a log is not flooded.
#pragma once

#include <chrono>
#include <string>

namespace rotorguard::util {

// Seconds as m:ss, or h:mm:ss from an hour on.
std::string hms(double seconds);

class ProgressBar {
 public:
  // `log_step`: in a log, a line per this fraction (0.1: each 10%); 0: no
  // bar in a log at all.
  explicit ProgressBar(bool enabled, double log_step = 0.1);
  ~ProgressBar();  // ends a bar left drawn
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  bool tty() const noexcept { return tty_; }
  // Draws `head[####....]tail` at `fraction` (0..1). On a terminal at most
  // every 250 ms unless `final`; `final` ends the line.
  void draw(double fraction, const std::string& head, const std::string& tail, bool final = false);
  // Ends a drawn bar's line (before a line of one's own).
  void end_line();
  // Clears a drawn bar from its line, so that a line of one's own replaces it.
  void clear();

 private:
  bool enabled_, tty_;
  double log_step_;
  double logged_ = -1.0;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point next_draw_{};
};

}  // namespace rotorguard::util
