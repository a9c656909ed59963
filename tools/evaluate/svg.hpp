// A small hand-written SVG writer for the evaluation report: a document of
// shapes and text, and plot axes (linear scales, ticks, grid, clipped data lines,
// legends) on it. Coordinates are pixels with y down, except Axes' data
// coordinates. Every string that goes into the SVG is XML-escaped here.
#pragma once

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace rotorguard::evaluate::svg {

// XML text and attribute escaping (& < > " ').
std::string escape(const std::string& s);
// A number as short text: fixed with `decimals` digits, "-0" written as "0".
std::string num(double v, int decimals = 2);

// Fill/stroke colours (CSS hex).
std::string mix(const std::string& from_hex, const std::string& to_hex, double t);  // t in [0,1]

class Document {
 public:
  Document(double width, double height);

  double width() const noexcept { return width_; }
  double height() const noexcept { return height_; }

  // `extra`: more attributes written verbatim (already escaped), e.g. `opacity="0.5"`.
  void rect(double x, double y, double w, double h, const std::string& fill, const std::string& extra = "");
  void line(double x1, double y1, double x2, double y2, const std::string& stroke, double width = 1,
            const std::string& extra = "");
  void polyline(const std::vector<std::pair<double, double>>& points, const std::string& stroke, double width = 1.5,
                const std::string& extra = "");
  // anchor: "start", "middle", "end".
  void text(double x, double y, const std::string& s, double size = 12, const std::string& anchor = "start",
            const std::string& extra = "");
  // Text rotated by -90 degrees around (x, y) (a y-axis title).
  void vtext(double x, double y, const std::string& s, double size = 12, const std::string& anchor = "middle");
  // A clip rectangle; returns its id for `clip-path="url(#id)"`.
  std::string clip(double x, double y, double w, double h);
  // A linear gradient from bottom to top; returns its id for `fill="url(#id)"`.
  std::string vertical_gradient(const std::string& bottom, const std::string& top);
  void raw(const std::string& element);  // an element written as given

  std::string str() const;
  // Throws std::runtime_error if the file cannot be written.
  void save(const std::string& path) const;

 private:
  double width_, height_;
  std::string defs_, body_;
  int clips_ = 0;
};

// Round tick values covering [lo, hi] (about `target` of them) and their step.
struct Ticks {
  std::vector<double> values;
  double step = 1;
  int decimals = 0;  // enough to tell neighbouring ticks apart
};
Ticks nice_ticks(double lo, double hi, int target = 6);

// Indices of at most max_points of a series, keeping each bucket's minimum and
// maximum (in index order) so that spikes survive; all of them if it is short.
std::vector<std::size_t> downsample_minmax(const std::vector<double>& y, std::size_t max_points);

inline constexpr std::size_t kMaxLinePoints = 2000;

struct LegendEntry {
  std::string name;
  std::string colour;
  bool dashed = false;
  bool box = false;  // a filled square instead of a line sample
};

// Legend entries in one row from x (or ending at x if right_aligned), text
// baseline y; returns its width.
double legend_row(Document& doc, double x, double y, const std::vector<LegendEntry>& entries, double size = 12,
                  bool right_aligned = false);

// A plot area at (left, top) of w x h pixels on `doc` showing data x in [x0, x1]
// and y in [y0, y1].
class Axes {
 public:
  Axes(Document& doc, double left, double top, double w, double h, double x0, double x1, double y0, double y1);

  double px(double x) const;  // data -> pixel
  double py(double y) const;
  double left() const noexcept { return left_; }
  double top() const noexcept { return top_; }
  double right() const noexcept { return left_ + w_; }
  double bottom() const noexcept { return top_ + h_; }

  // Frame, grid, ticks with labels and titles. x_ticks false: no x tick labels
  // (panels sharing the x axis of the one below).
  void frame(const std::string& x_title, const std::string& y_title, const std::string& title = "",
             bool x_tick_labels = true);
  // y ticks at given positions with given labels (categorical axes).
  void frame_y_categories(const std::vector<double>& at, const std::vector<std::string>& labels,
                          const std::string& x_title, const std::string& title = "", bool x_tick_labels = true);
  // Bar charts: category i centred at data x = i + 0.5 (x range [0, labels.size()]);
  // a label may hold '\n' for more lines.
  void frame_x_categories(const std::vector<std::string>& labels, const std::string& y_title,
                          const std::string& title = "");

  // A data line, downsampled to kMaxLinePoints, clipped to the plot area.
  void line(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour, double width = 1.5,
            const std::string& extra = "");
  // A step line (value y[i] from x[i] to x[i+1]), only its changes drawn.
  void step(const std::vector<double>& x, const std::vector<double>& y, const std::string& colour, double width = 1.5,
            const std::string& extra = "");
  // A vertical marker line at data x over the whole plot height, with a label.
  void vmarker(double x, const std::string& colour, const std::string& label = "");
  // A legend box inside the plot, corner "tr", "tl", "br", "bl"; or "above": one
  // row right-aligned above the plot, on the line of its title.
  void legend(const std::vector<LegendEntry>& entries, const std::string& corner = "tr", double size = 12);

  const std::string& clip_id() const noexcept { return clip_; }

 private:
  void draw_x_ticks(bool labels);
  void draw_y_ticks();
  void draw_box_and_titles(const std::string& x_title, const std::string& y_title, const std::string& title);
  Document& doc_;
  double left_, top_, w_, h_, x0_, x1_, y0_, y1_;
  std::string clip_;
};

}  // namespace rotorguard::evaluate::svg
