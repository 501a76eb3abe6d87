#pragma once
// A tiny built-in bitmap font for labelling pictures (plots, debug images) without a font
// library: 5x7 glyphs plus one descender row for printable ASCII, drawn at an integer scale.
// Any other byte (or UTF-8 sequence) renders as a hollow box, so bad text stays visible.
#include <cstdint>
#include <string>

#include "seil/core/rgb_image.h"

namespace seil {

struct RgbColour {
  std::uint8_t r = 0, g = 0, b = 0;
  bool operator==(const RgbColour& other) const { return r == other.r && g == other.g && b == other.b; }
  bool operator!=(const RgbColour& other) const { return !(*this == other); }
};

// Glyph cell in font pixels: 5 columns of ink, 1 of spacing; 7 rows above the baseline, 1 below.
constexpr int kGlyphInkWidth = 5;
constexpr int kGlyphAdvance = 6;
constexpr int kGlyphHeight = 8;

// Size in image pixels of `text` drawn at `scale` (the trailing spacing column is not counted).
int text_width(const std::string& text, int scale);
inline int text_height(int scale) { return kGlyphHeight * scale; }

// Draws `text` with its top-left corner at (top, left); pixels outside the image are skipped.
void draw_text(RgbImage* image, int top, int left, const std::string& text, int scale, RgbColour colour);

// Draws `text` turned 90 degrees counter-clockwise (reading bottom to top, as a y-axis label),
// with its bounding box's top-left corner at (top, left): text_height wide, text_width tall.
void draw_text_up(RgbImage* image, int top, int left, const std::string& text, int scale, RgbColour colour);

}  // namespace seil
