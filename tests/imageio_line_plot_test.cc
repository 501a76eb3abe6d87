#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "seil/core/error.h"
#include "seil/core/rgb_image.h"
#include "seil/imageio/bitmap_font.h"
#include "seil/imageio/line_plot.h"
#include "seil/imageio/png_writer.h"

namespace seil {
namespace {

namespace fs = std::filesystem;

RgbColour at(const RgbImage& image, int row, int col) {
  const std::uint8_t* p = image.pixel(row, col);
  return {p[0], p[1], p[2]};
}

bool dark(RgbColour c) { return c.r < 100 && c.g < 100 && c.b < 100; }

int count_colour(const RgbImage& image, RgbColour colour) {
  int n = 0;
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) n += at(image, r, c) == colour;
  }
  return n;
}

int count_dark(const RgbImage& image, int row0, int row1, int col0, int col1) {
  int n = 0;
  for (int r = row0; r < row1; ++r) {
    for (int c = col0; c < col1; ++c) n += dark(at(image, r, c));
  }
  return n;
}

// True when `colour` appears within `radius` pixels of (row, col).
bool colour_near(const RgbImage& image, double row, double col, RgbColour colour, int radius = 1) {
  const int r0 = static_cast<int>(std::lround(row)), c0 = static_cast<int>(std::lround(col));
  for (int r = r0 - radius; r <= r0 + radius; ++r) {
    for (int c = c0 - radius; c <= c0 + radius; ++c) {
      if (r >= 0 && c >= 0 && r < image.height && c < image.width && at(image, r, c) == colour) return true;
    }
  }
  return false;
}

LinePlot success_plot() {
  LinePlot plot;
  plot.title = "block stacking";
  plot.x_label = "demonstrations";
  plot.y_label = "success rate (%)";
  plot.y_min = 0;
  plot.y_max = 100;
  plot.series.push_back({"equivariant", {1, 5, 10, 20}, {20, 55, 80, 95}, {5, 6, 4, 2}});
  plot.series.push_back({"CNN", {1, 5, 10, 20}, {5, 20, 40, 60}, {}});
  return plot;
}

TEST(LinePlotTest, RendersRequestedSizeOnWhiteWithBlackAxes) {
  LinePlot plot = success_plot();
  plot.width = 800;
  plot.height = 500;
  const RgbImage image = render_plot(plot);
  ASSERT_TRUE(image.valid());
  EXPECT_EQ(image.width, 800);
  EXPECT_EQ(image.height, 500);
  EXPECT_GT(count_colour(image, {255, 255, 255}), image.width * image.height * 7 / 10);

  // The left and bottom axes run the length of the box in black.
  const PlotLayout layout = layout_plot(plot);
  for (int r = layout.top + 5; r < layout.bottom - 5; r += 7) EXPECT_EQ(at(image, r, layout.left), RgbColour{});
  for (int c = layout.left + 5; c < layout.right - 5; c += 7) EXPECT_EQ(at(image, layout.bottom, c), RgbColour{});
}

TEST(LinePlotTest, EachSeriesGetsItsOwnPaletteColour) {
  ASSERT_NE(plot_colour(0), plot_colour(1));
  for (int i = 0; i < 8; ++i) {
    EXPECT_NE(plot_colour(i), (RgbColour{255, 255, 255}));
    EXPECT_NE(plot_colour(i), RgbColour{});
  }
  const RgbImage image = render_plot(success_plot());
  EXPECT_GT(count_colour(image, plot_colour(0)), 300);
  EXPECT_GT(count_colour(image, plot_colour(1)), 300);

  LinePlot one = success_plot();
  one.series.pop_back();
  EXPECT_EQ(count_colour(render_plot(one), plot_colour(1)), 0);
}

TEST(LinePlotTest, DataPointLandsAtMappedPixel) {
  LinePlot plot;
  plot.y_min = 0;
  plot.y_max = 100;
  plot.series.push_back({"", {0, 10}, {25, 75}, {}});
  const PlotLayout layout = layout_plot(plot);
  // The data range spans the box less its inset: ends map to the inset edges.
  EXPECT_DOUBLE_EQ(layout.col(0), layout.left + layout.inset);
  EXPECT_DOUBLE_EQ(layout.col(10), layout.right - layout.inset);
  EXPECT_DOUBLE_EQ(layout.row(0), layout.bottom - layout.inset);
  EXPECT_DOUBLE_EQ(layout.row(100), layout.top + layout.inset);
  EXPECT_LT(layout.row(75), layout.row(25));

  const RgbImage image = render_plot(plot);
  const RgbColour colour = plot_colour(0);
  EXPECT_TRUE(colour_near(image, layout.row(25), layout.col(0), colour, 0));
  EXPECT_TRUE(colour_near(image, layout.row(75), layout.col(10), colour, 0));
  EXPECT_TRUE(colour_near(image, layout.row(50), layout.col(5), colour, 1));  // on the line between
  EXPECT_FALSE(colour_near(image, layout.row(75), layout.col(0), colour, 8));
  EXPECT_FALSE(colour_near(image, layout.row(25), layout.col(10), colour, 8));
}

