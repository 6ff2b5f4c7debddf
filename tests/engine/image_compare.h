// Golden-image comparison (tests only). An image matches its golden when
//   - at most max_failing_fraction of its pixels "fail", a pixel failing when any channel differs by more
//     than pixel_threshold (out of 255), and
//   - no channel anywhere differs by more than max_abs.
// The first rule tolerates a few pixels moving along shadow and silhouette edges (rasterisation or LLVM
// version changes); the second catches a small but wrong region that the fraction would let through.
#pragma once
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

namespace skelgi::vk::test {

struct Tolerance {
    int pixel_threshold = 8;
    double max_failing_fraction = 0.002;
    int max_abs = 96;
};

struct Comparison {
    bool same_size = false;
    std::size_t failing_pixels = 0;
    double failing_fraction = 0.0;
    int max_abs = 0;
    double mean_abs = 0.0;
    std::vector<std::uint8_t> diff_rgba;  // |a - b| x 4 per channel; failing pixels drawn in red

    bool passes(const Tolerance& t) const {
        return same_size && failing_fraction <= t.max_failing_fraction && max_abs <= t.max_abs;
    }
    std::string summary(const Tolerance& t) const {
        if (!same_size) return "image sizes differ";
        return std::to_string(failing_pixels) + " pixels (" + std::to_string(100.0 * failing_fraction) +
               " %, allowed " + std::to_string(100.0 * t.max_failing_fraction) + " %) differ by more than " +
               std::to_string(t.pixel_threshold) + "/255; largest difference " + std::to_string(max_abs) +
               " (allowed " + std::to_string(t.max_abs) + "); mean " + std::to_string(mean_abs);
    }
};

inline Comparison compare_images(std::uint32_t width, std::uint32_t height, const std::vector<std::uint8_t>& expected,
                                 const std::vector<std::uint8_t>& actual, const Tolerance& t) {
    Comparison c;
    const std::size_t pixels = std::size_t(width) * height;
    c.same_size = expected.size() == pixels * 4 && actual.size() == pixels * 4;
    if (!c.same_size) return c;
    c.diff_rgba.assign(pixels * 4, 255);
    double sum = 0.0;
    for (std::size_t p = 0; p < pixels; ++p) {
        int worst = 0;
        for (int ch = 0; ch < 3; ++ch) {
            const int d = std::abs(int(expected[4 * p + ch]) - int(actual[4 * p + ch]));
            worst = std::max(worst, d);
            sum += d;
            c.diff_rgba[4 * p + ch] = std::uint8_t(std::min(255, 4 * d));
        }
        c.max_abs = std::max(c.max_abs, worst);
        if (worst > t.pixel_threshold) {
            ++c.failing_pixels;
            c.diff_rgba[4 * p] = 255;
            c.diff_rgba[4 * p + 1] = 0;
            c.diff_rgba[4 * p + 2] = 0;
        }
    }
    c.failing_fraction = double(c.failing_pixels) / double(pixels);
    c.mean_abs = sum / double(pixels * 3);
    return c;
}

}  // namespace skelgi::vk::test
