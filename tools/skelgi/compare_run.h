// What `skelgi compare` and `skelgi sweep` share: the reference at a set of points, every skeleton
// heuristic and the probe-grid baseline at the same points, and their factor-error summaries.
#pragma once
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "reference/accuracy.h"
#include "reference/probe_grid.h"
#include "reference/tracer.h"
#include "skeleton/skeleton.h"
#include "util/result.h"

namespace skelgi::cli {

struct ReferenceSet {
    std::vector<QueryPoint> points;
    std::vector<reference::PointIrradiance> values;
    std::vector<reference::PointClass> classes;
    std::vector<bool> usable;  // false where the reference is exactly 0 (no light reaches the point)
    reference::TraceStats stats;
};

ReferenceSet compute_reference(const reference::Tracer& tracer, std::vector<QueryPoint> points,
                               const reference::PointOptions& options);

// `n` points sampled over the surfaces (reference::sample_surface_points) and their reference. The sampler's
// light test cannot see every path the reference does, so a point can still trace to exactly 0; such points
// are replaced by freshly sampled ones (named "<name>+<round>", up to 4 rounds) until n are lit. When fewer
// than n come back, `shortfall` says why in one line; otherwise it is left empty.
ReferenceSet sample_reference(const reference::Tracer& tracer, const Scene& scene, std::size_t n, std::uint64_t seed,
                              const reference::PointOptions& options, std::string* shortfall);

// The points and reference of a `skelgi compare --json` output, to judge new estimates without tracing
// again. Errors: unreadable file, missing keys.
Result<ReferenceSet> load_reference_json(const std::string& path);

// One method's answer at every point, and what it cost.
struct MethodResult {
    std::string name;
    std::vector<glm::dvec3> E;
    double ms = 0.0;           // this method's own time (heuristic: light tables + heuristic + queries)
    double shared_ms = 0.0;    // time shared with other methods of its family (voxelize + skeleton)
    std::string detail;        // one line: resolution, nodes, rays per probe
};

struct SkeletonSetup {
    int res = 0;
    double node_spacing = 0.0;      // SkeletonOptions::node_spacing the skeleton was built with
    std::uint32_t nodes = 0;
    std::size_t lattice_nodes = 0;  // graph nodes before the chains were resampled
    std::size_t distinct_nodes = 0; // different nodes the points read (their voxel->node lookups)
    std::size_t points_without_node = 0;
    std::size_t skeleton_bytes = 0; // graph + voxel->node map, resident after the build
    double voxelize_ms = 0.0, skeleton_ms = 0.0;
};

// The three heuristics, each as the node value alone ("backward") and as exact direct plus the skeleton's
// indirect share ("backward+direct"): six methods, on a skeleton built with `options`.
Result<std::vector<MethodResult>> run_heuristics(const Scene& scene, int res, std::span<const QueryPoint> points,
                                                 SkeletonSetup* setup, const SkeletonOptions& options = {});

// A probe grid of about `probe_count` probes with `rays_per_probe` rays each, or, when it is 0, as many rays
// as fit in `budget_ms` (measured with a 16-ray pass, at least 16), traced on `threads` (0: all cores).
reference::ProbeGrid equal_time_probe_grid(const reference::Tracer& tracer, const Scene& scene, std::size_t probe_count,
                                          int rays_per_probe, double budget_ms, std::uint64_t seed, int threads = 0);

// Probes as many as `probe_count`, with `rays_per_probe` rays, or, when it is 0, as many rays as fit in
// `budget_ms` (measured with a 16-ray pass). Two methods: "probes" (all light from the probes) and
// "probes+direct" (exact direct light from the tracer, indirect from the probes).
std::vector<MethodResult> run_probes(const reference::Tracer& tracer, const Scene& scene,
                                     std::span<const QueryPoint> points, std::size_t probe_count, int rays_per_probe,
                                     double budget_ms, std::uint64_t seed);

struct MethodSummary {
    reference::FactorSummary all;
    std::array<reference::FactorSummary, 3> by_class;  // direct, indirect, dark
};

MethodSummary summarize_method(const MethodResult& method, const ReferenceSet& ref);

}  // namespace skelgi::cli
