#include "skeleton/heuristics.h"

#include <algorithm>
#include <cmath>

#include "skeleton/visibility.h"

namespace skelgi {
namespace {

// Children of each node in the light's shortest-path tree, CSR form.
struct Tree {
    std::vector<std::uint32_t> offset;
    std::vector<std::uint32_t> child;
};

Tree shortest_path_tree(const LightTable& table) {
    const std::size_t n = table.predecessor.size();
    Tree t;
    t.offset.assign(n + 1, 0);
    for (std::uint32_t p : table.predecessor)
        if (p != kNoNode) ++t.offset[p + 1];
    for (std::size_t i = 0; i < n; ++i) t.offset[i + 1] += t.offset[i];
    t.child.resize(t.offset[n]);
    std::vector<std::uint32_t> fill(t.offset.begin(), t.offset.end() - 1);
    // Children in settle order, so the result does not depend on node numbering beyond Dijkstra's.
    for (std::uint32_t c : table.order)
        if (const std::uint32_t p = table.predecessor[c]; p != kNoNode) t.child[fill[p]++] = c;
    return t;
}

glm::dvec3 safe_normalize(glm::dvec3 v) {
    const double len = glm::length(v);
    return len > 0.0 && std::isfinite(len) ? v / len : glm::dvec3(0.0);
}

NodeIrradiance empty_irradiance(std::size_t n) {
    NodeIrradiance out;
    out.irradiance.assign(n, glm::vec3(0.0f));
    out.direction.assign(n, glm::vec3(0.0f));
    return out;
}

// Near the light d -> 0: a node stands for the surfaces around it, which are about its maxball away.
double effective_distance(double d, double maxball) { return std::max(d, maxball); }

// The intensity that the surfaces of node c receive from a light at distance d_all. They lie all around c,
// about r = maxball(c) away, so seen from the light they fill a ball of apparent size ~ (r / d_all)^2: a
// far node's surfaces all see the lobe toward c, a ball that holds the light surrounds it and its surfaces
// average the whole lobe, Phi / (4 pi). The weight of that average is min(1, (r / d_all)^2). Equal to I
// for a point light; for a panel it stops the node next to the lamp (often the room's one big node) from
// giving every wall the panel's on-axis L A.
glm::dvec3 intensity_seen_by_ball(const LightSource& light, glm::dvec3 toward_node, double d_all, double r) {
    const glm::dvec3 lobe = intensity_toward(light, toward_node);
    if (light.kind == LightKind::Point) return lobe;  // no lobe: exactly I, bit for bit
    const double s = d_all <= r ? 1.0 : (r / d_all) * (r / d_all);
    return lobe + s * (mean_intensity(light) - lobe);
}

// The sun, for all three heuristics: it enters the void at the table's entry nodes (whose centres see the
// sky against its direction); there the node's surfaces receive on average E_e = entry_share E_s (the flux
// through the node's ball, spread over its surfaces). Beyond them, the light that passed an entry node
// spreads from that node's opening as from a diffuse disc of its maximal ball's radius R: on the disc's
// axis at distance d the irradiance is E_e R^2 / (R^2 + d^2) (a Lambertian disc of exitance E_e), with d the
// path length from the entry node, R and E_e those of the entry node the path starts at. The direction
// points along the path towards the entry (at an entry node: towards the sun).
NodeIrradiance sun_irradiance(const SkeletonGraph& graph, const LightTable& table, const LightSource& light,
                              const std::vector<double>* tau = nullptr) {
    const std::uint32_t n = graph.node_count();
    NodeIrradiance out = empty_irradiance(n);
    if (table.light_node == kNoNode || table.entry_share.size() != n) return out;
    std::vector<std::uint32_t> root(n, kNoNode);
    for (std::uint32_t c : table.order) {
        const std::uint32_t p = table.predecessor[c];
        const bool entry = table.entry_share[c] > 0.0;
        root[c] = entry || p == kNoNode ? c : root[p];
        const double r = graph.maxball[root[c]], d = table.distance[c];
        const double passed = tau && c < tau->size() ? (*tau)[c] : 1.0;
        const glm::dvec3 E = light.irradiance * (passed * table.entry_share[root[c]] * r * r / (r * r + d * d));
        out.irradiance[c] = glm::vec3(E);
        if (!(E.x > 0.0 || E.y > 0.0 || E.z > 0.0)) continue;
        out.direction[c] = entry ? glm::vec3(-light.direction)
                                          : glm::vec3(safe_normalize(graph.position[p] - graph.position[c]));
    }
    return out;
}

}  // namespace

double falloff_distance(double d, std::uint32_t c, const SkeletonGraph& graph, glm::dvec3 light,
                        const NodeSurfaces* surfaces) {
    d = effective_distance(d, graph.maxball[c]);
    if (surfaces == nullptr || c >= surfaces->count.size() || surfaces->count[c] == 0) return d;
    const glm::dvec3 v = surfaces->centroid[c] - light;
    return std::max(d, std::sqrt(glm::dot(v, v) + surfaces->spread2[c]));
}

std::string_view heuristic_name(Heuristic h) {
    switch (h) {
        case Heuristic::Backward: return "backward";
        case Heuristic::Forward: return "forward";
        case Heuristic::Reflective: return "reflective";
        case Heuristic::Transport: return "transport";
    }
    return "?";
}

std::optional<Heuristic> parse_heuristic(std::string_view name) {
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport})
        if (heuristic_name(h) == name) return h;
    return std::nullopt;
}

