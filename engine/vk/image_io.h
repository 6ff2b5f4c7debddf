// Image files: PNG (8-bit RGBA, through stb) and PFM (float RGB) encoding, and PNG decoding for tests.
#pragma once
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "util/result.h"

namespace skelgi::vk {

struct Rgba8Image {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgba;  // row 0 at the top
};

// Encodes rgba (width * height * 4 bytes, row 0 at the top) as PNG bytes.
Result<std::vector<unsigned char>> encode_png(std::uint32_t width, std::uint32_t height, std::span<const std::uint8_t> rgba);
// Portable float map ("PF", little-endian, rows stored bottom to top as the format requires).
std::vector<unsigned char> encode_pfm(std::uint32_t width, std::uint32_t height, std::span<const float> rgb);
// Reads a PNG (any channel count, converted to RGBA).
Result<Rgba8Image> read_png(const std::filesystem::path& path);

}  // namespace skelgi::vk
