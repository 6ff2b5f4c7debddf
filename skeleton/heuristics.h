// Irradiance heuristics on the skeleton (docs/method.md step 8), per light and per node. Formulas, their
// physical reasons and how area and spot lights enter: docs/heuristics.md.
#pragma once
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/light_table.h"
#include "skeleton/reflectivity.h"

namespace skelgi {

// The poster's three heuristics, and the region transport (engine/pipeline/transport.h: radiosity between the
// skeleton's node regions, traced on the scene's triangles; its per-light step comes from the pipeline
// through HeuristicSettings::transport).
enum class Heuristic { Backward, Forward, Reflective, Transport };

std::string_view heuristic_name(Heuristic h);  // "backward", "forward", "reflective", "transport"
std::optional<Heuristic> parse_heuristic(std::string_view name);

// The falloff distance the heuristics use for node c: max(d, maxball(c)) as before, and, where c has
// surface voxels, at least their rms distance from the light, sqrt(|centroid - L|^2 + spread2): a node's
// surfaces are not all at the node (a room's one node near its ceiling lamp must not light the floor as
// if the floor were there). surfaces == nullptr or c without surface voxels: max(d, maxball(c)).
double falloff_distance(double d, std::uint32_t c, const SkeletonGraph& graph, glm::dvec3 light,
                        const NodeSurfaces* surfaces);

// Per node, for one light.
struct NodeIrradiance {
    std::vector<glm::vec3> irradiance;  // RGB W/m^2 on a surface facing the arriving light; 0 where none
    // Unit direction light arrives from (pointing toward where it comes from). The zero vector where no
    // light arrives or the direction is undefined (the light exactly on the node).
    std::vector<glm::vec3> direction;
    // Optional, per node an ambient cube (the region transport's indirect term): the irradiance on a surface
    // facing +x, -x, +y, -y, +z, -z; at unit normal n it is sum_i n_i^2 times the face n points to on axis i,
    // and `irradiance` is the faces' mean. Empty: `irradiance` in every direction.
    std::vector<std::array<glm::vec3, 6>> faces;
    // The region transport's solution behind these terms (per patch the radiosity its bounces added to the
    // directly reflected light), from which the same light's next solve starts after a move; empty for the
    // heuristics.
    std::vector<glm::vec3> radiosity;
};

// The light itself as the last vertex of every path: BackwardChain::farthest_visible holds it when the
// node sees the light directly.
inline constexpr std::uint32_t kLightVertex = kNoNode - 1;

// The backward search's answer per node: n_e, the farthest vertex on the node's shortest path to the
// light that is still visible from it (a node, or kLightVertex), kNoNode for unreachable nodes.
// Built in one outward pass reusing the predecessor's answer (not a re-walk of every path).
struct BackwardChain {
    std::vector<std::uint32_t> farthest_visible;
    std::uint64_t visibility_tests = 0;  // DDA segments traced (for benchmarks)
};

BackwardChain backward_chain(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table);

// A directional light (the sun), for all three heuristics below: E_e = entry_share E_s at the table's
// entry nodes (where the sun enters the void: the flux through the node's ball over its surfaces' area),
// and beyond them E_e R^2 / (R^2 + d^2), the on-axis irradiance of a diffuse disc of exitance E_e and
// radius R = the entry node's maximal ball, at the path length d from it (docs/heuristics.md, "Sunlight").

// Backward: d_all = d(l, n_e) + |n_c - n_e|, E = I(toward the path) / max(d_all, maxball(n_c))^2.
// A node seeing a point light at d >= its maxball gets exactly I/d^2. With `surfaces`, d is
// falloff_distance(d_all, ...) instead (the light at table.light_position; an area light at its centre).
// `surfaces` defaults to table.surfaces (what build_light_table attached); a table without them keeps
// max(d, maxball).
NodeIrradiance backward_irradiance(const SkeletonGraph& graph, const LightTable& table, const LightSource& light,
                                   const BackwardChain& chain, const NodeSurfaces* surfaces = nullptr);
NodeIrradiance backward_irradiance(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                   const LightSource& light, const NodeSurfaces* surfaces = nullptr);

struct ForwardOptions {
    // Also share a node's flux among its children in proportion to their cross-sections (maxball^2).
    // Off by default: inside rooms the skeleton branches at almost every node and the shares compound
    // (measured on builtin:two-rooms at res 64: 6e-6 of the light left right under the lamp).
    bool split_at_branches = false;
    // Radii closer than this many voxels count as equal: maxball radii jitter by about a voxel along a
    // uniform corridor, and that noise must not read as a chain of doorways.
    double hysteresis_voxels = 1.0;
    // A narrowing becomes a passage (and costs flux) once the path has stayed at its narrowest for this
    // many passage diameters, or as soon as it widens again; a narrowing that only ends in a corner of the
    // room costs nothing.
    double passage_length_diameters = 1.0;
};

// Forward: transmission tau dispatched outward from the light's node along the shortest-path tree, each
// passage passed multiplying it by (r_passage / r_before)^2 (flux through a cross-section ~ r^2),
// E = I(toward the node) * tau / max(d, maxball)^2 (tau = 1 in open space: the 1/d^2 already spreads it).
// With surfaces (argument, else table.surfaces), the denominator is falloff_distance(d, ...)^2.
NodeIrradiance forward_irradiance(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                  const LightSource& light, const ForwardOptions& options = {},
                                  const NodeSurfaces* surfaces = nullptr);

// Reflective: the backward estimate attenuated, at every bounce of the visibility chain (each n_e that is
// not the light), by the oriented reflectivity of the surfaces at n_e that face the arriving light.
NodeIrradiance reflective_irradiance(const SkeletonGraph& graph, const LightTable& table, const LightSource& light,
                                     const BackwardChain& chain, const NodeReflectivity& reflectivity,
                                     const NodeSurfaces* surfaces = nullptr);

}  // namespace skelgi
