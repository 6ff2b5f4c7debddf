#include "engine/pipeline/estimate_points.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fmt/core.h>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/pipeline.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/skeleton.h"
#include "skeleton/visibility.h"
#include "util/config.h"
#include "util/timing.h"

namespace skelgi {
namespace {

using Clock = std::chrono::steady_clock;


struct EmitterSample {
    glm::dvec3 p, n;       // on the emitter, its front normal
    glm::dvec3 power;      // radiance * area of the piece it stands for
    double area = 0.0;
};

std::vector<EmitterSample> emitter_samples(const Scene& scene, const Light& light, double voxel_size) {
    std::vector<EmitterSample> out;
    if (light.mesh >= scene.meshes.size()) return out;
    const Mesh& m = scene.meshes[light.mesh];
    const glm::dvec3 L = m.material < scene.materials.size() ? glm::dvec3(scene.materials[m.material].emission) : glm::dvec3(0.0);
    double total = 0.0;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        total += 0.5 * glm::length(glm::cross(b - a, c - a));
    }
    if (!(total > 0.0)) return out;
    // About one sample per voxel face of emitter, at most config::kMaxEmitterSamples in all.
    const double density = std::min(1.0 / (voxel_size * voxel_size), config::kMaxEmitterSamples / total);
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::dvec3 a(m.positions[m.indices[t]]), b(m.positions[m.indices[t + 1]]), c(m.positions[m.indices[t + 2]]);
        const glm::dvec3 cr = glm::cross(b - a, c - a);
        const double area = 0.5 * glm::length(cr);
        if (!(area > 0.0) || !std::isfinite(area)) continue;
        const int k = std::max(1, int(std::round(std::sqrt(area * density))));
        const double sub = area / double(k * k);
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k - i; ++j)
                for (int flip = 0; flip < 2; ++flip) {
                    if (flip && j == k - i - 1) continue;
                    const double u = (i + (flip ? 2.0 : 1.0) / 3.0) / k, v = (j + (flip ? 2.0 : 1.0) / 3.0) / k;
                    out.push_back({a + (b - a) * u + (c - a) * v, cr / (2.0 * area), L * sub, sub});
                }
    }
    return out;
}

// Direct irradiance at (p, n) from one light, with voxel-DDA shadow rays.
glm::dvec3 direct_irradiance(const VoxelGrid& grid, const LightSource& source, const LightTable& table,
                             const std::vector<EmitterSample>& samples, glm::dvec3 p, glm::dvec3 n) {
    const glm::dvec3 p_off = p + n * (config::kShadowOffsetVoxels * grid.voxel_size);
    if (source.kind == LightKind::Directional) {
        const double cos_p = -glm::dot(n, source.direction);
        if (cos_p <= 0.0 || !sees_light(table, grid, p_off)) return glm::dvec3(0.0);
        return source.irradiance * cos_p;
    }
    if (source.kind != LightKind::Area) {
        const glm::dvec3 to_light = table.light_position - p;
        const double d2 = glm::dot(to_light, to_light);
        if (!(d2 > 0.0)) return glm::dvec3(0.0);
        const glm::dvec3 w = to_light / std::sqrt(d2);
        const double cos_p = glm::dot(n, w);
        if (cos_p <= 0.0 || !segment_visible(grid, p_off, table.light_position)) return glm::dvec3(0.0);
        return intensity_toward(source, -w) * (cos_p / d2);
    }
    glm::dvec3 E(0.0);
    for (const EmitterSample& s : samples) {
        const glm::dvec3 to_emitter = s.p - p;
        const double d2 = std::max(glm::dot(to_emitter, to_emitter), s.area);
        const glm::dvec3 w = to_emitter / std::sqrt(glm::dot(to_emitter, to_emitter) + 1e-300);
        const double cos_p = glm::dot(n, w), cos_l = -glm::dot(s.n, w);
        if (cos_p <= 0.0 || cos_l <= 0.0) continue;
        if (!segment_visible(grid, p_off, s.p + s.n * (config::kShadowOffsetVoxels * grid.voxel_size))) continue;
        E += s.power * (cos_p * cos_l / d2);
    }
    return E;
}

double weight(glm::dvec3 e) { return e.x + e.y + e.z; }

// A node's (or region's) value at unit normal n: its ambient cube where it has one (as the renderer reads it).
glm::dvec3 term_at(const NodeIrradiance& v, std::uint32_t k, glm::dvec3 n) {
    if (k >= v.faces.size()) return glm::dvec3(v.irradiance[k]);
    const glm::dvec3 w = n * n;
    const auto& f = v.faces[k];
    return w.x * glm::dvec3(f[n.x < 0.0 ? 1 : 0]) + w.y * glm::dvec3(f[n.y < 0.0 ? 3 : 2]) +
           w.z * glm::dvec3(f[n.z < 0.0 ? 5 : 4]);
}

}  // namespace

