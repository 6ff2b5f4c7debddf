#include "skeleton/heuristics_lights.h"

#include <chrono>
#include <cmath>

#include "util/timing.h"

namespace skelgi {

Result<NodeIrradiance> node_values(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                   const LightSource& source, const HeuristicSettings& settings,
                                   const NodeIrradiance* previous) {
    switch (settings.heuristic) {
        case Heuristic::Backward: return backward_irradiance(graph, grid, table, source);
        case Heuristic::Forward: return forward_irradiance(graph, grid, table, source, settings.forward);
        case Heuristic::Reflective:
            if (settings.reflectivity == nullptr) return make_error("reflective heuristic: no per-node reflectivity given");
            return reflective_irradiance(graph, table, source, backward_chain(graph, grid, table), *settings.reflectivity);
        case Heuristic::Transport:
            if (!settings.transport) return make_error("transport: no region transfers built for this geometry");
            return settings.transport(table, source, previous);
    }
    return make_error("unknown heuristic");
}

namespace {

Result<LitLight> light_with(Result<LightTable> table, double table_ms, const SkeletonGraph& graph,
                            const VoxelGrid& grid, const LightSource& source, const HeuristicSettings& settings) {
    if (!table) return table.error();
    LitLight lit;
    lit.source = source;
    lit.table = std::move(*table);
    lit.table_ms = table_ms;
    const auto t0 = std::chrono::steady_clock::now();
    Result<NodeIrradiance> values = node_values(graph, grid, lit.table, source, settings);
    if (!values) return values.error();
    lit.irradiance = std::move(*values);
    if (settings.heuristic == Heuristic::Transport)
        lit.indirect = lit.irradiance;  // the transport's term is the indirect light itself
    else if (settings.bounce)
        lit.indirect = indirect_share(*settings.bounce, graph, grid, lit.table, lit.irradiance);
    lit.heuristic_ms = ms_since(t0);
    return lit;
}

}  // namespace

Result<LitLight> light_skeleton(const Skeleton& skeleton, const VoxelGrid& grid, const LightSource& source,
                                const HeuristicSettings& settings) {
    if (settings.heuristic == Heuristic::Reflective && settings.reflectivity == nullptr)
        return make_error("reflective heuristic: no per-node reflectivity given");
    if (settings.heuristic == Heuristic::Transport && !settings.transport)
        return make_error("transport: no region transfers built for this geometry");
    const auto t0 = std::chrono::steady_clock::now();
    Result<LightTable> table = build_light_table(skeleton, grid, source, settings.placement);
    return light_with(std::move(table), ms_since(t0), skeleton.graph, grid, source, settings);
}

Result<LitLight> light_skeleton(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                const LightSource& source, const HeuristicSettings& settings) {
    if (settings.heuristic == Heuristic::Reflective && settings.reflectivity == nullptr)
        return make_error("reflective heuristic: no per-node reflectivity given");
    const auto t0 = std::chrono::steady_clock::now();
    Result<LightTable> table = build_light_table(graph, grid, map, source, settings.placement);
    return light_with(std::move(table), ms_since(t0), graph, grid, source, settings);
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
