// A small log-log line plot written as SVG text: the sweep's error-versus-time picture, with no
// plotting library to install.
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

}  // namespace skelgi::reference
