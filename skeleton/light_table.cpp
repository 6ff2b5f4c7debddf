#include "skeleton/light_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <queue>
#include <utility>

#include "skeleton/visibility.h"
#include "util/config.h"

namespace skelgi {
namespace {

constexpr double kPi = 3.14159265358979323846;

bool finite(glm::dvec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
bool non_negative(glm::dvec3 v) { return v.x >= 0.0 && v.y >= 0.0 && v.z >= 0.0; }

std::string label(const LightSource& light) { return light.name.empty() ? std::string("light") : "light '" + light.name + "'"; }

std::string fmt_double(double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.4g", v);
    return buf;
}

// The nearest void voxel (by distance from p to its centre) whose region reaches a node, searched in
// growing cubic shells around the grid voxel closest to p. Returns false when there is none.
bool nearest_mapped_void(const VoxelGrid& grid, const VoxelNodeMap& map, glm::dvec3 p, glm::ivec3& out) {
    const glm::ivec3 hi = grid.dims - 1;
    const glm::ivec3 c = glm::clamp(grid.voxel_of(p), glm::ivec3(0), hi);
    const double slack = glm::length(p - grid.voxel_center(c));
    const int max_k = std::max({grid.dims.x, grid.dims.y, grid.dims.z});
    double best = 1e300;
    bool found = false;
    for (int k = 0; k <= max_k; ++k) {
        // Shell k lies at least k voxels from c's centre, so at least k * voxel_size - slack from p.
        if (found && k * grid.voxel_size - slack > best) break;
        const glm::ivec3 lo_k = c - k, hi_k = c + k;
        for (int z = std::max(lo_k.z, 0); z <= std::min(hi_k.z, hi.z); ++z)
            for (int y = std::max(lo_k.y, 0); y <= std::min(hi_k.y, hi.y); ++y) {
                const bool face_zy = z == lo_k.z || z == hi_k.z || y == lo_k.y || y == hi_k.y;
                for (int x = std::max(lo_k.x, 0); x <= std::min(hi_k.x, hi.x); ++x) {
                    if (!face_zy && x != lo_k.x && x != hi_k.x) {
                        // The shell's interior was visited by smaller shells: jump to its far face.
                        if (hi_k.x > hi.x) break;
                        x = hi_k.x;
                    }
                    const std::size_t i = grid.index(x, y, z);
                    if (grid.solid(i) || map.node_at(x, y, z) == kNoNode) continue;
                    const double dist = glm::length(p - grid.voxel_center({x, y, z}));
                    if (dist < best) {
                        best = dist;
                        out = {x, y, z};
                        found = true;
                    }
                }
            }
    }
    return found;
}

// Dijkstra with a binary heap and lazy deletion (a settled node's stale entries are skipped) from every node
// whose table.distance is already finite (the sources, at those distances); fills distance, predecessor and
// order.
void shortest_paths(const SkeletonGraph& graph, LightTable& table) {
    const std::uint32_t n = graph.node_count();
    table.predecessor.assign(n, kNoNode);
    table.order.clear();
    table.order.reserve(n);
    std::vector<bool> settled(n, false);
    using Entry = std::pair<double, std::uint32_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
    for (std::uint32_t i = 0; i < n; ++i)
        if (table.distance[i] < kUnreachable) heap.push({table.distance[i], i});
    while (!heap.empty()) {
        const auto [d, u] = heap.top();
        heap.pop();
        if (settled[u]) continue;
        settled[u] = true;
        table.order.push_back(u);
        for (std::uint32_t k = graph.adjacency_offset[u]; k < graph.adjacency_offset[u + 1]; ++k) {
            const std::uint32_t w = graph.adjacency[k];
            const double nd = d + graph.edges[graph.adjacency_edge[k]].length;
            if (nd < table.distance[w]) {
                table.distance[w] = nd;
                table.predecessor[w] = u;
                heap.push({nd, w});
            }
        }
    }
}

// A directional light enters the void where a node's centre sees the sky against its direction: those
// nodes are the table's sources, each at distance 0 (LightTable::entry_share above 0).
LightTable sun_table(const SkeletonGraph& graph, const VoxelGrid& grid, const LightSource& light,
                     const NodeSurfaces* surfaces) {
    const std::uint32_t n = graph.node_count();
    LightTable table;
    table.travel = light.direction;
    table.entry_share.assign(n, 0.0);
    table.distance.assign(n, kUnreachable);
    const double voxel_area = grid.voxel_size * grid.voxel_size;
    double widest = -1.0;
    for (std::uint32_t i = 0; i < n; ++i) {
        if (!sees_light(table, grid, graph.position[i])) continue;
        table.distance[i] = 0.0;
        const double r = graph.maxball[i];
        const double area = surfaces && i < surfaces->count.size() ? double(surfaces->count[i]) * voxel_area : 0.0;
        table.entry_share[i] = area > 0.0 ? std::min(1.0, kPi * r * r / area) : 1.0;
        if (graph.maxball[i] > widest) {
            widest = graph.maxball[i];
            table.light_node = i;
        }
    }
    shortest_paths(graph, table);
    if (table.light_node == kNoNode) {
        table.warning = label(light) + ": the sun reaches no skeleton node (the scene is closed to it)";
        table.light_position = -light.direction * past_grid(grid);
    } else {
        table.light_position = light_point(table, grid, graph.position[table.light_node]);
    }
    return table;
}

}  // namespace

glm::dvec3 light_point(const LightTable& table, const VoxelGrid& grid, glm::dvec3 p) {
    if (table.travel == glm::dvec3(0.0)) return table.light_position;
    return p - table.travel * past_grid(grid);
}

bool sees_light(const LightTable& table, const VoxelGrid& grid, glm::dvec3 p) {
    return segment_visible(grid, p, light_point(table, grid, p));
}

glm::dvec3 intensity_toward(const LightSource& light, glm::dvec3 dir) {
    const double len = glm::length(dir);
    switch (light.kind) {
        case LightKind::Point:
            return light.intensity;
        case LightKind::Spot: {
            // An undefined direction (the light on the node itself) is taken along the axis: peak value.
            const double c = len > 0.0 ? glm::dot(dir / len, light.spot_axis) : 1.0;
            const double ci = std::cos(light.spot_inner), co = std::cos(light.spot_outer);
            double s = ci - co > 1e-12 ? std::clamp((c - co) / (ci - co), 0.0, 1.0) : (c >= co ? 1.0 : 0.0);
            return light.intensity * (s * s);
        }
        case LightKind::Area: {
            if (!light.flat) return light.radiance * (light.area / 4.0);
            const double c = len > 0.0 ? glm::dot(dir / len, light.normal) : 1.0;
            return light.radiance * (light.area * std::max(0.0, c));
        }
        case LightKind::Directional:
            return glm::dvec3(0.0);
    }
    return glm::dvec3(0.0);
}

glm::dvec3 emitted_flux(const LightSource& light) {
    switch (light.kind) {
        case LightKind::Point:
            return light.intensity * (4.0 * kPi);
        case LightKind::Spot: {
            // 2 pi * integral over mu = cos(angle) of s(mu)^2: full inside the inner cone, (mu-co)^2/(ci-co)^2
            // ramp between the cones, which integrates to (ci - co) / 3.
            const double ci = std::cos(light.spot_inner), co = std::cos(light.spot_outer);
            return light.intensity * (2.0 * kPi * ((1.0 - ci) + std::max(0.0, ci - co) / 3.0));
        }
        case LightKind::Area:
            return light.radiance * (kPi * light.area);
        case LightKind::Directional:
            return glm::dvec3(0.0);
    }
    return glm::dvec3(0.0);
}

Status validate_light(const LightSource& light) {
    const std::string who = label(light);
    if (!finite(light.position)) return make_error(who + ": position is not finite");
    switch (light.kind) {
        case LightKind::Point:
        case LightKind::Spot:
            if (!finite(light.intensity) || !non_negative(light.intensity))
                return make_error(who + ": intensity must be finite and non-negative");
            if (light.kind == LightKind::Spot) {
                const double len = glm::length(light.spot_axis);
                if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3) return make_error(who + ": spot axis must be a unit vector");
                if (!(light.spot_inner >= 0.0 && light.spot_inner <= light.spot_outer && light.spot_outer <= kPi))
                    return make_error(who + ": spot cones must satisfy 0 <= inner <= outer <= pi");
            }
            break;
        case LightKind::Area: {
            const double len = glm::length(light.normal);
            if (light.flat && (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3))
                return make_error(who + ": area light normal must be a unit vector");
            if (!(std::isfinite(light.area) && light.area >= 0.0)) return make_error(who + ": area must be finite and non-negative");
            if (!finite(light.radiance) || !non_negative(light.radiance))
                return make_error(who + ": radiance must be finite and non-negative");
            break;
        }
        case LightKind::Directional: {
            const double len = glm::length(light.direction);
            if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3) return make_error(who + ": direction must be a unit vector");
            if (!finite(light.irradiance) || !non_negative(light.irradiance))
                return make_error(who + ": irradiance must be finite and non-negative");
            if (!(light.angular_radius >= 0.0 && light.angular_radius <= double(config::kMaxSunAngularRadius)))
                return make_error(who + ": angular radius must lie in [0, " + fmt_double(config::kMaxSunAngularRadius) + "] radians");
            break;
        }
    }
    return Ok{};
}

