#include "seil/imageio/line_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "seil/core/error.h"
#include "seil/imageio/png_writer.h"

namespace seil {
namespace {

constexpr int kTextScale = 2;   // 12 px per character: legible on a report page
constexpr int kTitleScale = 3;  // dropped to kTextScale when the title would not fit
constexpr int kPad = 12;        // between the picture's edge and anything drawn
constexpr int kTickLength = 6;
constexpr int kInset = 12;      // keeps markers and error-bar caps at the range ends inside the box
constexpr double kLineHalfWidth = 1.3;
constexpr int kMarkerRadius = 5;
constexpr int kCapHalfWidth = 6;
constexpr int kLegendPad = 10;
constexpr int kLegendSwatch = 36;
constexpr int kLegendRowGap = 8;

const RgbColour kWhite{255, 255, 255};
const RgbColour kBlack{0, 0, 0};
const RgbColour kGrid{226, 226, 226};
const RgbColour kLegendBorder{140, 140, 140};
const RgbColour kNote{90, 90, 90};

// The Okabe-Ito colours (yellow darkened to show on white) plus a grey and a dark red: all
// distinguishable with the common colour-vision deficiencies and from black axes.
const RgbColour kPalette[8] = {{0, 114, 178},  {213, 94, 0},    {0, 158, 115}, {204, 121, 167},
                               {230, 159, 0},  {86, 180, 233},  {110, 110, 110}, {160, 30, 60}};

std::string quoted(const std::string& name) { return "'" + name + "'"; }

void validate(const LinePlot& plot) {
  if (plot.width < 200 || plot.height < 150 || plot.width > 10000 || plot.height > 10000) {
    throw Error("plot size " + std::to_string(plot.width) + "x" + std::to_string(plot.height) +
                " is outside 200x150 .. 10000x10000");
  }
  for (const auto& [bound, name] : {std::pair{plot.y_min, "y_min"}, std::pair{plot.y_max, "y_max"}}) {
    if (bound && !std::isfinite(*bound)) throw Error(std::string("plot ") + name + " is not finite");
  }
  if (plot.y_min && plot.y_max && !(*plot.y_min < *plot.y_max)) {
    throw Error("plot y range " + std::to_string(*plot.y_min) + " .. " + std::to_string(*plot.y_max) +
                " is empty");
  }
  for (const PlotSeries& s : plot.series) {
    if (s.x.size() != s.y.size()) {
      throw Error("plot series " + quoted(s.name) + ": x has " + std::to_string(s.x.size()) +
                  " values but y has " + std::to_string(s.y.size()));
    }
    if (!s.y_error.empty() && s.y_error.size() != s.y.size()) {
      throw Error("plot series " + quoted(s.name) + ": y_error has " + std::to_string(s.y_error.size()) +
                  " values but y has " + std::to_string(s.y.size()));
    }
  }
}

bool plottable(const LinePlot& plot, const PlotSeries& s, std::size_t i) {
  return std::isfinite(s.x[i]) && std::isfinite(s.y[i]) && (!plot.x_log || s.x[i] > 0);
}

// Half-length of point i's error bar, 0 when it has none.
double error_of(const PlotSeries& s, std::size_t i) {
  if (s.y_error.empty() || !std::isfinite(s.y_error[i])) return 0;
  return std::abs(s.y_error[i]);
}

// A range holding one value gets some width, so the value sits in the middle.
void widen_if_degenerate(double* lo, double* hi, bool log_scale) {
  if (*hi > *lo) return;
  if (log_scale) {
    *lo /= 2;
    *hi *= 2;
  } else {
    const double half = std::max(std::abs(*lo) * 0.1, 1.0);
    *lo -= half;
    *hi += half;
  }
}

std::vector<double> log_ticks(double lo, double hi, int target) {
  const int e0 = static_cast<int>(std::floor(std::log10(lo)));
  const int e1 = static_cast<int>(std::ceil(std::log10(hi)));
  auto collect = [&](std::vector<double> multipliers, int stride) {
    std::vector<double> ticks;
    for (int e = e0; e <= e1; ++e) {
      if ((e - e0) % stride != 0) continue;
      for (const double m : multipliers) {
        const double v = m * std::pow(10.0, e);
        if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) ticks.push_back(v);
      }
    }
    return ticks;
  };
  std::vector<double> ticks = collect({1, 2, 5}, 1);
  if (ticks.size() < 2) return nice_ticks(lo, hi, target);  // less than a decade: linear steps
  for (int stride = 1; static_cast<int>(ticks.size()) > target + 1 && stride <= e1 - e0 + 1; ++stride) {
    ticks = collect({1}, stride);
  }
  return ticks;
}

std::vector<std::string> tick_labels(const std::vector<double>& ticks, bool log_scale) {
  std::vector<std::string> labels;
  for (std::size_t i = 0; i < ticks.size(); ++i) {
    double step = ticks.size() > 1 ? ticks[1] - ticks[0] : std::abs(ticks[0]);
    if (log_scale) step = ticks[i];  // each label only needs its own digits
    labels.push_back(format_tick(ticks[i], step));
  }
  return labels;
}

bool labels_crowded(const PlotLayout& layout) {
  for (std::size_t i = 0; i + 1 < layout.x_ticks.size(); ++i) {
    const double gap = layout.col(layout.x_ticks[i + 1]) - layout.col(layout.x_ticks[i]);
    const double needed = (text_width(layout.x_tick_labels[i], kTextScale) +
                           text_width(layout.x_tick_labels[i + 1], kTextScale)) / 2.0 + 12;
    if (gap < needed) return true;
  }
  return false;
}

// The plot's own x ticks if they fit, else fewer nice ticks until neighbouring labels leave
// a gap between them.
void choose_x_ticks(const LinePlot& plot, PlotLayout* layout) {
  if (!plot.x_tick_values.empty()) {
    layout->x_ticks.clear();
    for (const double v : plot.x_tick_values) {
      if (v >= layout->x_lo && v <= layout->x_hi && (!layout->x_log || v > 0)) layout->x_ticks.push_back(v);
    }
    layout->x_tick_labels = tick_labels(layout->x_ticks, /*log_scale=*/true);  // each label its own digits
    if (!layout->x_ticks.empty() && !labels_crowded(*layout)) return;
  }
  for (int target = std::clamp((layout->right - layout->left) / 110, 2, 10); target >= 1; --target) {
    layout->x_ticks = layout->x_log ? log_ticks(layout->x_lo, layout->x_hi, target)
                                    : nice_ticks(layout->x_lo, layout->x_hi, target);
    layout->x_tick_labels = tick_labels(layout->x_ticks, layout->x_log);
    if (!labels_crowded(*layout)) return;
  }
}

struct LegendEntry {
  int series = 0;
  std::string text;
};

// Legend rows for named series, names cut short so the box stays within half the axes width.
std::vector<LegendEntry> legend_entries(const LinePlot& plot, int max_text_width) {
  const int max_chars = std::max(3, (max_text_width + kTextScale) / (kGlyphAdvance * kTextScale));
  std::vector<LegendEntry> entries;
  for (std::size_t i = 0; i < plot.series.size(); ++i) {
    std::string text = plot.series[i].name;
    if (text.empty()) continue;
    if (static_cast<int>(text.size()) > max_chars) text = text.substr(0, max_chars - 2) + "..";
    entries.push_back({static_cast<int>(i), text});
  }
  return entries;
}

int legend_max_text_width(const PlotLayout& layout) {
  const bool outside = layout.legend.width > 0 && layout.legend.left > layout.right;
  return outside ? layout.legend.width - (3 * kLegendPad + kLegendSwatch)  // sized for its names
                 : (layout.right - layout.left) / 2 - (3 * kLegendPad + kLegendSwatch);
}

// The legend's size (width 0 without named series) with names cut to `max_text_width`.
PixelRect legend_size(const LinePlot& plot, int max_text_width) {
  const std::vector<LegendEntry> entries = legend_entries(plot, max_text_width);
  PixelRect box;
  if (entries.empty()) return box;
  int text_w = 0;
  for (const LegendEntry& e : entries) text_w = std::max(text_w, text_width(e.text, kTextScale));
  const int n = static_cast<int>(entries.size());
  box.width = 3 * kLegendPad + kLegendSwatch + text_w;
  box.height = 2 * kLegendPad + n * text_height(kTextScale) + (n - 1) * kLegendRowGap;
  return box;
}

struct Point {
  double col = 0, row = 0;
};

// Calls visit(points) for each run of consecutive plottable points of series s, in pixels.
template <typename Visit>
void for_each_run(const LinePlot& plot, const PlotLayout& layout, const PlotSeries& s, Visit visit) {
  std::vector<Point> run;
  for (std::size_t i = 0; i <= s.x.size(); ++i) {
    if (i < s.x.size() && plottable(plot, s, i)) {
      run.push_back({layout.col(s.x[i]), layout.row(s.y[i])});
    } else if (!run.empty()) {
      visit(run);
      run.clear();
    }
  }
}

// Pixels the data covers (roughly, every few pixels): what the legend should avoid.
std::vector<Point> data_samples(const LinePlot& plot, const PlotLayout& layout) {
  std::vector<Point> samples;
  auto add_segment = [&](Point a, Point b) {
    const int n = 1 + static_cast<int>(std::hypot(b.col - a.col, b.row - a.row) / 4);
    for (int k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) / n;
      samples.push_back({a.col + t * (b.col - a.col), a.row + t * (b.row - a.row)});
    }
  };
  for (const PlotSeries& s : plot.series) {
    for_each_run(plot, layout, s, [&](const std::vector<Point>& run) {
      for (std::size_t k = 0; k < run.size(); ++k) add_segment(run[k], k + 1 < run.size() ? run[k + 1] : run[k]);
    });
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double e = plottable(plot, s, i) ? error_of(s, i) : 0;
      if (e > 0) {
        const double col = layout.col(s.x[i]);
        add_segment({col, layout.row(s.y[i] - e)}, {col, layout.row(s.y[i] + e)});
      }
    }
  }
  return samples;
}

