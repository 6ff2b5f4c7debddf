// File access shared by the loaders: paths confined to a root, bounded reads, image decoding with limits.
#pragma once
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>

#include "engine/scene/scene.h"

namespace skelgi {

// Largest scene or data file a loader reads: far above any real scene here, low enough that a hostile
// size cannot exhaust memory.
inline constexpr std::uintmax_t kMaxFileBytes = std::uintmax_t(2) << 30;

// Resolves `reference` (as written in `subject`) against `folder`. Unless `allow_outside`, refuses absolute
// paths and paths whose normalised form (symbolic links followed) leaves `root`.
Result<std::filesystem::path> resolve_path(const std::filesystem::path& folder, const std::filesystem::path& root,
                                           const std::string& reference, bool allow_outside,
                                           const std::string& subject);

Result<std::string> read_file(const std::filesystem::path& file, const std::string& subject);

// Decodes a PNG/JPEG/... (stb_image) to sRGB rgba8, refusing images larger than max_texture_size per side
// before allocating their pixels. On failure, *over_limit (when given) says whether the image was refused
// for its size (a limit) rather than for bytes stb_image cannot decode.
Result<Texture> decode_image(std::span<const unsigned char> bytes, const std::string& name, int max_texture_size,
                             const std::string& subject, bool* over_limit = nullptr);

// Loads an image file once per scene (by resolved path) and returns its index in scene.textures.
Result<int> load_texture_file(Scene& scene, const std::filesystem::path& file, const LoadOptions& options,
                              const std::string& subject);

}  // namespace skelgi