BackwardChain backward_chain(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table) {
    const std::uint32_t n = graph.node_count();
    BackwardChain chain;
    chain.farthest_visible.assign(n, kNoNode);
    // A directional light has no light vertex to see: the sun's rule (sun_irradiance) reads no chain.
    if (table.light_node == kNoNode || table.light_node >= n || table.travel != glm::dvec3(0.0)) return chain;
    const Tree tree = shortest_path_tree(table);

    // Depth-first over the tree keeps the current root path in `path` (path[0] is the light itself), so the
    // search can step both toward the light and back toward the node by index. Between visiting a node and
    // one of its descendants only deeper nodes are visited, so the ancestors' entries stay in place.
    std::vector<std::uint32_t> path;
    std::vector<std::uint32_t> depth(n, 0), e_index(n, 0);
    std::vector<std::uint32_t> stack{table.light_node};
    auto vertex = [&](std::uint32_t v) { return v == kLightVertex ? table.light_position : graph.position[v]; };
    auto visible = [&](glm::dvec3 a, std::uint32_t v) {
        ++chain.visibility_tests;
        return segment_visible(grid, a, vertex(v));
    };
    path.push_back(kLightVertex);
    depth[table.light_node] = 1;
    while (!stack.empty()) {
        const std::uint32_t c = stack.back();
        stack.pop_back();
        const std::uint32_t k = depth[c];
        if (path.size() <= k) path.resize(k + 1);
        path[k] = c;
        std::uint32_t j = 0;
        if (c != table.light_node) {
            // Start from the predecessor's answer: neighbours see nearly the same part of the path.
            const glm::dvec3 pc = graph.position[c];
            j = e_index[table.predecessor[c]];
            if (visible(pc, path[j])) {
                while (j > 0 && visible(pc, path[j - 1])) --j;
            } else {
                // Back toward the node; the predecessor is linked to it through the void and needs no test.
                ++j;
                while (j < k - 1 && !visible(pc, path[j])) ++j;
            }
        }
        // The light node is taken to see the light: the light's voxel maps to it through the void.
        e_index[c] = j;
        chain.farthest_visible[c] = path[j];
        for (std::uint32_t i = tree.offset[c]; i < tree.offset[c + 1]; ++i) {
            const std::uint32_t ch = tree.child[i];
            depth[ch] = k + 1;
            stack.push_back(ch);
        }
    }
    return chain;
}

