// Per-point irradiance queries: each surface point finds its node through the
// voxel->node map and reads the heuristic's per-light node values. Shared by `skelgi estimate`,
// `skelgi compare` and `skelgi sweep`.
#pragma once
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/pipeline/transport.h"
#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "util/result.h"

namespace skelgi {

struct Skeleton;  // skeleton/skeleton.h

struct PointEstimate {
    std::string name;
    glm::dvec3 p{0.0}, n{0.0};
    std::uint32_t node = kNoNode;  // kNoNode: the point reaches no node; E is then 0
    glm::dvec3 E{0.0};             // total RGB irradiance, W/m^2
    std::vector<glm::dvec3> E_per_light;
    glm::dvec3 direction{0.0};     // unit, toward where most light comes from; 0 when no light arrives
};

// What a point's value is made of.
enum class EstimateTerms {
    // The node's heuristic value, as the poster does: the skeleton estimates all of it.
    HeuristicOnly,
    // Exact direct light at the point (voxel-DDA shadow ray to each light, I cos / d^2) plus the
    // heuristic's node value as the indirect share.
    ExactDirectPlusIndirect,
};

struct EstimateOptions {
    EstimateTerms terms = EstimateTerms::HeuristicOnly;
    ForwardOptions forward;
    // Heuristic::Transport (required by it): its rays and options. The transport is indirect light only:
    // a point reads its region's term at its normal (through the renderer's lookup rule), alone with
    // HeuristicOnly, beside the exact direct light with ExactDirectPlusIndirect.
    const TransportSetup* transport = nullptr;
};

// Milliseconds spent per stage (all lights together), for `compare`'s and `bench`'s timings.
struct EstimateTimings {
    double light_tables_ms = 0.0;
    double heuristic_ms = 0.0;     // backward chain + heuristic, or forward
    double reflectivity_ms = 0.0;  // scene sampling for the reflective heuristic / indirect share
    double transport_ms = 0.0;     // the region transport's build (Embree scene + transfers)
    double query_ms = 0.0;         // point -> node lookups and sums
    double total_ms = 0.0;
    std::vector<std::string> warnings;  // lights moved out of solid, points that reach no node
};

// `--node-spacing` of estimate, compare and sweep (SkeletonOptions::node_spacing): an error unless finite
// and >= 0.
Status check_node_spacing(double spacing);

// Errors: a light that cannot be placed (see build_light_table), an invalid light.
Result<std::vector<PointEstimate>> estimate_points(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                                   std::span<const QueryPoint> points, Heuristic heuristic,
                                                   const EstimateOptions& options = {},
                                                   EstimateTimings* timings = nullptr);

}  // namespace skelgi