// The inside corner of the axes box whose legend would hide the fewest data pixels; returns
// how many data samples it still hides there.
int place_legend(const LinePlot& plot, PlotLayout* layout) {
  PixelRect box = legend_size(plot, legend_max_text_width(*layout));
  if (box.width == 0) return 0;
  const int margin = 10;
  const int left = layout->left + margin, right = layout->right - margin - box.width;
  const int top = layout->top + margin, bottom = layout->bottom - margin - box.height;
  const std::pair<int, int> corners[4] = {{left, top}, {right, top}, {right, bottom}, {left, bottom}};
  const std::vector<Point> samples = data_samples(plot, *layout);
  int best_hidden = std::numeric_limits<int>::max();
  for (const auto& [col, row] : corners) {
    int hidden = 0;
    for (const Point& p : samples) {
      hidden += p.col >= col - 6 && p.col <= col + box.width + 6 && p.row >= row - 6 &&
                p.row <= row + box.height + 6;
    }
    if (hidden < best_hidden) {
      best_hidden = hidden;
      box.left = col;
      box.top = row;
    }
  }
  layout->legend = box;
  return best_hidden;
}

// Drawing onto an image, optionally clipped to a rectangle (the inside of the axes box).
class Canvas {
 public:
  explicit Canvas(RgbImage* image) : image_(image), clip_{0, 0, image->width, image->height} {}
  void clip_to(PixelRect clip) { clip_ = clip; }