NodeIrradiance backward_irradiance(const SkeletonGraph& graph, const LightTable& table, const LightSource& light,
                                   const BackwardChain& chain, const NodeSurfaces* surfaces) {
    if (light.kind == LightKind::Directional) return sun_irradiance(graph, table, light);
    const std::uint32_t n = graph.node_count();
    NodeIrradiance out = empty_irradiance(n);
    if (surfaces == nullptr) surfaces = table.surfaces.get();
    // exit[c]: the direction in which the light emits the energy reaching c (toward the first node of c's
    // visibility chain that sees the light), for spot cones and area-light cosines.
    std::vector<glm::dvec3> exit(n, glm::dvec3(0.0));
    for (std::uint32_t c : table.order) {
        const std::uint32_t e = chain.farthest_visible[c];
        if (e == kNoNode) continue;
        const glm::dvec3 pc = graph.position[c];
        double d_all;
        glm::dvec3 toward;
        if (e == kLightVertex) {
            d_all = glm::length(table.light_position - pc);
            exit[c] = safe_normalize(pc - table.light_position);
            toward = table.light_position;
        } else {
            d_all = table.distance[e] + glm::length(graph.position[e] - pc);
            exit[c] = exit[e];
            toward = graph.position[e];
        }
        const double d = falloff_distance(d_all, c, graph, table.light_position, surfaces);
        // Light seen directly leaves in the emitter's own direction; light that turned a corner was
        // scattered on the way, and diffuse scattering forgets the emitter's lobe: it carries the mean
        // intensity. (A panel facing a dead-end wall lights the corridor behind it only that way.)
        const glm::dvec3 I = e == kLightVertex ? intensity_seen_by_ball(light, exit[c], d_all, graph.maxball[c])
                                               : mean_intensity(light);
        const glm::dvec3 E = I / (d * d);
        out.irradiance[c] = glm::vec3(E);
        if (E.x > 0.0 || E.y > 0.0 || E.z > 0.0) out.direction[c] = glm::vec3(safe_normalize(toward - pc));
    }
    return out;
}

NodeIrradiance backward_irradiance(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                   const LightSource& light, const NodeSurfaces* surfaces) {
    return backward_irradiance(graph, table, light, backward_chain(graph, grid, table), surfaces);
}

namespace {

// Per node the transmission tau of the passages its path from the light has passed (forward_irradiance),
// dispatched outward along the shortest-path tree from its roots: the light node, or a sun's entry nodes.
std::vector<double> passage_transmission(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                         const ForwardOptions& options) {
    const std::uint32_t n = graph.node_count();
    const Tree tree = shortest_path_tree(table);
    const double h = options.hysteresis_voxels * grid.voxel_size;
    // Per node, along its path from the light: tau, the transmission of the passages already passed; peak,
    // the radius of the open section the light last spread over; valley, the narrowest radius since then,
    // and how far the path has gone since it last narrowed. A valley becomes a passage (tau *= (valley /
    // peak)^2) when the path widens again past it or stays that narrow for a passage length.
    struct Flow {
        double tau = 0.0, peak = 0.0, valley = 0.0, narrow_run = 0.0;
    };
    std::vector<Flow> flow(n);
    for (std::uint32_t c : table.order)
        if (table.predecessor[c] == kNoNode) flow[c] = {1.0, graph.maxball[c], graph.maxball[c], 0.0};
    for (std::uint32_t p : table.order) {
        const std::uint32_t first = tree.offset[p], last = tree.offset[p + 1];
        if (first == last) continue;
        double children = 0.0;
        for (std::uint32_t i = first; i < last; ++i) children += graph.maxball[tree.child[i]] * graph.maxball[tree.child[i]];
        // A root's children lie in different directions from the light: each gets its full intensity.
        const bool split = options.split_at_branches && table.predecessor[p] != kNoNode && last - first > 1;
        const double rp = graph.maxball[p];
        for (std::uint32_t i = first; i < last; ++i) {
            const std::uint32_t c = tree.child[i];
            const double r = graph.maxball[c];
            Flow f = flow[p];
            if (split) f.tau *= r * r / std::max(rp * rp, children);
            f.narrow_run += table.distance[c] - table.distance[p];
            const bool narrowed = f.valley < f.peak - h;
            if (r >= f.valley + h) {
                if (narrowed) f.tau *= (f.valley / f.peak) * (f.valley / f.peak);
                f.peak = f.valley = r;
                f.narrow_run = 0.0;
            } else if (r < f.valley) {
                f.valley = r;
                f.narrow_run = 0.0;
            } else if (narrowed && f.narrow_run >= options.passage_length_diameters * 2.0 * f.valley) {
                f.tau *= (f.valley / f.peak) * (f.valley / f.peak);
                f.peak = f.valley;
            }
            flow[c] = f;
        }
    }
    std::vector<double> tau(n, 0.0);
    for (std::uint32_t c = 0; c < n; ++c) tau[c] = flow[c].tau;
    return tau;
}

}  // namespace

