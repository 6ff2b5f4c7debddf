#include "engine/vk/image_io.h"

#include <cstring>
#include <string>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

namespace skelgi::vk {

Result<std::vector<unsigned char>> encode_png(std::uint32_t width, std::uint32_t height, std::span<const std::uint8_t> rgba) {
    if (width == 0 || height == 0 || rgba.size() != std::size_t(width) * height * 4)
        return make_error("png: pixel data does not match " + std::to_string(width) + "x" + std::to_string(height));
    std::vector<unsigned char> out;
    auto append = [](void* context, void* data, int size) {
        auto* bytes = static_cast<std::vector<unsigned char>*>(context);
        const auto* p = static_cast<const unsigned char*>(data);
        bytes->insert(bytes->end(), p, p + size);
    };
    if (!stbi_write_png_to_func(append, &out, int(width), int(height), 4, rgba.data(), int(width * 4)))
        return make_error("png: encoding failed");
    return out;
}

std::vector<unsigned char> encode_pfm(std::uint32_t width, std::uint32_t height, std::span<const float> rgb) {
    // A negative scale marks little-endian samples (the host order here).
    const std::string header = "PF\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1.0\n";
    std::vector<unsigned char> out(header.begin(), header.end());
    const std::size_t row_bytes = std::size_t(width) * 3 * sizeof(float);
    out.resize(header.size() + row_bytes * height);
    for (std::uint32_t y = 0; y < height; ++y)
        std::memcpy(out.data() + header.size() + row_bytes * y, rgb.data() + std::size_t(height - 1 - y) * width * 3, row_bytes);
    return out;
}

Result<Rgba8Image> read_png(const std::filesystem::path& path) {
    int w = 0, h = 0, channels = 0;
    stbi_uc* data = stbi_load(path.c_str(), &w, &h, &channels, 4);
    if (!data) return make_error(path.string() + ": cannot read PNG: " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown"));
    Rgba8Image img;
    img.width = std::uint32_t(w);
    img.height = std::uint32_t(h);
    img.rgba.assign(data, data + std::size_t(w) * std::size_t(h) * 4);
    stbi_image_free(data);
    return img;
}

}  // namespace skelgi::vk
