// The PNG plot's pixels: the SVG plot's layout, palette and ticks drawn into an image, with the 5 x 7 font.
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "reference/raster_plot.h"
#include "reference/svg_plot.h"
#include "util/tiny_font.h"

namespace skelgi::reference {
namespace {

std::array<std::uint8_t, 3> colour_of(std::size_t k) {
    const unsigned long v = std::strtoul(plot_colour(k) + 1, nullptr, 16);
    return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
}

std::size_t count_colour(const RasterPlot& img, std::array<std::uint8_t, 3> c, int x0, int y0, int x1, int y1) {
    std::size_t n = 0;
    for (int y = std::max(0, y0); y < std::min(int(img.height), y1); ++y)
        for (int x = std::max(0, x0); x < std::min(int(img.width), x1); ++x) {
            const std::size_t i = (std::size_t(y) * img.width + std::size_t(x)) * 4;
            n += img.rgba[i] == c[0] && img.rgba[i + 1] == c[1] && img.rgba[i + 2] == c[2];
        }
    return n;
}

TEST(RasterPlot, PointsLinesAndLegendWhereTheFrameSays) {
    const PlotSpec spec{"title", "x", "y", 900, 560};
    const std::vector<PlotSeries> series = {{"fixed", {0.03}, {1.15}, {""}}, {"curve", {1.0, 60.0}, {2.4, 1.1}, {"a", "b"}}};
    const RasterPlot img = log_log_rgba8(spec, series);
    ASSERT_EQ(img.width, 900u);
    ASSERT_EQ(img.height, 560u);
    ASSERT_EQ(img.rgba.size(), std::size_t(900) * 560 * 4);
    const LogLogFrame f = log_log_frame(spec, series);
    // Each point a disc of its series' colour at the frame's pixel.
    for (std::size_t k = 0; k < series.size(); ++k)
        for (std::size_t i = 0; i < series[k].x.size(); ++i) {
            const int x = int(std::lround(f.px(series[k].x[i]))), y = int(std::lround(f.py(series[k].y[i])));
            EXPECT_GE(count_colour(img, colour_of(k), x - 3, y - 3, x + 4, y + 4), 25u) << series[k].name << " point " << i;
        }
    // The curve's line between its points, the single point has none: halfway along the curve there is ink.
    const double xm = 0.5 * (f.px(1.0) + f.px(60.0)), ym = 0.5 * (f.py(2.4) + f.py(1.1));
    EXPECT_GT(count_colour(img, colour_of(1), int(xm) - 3, int(ym) - 3, int(xm) + 4, int(ym) + 4), 0u);
    // The legend right of the plot: a key and the name in each series' colour.
    const int legend_x = int(f.left + f.pw);
    EXPECT_GT(count_colour(img, colour_of(0), legend_x + 40, int(f.top), int(img.width), int(f.top) + 22), 20u);
    EXPECT_GT(count_colour(img, colour_of(1), legend_x + 40, int(f.top) + 22, int(img.width), int(f.top) + 44), 20u);
    // Nothing of a series' colour outside the plot and the legend (the frame clips nothing it draws).
    EXPECT_EQ(count_colour(img, colour_of(0), 0, 0, int(f.left) - 1, int(img.height)), 0u);
}

TEST(RasterPlot, NarrowErrorRangesGetAtLeastThreeYTicks) {
    const PlotSpec spec;
    const LogLogFrame f = log_log_frame(spec, {{"s", {1.0, 10.0}, {1.05, 1.2}, {}}});
    EXPECT_GE(log_log_y_ticks(f).size(), 3u);
    const LogLogFrame wide = log_log_frame(spec, {{"s", {1.0, 10.0}, {1.05, 40.0}, {}}});
    for (double v : log_log_y_ticks(wide)) {  // wide ranges keep 1, 2, 5 per decade
        const double m = v / std::pow(10.0, std::floor(std::log10(v) + 1e-9));
        EXPECT_TRUE(std::abs(m - 1) < 1e-9 || std::abs(m - 2) < 1e-9 || std::abs(m - 5) < 1e-9) << v;
    }
}

TEST(TinyFont, LettersInkAndUnknownCharactersAreSpaces) {
    const std::uint32_t w = 64, h = 16;
    auto ink = [&](const std::string& s) {
        std::vector<std::uint8_t> rgba(std::size_t(w) * h * 4, 255);
        draw_tiny_text(rgba, w, h, 0, 0, s, 1, {10, 20, 30});
        std::size_t n = 0;
        for (std::size_t i = 0; i < rgba.size(); i += 4) n += rgba[i] == 10 && rgba[i + 1] == 20 && rgba[i + 2] == 30;
        return n;
    };
    for (char c : std::string("abcdefghijklmnopqrstuvwxyz0123456789.,-+/:()W")) EXPECT_GT(ink(std::string(1, c)), 0u) << c;
    EXPECT_EQ(ink("#~"), 0u);
    EXPECT_EQ(ink("P"), ink("p"));  // an upper-case letter without its own glyph is its lower-case one
    EXPECT_EQ(tiny_text_width("abc", 2), 3 * 12 - 2);
}

}  // namespace
}  // namespace skelgi::reference
