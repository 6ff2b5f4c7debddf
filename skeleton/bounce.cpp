#include "skeleton/bounce.h"

#include <algorithm>
#include <cmath>

#include "skeleton/visibility.h"
#include "util/config.h"

namespace skelgi {

double sky_fraction(const VoxelGrid& grid, glm::dvec3 p) {
    const double reach = past_grid(grid);  // parts of a segment outside the grid count as void
    constexpr double kGolden = 2.399963229728653;  // pi (3 - sqrt 5)
    int open = 0;
    for (int i = 0; i < kSkyDirections; ++i) {
        const double z = 1.0 - (2.0 * i + 1.0) / kSkyDirections, r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const glm::dvec3 d(r * std::cos(kGolden * i), z, r * std::sin(kGolden * i));  // z: up the y axis
        open += segment_visible(grid, p, p + reach * d) ? 1 : 0;
    }
    return double(open) / kSkyDirections;
}

BounceGather bounce_gather(const SkeletonGraph& graph, const VoxelGrid& grid, const NodeReflectivity& reflectivity) {
    const std::uint32_t n = graph.node_count();
    std::vector<double> area(n, 0.0);
    double total = 0.0;
    std::uint32_t sampled = 0;
    for (std::uint32_t k = 0; k < n && k < reflectivity.weight_sum.size(); ++k) {
        for (double w : reflectivity.weight_sum[k]) area[k] += w;
        total += area[k];
        sampled += area[k] > 0.0 ? 1u : 0u;
    }
    const double fallback = sampled > 0 ? total / double(sampled) : 1.0;
    for (double& a : area)
        if (!(a > 0.0)) a = fallback;

    std::vector<double> node_sky(n);
    for (std::uint32_t k = 0; k < n; ++k) node_sky[k] = sky_fraction(grid, graph.position[k]);

    BounceGather g;
    g.offset.reserve(std::size_t(n) + 1);
    g.gain.resize(n);
    g.sky.resize(n);
    g.offset.push_back(0);
    const double rho_max = config::kMaxEnclosureAlbedo;
    for (std::uint32_t k = 0; k < n; ++k) {
        const std::size_t first = g.node.size();
        g.node.push_back(k);
        g.weight.push_back(area[k]);
        for (std::uint32_t e = graph.adjacency_offset[k]; e < graph.adjacency_offset[k + 1]; ++e) {
            const std::uint32_t m = graph.adjacency[e];
            if (m == k || std::find(g.node.begin() + std::ptrdiff_t(first), g.node.end(), m) != g.node.end()) continue;
            if (!segment_visible(grid, graph.position[k], graph.position[m])) continue;
            g.node.push_back(m);
            g.weight.push_back(area[m]);
        }
        double sum = 0.0;
        for (std::size_t i = first; i < g.node.size(); ++i) sum += g.weight[i];
        glm::dvec3 rho(0.0);
        double sky = 0.0;
        for (std::size_t i = first; i < g.node.size(); ++i) {
            g.weight[i] /= sum;
            rho += g.weight[i] * mean_reflectivity(reflectivity, g.node[i]);
            sky += g.weight[i] * node_sky[g.node[i]];
        }
        g.sky[k] = std::clamp(sky, 0.0, 1.0);
        rho = glm::min(rho, glm::dvec3(rho_max)) * (1.0 - g.sky[k]);  // what each bounce keeps
        g.gain[k] = rho / (glm::dvec3(1.0) - rho);
        g.offset.push_back(std::uint32_t(g.node.size()));
    }
    return g;
}

NodeIrradiance indirect_share(const BounceGather& g, const SkeletonGraph& graph, const VoxelGrid& grid,
                              const LightTable& table, const NodeIrradiance& values) {
    const std::size_t n = g.gain.size();
    NodeIrradiance out;
    out.irradiance.assign(n, glm::vec3(0.0f));
    out.direction.assign(n, glm::vec3(0.0f));
    if (values.irradiance.size() != n || graph.node_count() != n || table.distance.size() != n) return out;
    if (values.direction.size() == n) out.direction = values.direction;  // where the light comes from, for display
    std::vector<std::uint8_t> sees(n, 0);
    for (std::size_t k = 0; k < n; ++k)
        sees[k] = table.distance[k] < kUnreachable && values.irradiance[k] != glm::vec3(0.0f) &&
                  sees_light(table, grid, graph.position[k]);
    for (std::size_t k = 0; k < n; ++k) {
        glm::dvec3 mean(0.0);
        for (std::uint32_t i = g.offset[k]; i < g.offset[k + 1]; ++i)
            if (sees[g.node[i]]) mean += g.weight[i] * glm::dvec3(values.irradiance[g.node[i]]);
        glm::dvec3 e = g.gain[k] * mean;
        // Light reaching a node that does not see the light has reflected at least once on its way: its
        // enclosure's albedo once (rho = gain / (1 + gain)).
        if (!sees[k]) e = glm::max(e, g.gain[k] / (glm::dvec3(1.0) + g.gain[k]) * glm::dvec3(values.irradiance[k]));
        out.irradiance[k] = glm::vec3(e);
    }
    return out;
}

}  // namespace skelgi
