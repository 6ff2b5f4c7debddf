#include "engine/scene/io.h"

#include <fstream>
#include <limits>

#include <fmt/core.h>
#include <stb/stb_image.h>

namespace skelgi {

namespace fs = std::filesystem;

Result<fs::path> resolve_path(const fs::path& folder, const fs::path& root, const std::string& reference,
                              bool allow_outside, const std::string& subject) {
    if (reference.empty()) return make_error(fmt::format("{}: empty file path", subject));
    if (reference.find('\0') != std::string::npos)
        return make_error(fmt::format("{}: file path contains a NUL byte", subject));
    const fs::path ref(reference);
    if (ref.is_absolute() && !allow_outside)
        return make_error(fmt::format("{}: absolute path '{}' refused (allow outside paths to load it)", subject, reference));
    const fs::path joined = ref.is_absolute() ? ref : folder / ref;
    if (allow_outside) return joined.lexically_normal();
    // weakly_canonical follows symbolic links, so a link inside the root cannot point outside it.
    std::error_code ec;
    const fs::path full = fs::weakly_canonical(joined, ec);
    const fs::path base = fs::weakly_canonical(root, ec);
    if (ec) return make_error(fmt::format("{}: cannot resolve path '{}': {}", subject, reference, ec.message()));
    const fs::path rel = full.lexically_relative(base);
    if (rel.empty() || *rel.begin() == "..")
        return make_error(fmt::format("{}: path '{}' leaves the folder {} (allow outside paths to load it)", subject,
                                      reference, base.string()));
    return full;
}

Result<std::string> read_file(const fs::path& file, const std::string& subject) {
    std::error_code ec;
    if (!fs::exists(file, ec)) return make_error(fmt::format("{}: file {} not found", subject, file.string()));
    if (!fs::is_regular_file(file, ec)) return make_error(fmt::format("{}: {} is not a regular file", subject, file.string()));
    const std::uintmax_t size = fs::file_size(file, ec);
    if (ec) return make_error(fmt::format("{}: cannot read {}: {}", subject, file.string(), ec.message()));
    if (size > kMaxFileBytes)
        return make_error(fmt::format("{}: {} is {} bytes (more than the {} a scene file may have)", subject,
                                      file.string(), size, kMaxFileBytes));
    std::ifstream in(file, std::ios::binary);
    if (!in) return make_error(fmt::format("{}: cannot open {}", subject, file.string()));
    std::string bytes(size, '\0');
    in.read(bytes.data(), std::streamsize(size));
    if (in.gcount() != std::streamsize(size)) return make_error(fmt::format("{}: cannot read {}", subject, file.string()));
    return bytes;
}

Result<Texture> decode_image(std::span<const unsigned char> bytes, const std::string& name, int max_texture_size,
                             const std::string& subject, bool* over_limit) {
    if (over_limit) *over_limit = bytes.size() > std::size_t(std::numeric_limits<int>::max());
    if (bytes.size() > std::size_t(std::numeric_limits<int>::max()))
        return make_error(fmt::format("{}: image '{}' is too large to decode", subject, name));
    int w = 0, h = 0, channels = 0;
    const int size = int(bytes.size());
    if (!stbi_info_from_memory(bytes.data(), size, &w, &h, &channels))
        return make_error(fmt::format("{}: image '{}' cannot be decoded ({})", subject, name, stbi_failure_reason()));
    if (w <= 0 || h <= 0) return make_error(fmt::format("{}: image '{}' cannot be decoded (no pixels)", subject, name));
    if (w > max_texture_size || h > max_texture_size) {
        if (over_limit) *over_limit = true;
        return make_error(fmt::format("{}: image '{}' is {}x{} (max_texture_size is {} per side)", subject, name, w, h,
                                      max_texture_size));
    }
    unsigned char* pixels = stbi_load_from_memory(bytes.data(), size, &w, &h, &channels, 4);
    if (!pixels)
        return make_error(fmt::format("{}: image '{}' cannot be decoded ({})", subject, name, stbi_failure_reason()));
    Texture t;
    t.name = name;
    t.width = w;
    t.height = h;
    t.rgba8.assign(pixels, pixels + std::size_t(w) * std::size_t(h) * 4);
    stbi_image_free(pixels);
    return t;
}

Result<int> load_texture_file(Scene& scene, const fs::path& file, const LoadOptions& options, const std::string& subject) {
    const std::string name = file.string();
    for (std::size_t i = 0; i < scene.textures.size(); ++i)
        if (scene.textures[i].name == name) return int(i);
    Result<std::string> bytes = read_file(file, subject);
    if (!bytes) return bytes.error();
    Result<Texture> t = decode_image(
        std::span(reinterpret_cast<const unsigned char*>(bytes->data()), bytes->size()), name, options.max_texture_size, subject);
    if (!t) return t.error();
    scene.textures.push_back(std::move(*t));
    return int(scene.textures.size() - 1);
}

}  // namespace skelgi
