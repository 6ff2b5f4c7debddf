// A small log-log line plot written as SVG text: the sweeps' error-versus-time pictures, with no
// plotting library to install. raster_plot.h draws the same layout into pixels.
#pragma once
#include <string>
#include <vector>

namespace skelgi::reference {

struct PlotSeries {
    std::string name;
    std::vector<double> x, y;          // positive values; others are skipped
    std::vector<std::string> labels;   // optional, one per point (e.g. "res 64")
};

struct PlotSpec {
    std::string title, x_label, y_label;
    int width = 900, height = 560;
};

std::string log_log_svg(const PlotSpec& spec, const std::vector<PlotSeries>& series);

// Where both plots put things: whole decades on x, quarter decades on y (factors of error start at 1),
// the plot area inside fixed margins with the legend to its right.
struct LogLogFrame {
    double lx0 = 0, lx1 = 1, ly0 = 0, ly1 = 1;  // log10 of the axes' ends
    double left = 80, right = 230, top = 50, bottom = 60;
    double pw = 0, ph = 0;                        // plot area size, pixels
    double px(double x) const;                    // pixel column of data x
    double py(double y) const;                    // pixel row of data y
};
LogLogFrame log_log_frame(const PlotSpec& spec, const std::vector<PlotSeries>& series);
// The k-th series' colour, "#rrggbb" (a colour-blind-safe palette, then greys).
const char* plot_colour(std::size_t k);
// The values at whole decades of x, and at 1, 2 and 5 times each decade inside the y range (finer when
// that gives fewer than three).
std::vector<double> log_log_x_ticks(const LogLogFrame& f);
std::vector<double> log_log_y_ticks(const LogLogFrame& f);
std::string log_tick_label(double v);

}  // namespace skelgi::reference
