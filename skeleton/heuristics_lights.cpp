#include "heuristics_lights.h"

#include <chrono>
#include <cmath>

namespace skelgi {
namespace {

double ms_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

Result<LitLight> light_skeleton(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                const LightSource& source, const HeuristicSettings& settings) {
    if (settings.heuristic == Heuristic::Reflective && settings.reflectivity == nullptr)
        return make_error("reflective heuristic: no per-node reflectivity given");
    LitLight lit;
    lit.source = source;
    auto t0 = std::chrono::steady_clock::now();
    auto table = build_light_table(graph, grid, map, source, settings.placement);
    if (!table) return table.error();
    lit.table = std::move(*table);
    lit.table_ms = ms_since(t0);
    t0 = std::chrono::steady_clock::now();
    switch (settings.heuristic) {
        case Heuristic::Backward:
            lit.irradiance = backward_irradiance(graph, grid, lit.table, source);
            break;
        case Heuristic::Forward:
            lit.irradiance = forward_irradiance(graph, grid, lit.table, source, settings.forward);
            break;
        case Heuristic::Reflective:
            lit.irradiance = reflective_irradiance(graph, lit.table, source, backward_chain(graph, grid, lit.table),
                                                   *settings.reflectivity);
            break;
    }
    lit.heuristic_ms = ms_since(t0);
    return lit;
}

NodeIrradiance total_irradiance(std::span<const LitLight> lights, std::uint32_t node_count) {
    std::vector<glm::dvec3> sum(node_count, glm::dvec3(0.0)), dir(node_count, glm::dvec3(0.0));
    for (const LitLight& l : lights) {
        if (l.irradiance.irradiance.size() != node_count) continue;
        for (std::uint32_t n = 0; n < node_count; ++n) {
            const glm::dvec3 e(l.irradiance.irradiance[n]);
            sum[n] += e;
            dir[n] += glm::dvec3(l.irradiance.direction[n]) * (e.x + e.y + e.z);
        }
    }
    NodeIrradiance out;
    out.irradiance.resize(node_count);
    out.direction.resize(node_count);
    for (std::uint32_t n = 0; n < node_count; ++n) {
        out.irradiance[n] = glm::vec3(sum[n]);
        const double len = glm::length(dir[n]);
        out.direction[n] = len > 0.0 && std::isfinite(len) ? glm::vec3(dir[n] / len) : glm::vec3(0.0f);
    }
    return out;
}

}  // namespace skelgi
