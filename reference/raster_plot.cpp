#include "reference/raster_plot.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <string>

#include "util/tiny_font.h"

namespace skelgi::reference {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

Rgb parse_hex(const char* hex) {
    const unsigned long v = std::strtoul(hex + 1, nullptr, 16);
    return {std::uint8_t(v >> 16), std::uint8_t(v >> 8), std::uint8_t(v)};
}

struct Canvas {
    RasterPlot& img;
    void put(int x, int y, Rgb c) {
        if (x < 0 || y < 0 || x >= int(img.width) || y >= int(img.height)) return;
        const std::size_t i = (std::size_t(y) * img.width + std::size_t(x)) * 4;
        img.rgba[i] = c[0];
        img.rgba[i + 1] = c[1];
        img.rgba[i + 2] = c[2];
        img.rgba[i + 3] = 255;
    }
    // A line `thick` pixels wide: squares stamped every half pixel along it.
    void line(double x0, double y0, double x1, double y1, Rgb c, int thick) {
        const double len = std::max(std::abs(x1 - x0), std::abs(y1 - y0));
        const int steps = std::max(1, int(std::ceil(2.0 * len)));
        for (int s = 0; s <= steps; ++s) {
            const double t = double(s) / steps;
            const int x = int(std::lround(x0 + t * (x1 - x0))), y = int(std::lround(y0 + t * (y1 - y0)));
            for (int dy = 0; dy < thick; ++dy)
                for (int dx = 0; dx < thick; ++dx) put(x + dx - thick / 2, y + dy - thick / 2, c);
        }
    }
    void disc(double cx, double cy, double r, Rgb c) {
        for (int y = int(std::floor(cy - r)); y <= int(std::ceil(cy + r)); ++y)
            for (int x = int(std::floor(cx - r)); x <= int(std::ceil(cx + r)); ++x)
                if ((x - cx) * (x - cx) + (y - cy) * (y - cy) <= r * r) put(x, y, c);
    }
    void text(int x, int y_top, const std::string& s, int scale, Rgb c) {
        draw_tiny_text(img.rgba, img.width, img.height, x, y_top, s, scale, c);
    }
};

bool plottable(double x, double y) { return x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y); }

}  // namespace

RasterPlot log_log_rgba8(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
    RasterPlot img;
    img.width = std::uint32_t(std::max(spec.width, 64));
    img.height = std::uint32_t(std::max(spec.height, 64));
    img.rgba.assign(std::size_t(img.width) * img.height * 4, 255);
    Canvas cv{img};
    const LogLogFrame f = log_log_frame(spec, series);
    const Rgb grid{221, 221, 221}, black{0, 0, 0};
    const int small = 1, big = 2;  // font scales: point labels, everything else
    const int glyph_h = 7 * big;

    cv.text(int(f.left + f.pw / 2) - tiny_text_width(spec.title, big) / 2, 14, spec.title, big, black);
    for (double v : log_log_x_ticks(f)) {
        const double x = f.px(v);
        cv.line(x, f.top, x, f.top + f.ph, grid, 1);
        const std::string label = log_tick_label(v);
        cv.text(int(x) - tiny_text_width(label, big) / 2, int(f.top + f.ph) + 8, label, big, black);
    }
    for (double v : log_log_y_ticks(f)) {
        const double y = f.py(v);
        cv.line(f.left, y, f.left + f.pw, y, grid, 1);
        const std::string label = log_tick_label(v);
        cv.text(int(f.left) - 8 - tiny_text_width(label, big), int(y) - glyph_h / 2, label, big, black);
    }
    cv.line(f.left, f.top, f.left + f.pw, f.top, black, 1);
    cv.line(f.left, f.top + f.ph, f.left + f.pw, f.top + f.ph, black, 1);
    cv.line(f.left, f.top, f.left, f.top + f.ph, black, 1);
    cv.line(f.left + f.pw, f.top, f.left + f.pw, f.top + f.ph, black, 1);
    cv.text(int(f.left + f.pw / 2) - tiny_text_width(spec.x_label, big) / 2, int(img.height) - glyph_h - 8, spec.x_label,
            big, black);
    // No rotated text in a pixel font: the y axis's name goes above the axis, left-aligned with it.
    cv.text(8, int(f.top) - glyph_h - 6, spec.y_label, big, black);

    for (std::size_t k = 0; k < series.size(); ++k) {
        const PlotSeries& s = series[k];
        const Rgb colour = parse_hex(plot_colour(k));
        bool have_last = false;
        double lx = 0, ly = 0;
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!plottable(s.x[i], s.y[i])) continue;
            const double x = f.px(s.x[i]), y = f.py(s.y[i]);
            if (have_last) cv.line(lx, ly, x, y, colour, 2);
            lx = x, ly = y, have_last = true;
        }
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!plottable(s.x[i], s.y[i])) continue;
            const double x = f.px(s.x[i]), y = f.py(s.y[i]);
            cv.disc(x, y, 4.0, colour);
            if (i < s.labels.size() && !s.labels[i].empty())
                cv.text(int(x) + 6, int(y) - 12, s.labels[i], small, colour);
        }
        const double ly_key = f.top + 10 + 22.0 * double(k);
        cv.line(f.left + f.pw + 12, ly_key, f.left + f.pw + 36, ly_key, colour, 3);
        cv.disc(f.left + f.pw + 24, ly_key, 4.0, colour);
        cv.text(int(f.left + f.pw + 42), int(ly_key) - glyph_h / 2, s.name, big, colour);
    }
    return img;
}

}  // namespace skelgi::reference