  void put(int row, int col, RgbColour c) {
    if (col < clip_.left || row < clip_.top || col >= clip_.left + clip_.width || row >= clip_.top + clip_.height)
      return;
    std::uint8_t* p = image_->pixel(row, col);
    p[0] = c.r;
    p[1] = c.g;
    p[2] = c.b;
  }

  void fill_rect(int top, int left, int height, int width, RgbColour c) {
    for (int r = top; r < top + height; ++r) {
      for (int col = left; col < left + width; ++col) put(r, col, c);
    }
  }

  // Every pixel whose centre lies within half_width of segment ab: even thickness at any angle.
  void line(Point a, Point b, double half_width, RgbColour c) {
    const double dc = b.col - a.col, dr = b.row - a.row, len2 = dc * dc + dr * dr;
    const int c0 = static_cast<int>(std::floor(std::min(a.col, b.col) - half_width));
    const int c1 = static_cast<int>(std::ceil(std::max(a.col, b.col) + half_width));
    const int r0 = static_cast<int>(std::floor(std::min(a.row, b.row) - half_width));
    const int r1 = static_cast<int>(std::ceil(std::max(a.row, b.row) + half_width));
    for (int r = std::max(r0, clip_.top); r <= std::min(r1, clip_.top + clip_.height - 1); ++r) {
      for (int col = std::max(c0, clip_.left); col <= std::min(c1, clip_.left + clip_.width - 1); ++col) {
        double t = len2 > 0 ? ((col - a.col) * dc + (r - a.row) * dr) / len2 : 0;
        t = std::clamp(t, 0.0, 1.0);
        const double ec = col - (a.col + t * dc), er = r - (a.row + t * dr);
        if (ec * ec + er * er <= half_width * half_width) put(r, col, c);
      }
    }
  }

