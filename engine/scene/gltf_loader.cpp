// Temporary until the glTF loader lands (this session): a clear error instead of a link failure.
#include <fmt/core.h>

#include "scene/loaders.h"

namespace skelgi {

Result<Scene> load_gltf(const std::filesystem::path& file, const LoadOptions&) {
    return make_error(fmt::format("{}: glTF loading is not available yet", file.string()));
}

}  // namespace skelgi
