// The renderer's indirect-light lookup, precomputed on the CPU when a skeleton is uploaded, and the same
// rule evaluated on the CPU for tests (docs/rendering.md, "Indirect light"). No Vulkan here.
//
// Node terms: the shader reads a node's indirect irradiance at normal n from an ambient cube summed over
// lights, one value per axis direction, E(n) = sum_i n_i^2 face(sign n_i, i) (shaders/gpu_types.h). The
// heuristics' values are indirect shares (skeleton/bounce.h), the same in every direction: six equal faces;
// their directions (the heuristic's, toward the light) are drawn by the direction view only. The region
// transport's terms (engine/pipeline/transport.h) fill the faces from its patches (NodeIrradiance::faces).
//
// Lookup field, one cell per voxel:
//   node   the voxel's node when the voxel is void and mapped, lit or not, else SKELGI_NO_NODE. A node no
//          light reaches reads 0: a sealed room stays dark. The field does not depend on the lights. Nodes
//          of thin components (thin_components: a pocket a lookup at a concave corner could otherwise
//          reach before the room) are left out, as if their void had no node, and so is the grid's
//          outermost layer (its margin: no scene there, but a walk out through a thin exterior wall
//          would read the sky's node in it).
//   walk   per axis direction (+x, -x, +y, -y, +z, -z) the steps k = 0..4 from this voxel to the first
//          voxel with a node along it, through solid voxels only before the first void one (a walk never
//          crosses a wall: it stops where the void it entered ends; 7: none within 4); bit 28:
//          the 2x2x2 voxels from this one to +(1,1,1) that have a node share one (the smoothing there is
//          that node's value).
// Rule for a surface point p with unit normal n (v = the voxel containing p): for each axis in order of
// decreasing |n_axis| with |n_axis| >= kLookupAxisMin, walk from v in the normal's sign along that axis;
// the first walk that finds a node within 4 voxels wins; else the nearest voxel with a node within
// SKELGI_LOOKUP_FALLBACK_REACH voxels whose offset o from v lies in front of the surface (o . n > 0: never the
// wall's other side); else no node. The
// lookup point q is p moved by the same whole-voxel offset (so smoothing stays continuous across a wall).
// Thin walls: a wall thinner than a voxel fills one layer of solid voxels holding both its faces, so for
// a point on a surface that meets it (a floor at its foot) neither the walk nor the fallback can tell its
// sides apart, and either may come out in the room beyond. Such an answer is found past solid voxels
// beyond p's own: a walk of 2 or more steps (along inside the wall), or the fallback. When the point's
// viewer is known (the camera for a pixel, the origin of a ray that hit it: `toward_viewer`, the unit
// direction from p to it), the rule checks those answers (a walk of one step, the void right in front of
// p's voxel, is left as it is): w = the first voxel with a node met at SKELGI_LOOKUP_VIEW_STEPS half-voxel
// steps from p toward the viewer. That stretch of the view ray lies in free space, and a void voxel (its
// closed box meets no triangle) lies wholly in one piece of free space, so w is on the point's side of
// every wall. The answer stands when its node is w's, or when the voxels on the straight lattice line
// from w to it (Chebyshev steps, each 26-adjacent to the last) all have a node: void voxels that share a
// corner are in the same piece of free space. Otherwise w's node is read, with q = p + (w - v) voxel.
// No voxel with a node in reach toward the viewer: the answer stands unchecked.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "shaders/gpu_types.h"
#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"

namespace skelgi {

// Axes whose normal component is below this are not walked along (they run nearly along the surface).
inline constexpr float kLookupAxisMin = float(SKELGI_LOOKUP_AXIS_MIN);

// Per node its ambient cube (gpu::NodeTerm).
std::vector<gpu::NodeTerm> node_terms(std::uint32_t node_count, std::span<const NodeIrradiance* const> lights);
// Per node 1 when its term is nonzero (some light reaches it).
std::vector<std::uint8_t> lit_nodes(std::span<const gpu::NodeTerm> terms);

// Per node: 1 when its graph component is thin: no maximal ball of config::kLookupThinVoxels voxels or
// more among its nodes, and no void voxel of it at the centre of a cube of void 2 r + 1 voxels a side
// (r = kLookupThinVoxels rounded up; the grid's border counts as solid). The void decides where the
// nodes cannot: a room open to the sky can collapse, with the sky, to one node in the thin margin.
// `centres`: centre_voxels(grid), when the caller has it already (null: made here).
std::vector<std::uint8_t> thin_components(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                                          const std::vector<std::uint8_t>* centres = nullptr);
// Per voxel 1 when it is void at the centre of a void cube of 2 r + 1 voxels (r: thin_components'): the grid
// alone decides it, so callers that map one grid twice make it once.
std::vector<std::uint8_t> centre_voxels(const VoxelGrid& grid);
// Per node, where its light comes from: the mean of the lights' directions weighted by their values' RGB
// sums, normalised; 0 where no light arrives or the directions cancel. Drawn by the direction view.
std::vector<glm::vec3> node_directions(std::uint32_t node_count, std::span<const NodeIrradiance* const> lights);
// voxel_node: per voxel the node of a void voxel, SKELGI_NO_NODE for solid or unmapped ones and for nodes
// of thin components.
// centres: as thin_components'.
std::vector<std::uint32_t> void_voxel_nodes(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                                            const std::vector<std::uint8_t>* centres = nullptr);
// The lookup field (gpu::LookupCell per voxel) from void_voxel_nodes.
// Walks are computed for voxels with a void voxel among their 26 neighbours (a visible surface point lies
// in one); the others get none.
std::vector<gpu::LookupCell> lookup_field(const VoxelGrid& grid, std::span<const std::uint32_t> voxel_node);

struct LookupHit {
    std::uint32_t node = SKELGI_NO_NODE;
    glm::vec3 q{0.0f};  // the lookup point (valid when node is set)
    bool through_solid = false;  // found past a solid voxel beyond p's own (a walk of 2+ steps, the fallback)
};
// The rule above on the CPU, in float like the shader.
// toward_viewer 0 (points without a viewer): the rule without the thin-wall check.
LookupHit lookup_node(glm::ivec3 dims, glm::vec3 origin, float voxel, std::span<const gpu::LookupCell> field,
                      glm::vec3 p, glm::vec3 n, glm::vec3 toward_viewer = glm::vec3(0.0f));
// lookup_node (without the thin-wall check) for many points at once: out[i] is lookup_node(p[i], n[i])'s.
// The lookups are independent and the field is tens of MiB at res 128, so one at a time each waits on
// memory twice (its voxel's cell, then the cell its walk reads); here both are prefetched some lookups
// ahead.
void lookup_nodes(glm::ivec3 dims, glm::vec3 origin, float voxel, std::span<const gpu::LookupCell> field,
                  std::span<const glm::vec3> p, std::span<const glm::vec3> n, std::span<LookupHit> out);
// The node term at unit normal n: sum_i n_i^2 face(sign n_i, i).
glm::vec3 node_term_value(const gpu::NodeTerm& t, glm::vec3 n);

}  // namespace skelgi
