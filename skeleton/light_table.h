// Light tables (docs/method.md step 7): per light, shortest paths along the skeleton from the light's node.
// A table depends on one light and the skeleton only, so moving a light rebuilds only its own table.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/node_surfaces.h"
#include "skeleton/skeleton.h"
#include "util/result.h"

namespace skelgi {

enum class LightKind { Point, Spot, Area, Directional };

// The skeleton's view of a light, in world units. Units as in engine/scene/scene.h.
struct LightSource {
    std::string name;
    LightKind kind = LightKind::Point;
    // Point, spot: the light's position. Area: the emitter's centre.
    glm::dvec3 position{0.0};
    // Point, spot: radiant intensity W/sr (RGB).
    glm::dvec3 intensity{0.0};
    // Spot: unit axis and cone half-angles in radians (glTF KHR_lights_punctual convention).
    glm::dvec3 spot_axis{0.0, -1.0, 0.0};
    double spot_inner = 0.0;
    double spot_outer = 0.7853981633974483;
    // Area: a flat one-sided Lambertian emitter; `normal` is the emitting side, unit.
    glm::dvec3 normal{0.0, -1.0, 0.0};
    double area = 0.0;             // m^2
    glm::dvec3 radiance{0.0};      // W/(sr m^2) (RGB)
    // Area: false for a curved or closed emitter (a lamp): it is treated as emitting its flux pi L A evenly,
    // L A / 4 W/sr in every direction (exact for a sphere), and `normal` is unused.
    bool flat = true;
    // Directional (the sun): the unit direction the light travels, the irradiance (W/m^2, RGB) on a surface
    // facing it, and its disc's angular radius (radians; the skeleton reads the disc's centre). `position`
    // is unused: the light is at infinity.
    glm::dvec3 direction{0.0, -1.0, 0.0};
    glm::dvec3 irradiance{0.0};
    double angular_radius = 0.0;
};

// Radiant intensity (W/sr, RGB) the light sends in unit direction `dir` (from the light outward); 0 for a
// directional light, which has no intensity (its irradiance is the same everywhere it reaches).
// Spot: I * s^2 with s = clamp((cos a - cos outer) / (cos inner - cos outer), 0, 1) (glTF's smooth cone).
// Area: the far-field intensity of a flat Lambertian emitter, L * A * max(0, n . dir); L * A / 4 if not flat.
glm::dvec3 intensity_toward(const LightSource& light, glm::dvec3 dir);

// Total emitted flux (W, RGB): 4 pi I for a point light, the cone's integral for a spot, pi L A for an area;
// 0 for a directional light (its flux depends on the area it falls on).
glm::dvec3 emitted_flux(const LightSource& light);
// The isotropic intensity of the same flux, emitted_flux / (4 pi): what light carries once scattered.
inline glm::dvec3 mean_intensity(const LightSource& light) { return emitted_flux(light) / (4.0 * 3.14159265358979323846); }

// Rejects what would make the heuristics produce NaN or inf: non-finite or negative values, a zero
// spot axis or area normal, a negative area. "<light name>: <problem>".
Status validate_light(const LightSource& light);

inline constexpr double kUnreachable = 1e300;  // distance of a node no path from the light reaches

struct LightTable {
    std::uint32_t light_node = kNoNode;  // nearest node reachable through the void from the light
    glm::dvec3 light_position{0.0};      // where the table places the light (moved out of solid if needed;
                                         // a point or spot outside the grid stays where it is)
    double light_to_node = 0.0;          // Euclidean |light_position - position[light_node]|
    std::string warning;                 // non-empty when the light was moved (one line)
    // Per node. distance: light_to_node + the shortest path length along the skeleton from light_node,
    // kUnreachable where no path exists. predecessor: the next node toward the light, kNoNode for the
    // light node and for unreachable nodes.
    std::vector<double> distance;
    std::vector<std::uint32_t> predecessor;
    // Reachable nodes in the order Dijkstra settled them (light_node first): every node comes after its
    // predecessor, so heuristics can walk the tree outward in one pass.
    std::vector<std::uint32_t> order;
    // The skeleton's surface statistics (Skeleton::surfaces), for the heuristics' falloff distance.
    std::shared_ptr<const NodeSurfaces> surfaces;
    // Directional light: the unit direction it travels, and per node (entry_share, below) whether it enters
    // the void there (the node's centre sees the sky against that direction: sees_light). Its table is a
    // multi-source one: distance is
    // the path length from the nearest entry node (0 at every entry node), predecessor leads towards it,
    // light_node is the entry node with the largest maximal ball (kNoNode and every node unreachable when
    // the sun enters nowhere: a sealed scene, or a sun below every opening), light_to_node is 0 and
    // light_position lies a grid diagonal beyond the grid towards the sun from the light node. Zero and
    // empty for lights with a position.
    glm::dvec3 travel{0.0};
    // Directional light, per node: the share of E_s that an entry node's surfaces receive on average. The
    // flux through the node's maximal ball's cross-section, pi R^2 E_s, spread over its surfaces (surface
    // voxels x voxel^2), at most 1 (1 for a node without surface voxels), always above 0; 0 marks the nodes
    // that are not entry nodes.
    std::vector<double> entry_share;
};

// The point a visibility segment from p runs to when it asks whether p sees the table's light: the light's
// position, or for a directional light the point a grid diagonal beyond the grid from p towards the sun
// (each point gets its own parallel ray). segment_visible(grid, p, light_point(table, grid, p)).
glm::dvec3 light_point(const LightTable& table, const VoxelGrid& grid, glm::dvec3 p);
bool sees_light(const LightTable& table, const VoxelGrid& grid, glm::dvec3 p);

struct LightTableOptions {
    // A light in a solid voxel is moved to the nearest void voxel (with a warning); when false such a light
    // is refused with an error instead. A point or spot light outside the grid is never moved: its light
    // node is that of the nearest void voxel with a node, light_position stays the light's own.
    bool move_out_of_solid = true;
};

// Errors: empty graph, grid/map mismatch, invalid light, a light whose void region reaches no node
// (sealed hollow interior), or one that must move while moving is disallowed.
Result<LightTable> build_light_table(const Skeleton& skeleton, const VoxelGrid& grid, const LightSource& light,
                                     const LightTableOptions& options = {});
// The same on a graph and map made by hand (tests): the surface statistics are computed for this table, or
// taken from `surfaces` when given (they must be those of this graph, grid and map).
Result<LightTable> build_light_table(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                     const LightSource& light, const LightTableOptions& options = {});
Result<LightTable> build_light_table(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                     const LightSource& light, const LightTableOptions& options,
                                     std::shared_ptr<const NodeSurfaces> surfaces);

}  // namespace skelgi
