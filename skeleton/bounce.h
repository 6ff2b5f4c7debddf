// The indirect share of a node (docs/method.md step 8, "From node values to indirect light"). A heuristic's
// node value estimates the light a region's surfaces receive straight from the light (its direction points
// at the light). What a surface there receives indirectly is that light reflected by the surfaces around
// it: in an enclosure whose surfaces have mean albedo rho and receive mean direct irradiance E, the
// reflected light settles (summing the bounces rho E + rho^2 E + ...) at rho E / (1 - rho), the same in
// every direction to first order (the integrating sphere; e.g. Ashdown, "Radiosity: A Programmer's
// Perspective", 1994, ch. 2). So per node: E and rho are averaged, area-weighted, over the node and the graph
// neighbours it sees through the void (its enclosure on the skeleton's scale), and the indirect share is
// rho / (1 - rho) times that E, with no direction: a ceiling facing away from a lamp receives it too, and a
// neighbour reached by the light but given 0 by the heuristic (behind an emitting panel) gets its
// enclosure's share. Only nodes that see the light hold direct light; the others keep at least rho times
// their own value (indirect_share). Nodes no path from the light reaches stay exactly 0.
//
// An enclosure open to the sky (a courtyard) keeps only part of each bounce: of the light its surfaces
// reflect, the share that leaves through the openings never comes back. With s the enclosure's sky
// fraction (below), each bounce keeps rho (1 - s) and the gain is rho' / (1 - rho') with rho' = rho (1 - s).
// s is measured per node as the fraction of kSkyDirections directions from the node's centre whose ray
// leaves the grid without meeting a solid voxel, and averaged over the enclosure with the same area
// weights. A closed scene has s = 0 everywhere and the gain it always had. (For a box with one face open,
// the share of diffusely reflected light that escapes is about the open area over the walls' area, 1/5 for
// a cube; its centre sees the open face under 1/6 of the sphere: the centre's fraction slightly
// underestimates the escape.)
#pragma once
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/light_table.h"
#include "skeleton/reflectivity.h"

namespace skelgi {

// Directions per node for its sky fraction: a spherical Fibonacci set, the same for every node.
inline constexpr int kSkyDirections = 64;

// Made once per skeleton and reflectivity: per node its enclosure (itself and the neighbours it sees) with
// normalised area weights, its sky fraction, and the enclosure's bounce gain (RGB).
struct BounceGather {
    std::vector<std::uint32_t> offset;  // CSR: node k's entries are [offset[k], offset[k + 1])
    std::vector<std::uint32_t> node;
    std::vector<double> weight;        // sums to 1 per node
    std::vector<double> sky;           // per node: the enclosure's mean sky fraction s in [0, 1]
    std::vector<glm::dvec3> gain;      // rho' / (1 - rho'), rho' = rho (1 - s), rho clamped to config::kMaxEnclosureAlbedo
};

// The fraction of kSkyDirections directions from p whose ray leaves the grid through void.
double sky_fraction(const VoxelGrid& grid, glm::dvec3 p);

// Neighbours count when the segment between the two node positions runs through the void (segment_visible).
// Areas are the reflectivity's sampled surface areas; a node without samples weighs as much as the mean.
BounceGather bounce_gather(const SkeletonGraph& graph, const VoxelGrid& grid, const NodeReflectivity& reflectivity);

// The indirect share of one light's node values. Its irradiance is the same in every direction; its
// direction field keeps the heuristic's (where the light comes from), for display only. Only the values of nodes that
// see the light (a straight segment through the void from the node to table.light_position) are direct
// light; the enclosure mean is taken over those (the others count as 0 in it) and times the gain. A node that
// does not see the light gets the larger of that and rho times its own value: the heuristic's value there is
// light that reached it indirectly (through a doorway, around a corner), so it has reflected at least once
// on its way and no further gain applies to it.
// Nodes no path from the light reaches, in enclosures of such nodes, stay exactly 0.
NodeIrradiance indirect_share(const BounceGather& gather, const SkeletonGraph& graph, const VoxelGrid& grid,
                              const LightTable& table, const NodeIrradiance& values);

}  // namespace skelgi
