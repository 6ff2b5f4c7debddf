// Temporary until the file loaders land (this session): a clear error instead of a link failure.
#include <fmt/core.h>

#include "scene/loaders.h"

namespace skelgi {

Result<Scene> load_obj(const std::filesystem::path& file, const LoadOptions&) {
    return make_error(fmt::format("{}: OBJ loading is not available yet", file.string()));
}
Result<Scene> load_gltf(const std::filesystem::path& file, const LoadOptions&) {
    return make_error(fmt::format("{}: glTF loading is not available yet", file.string()));
}
Result<Scene> load_json_scene(const std::filesystem::path& file, const LoadOptions&) {
    return make_error(fmt::format("{}: JSON scene loading is not available yet", file.string()));
}

}  // namespace skelgi