  // A filled marker; the shape varies with the series so lines stay apart in greyscale too.
  void marker(Point p, int shape, RgbColour c) {
    const int pc = static_cast<int>(std::lround(p.col)), pr = static_cast<int>(std::lround(p.row));
    const int rad = kMarkerRadius;
    for (int dr = -rad - 1; dr <= rad + 1; ++dr) {
      for (int dc = -rad - 1; dc <= rad + 1; ++dc) {
        bool inside = false;
        switch (shape % 5) {
          case 0: inside = dc * dc + dr * dr <= rad * rad; break;
          case 1: inside = std::abs(dc) < rad && std::abs(dr) < rad; break;
          case 2: inside = std::abs(dc) + std::abs(dr) <= rad + 1; break;
          case 3: inside = dr >= -rad && dr <= rad - 1 && 2 * std::abs(dc) <= dr + rad + 1; break;
          default: inside = dr <= rad && dr >= -rad + 1 && 2 * std::abs(dc) <= rad + 1 - dr; break;
        }
        if (inside) put(pr + dr, pc + dc, c);
      }
    }
  }

 private:
  RgbImage* image_;
  PixelRect clip_;
};

void draw_series(Canvas* canvas, const LinePlot& plot, const PlotLayout& layout) {
  for (std::size_t si = 0; si < plot.series.size(); ++si) {
    const PlotSeries& s = plot.series[si];
    const RgbColour colour = plot_colour(static_cast<int>(si));
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double e = plottable(plot, s, i) ? error_of(s, i) : 0;
      if (e <= 0) continue;
      const double col = layout.col(s.x[i]);
      const double hi = layout.row(s.y[i] + e), lo = layout.row(s.y[i] - e);
      canvas->line({col, hi}, {col, lo}, 1.0, colour);
      canvas->line({col - kCapHalfWidth, hi}, {col + kCapHalfWidth, hi}, 1.0, colour);
      canvas->line({col - kCapHalfWidth, lo}, {col + kCapHalfWidth, lo}, 1.0, colour);
    }
    for_each_run(plot, layout, s, [&](const std::vector<Point>& run) {
      for (std::size_t k = 0; k + 1 < run.size(); ++k) canvas->line(run[k], run[k + 1], kLineHalfWidth, colour);
      for (const Point& p : run) canvas->marker(p, static_cast<int>(si), colour);
    });
  }
}

void draw_grid(RgbImage* image, const PlotLayout& layout) {
  Canvas canvas(image);
  for (const double x : layout.x_ticks) {
    const double col = std::round(layout.col(x));
    canvas.line({col, double(layout.top)}, {col, double(layout.bottom)}, 0.5, kGrid);
  }
  for (const double y : layout.y_ticks) {
    const double row = std::round(layout.row(y));
    canvas.line({double(layout.left), row}, {double(layout.right), row}, 0.5, kGrid);
  }
}