TEST(LinePlotTest, LogAxisPlacesDecadesEvenly) {
  LinePlot plot;
  plot.x_log = true;
  plot.series.push_back({"a", {1, 10, 100}, {1, 2, 3}, {}});
  const PlotLayout layout = layout_plot(plot);
  EXPECT_NEAR(layout.col(10) - layout.col(1), layout.col(100) - layout.col(10), 1e-9);
  EXPECT_EQ(layout.x_ticks.front(), 1);
  EXPECT_EQ(layout.x_ticks.back(), 100);
}

// Demonstration counts as ticks: the labels are the counts themselves, not 1.5 or 2.5; when
// they would crowd the axis the plot falls back to nice ticks.
TEST(LinePlotTest, GivenXTicksAreUsedWhenTheyFit) {
  LinePlot plot = success_plot();
  plot.x_tick_values = {1, 5, 10, 20};
  const PlotLayout layout = layout_plot(plot);
  EXPECT_EQ(layout.x_ticks, (std::vector<double>{1, 5, 10, 20}));
  EXPECT_EQ(layout.x_tick_labels, (std::vector<std::string>{"1", "5", "10", "20"}));
  LinePlot narrow = success_plot();
  narrow.width = 200;
  for (int v = 1; v <= 20; ++v) narrow.x_tick_values.push_back(v);
  const PlotLayout crowded = layout_plot(narrow);
  EXPECT_LT(crowded.x_ticks.size(), 20u);
}

TEST(LinePlotTest, ErrorBarsExtendAboveAndBelowThePoint) {
  LinePlot plot;
  plot.y_min = 0;
  plot.y_max = 100;
  plot.series.push_back({"", {5}, {50}, {20}});
  const PlotLayout layout = layout_plot(plot);
  const RgbImage with_bars = render_plot(plot);
  plot.series[0].y_error.clear();
  const RgbImage without = render_plot(plot);
  const RgbColour colour = plot_colour(0);
  for (const double y : {35.0, 65.0, 70.0, 30.0}) {
    EXPECT_TRUE(colour_near(with_bars, layout.row(y), layout.col(5), colour, 0)) << y;
    EXPECT_FALSE(colour_near(without, layout.row(y), layout.col(5), colour, 0)) << y;
  }
  // Caps span sideways at the ends; nothing beyond them.
  EXPECT_TRUE(colour_near(with_bars, layout.row(70), layout.col(5) + 5, colour, 0));
  EXPECT_FALSE(colour_near(with_bars, layout.row(75), layout.col(5), colour, 2));
  EXPECT_FALSE(colour_near(with_bars, layout.row(25), layout.col(5), colour, 2));
}

TEST(LinePlotTest, TitleDrawsDarkPixelsOnlyWhenPresent) {
  LinePlot plot = success_plot();
  plot.title = "Success against demonstrations";
  const PlotLayout titled = layout_plot(plot);
  EXPECT_GT(count_dark(render_plot(plot), 0, titled.top - 4, 0, plot.width), 200);

  plot.title.clear();
  const PlotLayout untitled = layout_plot(plot);
  EXPECT_LT(untitled.top, titled.top);
  EXPECT_EQ(count_dark(render_plot(plot), 0, untitled.top - 4, 0, plot.width), 0);
}

TEST(LinePlotTest, AxisLabelsAndTickLabelsAreDrawn) {
  LinePlot plot = success_plot();
  const PlotLayout layout = layout_plot(plot);
  const RgbImage image = render_plot(plot);
  // Tick labels and the x label below the box; tick labels and the upright y label left of it.
  EXPECT_GT(count_dark(image, layout.bottom + 4, plot.height, layout.left, layout.right), 300);
  EXPECT_GT(count_dark(image, layout.top, layout.bottom, 0, layout.left - 4), 300);
  EXPECT_GT(count_dark(image, layout.top, layout.bottom, 0, 12 + text_height(2)), 100);  // the y label

  plot.x_label.clear();
  plot.y_label.clear();
  const PlotLayout bare = layout_plot(plot);
  EXPECT_GT(bare.bottom, layout.bottom);
  EXPECT_LT(bare.left, layout.left);
}

