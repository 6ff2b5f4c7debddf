// docs/method.md steps 7-8 for one light, start to finish: its light table and its heuristic's per-node
// output, as one value. A scene's lighting is a vector of these, so moving a light recomputes only its
// entry and adding or removing a light costs only that light. The renderer's skeleton job and the point
// queries both use it.
#pragma once
#include <span>
#include <vector>

#include "graph.h"
#include "grid.h"
#include "heuristics.h"
#include "light_table.h"
#include "reflectivity.h"
#include "result.h"

namespace skelgi {

struct HeuristicSettings {
    Heuristic heuristic = Heuristic::Backward;
    ForwardOptions forward;
    LightTableOptions placement;
    const NodeReflectivity* reflectivity = nullptr;  // required by Heuristic::Reflective
};

struct LitLight {
    LightSource source;
    LightTable table;
    NodeIrradiance irradiance;
    double table_ms = 0.0, heuristic_ms = 0.0;  // wall time of the two steps
};

// Errors: those of build_light_table, or Reflective without reflectivity.
Result<LitLight> light_skeleton(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                const LightSource& source, const HeuristicSettings& settings);

// Sum over lights per node; the direction is the irradiance-weighted (by the RGB sum) mean of the lights'
// directions, normalised, 0 where no light arrives or the directions cancel.
NodeIrradiance total_irradiance(std::span<const LitLight> lights, std::uint32_t node_count);

}  // namespace skelgi
