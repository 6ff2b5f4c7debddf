// `skelgi bench`, light section: per-light cost of the light table and of each heuristic on a built
// skeleton, and how it grows with the number of lights. Medians of repeated runs, one core.
#pragma once
#include <span>

#include <nlohmann/json.hpp>

#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/skeleton.h"

namespace skelgi {

// Keys: graph_nodes, reachable_nodes, per_light_ms {table, backward, forward, reflective} (medians over
// `runs`, the scene's first light), visibility_tests_per_node, reflectivity_ms (the per-scene surface
// sampling the reflective heuristic needs, once), and lights: [{count, total_ms {table, backward, forward,
// reflective}, per_light_ms {...}}] for each count in `light_counts`, the extra lights placed on reachable
// skeleton nodes spread along the first light's table. {"error": ...} when the scene has no usable light.
// With `transport` (built on this skeleton): per_light_ms.transport (the transport's step for the first
// light, median, from nothing), per_light_ms.transport_move (the same light moved by 1 % of the grid's
// diagonal, started from its solution before the move: what a walkthrough drag costs; point and spot lights,
// with transport_move_sweeps), per_light_ms.transport_total (with its table), transport_build_ms (Embree scene +
// transfers, one thread), transport_bytes (resident), and transport {regions, regions_with_receivers,
// patches, receivers, transfer_entries, build_rays, embree_scene_ms, light_rays, sweeps, lost_gather_fraction}.
nlohmann::json bench_lights_case(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton, int runs,
                                 std::span<const int> light_counts, const SceneTransport* transport = nullptr);

}  // namespace skelgi