TEST(LinePlotTest, TicksAreNiceAndLabelsCompact) {
  EXPECT_EQ(nice_ticks(0, 100, 5), (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(nice_ticks(0, 5000, 5), (std::vector<double>{0, 1000, 2000, 3000, 4000, 5000}));
  const std::vector<double> small = nice_ticks(0, 1, 4);
  ASSERT_EQ(small.size(), 6u);  // 0, 0.2, .., 1
  EXPECT_EQ(format_tick(small[1], small[1] - small[0]), "0.2");
  EXPECT_EQ(format_tick(0.1 + 0.2, 0.1), "0.3");
  EXPECT_EQ(format_tick(2000, 1000), "2000");
  EXPECT_EQ(format_tick(0.5, 0.5), "0.5");
  EXPECT_EQ(format_tick(-1e-17, 0.1), "0");

  LinePlot plot = success_plot();
  const PlotLayout layout = layout_plot(plot);
  EXPECT_EQ(layout.y_ticks, (std::vector<double>{0, 20, 40, 60, 80, 100}));
  EXPECT_EQ(layout.y_tick_labels.back(), "100");
  ASSERT_GE(layout.x_ticks.size(), 3u);
  for (std::size_t i = 0; i < layout.x_tick_labels.size(); ++i) {
    EXPECT_EQ(layout.x_tick_labels[i].find('.'), std::string::npos) << layout.x_tick_labels[i];
  }
}

TEST(LinePlotTest, LegendSitsInsideTheBoxWithSwatchesAndNames) {
  const LinePlot plot = success_plot();
  const PlotLayout layout = layout_plot(plot);
  const PixelRect& box = layout.legend;
  ASSERT_GT(box.width, 0);
  EXPECT_GT(box.left, layout.left);
  EXPECT_LT(box.left + box.width, layout.right);
  EXPECT_GT(box.top, layout.top);
  EXPECT_LT(box.top + box.height, layout.bottom);

  const RgbImage image = render_plot(plot);
  EXPECT_GT(count_dark(image, box.top, box.top + box.height, box.left, box.left + box.width), 100);
  int first = 0, second = 0;
  for (int r = box.top; r < box.top + box.height; ++r) {
    for (int c = box.left; c < box.left + box.width; ++c) {
      first += at(image, r, c) == plot_colour(0);
      second += at(image, r, c) == plot_colour(1);
    }
  }
  EXPECT_GT(first, 20);
  EXPECT_GT(second, 20);

  LinePlot unnamed = plot;
  for (PlotSeries& s : unnamed.series) s.name.clear();
  EXPECT_EQ(layout_plot(unnamed).legend.width, 0);
}

TEST(LinePlotTest, ALegendThatWouldHideDataInEveryCornerGoesRightOfTheAxes) {
  LinePlot plot = success_plot();
  plot.series.clear();
  // Lines along the top and the bottom of the box: every inside corner is taken.
  plot.series.push_back({"along the top", {1, 2, 3, 4}, {95, 95, 95, 95}, {}});
  plot.series.push_back({"along the bottom", {1, 2, 3, 4}, {5, 5, 5, 5}, {}});
  const PlotLayout layout = layout_plot(plot);
  const PixelRect& box = layout.legend;
  ASSERT_GT(box.width, 0);
  EXPECT_GT(box.left, layout.right);
  EXPECT_LE(box.left + box.width, plot.width - 1);
  EXPECT_GE(box.top, layout.top);
  EXPECT_LE(box.top + box.height, layout.bottom);
  EXPECT_GE(layout.right - layout.left, plot.width / 3);
  // Its swatches and names are drawn there, and the data stays inside the narrowed box.
  const RgbImage image = render_plot(plot);
  int first = 0, outside = 0;
  for (int r = 0; r < plot.height; ++r) {
    for (int c = 0; c < plot.width; ++c) {
      const bool in_legend = r >= box.top && r < box.top + box.height && c >= box.left && c < box.left + box.width;
      if (at(image, r, c) == plot_colour(0)) (in_legend ? first : outside) += c > layout.right;
    }
  }
  EXPECT_GT(first, 20);
  EXPECT_EQ(outside, 0);
  EXPECT_GT(count_dark(image, box.top, box.top + box.height, box.left, box.left + box.width), 100);
}

TEST(LinePlotTest, MismatchedSizesThrowNamingTheSeries) {
  LinePlot plot = success_plot();
  plot.series[1].name = "bad-series";
  plot.series[1].y.pop_back();
  try {
    render_plot(plot);
    FAIL() << "expected seil::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("bad-series"), std::string::npos) << e.what();
  }

  plot = success_plot();
  plot.series[0].y_error.push_back(1);
  try {
    layout_plot(plot);
    FAIL() << "expected seil::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("equivariant"), std::string::npos) << e.what();
  }

  plot = success_plot();
  plot.y_min = 100;
  plot.y_max = 0;
  EXPECT_THROW(render_plot(plot), Error);
  plot = success_plot();
  plot.width = 10;
  EXPECT_THROW(render_plot(plot), Error);
}

TEST(LinePlotTest, NonFinitePointsAreSkipped) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  LinePlot plot;
  plot.y_min = 0;
  plot.y_max = 100;
  plot.series.push_back({"a", {0, 1, 2, nan}, {10, nan, 90, 50}, {nan, 1, 2, 3}});
  const PlotLayout layout = layout_plot(plot);
  EXPECT_TRUE(layout.has_data);
  EXPECT_DOUBLE_EQ(layout.x_lo, 0);
  EXPECT_DOUBLE_EQ(layout.x_hi, 2);
  const RgbImage image = render_plot(plot);
  EXPECT_TRUE(colour_near(image, layout.row(10), layout.col(0), plot_colour(0), 0));
  EXPECT_TRUE(colour_near(image, layout.row(90), layout.col(2), plot_colour(0), 0));
  // The NaN point breaks the line: nothing halfway between its neighbours.
  EXPECT_FALSE(colour_near(image, layout.row(50), layout.col(1), plot_colour(0), 3));
}

TEST(LinePlotTest, EmptyPlotDrawsAxesAndNoDataNote) {
  for (const bool with_nan_series : {false, true}) {
    LinePlot plot;
    plot.title = "nothing yet";
    if (with_nan_series) plot.series.push_back({"a", {std::nan("")}, {1}, {}});
    const PlotLayout layout = layout_plot(plot);
    EXPECT_FALSE(layout.has_data);
    const RgbImage image = render_plot(plot);
    EXPECT_EQ(at(image, (layout.top + layout.bottom) / 2, layout.left), RgbColour{});
    const int mid_row = (layout.top + layout.bottom) / 2, mid_col = (layout.left + layout.right) / 2;
    EXPECT_GT(count_dark(image, mid_row - 20, mid_row + 20, mid_col - 60, mid_col + 60), 50);
  }
}

TEST(LinePlotTest, RenderingIsDeterministic) {
  EXPECT_EQ(render_plot(success_plot()).rgb, render_plot(success_plot()).rgb);
}

TEST(LinePlotTest, PngRoundTripKeepsPixels) {
  const fs::path dir = fs::path(SEIL_TEST_TMP) / "imageio_line_plot";
  fs::create_directories(dir);
  const std::string path = (dir / ("plot_" + std::to_string(::getpid()) + ".png")).string();
  const LinePlot plot = success_plot();
  write_plot_png(path, plot);
  const RgbImage read = read_png(path);
  const RgbImage expected = render_plot(plot);
  EXPECT_EQ(read.width, expected.width);
  EXPECT_EQ(read.height, expected.height);
  EXPECT_EQ(read.rgb, expected.rgb);
  fs::remove(path);
}

TEST(BitmapFontTest, MeasuresAndDrawsAsciiAndBoxesTheRest) {
  EXPECT_EQ(text_width("", 2), 0);
  EXPECT_EQ(text_width("A", 1), 5);
  EXPECT_EQ(text_width("AB", 2), 22);
  EXPECT_EQ(text_width("\xC2\xB0", 1), 5);  // one UTF-8 character: one box

  RgbImage image = RgbImage::blank(40, 20);
  draw_text(&image, 2, 2, "I", 2, {255, 0, 0});
  // 'I' has a full-width top bar (columns 1..3 of the glyph) and a centre stem.
  EXPECT_EQ(at(image, 2, 2 + 2 * 2), (RgbColour{255, 0, 0}));
  EXPECT_EQ(at(image, 2 + 3 * 2, 2 + 2 * 2), (RgbColour{255, 0, 0}));
  EXPECT_EQ(at(image, 2 + 3 * 2, 2 + 1 * 2), RgbColour{});

  RgbImage box = RgbImage::blank(10, 10);
  draw_text(&box, 0, 0, "\x01", 1, {255, 255, 255});
  EXPECT_EQ(at(box, 0, 0), (RgbColour{255, 255, 255}));
  EXPECT_EQ(at(box, 3, 0), (RgbColour{255, 255, 255}));
  EXPECT_EQ(at(box, 3, 2), RgbColour{});

  // Upright text: the first character ends up at the bottom.
  RgbImage up = RgbImage::blank(20, 20);
  draw_text_up(&up, 0, 0, "L", 1, {255, 255, 255});
  // 'L' has its bottom bar in font row 6: turned, that is column 6, rows 0..4 from the bottom.
  for (int k = 0; k < 5; ++k) EXPECT_EQ(at(up, 4 - k, 6), (RgbColour{255, 255, 255})) << k;
}

}  // namespace
}  // namespace seil
