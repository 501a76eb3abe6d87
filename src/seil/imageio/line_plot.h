#pragma once
// Line plots as pictures, for experiment reports (success rate against demonstrations or
// training step): title, axes with nice ticks, axis labels, one coloured line with markers per
// series, optional vertical error bars and a legend. Pure pixels, no plotting library.
#include <optional>
#include <string>
#include <vector>

#include "seil/core/rgb_image.h"
#include "seil/imageio/bitmap_font.h"

namespace seil {

struct PlotSeries {
  std::string name;  // shown in the legend; empty leaves the series out of it
  std::vector<double> x, y;  // points joined in this order; a non-finite value leaves a gap
  std::vector<double> y_error;  // empty, or one half-length of a vertical error bar per point
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  std::optional<double> y_min, y_max;  // fixed y range (e.g. 0..100); otherwise from the data
  bool x_log = false;                  // logarithmic x axis; points with x <= 0 are skipped
  // x ticks at exactly these values (e.g. the demonstration counts of a grid) when their
  // labels do not crowd; otherwise, or when empty, nice ticks.
  std::vector<double> x_tick_values;
  int width = 960, height = 600;
};

struct PixelRect {
  int left = 0, top = 0, width = 0, height = 0;  // width 0: nothing there
};

// Where everything lands in the picture; render_plot draws exactly this.
struct PlotLayout {
  int left = 0, top = 0, right = 0, bottom = 0;  // the axes box: columns / rows of its edges
  int inset = 0;                                 // pixels between the box and the data range
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;  // data values at the inset edges
  bool x_log = false;
  std::vector<double> x_ticks, y_ticks;
  std::vector<std::string> x_tick_labels, y_tick_labels;
  PixelRect legend;
  bool has_data = false;  // false: the picture says "no data"

  double col(double x) const;  // image column of data x (fractional)
  double row(double y) const;  // image row of data y (fractional; larger y is higher up)
};

// Validates `plot` (throws seil::Error naming the bad series or value) and lays it out.
PlotLayout layout_plot(const LinePlot& plot);

RgbImage render_plot(const LinePlot& plot);
void write_plot_png(const std::string& path, const LinePlot& plot);

// Series i is drawn in palette colour i (wrapping after 8): colour-blind-friendly hues.
RgbColour plot_colour(int index);

// "Nice" tick values (1, 2 or 5 times a power of ten apart) inside [lo, hi], about `target` of
// them, and their labels without trailing noise ("0.5", "2000").
std::vector<double> nice_ticks(double lo, double hi, int target);
std::string format_tick(double value, double step);

}  // namespace seil
