#include "skeleton/reflectivity.h"

#include <algorithm>
#include <cmath>

#include "skeleton/graph.h"

namespace skelgi {
namespace {

// Squared cosines to the six axes; they sum to 1 for a unit vector, so a sample's weight is shared, not
// duplicated, and a direction's blend is a convex combination.
std::array<double, 6> axis_weights(glm::dvec3 d) {
    const double len = glm::length(d);
    if (!(len > 0.0) || !std::isfinite(len)) return {0, 0, 0, 0, 0, 0};
    d /= len;
    auto pos = [](double v) { return v > 0.0 ? v * v : 0.0; };
    return {pos(d.x), pos(-d.x), pos(d.y), pos(-d.y), pos(d.z), pos(-d.z)};
}

glm::dvec3 clamp01(glm::dvec3 v) { return glm::clamp(v, glm::dvec3(0.0), glm::dvec3(1.0)); }

glm::dvec3 scene_fallback(const NodeReflectivity& r) {
    return r.scene_weight_sum > 0.0 ? clamp01(r.scene_albedo_sum / r.scene_weight_sum) : glm::dvec3(0.0);
}

}  // namespace

NodeReflectivity make_node_reflectivity(std::uint32_t node_count) {
    NodeReflectivity r;
    r.albedo_sum.assign(node_count, {});
    r.weight_sum.assign(node_count, {});
    for (auto& a : r.albedo_sum) a.fill(glm::dvec3(0.0));
    for (auto& w : r.weight_sum) w.fill(0.0);
    return r;
}

void add_surface_sample(NodeReflectivity& r, std::uint32_t node, glm::dvec3 normal, glm::dvec3 albedo, double area) {
    if (!(area > 0.0) || !std::isfinite(area)) return;
    albedo = clamp01(albedo);
    if (!std::isfinite(albedo.x + albedo.y + albedo.z)) return;
    r.scene_albedo_sum += albedo * area;
    r.scene_weight_sum += area;
    if (node == kNoNode || node >= r.albedo_sum.size()) return;
    const std::array<double, 6> w = axis_weights(normal);
    for (int i = 0; i < 6; ++i) {
        r.albedo_sum[node][i] += albedo * (area * w[i]);
        r.weight_sum[node][i] += area * w[i];
    }
}

glm::dvec3 mean_reflectivity(const NodeReflectivity& r, std::uint32_t node) {
    if (node >= r.albedo_sum.size()) return scene_fallback(r);
    glm::dvec3 a(0.0);
    double w = 0.0;
    for (int i = 0; i < 6; ++i) {
        a += r.albedo_sum[node][i];
        w += r.weight_sum[node][i];
    }
    return w > 0.0 ? clamp01(a / w) : scene_fallback(r);
}

glm::dvec3 oriented_reflectivity(const NodeReflectivity& r, std::uint32_t node, glm::dvec3 facing) {
    if (node >= r.albedo_sum.size()) return scene_fallback(r);
    const std::array<double, 6> f = axis_weights(facing);
    glm::dvec3 a(0.0);
    double w = 0.0;
    for (int i = 0; i < 6; ++i) {
        if (f[i] <= 0.0 || r.weight_sum[node][i] <= 0.0) continue;
        a += f[i] * (r.albedo_sum[node][i] / r.weight_sum[node][i]);
        w += f[i];
    }
    return w > 0.0 ? clamp01(a / w) : mean_reflectivity(r, node);
}

}  // namespace skelgi