void draw_frame_and_ticks(RgbImage* image, const PlotLayout& layout) {
  Canvas canvas(image);
  const int box_h = layout.bottom - layout.top + 1, box_w = layout.right - layout.left + 1;
  // Two pixels thick, growing outwards so the inside (where data is drawn) keeps its size.
  canvas.fill_rect(layout.top - 1, layout.left - 1, 2, box_w + 2, kBlack);
  canvas.fill_rect(layout.bottom, layout.left - 1, 2, box_w + 2, kBlack);
  canvas.fill_rect(layout.top - 1, layout.left - 1, box_h + 2, 2, kBlack);
  canvas.fill_rect(layout.top - 1, layout.right, box_h + 2, 2, kBlack);
  // Label ink is 7 font rows tall: centre those on the tick.
  const int half_ink = 7 * kTextScale / 2;
  for (std::size_t i = 0; i < layout.y_ticks.size(); ++i) {
    const int row = static_cast<int>(std::lround(layout.row(layout.y_ticks[i])));
    canvas.fill_rect(row, layout.left - 1 - kTickLength, 2, kTickLength, kBlack);
    const std::string& label = layout.y_tick_labels[i];
    const int right_edge = layout.left - 1 - kTickLength - 6;
    draw_text(image, row - half_ink, right_edge - text_width(label, kTextScale), label, kTextScale, kBlack);
  }
  for (std::size_t i = 0; i < layout.x_ticks.size(); ++i) {
    const int col = static_cast<int>(std::lround(layout.col(layout.x_ticks[i])));
    canvas.fill_rect(layout.bottom + 2, col, kTickLength, 2, kBlack);
    const std::string& label = layout.x_tick_labels[i];
    draw_text(image, layout.bottom + 2 + kTickLength + 6, col + 1 - text_width(label, kTextScale) / 2, label,
              kTextScale, kBlack);
  }
}

int title_scale(const LinePlot& plot) {
  return text_width(plot.title, kTitleScale) <= plot.width - 2 * kPad ? kTitleScale : kTextScale;
}

// Centred on `centre`, but kept inside the picture when there is room.
int centred_start(int centre, int length, int limit) {
  const int start = centre - length / 2;
  if (length > limit - 2 * kPad) return std::max(0, start);
  return std::clamp(start, kPad, limit - kPad - length);
}

// `text`, cut short with ".." where it would be wider than `max_width`.
std::string fit_text(const std::string& text, int scale, int max_width) {
  if (text_width(text, scale) <= max_width) return text;
  std::string cut = text;
  while (!cut.empty() && text_width(cut + "..", scale) > max_width) cut.pop_back();
  return cut + "..";
}

void draw_labels(RgbImage* image, const LinePlot& plot, const PlotLayout& layout) {
  const int box_centre_col = (layout.left + layout.right) / 2;
  if (!plot.title.empty()) {
    const int scale = title_scale(plot);
    const std::string title = fit_text(plot.title, scale, plot.width - 2 * kPad);
    draw_text(image, kPad, centred_start(box_centre_col, text_width(title, scale), plot.width), title, scale,
              kBlack);
  }
  if (!plot.x_label.empty()) {
    const int top = layout.bottom + 2 + kTickLength + 6 + text_height(kTextScale) + 10;
    const std::string label = fit_text(plot.x_label, kTextScale, plot.width - 2 * kPad);
    draw_text(image, top, centred_start(box_centre_col, text_width(label, kTextScale), plot.width), label,
              kTextScale, kBlack);
  }
  if (!plot.y_label.empty()) {
    const std::string label = fit_text(plot.y_label, kTextScale, plot.height - 2 * kPad);
    const int length = text_width(label, kTextScale);
    draw_text_up(image, centred_start((layout.top + layout.bottom) / 2, length, plot.height), kPad, label,
                 kTextScale, kBlack);
  }
  if (!layout.has_data) {
    const std::string note = "no data";
    draw_text(image, (layout.top + layout.bottom) / 2 - text_height(kTextScale) / 2,
              box_centre_col - text_width(note, kTextScale) / 2, note, kTextScale, kNote);
  }
}

