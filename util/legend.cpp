#include "util/legend.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "util/tiny_font.h"

namespace skelgi {

Log10Range percentile_range(std::span<const float> values, std::size_t stride) {
    std::vector<float> logs;
    if (stride >= 3)
        for (std::size_t i = 0; i + 2 < values.size(); i += stride) {
            const float mean = (values[i] + values[i + 1] + values[i + 2]) / 3.0f;
            if (mean > 0.0f && std::isfinite(mean)) logs.push_back(std::log10(mean));
        }
    if (logs.empty()) return {};
    const auto at = [&](double q) {
        const std::size_t k = std::min(logs.size() - 1, std::size_t(q * double(logs.size() - 1) + 0.5));
        std::nth_element(logs.begin(), logs.begin() + std::ptrdiff_t(k), logs.end());
        return logs[k];
    };
    Log10Range r{at(0.02), at(0.98)};
    if (r.max - r.min < 1.0f) {
        const float mid = 0.5f * (r.min + r.max);
        r = {mid - 0.5f, mid + 0.5f};
    }
    return r;
}

std::string legend_number(double value) {
    const double d = std::log10(value);
    char buf[32];
    if (std::abs(d - std::round(d)) < 1e-4) {
        const int k = int(std::lround(d));
        if (k >= 0 && k <= 4) std::snprintf(buf, sizeof buf, "%.0f", std::pow(10.0, k));
        else if (k < 0 && k >= -3) std::snprintf(buf, sizeof buf, "%.*f", -k, std::pow(10.0, k));
        else std::snprintf(buf, sizeof buf, "1e%d", k);
    } else {
        std::snprintf(buf, sizeof buf, "%.2g", value);
    }
    return buf;
}

int draw_legend_labels(std::vector<std::uint8_t>& rgba8, std::uint32_t width, std::uint32_t height, Log10Range range) {
    const std::uint32_t rows = legend_strip_rows(height);
    if (rows < 9 || rows > height || rgba8.size() < std::size_t(width) * height * 4 || !(range.max > range.min)) return 0;
    const int scale = std::clamp(int(rows - 2) / 7, 1, 4);
    const int y_top = int(height - rows) + (int(rows) - 7 * scale) / 2;
    const double span = double(range.max) - double(range.min);
    const auto x_of = [&](double decade) { return (decade - double(range.min)) / span * double(width); };
    const std::string unit = "W/m^2";
    const int unit_x = int(width) - tiny_text_width(unit, scale) - 2 * scale;
    if (unit_x < 0) return 0;
    draw_tiny_text(rgba8, width, height, unit_x, y_top, unit, scale);
    int drawn = 0, free_from = 0;  // labels go left to right; each starts after the last one ends
    auto place = [&](int x, const std::string& s) {
        const int w = tiny_text_width(s, scale);
        if (x < free_from || x + w + 2 * scale > unit_x) return;
        draw_tiny_text(rgba8, width, height, x, y_top, s, scale);
        free_from = x + w + 3 * scale;
        ++drawn;
    };
    const int first = int(std::ceil(range.min)), last = int(std::floor(range.max));
    for (int k = first; k <= last; ++k) place(int(std::floor(x_of(k))) + 2 * scale, legend_number(std::pow(10.0, k)));
    if (first > last) {  // no whole decade inside: label both ends
        place(2 * scale, legend_number(std::pow(10.0, double(range.min))));
        const std::string hi = legend_number(std::pow(10.0, double(range.max)));
        place(unit_x - tiny_text_width(hi, scale) - 4 * scale, hi);
    }
    return drawn;
}

}  // namespace skelgi
