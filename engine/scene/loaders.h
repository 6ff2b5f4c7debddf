// Internal to skelgi_scene: one entry point per format; load_scene (scene.cpp) dispatches and validates.
#pragma once
#include <filesystem>
#include <string>

#include "engine/scene/scene.h"

namespace skelgi {

Result<Scene> load_builtin(const std::string& spec);
Result<Scene> load_obj(const std::filesystem::path& file, const LoadOptions& options);
Result<Scene> load_gltf(const std::filesystem::path& file, const LoadOptions& options);
Result<Scene> load_json_scene(const std::filesystem::path& file, const LoadOptions& options);

// Checks what every loader must guarantee (finite positions, indices in range, unit normals of the right
// size, valid material indices, at least one and at most max_triangles triangles) and fills in missing
// normals. `subject` names the file in the error.
Status finalize_scene(Scene& scene, const LoadOptions& options, const std::string& subject);

}  // namespace skelgi
