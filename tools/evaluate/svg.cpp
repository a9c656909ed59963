// The SVG writer (svg.hpp).
#include "evaluate/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace rotorguard::evaluate::svg {
namespace {

constexpr const char* kFont = "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\"";
constexpr const char* kAxisColour = "#333333";
constexpr const char* kGridColour = "#e3e3e3";

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return 0;
}

void rgb(const std::string& hex, double out[3]) {
  for (int i = 0; i < 3; ++i) {
    const std::size_t at = 1 + 2 * static_cast<std::size_t>(i);
    out[i] = hex.size() >= at + 2 ? hex_digit(hex[at]) * 16 + hex_digit(hex[at + 1]) : 0;
  }
}

std::string points_attr(const std::vector<std::pair<double, double>>& points) {
  std::string s;
  s.reserve(points.size() * 14);
  for (const auto& [x, y] : points) {
    if (!s.empty()) s += ' ';
    s += num(x, 1) + ',' + num(y, 1);
  }
  return s;
}

}  // namespace

std::string escape(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default:
        // Control characters are not allowed in XML 1.0 (but tab, LF, CR).
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n' && c != '\r') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string num(double v, int decimals) {
  if (!std::isfinite(v)) return "0";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", std::clamp(decimals, 0, 12), v);
  std::string s(buf);
  if (s.find_first_not_of("-0.") == std::string::npos && s[0] == '-') s.erase(0, 1);  // "-0.00" -> "0.00"
  return s;
}

std::string mix(const std::string& from_hex, const std::string& to_hex, double t) {
  double a[3], b[3];
  rgb(from_hex, a);
  rgb(to_hex, b);
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(std::lround(a[0] + (b[0] - a[0]) * t)),
                static_cast<int>(std::lround(a[1] + (b[1] - a[1]) * t)),
                static_cast<int>(std::lround(a[2] + (b[2] - a[2]) * t)));
  return buf;
}

Document::Document(double width, double height) : width_(width), height_(height) {}

std::string Document::vertical_gradient(const std::string& bottom, const std::string& top) {
  const std::string id = "grad" + std::to_string(++clips_);
  defs_ += "<linearGradient id=\"" + id + "\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\"><stop offset=\"0\" stop-color=\"" +
           bottom + "\"/><stop offset=\"1\" stop-color=\"" + top + "\"/></linearGradient>\n";
  return id;
}

void Document::rect(double x, double y, double w, double h, const std::string& fill, const std::string& extra) {
  body_ += "<rect x=\"" + num(x, 1) + "\" y=\"" + num(y, 1) + "\" width=\"" + num(std::max(0.0, w), 1) +
           "\" height=\"" + num(std::max(0.0, h), 1) + "\" fill=\"" + fill + "\"" + (extra.empty() ? "" : " " + extra) +
           "/>\n";
}

void Document::line(double x1, double y1, double x2, double y2, const std::string& stroke, double width,
                    const std::string& extra) {
  body_ += "<line x1=\"" + num(x1, 1) + "\" y1=\"" + num(y1, 1) + "\" x2=\"" + num(x2, 1) + "\" y2=\"" + num(y2, 1) +
           "\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width, 2) + "\"" + (extra.empty() ? "" : " " + extra) +
           "/>\n";
}

void Document::polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke, double width,
                        const std::string& extra) {
  if (points.empty()) return;
  body_ += "<polyline fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"" + num(width, 2) +
           "\" stroke-linejoin=\"round\"" + (extra.empty() ? "" : " " + extra) + " points=\"" + points_attr(points) +
           "\"/>\n";
}

void Document::text(double x, double y, const std::string& s, double size, const std::string& anchor,
                    const std::string& extra) {
  body_ += "<text x=\"" + num(x, 1) + "\" y=\"" + num(y, 1) + "\" font-size=\"" + num(size, 1) + "\" text-anchor=\"" +
           anchor + "\"" + (extra.empty() ? "" : " " + extra) + ">" + escape(s) + "</text>\n";
}

void Document::vtext(double x, double y, const std::string& s, double size, const std::string& anchor) {
  text(x, y, s, size, anchor, "transform=\"rotate(-90 " + num(x, 1) + " " + num(y, 1) + ")\"");
}

std::string Document::clip(double x, double y, double w, double h) {
  const std::string id = "clip" + std::to_string(++clips_);
  defs_ += "<clipPath id=\"" + id + "\"><rect x=\"" + num(x, 1) + "\" y=\"" + num(y, 1) + "\" width=\"" +
           num(w, 1) + "\" height=\"" + num(h, 1) + "\"/></clipPath>\n";
  return id;
}

void Document::raw(const std::string& element) { body_ += element + "\n"; }

std::string Document::str() const {
  std::string s = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  s += "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + num(width_, 0) + "\" height=\"" + num(height_, 0) +
       "\" viewBox=\"0 0 " + num(width_, 0) + " " + num(height_, 0) + "\" " + kFont + " fill=\"" + kAxisColour +
       "\">\n";
  if (!defs_.empty()) s += "<defs>\n" + defs_ + "</defs>\n";
  s += "<rect x=\"0\" y=\"0\" width=\"" + num(width_, 0) + "\" height=\"" + num(height_, 0) + "\" fill=\"#ffffff\"/>\n";
  s += body_;
  s += "</svg>\n";
  return s;
}