void draw_legend(RgbImage* image, const LinePlot& plot, const PlotLayout& layout) {
  const PixelRect& box = layout.legend;
  if (box.width == 0) return;
  Canvas canvas(image);
  canvas.fill_rect(box.top, box.left, box.height, box.width, kLegendBorder);
  canvas.fill_rect(box.top + 1, box.left + 1, box.height - 2, box.width - 2, kWhite);
  const int row_step = text_height(kTextScale) + kLegendRowGap;
  const std::vector<LegendEntry> entries = legend_entries(plot, legend_max_text_width(layout));
  for (std::size_t k = 0; k < entries.size(); ++k) {
    const int top = box.top + kLegendPad + static_cast<int>(k) * row_step;
    const double mid_row = top + 7 * kTextScale / 2;
    const double start = box.left + kLegendPad, end = start + kLegendSwatch;
    const RgbColour colour = plot_colour(entries[k].series);
    canvas.line({start, mid_row}, {end, mid_row}, kLineHalfWidth, colour);
    canvas.marker({(start + end) / 2, mid_row}, entries[k].series, colour);
    draw_text(image, top, static_cast<int>(end) + kLegendPad, entries[k].text, kTextScale, kBlack);
  }
}

}  // namespace

double PlotLayout::col(double x) const {
  const double t = x_log ? (std::log10(x) - std::log10(x_lo)) / (std::log10(x_hi) - std::log10(x_lo))
                         : (x - x_lo) / (x_hi - x_lo);
  return left + inset + t * (right - left - 2 * inset);
}

double PlotLayout::row(double y) const {
  return bottom - inset - (y - y_lo) / (y_hi - y_lo) * (bottom - top - 2 * inset);
}

