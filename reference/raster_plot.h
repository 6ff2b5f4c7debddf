// The log-log plot of svg_plot.h drawn into an RGBA8 image (same layout, palette and ticks), so that a
// sweep's picture can be looked at without an SVG renderer: lines two pixels wide, a filled disc per
// point, labels and the legend in the 5 x 7 font of util/tiny_font.h. The caller encodes it (PNG).
#pragma once
#include <cstdint>
#include <vector>

#include "reference/svg_plot.h"

namespace skelgi::reference {

struct RasterPlot {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // row 0 at the top
};

RasterPlot log_log_rgba8(const PlotSpec& spec, const std::vector<PlotSeries>& series);

}  // namespace skelgi::reference
