#include "util/legend.h"

#include <algorithm>
#include <charconv>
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

LegendLayout legend_layout(std::uint32_t width, Log10Range range, const std::function<float(const std::string&)>& text_width,
                           float pad) {
    LegendLayout out;
    if (!(range.max > range.min)) return out;
    const double span = double(range.max) - double(range.min);
    const auto x_of = [&](double decade) { return float(std::floor((decade - double(range.min)) / span * double(width))); };
    const std::string unit = "W/m^2";
    const float unit_x = float(width) - text_width(unit) - 2.0f * pad;
    if (unit_x < 0.0f) return out;
    out.unit = {unit_x, unit};
    float free_from = 0.0f;  // labels go left to right; each starts after the last one ends
    auto place = [&](float x, std::string s) {
        const float w = text_width(s);
        if (x < free_from || x + w + 2.0f * pad > unit_x) return;
        free_from = x + w + 3.0f * pad;
        out.numbers.push_back({x, std::move(s)});
    };
    const int first = int(std::ceil(range.min)), last = int(std::floor(range.max));
    for (int k = first; k <= last; ++k) place(x_of(k) + 2.0f * pad, legend_number(std::pow(10.0, k)));
    if (first > last) {  // no whole decade inside: label both ends
        place(2.0f * pad, legend_number(std::pow(10.0, double(range.min))));
        const std::string hi = legend_number(std::pow(10.0, double(range.max)));
        place(unit_x - text_width(hi) - 4.0f * pad, hi);
    }
    return out;
}

Result<Log10Range> parse_range(const std::string& text) {
    const std::string bad = "--range '" + text + "': expected MIN,MAX in W/m^2 with 0 < MIN < MAX";
    const std::size_t comma = text.find(',');
    if (comma == std::string::npos) return make_error(bad);
    double v[2] = {0.0, 0.0};
    const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
    for (int i = 0; i < 2; ++i) {
        const char* b = parts[i].data() + (parts[i].starts_with('+') ? 1 : 0);
        const char* e = b + parts[i].size();
        auto [p, ec] = std::from_chars(b, e, v[i]);
        if (parts[i].empty() || ec != std::errc() || p != e || !std::isfinite(v[i])) return make_error(bad);
    }
    if (!(v[0] > 0.0) || !(v[1] > v[0])) return make_error(bad);
    return Log10Range{float(std::log10(v[0])), float(std::log10(v[1]))};
}

int draw_legend_labels(std::vector<std::uint8_t>& rgba8, std::uint32_t width, std::uint32_t height, Log10Range range) {
    const std::uint32_t rows = legend_strip_rows(height);
    if (rows < 9 || rows > height || rgba8.size() < std::size_t(width) * height * 4 || !(range.max > range.min)) return 0;
    const int scale = std::clamp(int(rows - 2) / 7, 1, 4);
    const int y_top = int(height - rows) + (int(rows) - 7 * scale) / 2;
    const LegendLayout layout =
        legend_layout(width, range, [&](const std::string& s) { return float(tiny_text_width(s, scale)); }, float(scale));
    if (layout.unit.text.empty()) return 0;
    draw_tiny_text(rgba8, width, height, int(layout.unit.x), y_top, layout.unit.text, scale);
    for (const LegendText& t : layout.numbers) draw_tiny_text(rgba8, width, height, int(t.x), y_top, t.text, scale);
    return int(layout.numbers.size());
}

}  // namespace skelgi