NodeIrradiance forward_irradiance(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                  const LightSource& light, const ForwardOptions& options,
                                  const NodeSurfaces* surfaces) {
    const std::uint32_t n = graph.node_count();
    NodeIrradiance out = empty_irradiance(n);
    if (table.light_node == kNoNode || table.light_node >= n) return out;
    const std::vector<double> tau = passage_transmission(graph, grid, table, options);
    // The sun: its rule (sun_irradiance), with the passages passed since its entry.
    if (light.kind == LightKind::Directional) return sun_irradiance(graph, table, light, &tau);
    if (surfaces == nullptr) surfaces = table.surfaces.get();
    for (std::uint32_t c : table.order) {
        const glm::dvec3 pc = graph.position[c];
        const double d = falloff_distance(table.distance[c], c, graph, table.light_position, surfaces);
        // The forward pass knows no visibility: the emitter's lobe where it is the larger, else the mean
        // intensity that scattering spreads (see backward_irradiance).
        const glm::dvec3 I = glm::max(intensity_seen_by_ball(light, pc - table.light_position, table.distance[c],
                                                             graph.maxball[c]),
                                      mean_intensity(light));
        const glm::dvec3 E = I * (tau[c] / (d * d));
        out.irradiance[c] = glm::vec3(E);
        const std::uint32_t p = table.predecessor[c];
        const glm::dvec3 toward = p == kNoNode ? table.light_position : graph.position[p];
        if (E.x > 0.0 || E.y > 0.0 || E.z > 0.0) out.direction[c] = glm::vec3(safe_normalize(toward - pc));
    }
    return out;
}

NodeIrradiance reflective_irradiance(const SkeletonGraph& graph, const LightTable& table, const LightSource& light,
                                     const BackwardChain& chain, const NodeReflectivity& reflectivity,
                                     const NodeSurfaces* surfaces) {
    if (light.kind == LightKind::Directional) return sun_irradiance(graph, table, light);
    NodeIrradiance out = backward_irradiance(graph, table, light, chain, surfaces);
    const std::uint32_t n = graph.node_count();
    // transmission[c]: product of the reflectivities met at the bounces of c's visibility chain. At a
    // bounce node the light arrives from direction[e]; the surfaces it lights there face that way.
    std::vector<glm::dvec3> transmission(n, glm::dvec3(1.0));
    for (std::uint32_t c : table.order) {
        const std::uint32_t e = chain.farthest_visible[c];
        if (e == kNoNode || e == kLightVertex) continue;
        const glm::dvec3 facing = glm::dvec3(out.direction[e]);
        const glm::dvec3 rho = glm::length(facing) > 0.0 ? oriented_reflectivity(reflectivity, e, facing)
                                                         : mean_reflectivity(reflectivity, e);
        transmission[c] = transmission[e] * rho;
        out.irradiance[c] = glm::vec3(glm::dvec3(out.irradiance[c]) * transmission[c]);
        if (out.irradiance[c] == glm::vec3(0.0f)) out.direction[c] = glm::vec3(0.0f);
    }
    return out;
}

}  // namespace skelgi
