#include "reference/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

namespace skelgi::reference {

namespace {

std::string escape(const std::string& s) {
    std::string out;
    for (char c : s) {
        if (c == '<') out += "&lt;";
        else if (c == '>') out += "&gt;";
        else if (c == '&') out += "&amp;";
        else out += c;
    }
    return out;
}

bool plottable(double x, double y) { return x > 0 && y > 0 && std::isfinite(x) && std::isfinite(y); }

}  // namespace

double LogLogFrame::px(double x) const { return left + (std::log10(x) - lx0) / (lx1 - lx0) * pw; }
double LogLogFrame::py(double y) const { return top + ph - (std::log10(y) - ly0) / (ly1 - ly0) * ph; }

LogLogFrame log_log_frame(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
    double x0 = std::numeric_limits<double>::max(), x1 = 0, y0 = std::numeric_limits<double>::max(), y1 = 0;
    for (const PlotSeries& s : series)
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!plottable(s.x[i], s.y[i])) continue;
            x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
            y0 = std::min(y0, s.y[i]), y1 = std::max(y1, s.y[i]);
        }
    if (x1 <= 0) x0 = 1, x1 = 10, y0 = 1, y1 = 10;
    LogLogFrame f;
    f.lx0 = std::floor(std::log10(x0));
    f.lx1 = std::max(f.lx0 + 1, std::ceil(std::log10(x1)));
    f.ly0 = std::floor(std::log10(y0) * 4) / 4;
    f.ly1 = std::max(f.ly0 + 0.25, std::ceil(std::log10(y1) * 4) / 4);
    f.pw = spec.width - f.left - f.right;
    f.ph = spec.height - f.top - f.bottom;
    return f;
}

const char* plot_colour(std::size_t k) {
    // Okabe and Ito (2008), then greys.
    static const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00",
                                     "#56B4E9", "#000000", "#F0E442", "#777777", "#AAAAAA"};
    return kColours[k % (sizeof(kColours) / sizeof(kColours[0]))];
}

std::vector<double> log_log_x_ticks(const LogLogFrame& f) {
    std::vector<double> out;
    for (double d = f.lx0; d <= f.lx1 + 1e-9; d += 1.0) out.push_back(std::pow(10.0, d));
    return out;
}

std::vector<double> log_log_y_ticks(const LogLogFrame& f) {
    // 1, 2 and 5 per decade; a range under half a decade (errors of 1.0-1.8) gets finer steps so that it
    // has at least three ticks.
    static const std::vector<double> kCoarse = {1.0, 2.0, 5.0}, kFine = {1.0, 1.1, 1.2, 1.3, 1.5, 2.0, 3.0, 5.0, 7.0};
    std::vector<double> out;
    for (const std::vector<double>* steps : {&kCoarse, &kFine}) {
        out.clear();
        for (double d = std::floor(f.ly0); d <= f.ly1; d += 1.0)
            for (double m : *steps) {
                const double v = m * std::pow(10.0, d);
                if (std::log10(v) < f.ly0 - 1e-9 || std::log10(v) > f.ly1 + 1e-9) continue;
                out.push_back(v);
            }
        if (out.size() >= 3) break;
    }
    return out;
}

std::string log_tick_label(double v) {
    if (v >= 1e4 || v < 1e-2) return fmt::format("1e{}", int(std::lround(std::log10(v))));
    return fmt::format("{:g}", v);
}

std::string log_log_svg(const PlotSpec& spec, const std::vector<PlotSeries>& series) {
    const LogLogFrame f = log_log_frame(spec, series);
    const double left = f.left, top = f.top, pw = f.pw, ph = f.ph;

    std::string svg = fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{}\" height=\"{}\" font-family=\"sans-serif\" "
        "font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n",
        spec.width, spec.height);
    svg += fmt::format("<text x=\"{}\" y=\"24\" font-size=\"15\" text-anchor=\"middle\">{}</text>\n", left + pw / 2,
                       escape(spec.title));
    // Grid and ticks.
    for (double v : log_log_x_ticks(f)) {
        const double x = f.px(v);
        svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>\n", x, top, x, top + ph);
        svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", x, top + ph + 18,
                           log_tick_label(v));
    }
    for (double v : log_log_y_ticks(f)) {
        const double y = f.py(v);
        svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"#ddd\"/>\n", left, y, left + pw, y);
        svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"end\">{:g}</text>\n", left - 6, y + 4, v);
    }
    svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"black\"/>\n", left, top, pw, ph);
    svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" text-anchor=\"middle\">{}</text>\n", left + pw / 2,
                       double(spec.height) - 15, escape(spec.x_label));
    svg += fmt::format("<text transform=\"translate(20,{:.1f}) rotate(-90)\" text-anchor=\"middle\">{}</text>\n",
                       top + ph / 2, escape(spec.y_label));
    // Series.
    for (std::size_t k = 0; k < series.size(); ++k) {
        const PlotSeries& s = series[k];
        const char* colour = plot_colour(k);
        std::string pts;
        std::string marks;
        for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
            if (!plottable(s.x[i], s.y[i])) continue;
            pts += fmt::format("{:.1f},{:.1f} ", f.px(s.x[i]), f.py(s.y[i]));
            marks += fmt::format("<circle cx=\"{:.1f}\" cy=\"{:.1f}\" r=\"3\" fill=\"{}\"/>\n", f.px(s.x[i]), f.py(s.y[i]), colour);
            if (i < s.labels.size() && !s.labels[i].empty())
                marks += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\" font-size=\"9\" fill=\"{}\">{}</text>\n",
                                     f.px(s.x[i]) + 4, f.py(s.y[i]) - 4, colour, escape(s.labels[i]));
        }
        svg += fmt::format("<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\"/>\n", pts, colour);
        svg += marks;
        const double ly = top + 10 + 18.0 * double(k);
        svg += fmt::format("<line x1=\"{:.1f}\" y1=\"{:.1f}\" x2=\"{:.1f}\" y2=\"{:.1f}\" stroke=\"{}\" stroke-width=\"2\"/>\n",
                           left + pw + 15, ly, left + pw + 40, ly, colour);
        svg += fmt::format("<text x=\"{:.1f}\" y=\"{:.1f}\">{}</text>\n", left + pw + 46, ly + 4, escape(s.name));
    }
    svg += "</svg>\n";
    return svg;
}

}  // namespace skelgi::reference
