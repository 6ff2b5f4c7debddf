// Per-node average oriented reflectivity (the poster's proposed fix for its heuristics' blindness to
// surface colour). Surface samples around a node are binned by the axis their normal faces (an "ambient
// cube"), so a node can answer "how reflective are the surfaces facing direction d here".
// The Scene-dependent sampling lives in tools/skelgi; this is only the per-node math.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace skelgi {

struct NodeReflectivity {
    // Per node and per axis direction (+x, -x, +y, -y, +z, -z): sum of area * w * albedo and of area * w,
    // w = max(0, normal . axis)^2 (the squared weights of a direction over the six axes sum to 1).
    std::vector<std::array<glm::dvec3, 6>> albedo_sum;
    std::vector<std::array<double, 6>> weight_sum;
    glm::dvec3 scene_albedo_sum{0.0};  // over every sample: the fallback for nodes no surface maps to
    double scene_weight_sum = 0.0;
};

NodeReflectivity make_node_reflectivity(std::uint32_t node_count);

// Adds one surface sample (unit normal, linear albedo in [0,1], the area it stands for) to `node`.
// Samples with node == kNoNode count only toward the scene fallback.
void add_surface_sample(NodeReflectivity& r, std::uint32_t node, glm::dvec3 normal, glm::dvec3 albedo, double area);

// Average albedo of the surfaces around `node` whose normals face `facing` (unit), blending the six
// bins with the squared direction cosines. Falls back to the node's all-direction average, then to the
// scene average, then to 0 when nothing at all was sampled. Always finite, in [0,1].
glm::dvec3 oriented_reflectivity(const NodeReflectivity& r, std::uint32_t node, glm::dvec3 facing);

// Area-weighted average albedo around a node over all orientations (same fallbacks).
glm::dvec3 mean_reflectivity(const NodeReflectivity& r, std::uint32_t node);

}  // namespace skelgi