void Document::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(path + ": cannot open for writing");
  out << str();
  out.close();
  if (!out) throw std::runtime_error(path + ": write failed");
}

Ticks nice_ticks(double lo, double hi, int target) {
  Ticks t;
  if (!std::isfinite(lo) || !std::isfinite(hi)) return t;
  if (hi < lo) std::swap(lo, hi);
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    t.values = {lo};
    return t;
  }
  const double raw = (hi - lo) / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;  // the round step nearest to raw (by ratio)
  for (double m : {2.0, 2.5, 5.0, 10.0}) {
    if (std::abs(std::log(m * mag / raw)) < std::abs(std::log(step / raw))) step = m * mag;
  }
  t.step = step;
  t.decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  if (std::abs(step / std::pow(10.0, -t.decimals) - std::round(step / std::pow(10.0, -t.decimals))) > 1e-6) {
    ++t.decimals;  // 2.5 x 10^k
  }
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
    t.values.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return t;
}

std::vector<std::size_t> downsample_minmax(const std::vector<double>& y, std::size_t max_points) {
  const std::size_t n = y.size();
  std::vector<std::size_t> idx;
  if (n <= max_points || max_points < 4) {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = i;
    return idx;
  }
  const std::size_t buckets = max_points / 2;
  idx.reserve(max_points);
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t a = b * n / buckets, e = (b + 1) * n / buckets;
    std::size_t lo = a, hi = a;
    for (std::size_t i = a; i < e; ++i) {
      if (y[i] < y[lo]) lo = i;
      if (y[i] > y[hi]) hi = i;
    }
    idx.push_back(std::min(lo, hi));
    if (lo != hi) idx.push_back(std::max(lo, hi));
  }
  return idx;
}

Axes::Axes(Document& doc, double left, double top, double w, double h, double x0, double x1, double y0, double y1)
    : doc_(doc), left_(left), top_(top), w_(w), h_(h), x0_(x0), x1_(x1), y0_(y0), y1_(y1) {
  if (!(x1_ > x0_)) x1_ = x0_ + 1;
  if (!(y1_ > y0_)) {
    y0_ -= 0.5;
    y1_ = y0_ + 1;
  }
  clip_ = doc_.clip(left_, top_, w_, h_);
}

double Axes::px(double x) const { return left_ + (x - x0_) / (x1_ - x0_) * w_; }
double Axes::py(double y) const { return top_ + h_ - (y - y0_) / (y1_ - y0_) * h_; }

void Axes::draw_x_ticks(bool labels) {
  const Ticks xt = nice_ticks(x0_, x1_, static_cast<int>(std::max(2.0, w_ / 90)));
  for (double v : xt.values) {
    const double x = px(v);
    doc_.line(x, top_, x, bottom(), kGridColour, 1);
    doc_.line(x, bottom(), x, bottom() + 5, kAxisColour, 1);
    if (labels) doc_.text(x, bottom() + 18, num(v, xt.decimals), 12, "middle");
  }
}

void Axes::draw_y_ticks() {
  const Ticks yt = nice_ticks(y0_, y1_, static_cast<int>(std::max(2.0, h_ / 45)));
  for (double v : yt.values) {
    const double y = py(v);
    doc_.line(left_, y, right(), y, kGridColour, 1);
    doc_.line(left_ - 5, y, left_, y, kAxisColour, 1);
    doc_.text(left_ - 8, y + 4, num(v, yt.decimals), 12, "end");
  }
}

void Axes::draw_box_and_titles(const std::string& x_title, const std::string& y_title, const std::string& title) {
  doc_.rect(left_, top_, w_, h_, "none", "stroke=\"" + std::string(kAxisColour) + "\" stroke-width=\"1\"");
  if (!x_title.empty()) doc_.text(left_ + w_ / 2, bottom() + 38, x_title, 13, "middle");
  if (!y_title.empty()) doc_.vtext(left_ - 52, top_ + h_ / 2, y_title, 13);
  if (!title.empty()) doc_.text(left_, top_ - 8, title, 14, "start", "font-weight=\"bold\"");
}

void Axes::frame(const std::string& x_title, const std::string& y_title, const std::string& title,
                 bool x_tick_labels) {
  draw_y_ticks();
  draw_x_ticks(x_tick_labels);
  draw_box_and_titles(x_title, y_title, title);
}

void Axes::frame_y_categories(const std::vector<double>& at, const std::vector<std::string>& labels,
                              const std::string& x_title, const std::string& title, bool x_tick_labels) {
  for (std::size_t i = 0; i < at.size() && i < labels.size(); ++i) {
    const double y = py(at[i]);
    doc_.line(left_, y, right(), y, kGridColour, 1);
    doc_.line(left_ - 5, y, left_, y, kAxisColour, 1);
    doc_.text(left_ - 8, y + 4, labels[i], 11, "end");
  }
  draw_x_ticks(x_tick_labels);
  draw_box_and_titles(x_title, "", title);
}

