// A 5 x 7 pixel font for text drawn straight into RGBA8 images, where no font library is linked: the
// irradiance legend's numbers and unit (util/legend.h) and the labels of the PNG plots
// (reference/raster_plot.h). Digits, lower-case letters, '.', ',', '-', '+', '/', ':', '(', ')', 'W'; an
// upper-case letter without a glyph of its own is drawn as its lower-case one, anything else as a space.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace skelgi {

// Width in pixels of `s` at `scale` (6 * scale per character, less the last gap; '^' takes no room).
int tiny_text_width(std::string_view s, int scale);

// Draws `s` with its top-left corner at (x, y_top) in `colour` (RGB, opaque), clipped to the image (row 0
// at the top). '^' raises the next character as a superscript at 3/5 size.
void draw_tiny_text(std::vector<std::uint8_t>& rgba8, std::uint32_t width, std::uint32_t height, int x, int y_top,
                    std::string_view s, int scale, std::array<std::uint8_t, 3> colour = {0, 0, 0});

}  // namespace skelgi