Result<LightTable> build_light_table(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                     const LightSource& light, const LightTableOptions& options,
                                     std::shared_ptr<const NodeSurfaces> surfaces) {
    const std::string who = label(light);
    if (Status s = validate_light(light); !s) return s.error();
    const std::uint32_t n = graph.node_count();
    if (n == 0) return make_error(who + ": the skeleton has no nodes");
    if (graph.maxball.size() != n || graph.adjacency_offset.size() != std::size_t(n) + 1)
        return make_error(who + ": skeleton graph arrays are inconsistent");
    for (std::uint32_t i = 0; i < n; ++i)
        if (!(graph.maxball[i] > 0.0 && std::isfinite(graph.maxball[i])) || !finite(graph.position[i]))
            return make_error(who + ": skeleton node " + std::to_string(i) + " has a non-positive maxball or a non-finite position");
    if (map.dims != grid.dims || map.palette_index.size() != grid.voxel_count() || grid.voxel_count() == 0)
        return make_error(who + ": voxel->node map does not match the grid");

    if (light.kind == LightKind::Directional) {
        LightTable table = sun_table(graph, grid, light, surfaces.get());
        table.surfaces = std::move(surfaces);
        return table;
    }
    LightTable table;
    table.light_position = light.position;
    glm::ivec3 v = grid.voxel_of(light.position);
    bool placed = false;
    if (light.kind == LightKind::Area && light.flat) {
        // The emitter's own triangles are voxelized solid: the light leaves from the void in front of it.
        const glm::dvec3 front = light.position + light.normal * (1.5 * grid.voxel_size);
        const glm::ivec3 f = grid.voxel_of(front);
        if (grid.inside(f) && !grid.solid(grid.index(f.x, f.y, f.z)) && map.node_of(grid.index(f.x, f.y, f.z)) != kNoNode) {
            table.light_position = front;
            v = f;
            placed = true;
        }
    }
    if (!placed && grid.inside(v) && !grid.solid(grid.index(v.x, v.y, v.z))) {
        // An emitter's centre may well lie in the hollow inside a lamp: only a point or spot is refused.
        if (map.node_of(grid.index(v.x, v.y, v.z)) == kNoNode && light.kind != LightKind::Area)
            return make_error(who + ": lies in a void region that reaches no skeleton node (a sealed hollow interior)");
        placed = map.node_of(grid.index(v.x, v.y, v.z)) != kNoNode;
    }
    if (!placed && !grid.inside(v) && light.kind != LightKind::Area) {
        // Outside the grid (which covers the geometry, not the lights: a sun above an open roof) all is
        // void. The light stays where it is; its paths enter the grid at the nearest void voxel with a node,
        // whose node is the light node, and light_to_node is the straight distance from the light to it.
        glm::ivec3 m;
        if (!nearest_mapped_void(grid, map, light.position, m))
            return make_error(who + ": is outside the voxel grid and no void voxel reaching a skeleton node exists");
        v = m;
        placed = true;
    }
    if (!placed) {
        const char* where = grid.inside(v) ? "inside a solid voxel" : "outside the voxel grid";
        if (!options.move_out_of_solid && light.kind != LightKind::Area)
            return make_error(who + ": is " + where + " (moving lights is disabled)");
        glm::ivec3 m;
        if (!nearest_mapped_void(grid, map, light.position, m))
            return make_error(who + ": is " + where + " and no void voxel reaching a skeleton node exists");
        table.light_position = grid.voxel_center(m);
        v = m;
        if (light.kind != LightKind::Area)
            table.warning = who + ": is " + where + "; moved " + fmt_double(glm::length(table.light_position - light.position)) +
                            " to the nearest void voxel";
    }
    table.light_node = map.node_of(grid.index(v.x, v.y, v.z));
    if (table.light_node >= n) return make_error(who + ": voxel->node map names a node the graph does not have");
    table.light_to_node = glm::length(table.light_position - graph.position[table.light_node]);

    table.distance.assign(n, kUnreachable);
    table.distance[table.light_node] = table.light_to_node;
    shortest_paths(graph, table);
    table.surfaces = std::move(surfaces);
    return table;
}

Result<LightTable> build_light_table(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                     const LightSource& light, const LightTableOptions& options) {
    return build_light_table(graph, grid, map, light, options,
                             std::make_shared<const NodeSurfaces>(node_surfaces(graph, grid, map)));
}

Result<LightTable> build_light_table(const Skeleton& skeleton, const VoxelGrid& grid, const LightSource& light,
                                     const LightTableOptions& options) {
    if (!skeleton.surfaces) return build_light_table(skeleton.graph, grid, skeleton.map, light, options);
    return build_light_table(skeleton.graph, grid, skeleton.map, light, options, skeleton.surfaces);
}

}  // namespace skelgi