void Axes::frame_x_categories(const std::vector<std::string>& labels, const std::string& y_title,
                              const std::string& title) {
  draw_y_ticks();
  for (std::size_t i = 0; i < labels.size(); ++i) {
    const double x = px(static_cast<double>(i) + 0.5);
    double y = bottom() + 18;
    std::size_t from = 0;
    while (from <= labels[i].size()) {
      const std::size_t nl = std::min(labels[i].find('\n', from), labels[i].size());
      doc_.text(x, y, labels[i].substr(from, nl - from), y == bottom() + 18 ? 12 : 11, "middle");
      y += 15;
      from = nl + 1;
    }
  }
  draw_box_and_titles("", y_title, title);
}

void Axes::line(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour, double width,
                const std::string& extra) {
  const std::size_t n = std::min(x.size(), y.size());
  std::vector<double> ys(y.begin(), y.begin() + static_cast<std::ptrdiff_t>(n));
  std::vector<std::pair<double, double>> pts;
  for (std::size_t i : downsample_minmax(ys, kMaxLinePoints)) {
    if (std::isfinite(x[i]) && std::isfinite(y[i])) pts.emplace_back(px(x[i]), py(y[i]));
  }
  doc_.polyline(pts, colour, width, "clip-path=\"url(#" + clip_ + ")\"" + (extra.empty() ? "" : " " + extra));
}

void Axes::step(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour, double width,
                const std::string& extra) {
  const std::size_t n = std::min(x.size(), y.size());
  if (n == 0) return;
  std::vector<double> sx{x[0]}, sy{y[0]};
  for (std::size_t i = 1; i < n; ++i) {
    if (y[i] != y[i - 1]) {
      sx.push_back(x[i]);
      sy.push_back(y[i - 1]);
      sx.push_back(x[i]);
      sy.push_back(y[i]);
    }
  }
  sx.push_back(x[n - 1]);
  sy.push_back(y[n - 1]);
  line(sx, sy, colour, width, extra);
}

void Axes::vmarker(double x, const std::string& colour, const std::string& label) {
  if (!std::isfinite(x) || x < x0_ || x > x1_) return;
  doc_.line(px(x), top_, px(x), bottom(), colour, 1.5, "stroke-dasharray=\"6 4\"");
  if (!label.empty()) doc_.text(px(x) + 4, top_ + 13, label, 11, "start", "fill=\"" + colour + "\"");
}

double legend_row(Document& doc, double x, double y, const std::vector<LegendEntry>& entries, double size,
                  bool right_aligned) {
  auto width = [&](const LegendEntry& e) {
    return (e.box ? size : 22.0) + 6 + static_cast<double>(e.name.size()) * size * 0.58 + 16;
  };
  double total = 0;
  for (const LegendEntry& e : entries) total += width(e);
  double at = right_aligned ? x - total + 16 : x;
  for (const LegendEntry& e : entries) {
    if (e.box) {
      doc.rect(at, y - size * 0.85, size, size, e.colour);
      doc.text(at + size + 6, y, e.name, size);
    } else {
      doc.line(at, y - size * 0.35, at + 22, y - size * 0.35, e.colour, 2.5, e.dashed ? "stroke-dasharray=\"5 3\"" : "");
      doc.text(at + 28, y, e.name, size);
    }
    at += width(e);
  }
  return total;
}

void Axes::legend(const std::vector<LegendEntry>& entries, const std::string& corner, double size) {
  if (entries.empty()) return;
  if (corner == "above") {
    legend_row(doc_, right(), top_ - 8, entries, size, true);
    return;
  }
  std::size_t longest = 0;
  for (const LegendEntry& e : entries) longest = std::max(longest, e.name.size());
  const double row = size * 1.45, sample = 22, pad = 8;
  const double w = pad * 2 + sample + 6 + static_cast<double>(longest) * size * 0.58;
  const double h = pad * 2 + row * static_cast<double>(entries.size()) - (row - size);
  const double x = corner[1] == 'l' ? left_ + 8 : right() - 8 - w;
  const double y = corner[0] == 't' ? top_ + 8 : bottom() - 8 - h;
  doc_.rect(x, y, w, h, "#ffffff", "fill-opacity=\"0.9\" stroke=\"#bbbbbb\" stroke-width=\"1\"");
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double cy = y + pad + row * static_cast<double>(i) + size / 2;
    if (e.box) {
      doc_.rect(x + pad + 5, cy - size / 2, size, size, e.colour);
    } else {
      doc_.line(x + pad, cy, x + pad + sample, cy, e.colour, 2.5, e.dashed ? "stroke-dasharray=\"5 3\"" : "");
    }
    doc_.text(x + pad + sample + 6, cy + size * 0.36, e.name, size);
  }
}

}  // namespace rotorguard::evaluate::svg
