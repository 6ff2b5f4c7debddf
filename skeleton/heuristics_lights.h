// One light, start to finish (docs/method.md steps 7-8): its light table and its heuristic's per-node output,
// as one value. A scene's lighting is a vector of these, so moving a light recomputes only its entry, and
// adding or removing a light costs only that light. node_values() is the one place that maps a Heuristic to
// its function: the pipeline and the job go through it.
#pragma once
#include <functional>
#include <span>
#include <vector>

#include "skeleton/bounce.h"
#include "skeleton/graph.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/light_table.h"
#include "skeleton/reflectivity.h"
#include "skeleton/skeleton.h"
#include "util/result.h"

namespace skelgi {

// Heuristic::Transport's per-light step, supplied by the layer that holds the scene's triangles and the
// region transfers (engine/pipeline/transport.h): the light's indirect term per region. `previous` (may be
// null): this light's last result on the same geometry, whose solution the solve starts from.
using TransportFn = std::function<Result<NodeIrradiance>(const LightTable& table, const LightSource& source,
                                                         const NodeIrradiance* previous)>;

struct HeuristicSettings {
    Heuristic heuristic = Heuristic::Backward;
    ForwardOptions forward;
    LightTableOptions placement;
    const NodeReflectivity* reflectivity = nullptr;  // required by Heuristic::Reflective
    // When given, each light also gets its indirect share (skeleton/bounce.h), what the renderer and the
    // point estimates' direct + indirect terms add to exact direct light.
    const BounceGather* bounce = nullptr;
    // Required by Heuristic::Transport; its result is the light's indirect term (no share is applied).
    TransportFn transport;
};

// The node values of settings.heuristic for one light whose table is built. Errors: Reflective without
// reflectivity, Transport without its function, and that function's.
// `previous`: passed to the transport (the heuristics start from nothing).
Result<NodeIrradiance> node_values(const SkeletonGraph& graph, const VoxelGrid& grid, const LightTable& table,
                                   const LightSource& source, const HeuristicSettings& settings,
                                   const NodeIrradiance* previous = nullptr);

struct LitLight {
    LightSource source;
    LightTable table;
    NodeIrradiance irradiance;  // the heuristic's node values
    NodeIrradiance indirect;    // their indirect share (empty unless HeuristicSettings::bounce was given)
    double table_ms = 0.0, heuristic_ms = 0.0;  // wall time of the two steps (the share counts as heuristic)
};

// Errors: those of build_light_table and node_values.
Result<LitLight> light_skeleton(const Skeleton& skeleton, const VoxelGrid& grid, const LightSource& source,
                                const HeuristicSettings& settings);
// The same on a graph and map made by hand (tests): the table computes its own surface statistics.
Result<LitLight> light_skeleton(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map,
                                const LightSource& source, const HeuristicSettings& settings);

// Sum over lights per node; the direction is the irradiance-weighted (by the RGB sum) mean of the lights'
// directions, normalised, 0 where no light arrives or the directions cancel.
NodeIrradiance total_irradiance(std::span<const LitLight> lights, std::uint32_t node_count);

}  // namespace skelgi
