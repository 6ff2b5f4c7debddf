// Colour encoding shared by every image writer (the GPU's tonemap pass has its GLSL twin in shaders/tonemap.frag).
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>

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

}  // namespace skelgi