RgbColour plot_colour(int index) { return kPalette[((index % 8) + 8) % 8]; }

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {lo};
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / magnitude;
  const double step = (f < 1.5 ? 1 : f < 3 ? 2 : f < 7 ? 5 : 10) * magnitude;
  // Multiples of the step, not a running sum, so 0.1 + 0.2 noise never shows in a label.
  std::vector<double> ticks;
  for (double k = std::ceil(lo / step - 1e-9); k <= std::floor(hi / step + 1e-9); ++k) {
    const double v = k * step;
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::string format_tick(double value, double step) {
  step = std::abs(step);
  if (value == 0 || (step > 0 && std::abs(value) < step * 1e-6)) return "0";
  char buffer[64];
  if (std::abs(value) >= 1e7 || std::abs(value) < 1e-6) {
    std::snprintf(buffer, sizeof buffer, "%g", value);
  } else {
    const int decimals = step >= 1 || step == 0 ? 0 : std::min(10, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
    std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  }
  // "1.0" next to "0.5" reads as noise: drop trailing zeros (and a bare point).
  std::string text = buffer;
  if (text.find('.') != std::string::npos && text.find('e') == std::string::npos) {
    text.erase(text.find_last_not_of('0') + 1);
    if (text.back() == '.') text.pop_back();
  }
  return text;
}


PlotLayout layout_plot(const LinePlot& plot) {
  validate(plot);
  PlotLayout layout;
  layout.inset = kInset;
  layout.x_log = plot.x_log;

  double x_lo = std::numeric_limits<double>::infinity(), x_hi = -x_lo, y_lo = x_lo, y_hi = -x_lo;
  for (const PlotSeries& s : plot.series) {
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (!plottable(plot, s, i)) continue;
      const double e = error_of(s, i);
      x_lo = std::min(x_lo, s.x[i]);
      x_hi = std::max(x_hi, s.x[i]);
      y_lo = std::min(y_lo, s.y[i] - e);
      y_hi = std::max(y_hi, s.y[i] + e);
      layout.has_data = true;
    }
  }
  if (!layout.has_data) {
    x_lo = plot.x_log ? 1 : 0;
    x_hi = plot.x_log ? 10 : 1;
    y_lo = 0;
    y_hi = 1;
  }
  widen_if_degenerate(&x_lo, &x_hi, plot.x_log);
  // Free y ends get a margin so the data does not run into the frame; fixed ends are exact.
  widen_if_degenerate(&y_lo, &y_hi, false);
  const double margin = 0.05 * (y_hi - y_lo);
  y_lo = plot.y_min ? *plot.y_min : y_lo - margin;
  y_hi = plot.y_max ? *plot.y_max : y_hi + margin;
  if (!(y_hi > y_lo)) {  // one fixed end beyond all the data
    const double span = std::max(std::abs(plot.y_min ? y_lo : y_hi) * 0.1, 1.0);
    if (plot.y_min) y_hi = y_lo + span;
    else y_lo = y_hi - span;
  }
  layout.x_lo = x_lo;
  layout.x_hi = x_hi;
  layout.y_lo = y_lo;
  layout.y_hi = y_hi;

  const int text_h = text_height(kTextScale);
  layout.top = plot.title.empty() ? kPad + 8 : 2 * kPad + text_height(title_scale(plot));
  const int below = 2 + kTickLength + 6 + text_h + (plot.x_label.empty() ? 0 : 10 + text_h) + kPad;
  layout.bottom = plot.height - 1 - below;
  layout.y_ticks = nice_ticks(y_lo, y_hi, std::clamp((layout.bottom - layout.top) / 90, 3, 10));
  layout.y_tick_labels = tick_labels(layout.y_ticks, false);
  int label_w = 0;
  for (const std::string& label : layout.y_tick_labels) label_w = std::max(label_w, text_width(label, kTextScale));
  layout.left = kPad + (plot.y_label.empty() ? 0 : text_h + 10) + label_w + 6 + kTickLength + 1;

  // The last x label may hang past the box; pull the box in until it fits the picture.
  layout.right = plot.width - 1 - 2 * kPad;
  for (int pass = 0; pass < 2; ++pass) {
    choose_x_ticks(plot, &layout);
    if (layout.x_ticks.empty()) break;
    const double last_end = layout.col(layout.x_ticks.back()) + text_width(layout.x_tick_labels.back(), kTextScale) / 2.0;
    const int overhang = static_cast<int>(std::ceil(last_end)) - (plot.width - 1 - kPad / 2);
    if (overhang <= 0) break;
    layout.right -= overhang;
  }
  if (place_legend(plot, &layout) > 0) {
    // Every inside corner would hide data (a grid's eight variants fill the box): the legend
    // goes right of the axes, which narrow to make room, unless they would get too narrow.
    // Outside, names may take up to two fifths of the picture.
    PixelRect box = legend_size(plot, plot.width * 2 / 5 - (3 * kLegendPad + kLegendSwatch));
    const int right = plot.width - 1 - kPad - box.width - 2 * kPad;
    if (right - layout.left >= plot.width / 3 && box.height <= layout.bottom - layout.top) {
      layout.right = right;
      choose_x_ticks(plot, &layout);
      box.left = right + 2 * kPad;
      box.top = layout.top;
      layout.legend = box;
    }
  }
  return layout;
}

RgbImage render_plot(const LinePlot& plot) {
  const PlotLayout layout = layout_plot(plot);
  RgbImage image = RgbImage::blank(plot.width, plot.height);
  std::fill(image.rgb.begin(), image.rgb.end(), std::uint8_t{255});
  draw_grid(&image, layout);
  Canvas inside(&image);
  inside.clip_to({layout.left + 1, layout.top + 1, layout.right - layout.left - 1, layout.bottom - layout.top - 1});
  draw_series(&inside, plot, layout);
  draw_frame_and_ticks(&image, layout);
  draw_labels(&image, plot, layout);
  draw_legend(&image, plot, layout);
  return image;
}

void write_plot_png(const std::string& path, const LinePlot& plot) { write_png(path, render_plot(plot)); }

}  // namespace seil
