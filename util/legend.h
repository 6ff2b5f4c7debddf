// The irradiance view's legend: its numbers and unit drawn into the colour strip that shaders/lighting.frag
// (and its CPU twin reference/irradiance_view.cpp) puts at the bottom of the image, and the default range
// taken from an image's percentiles. Used by the renderer's offscreen frames and the reference view alike.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "util/result.h"

namespace skelgi {

// The strip's height in rows: 1/16 of the image height, at least 8.
inline std::uint32_t legend_strip_rows(std::uint32_t height) { return std::max<std::uint32_t>(8u, height / 16u); }

struct Log10Range {
    float min = -2.0f, max = 2.0f;  // log10 of W/m^2
};

// The default range of an irradiance image: log10 of the 2nd and 98th percentiles of the mean of R, G, B
// over the pixels where it is > 0 (background and unlit pixels left out), values `stride` floats apart.
// A range under one decade is widened to one decade about its middle; no lit pixel gives -2..2.
Log10Range percentile_range(std::span<const float> values, std::size_t stride);

// "0.01", "1", "100", "1e-05"-style label of 10^decade; "%.2g" of other values.
std::string legend_number(double value);

// Where the legend's texts go along a strip `width` pixels wide: each whole decade's value just right of
// its tick, the unit at the right end; a label that would overlap the unit or the label before it is left
// out, and with no whole decade in range the two ends are labelled. `text_width` measures a text in pixels
// and `pad` is the spacing unit (the glyph scale for the tiny font). Empty when the unit does not fit.
struct LegendText {
    float x = 0.0f;  // left edge, pixels from the strip's left
    std::string text;
};
struct LegendLayout {
    std::vector<LegendText> numbers;
    LegendText unit;  // "W/m^2"
};
LegendLayout legend_layout(std::uint32_t width, Log10Range range, const std::function<float(const std::string&)>& text_width,
                           float pad);

// Parses "MIN,MAX" in W/m^2 (0 < MIN < MAX, finite) into a log10 range; the error names the text.
Result<Log10Range> parse_range(const std::string& text);

// Writes, in black over the strip of an RGBA8 image (row 0 at the top), each whole decade's value just
// right of its tick, and the unit "W/m2" (a raised 2) at the right end; labels that would overlap the unit
// or each other are left out, and with no whole decade in range the two ends are labelled. Glyphs are
// 5 x 7 pixels times a scale that fills the strip (1 for strips of 9-15 rows, 2 from 16, at most 4); strips
// under 9 rows get no labels. Returns how many numbers were drawn.
int draw_legend_labels(std::vector<std::uint8_t>& rgba8, std::uint32_t width, std::uint32_t height, Log10Range range);

}  // namespace skelgi