Result<std::vector<PointEstimate>> estimate_points(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                                   std::span<const QueryPoint> points, Heuristic heuristic,
                                                   const EstimateOptions& options, EstimateTimings* timings) {
    const auto t_total = Clock::now();
    EstimateTimings local;
    EstimateTimings& tm = timings ? *timings : local;
    tm = {};
    const bool exact_direct = options.terms == EstimateTerms::ExactDirectPlusIndirect;
    HeuristicSettings settings;
    settings.heuristic = heuristic;
    settings.forward = options.forward;
    SceneTransport transport;
    if (heuristic == Heuristic::Transport) {
        if (options.transport == nullptr) return make_error("transport: no ray tracer given to build the region transfers with");
        const auto t0 = Clock::now();
        Result<SceneTransport> t = build_scene_transport(scene, grid, skeleton, *options.transport);
        if (!t) return t.error();
        transport = std::move(*t);
        settings.transport = transport.step();
        tm.transport_ms = ms_since(t0);
    }
    const RegionTransport* regions = transport.transport.get();
    Result<SceneLighting> lighting = light_scene(scene, grid, skeleton, settings);
    if (!lighting) return lighting.error();
    const std::vector<LitLight>& lit = lighting->lights;
    tm.reflectivity_ms = lighting->reflectivity_ms;
    tm.light_tables_ms = lighting->tables_ms;
    tm.heuristic_ms = lighting->heuristic_ms;
    tm.warnings = lighting->warnings;
    std::vector<std::vector<EmitterSample>> samples(lit.size());
    if (exact_direct)
        for (std::size_t i = 0; i < lit.size(); ++i)
            if (lit[i].source.kind == LightKind::Area) samples[i] = emitter_samples(scene, scene.lights[i], grid.voxel_size);

    const auto t_query = Clock::now();
    std::vector<PointEstimate> out;
    out.reserve(points.size());
    std::size_t unmapped = 0;
    for (const QueryPoint& q : points) {
        PointEstimate e;
        e.name = q.name;
        e.p = q.p;
        e.n = q.n;
        // The transport's terms are per region, found as the renderer finds them.
        e.node = regions ? lookup_node(regions->dims, regions->origin, regions->voxel, regions->field, glm::vec3(q.p),
                                       glm::vec3(q.n)).node
                         : node_for_surface_point(grid, skeleton.map, q.p, q.n);
        if (e.node == kNoNode && ++unmapped <= 3)
            tm.warnings.push_back("point '" + q.name + "' reaches no skeleton node: its skeleton estimate is 0");
        glm::dvec3 dir(0.0);
        e.E_per_light.assign(lit.size(), glm::dvec3(0.0));
        for (std::size_t l = 0; l < lit.size(); ++l) {
            glm::dvec3 node_E(0.0), node_dir(0.0);
            if (e.node != kNoNode) {
                node_E = term_at(lit[l].irradiance, e.node, q.n);
                node_dir = glm::dvec3(lit[l].irradiance.direction[e.node]);
            }
            glm::dvec3 E = node_E;
            if (exact_direct) {
                // The node's indirect share (skeleton/bounce.h), as the renderer adds it to exact direct light.
                const glm::dvec3 indirect = e.node != kNoNode ? term_at(lit[l].indirect, e.node, q.n) : glm::dvec3(0.0);
                const glm::dvec3 direct = direct_irradiance(grid, lit[l].source, lit[l].table, samples[l], q.p, q.n);
                E = direct + indirect;
                const glm::dvec3 to_light = light_point(lit[l].table, grid, q.p) - q.p;
                if (glm::length(to_light) > 0.0) dir += glm::normalize(to_light) * weight(direct);
                dir += node_dir * weight(indirect);
            } else {
                dir += node_dir * weight(node_E);
            }
            e.E_per_light[l] = E;
            e.E += E;
        }
        const double len = glm::length(dir);
        e.direction = len > 0.0 && std::isfinite(len) ? dir / len : glm::dvec3(0.0);
        out.push_back(std::move(e));
    }
    if (unmapped > 3) tm.warnings.push_back(std::to_string(unmapped) + " points in all reach no skeleton node");
    tm.query_ms = ms_since(t_query);
    tm.total_ms = ms_since(t_total);
    return out;
}

Status check_node_spacing(double spacing) {
    if (std::isfinite(spacing) && spacing >= 0.0) return Ok{};
    return make_error(fmt::format("--node-spacing {}: expected a finite number >= 0 (maximal-ball radii; 0: every "
                                  "lattice point a node)", spacing));
}

}  // namespace skelgi
