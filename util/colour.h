// Colour encoding shared by every image writer (the GPU's tonemap pass has its GLSL twin in shaders/tonemap.frag).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

namespace skelgi {

// Linear [0, 1] to the sRGB transfer curve (IEC 61966-2-1), clamped; float or double, computed in that type.
template <class T>
T srgb_encode(T c) {
    c = std::clamp(c, T(0), T(1));
    return c <= T(0.0031308) ? c * T(12.92) : T(1.055) * std::pow(c, T(1) / T(2.4)) - T(0.055);
}

// [0, 1] to an 8-bit channel, rounded to nearest, clamped.
template <class T>
std::uint8_t to_unorm8(T v) {
    return std::uint8_t(std::lround(std::clamp(v, T(0), T(1)) * T(255)));
}

// Linear RGB of an error of log2(estimate / reference) stops in the error maps (compare --pixels, icache):
// white at 0, to blue at -3 stops (too dark) and to red at +3 (too bright), clamped beyond.
inline glm::vec3 error_colour(double log2_error) {
    const float t = float(std::clamp(log2_error / 3.0, -1.0, 1.0));
    const glm::vec3 white(1.0f), blue(0.1f, 0.3f, 1.0f), red(1.0f, 0.15f, 0.0f);
    return t < 0.0f ? glm::mix(white, blue, -t) : glm::mix(white, red, t);
}

}  // namespace skelgi
