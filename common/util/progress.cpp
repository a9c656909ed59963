#include "util/progress.hpp"

#include <fmt/format.h>
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace rotorguard::util {

std::string hms(double seconds) {
  const auto t = static_cast<long>(std::max(0.0, seconds) + 0.5);
  return t >= 3600 ? fmt::format("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
                   : fmt::format("{}:{:02}", t / 60, t % 60);
}

ProgressBar::ProgressBar(bool enabled, double log_step)
    : enabled_(enabled), tty_(::isatty(2) == 1), log_step_(log_step) {}

ProgressBar::~ProgressBar() { end_line(); }

void ProgressBar::end_line() {
  if (drawn_) std::fputc('\n', stderr);
  drawn_ = false;
}

void ProgressBar::clear() {
  if (drawn_) std::fputs("\r\033[K", stderr);
  drawn_ = false;
}

void ProgressBar::draw(double fraction, const std::string& head, const std::string& tail, bool final) {
  if (!enabled_) return;
  const double frac = std::clamp(fraction, 0.0, 1.0);
  if (!tty_) {
    if (log_step_ <= 0) return;
    if (!final && frac < logged_ + log_step_) return;
    logged_ = frac;
  } else {
    const auto now = std::chrono::steady_clock::now();
    if (!final && now < next_draw_) return;
    next_draw_ = now + std::chrono::milliseconds(250);
  }
  // The bar takes what the terminal's width leaves (a line that wraps would
  // leave a copy behind at every redraw); 30 characters in a log.
  int width = 30;
  if (tty_) {
    winsize ws{};
    const int columns = ::ioctl(2, TIOCGWINSZ, &ws) == 0 && ws.ws_col > 0 ? ws.ws_col : 80;
    width = std::clamp(columns - 3 - static_cast<int>(head.size() + tail.size()), 5, 30);
  }
  const int filled = static_cast<int>(frac * width);
  const std::string bar = head + "[" + std::string(filled, '#') + std::string(width - filled, '.') + "]" + tail;
  if (tty_) {
    fmt::print(stderr, "\r\033[K{}", bar);
    drawn_ = !final;
    if (final) std::fputc('\n', stderr);
  } else {
    fmt::print(stderr, "{}\n", bar);
  }
  std::fflush(stderr);
}

}  // namespace rotorguard::util
