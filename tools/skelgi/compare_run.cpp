#include "tools/skelgi/compare_run.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <fstream>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/estimate_points.h"
#include "engine/pipeline/pipeline.h"
#include "reference/probe_grid.h"
#include "reference/rng.h"
#include "skeleton/heuristics.h"
#include "skeleton/skeleton.h"
#include "tools/skelgi/scene_setup.h"
#include "util/timing.h"

namespace skelgi::cli {

namespace {

using Clock = std::chrono::steady_clock;

// Light classes (direct / indirect / dark, relative to the 90th percentile) and usability per point.
void classify_points(ReferenceSet& r) {
    std::vector<double> lum;
    for (const auto& v : r.values) lum.push_back(reference::luminance(v.E));
    const double bright = reference::quantile(lum, 0.9);
    for (const auto& v : r.values) {
        r.classes.push_back(reference::classify(v, bright));
        r.usable.push_back(reference::luminance(v.E) > 0.0);
    }
}
}  // namespace

ReferenceSet compute_reference(const reference::Tracer& tracer, std::vector<QueryPoint> points,
                               const reference::PointOptions& options) {
    ReferenceSet r;
    r.points = std::move(points);
    r.values = tracer.irradiance(r.points, options, &r.stats);
    classify_points(r);
    return r;
}

ReferenceSet sample_reference(const reference::Tracer& tracer, const Scene& scene, std::size_t n, std::uint64_t seed,
                              const reference::PointOptions& options, std::string* shortfall) {
    ReferenceSet r;
    const std::vector<QueryPoint> first = reference::sample_surface_points(scene, tracer, n, seed);
    std::size_t unlit = 0;
    const auto add_lit = [&](const std::vector<QueryPoint>& points, const std::string& suffix) {
        reference::TraceStats stats;
        const std::vector<reference::PointIrradiance> values = tracer.irradiance(points, options, &stats);
        r.stats.seconds += stats.seconds;
        r.stats.samples += stats.samples;
        r.stats.rays += stats.rays;
        for (std::size_t i = 0; i < points.size() && r.points.size() < n; ++i) {
            if (!(reference::luminance(values[i].E) > 0.0)) {
                ++unlit;
                continue;
            }
            r.points.push_back(points[i]);
            r.points.back().name += suffix;
            r.values.push_back(values[i]);
        }
    };
    add_lit(first, "");
    constexpr std::uint64_t kRefills = 4;
    for (std::uint64_t round = 1; round <= kRefills && !first.empty() && r.points.size() < n; ++round) {
        const std::size_t missing = n - r.points.size();
        // Twice what is missing: the points that replace unlit ones are as likely to be unlit.
        const std::vector<QueryPoint> more =
            reference::sample_surface_points(scene, tracer, 2 * missing + 2, reference::mix_seed(seed, 0xf111 + round));
        if (more.empty()) break;
        add_lit(more, "+" + std::to_string(round));
    }
    classify_points(r);
    if (shortfall) {
        shortfall->clear();
        if (r.points.size() < n && first.size() < n)
            *shortfall = fmt::format("{}: {} of {} points: the sampler found too few surface points that face the scene's "
                                     "inside and see a light", scene.source, r.points.size(), n);
        else if (r.points.size() < n)
            *shortfall = fmt::format("{}: {} of {} points: {} sampled points traced to exactly 0 (no light reached them) and "
                                     "{} rounds of replacements did not make up for them",
                                     scene.source, r.points.size(), n, unlit, kRefills);
    }
    return r;
}

namespace {
glm::dvec3 vec_from_json(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

}  // namespace

Result<ReferenceSet> load_reference_json(const std::string& path) {
    std::ifstream in(path);
    if (!in) return make_error(path + ": cannot open");
    nlohmann::json doc;
    try {
        in >> doc;
        ReferenceSet r;
        for (const auto& p : doc.at("points")) {
            r.points.push_back({p.at("name").get<std::string>(), vec_from_json(p.at("p")), vec_from_json(p.at("n"))});
            reference::PointIrradiance v;
            const auto& ref = p.at("reference");
            v.E = vec_from_json(ref.at("E"));
            v.stderr_E = vec_from_json(ref.at("stderr"));
            v.E_direct = vec_from_json(ref.at("E_direct"));
            v.samples = ref.at("samples").get<std::uint64_t>();
            v.stderr_luminance = ref.value("stderr_luminance", reference::luminance(v.stderr_E));
            r.values.push_back(v);
        }
        r.stats.seconds = doc.at("reference").at("seconds").get<double>();
        r.stats.samples = doc.at("reference").at("samples").get<std::uint64_t>();
        classify_points(r);
        if (r.points.empty()) return make_error(path + ": no points");
        return r;
    } catch (const std::exception& e) {
        return make_error(path + ": not a `skelgi compare --json` output (" + std::string(e.what()) + ")");
    }
}

Result<std::vector<MethodResult>> run_heuristics(const Scene& scene, int res, std::span<const QueryPoint> points,
                                                 SkeletonSetup* setup, const SkeletonOptions& skeleton_options) {
    GeometryOptions geometry;
    geometry.res = res;
    geometry.skeleton = skeleton_options;
    Result<SceneGeometry> g = build_geometry(scene, geometry);
    if (!g) return g.error();
    const VoxelGrid* grid = &g->grid;
    const Skeleton* skeleton = &g->skeleton;
    const double voxelize_ms = g->voxelize_ms, skeleton_ms = g->skeleton_ms;
    SkeletonSetup s;
    s.res = res;
    s.node_spacing = skeleton_options.node_spacing;
    s.nodes = skeleton->graph.node_count();
    s.lattice_nodes = skeleton->stats.lattice_nodes;
    s.skeleton_bytes = skeleton->memory.skeleton;
    s.voxelize_ms = voxelize_ms;
    s.skeleton_ms = skeleton_ms;
    std::vector<MethodResult> out;
    for (EstimateTerms terms : {EstimateTerms::HeuristicOnly, EstimateTerms::ExactDirectPlusIndirect}) {
        for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport}) {
            // The transport is indirect light only: it is compared beside exact direct light, not alone.
            if (h == Heuristic::Transport && terms == EstimateTerms::HeuristicOnly) continue;
            EstimateOptions options;
            options.terms = terms;
            options.transport = &embree_transport();
            EstimateTimings timings;
            const auto t0 = Clock::now();
            auto estimates = estimate_points(scene, *grid, *skeleton, points, h, options, &timings);
            if (!estimates) return estimates.error();
            if (out.empty()) {  // every method looks the points up in the same map
                std::vector<std::uint32_t> nodes;
                for (const PointEstimate& e : *estimates) {
                    if (e.node == kNoNode) ++s.points_without_node;
                    else nodes.push_back(e.node);
                }
                std::sort(nodes.begin(), nodes.end());
                s.distinct_nodes = std::size_t(std::unique(nodes.begin(), nodes.end()) - nodes.begin());
            }
            MethodResult m;
            m.name = std::string(heuristic_name(h)) + (terms == EstimateTerms::HeuristicOnly ? "" : "+direct");
            m.ms = ms_since(t0);
            m.shared_ms = voxelize_ms + skeleton_ms;
            m.detail = fmt::format("res {}, spacing {:g}, {} nodes", res, skeleton_options.node_spacing,
                                   skeleton->graph.node_count());
            for (const PointEstimate& e : *estimates) m.E.push_back(e.E);
            out.push_back(std::move(m));
        }
    }
    if (setup) *setup = s;
    return out;
}

reference::ProbeGrid equal_time_probe_grid(const reference::Tracer& tracer, const Scene& scene, std::size_t probe_count,
                                          int rays_per_probe, double budget_ms, std::uint64_t seed, int threads) {
    reference::ProbeOptions o;
    o.target_probes = std::max<std::size_t>(1, probe_count);
    o.seed = seed;
    o.threads = threads;
    o.rays_per_probe = rays_per_probe > 0 ? rays_per_probe : 16;
    reference::ProbeGrid grid = reference::build_probe_grid(tracer, scene.bounds(), o);
    if (rays_per_probe <= 0) {
        // Equal time: scale the calibration pass to the budget (at least 16 rays, the calibration).
        const double per_ray = grid.ms / 16.0;
        const int rays = int(std::clamp(budget_ms / std::max(per_ray, 1e-6), 16.0, 16384.0));
        if (rays > 16) {
            o.rays_per_probe = rays;
            grid = reference::build_probe_grid(tracer, scene.bounds(), o);
        }
    }
    return grid;
}

std::vector<MethodResult> run_probes(const reference::Tracer& tracer, const Scene& scene,
                                     std::span<const QueryPoint> points, std::size_t probe_count, int rays_per_probe,
                                     double budget_ms, std::uint64_t seed) {
    const reference::ProbeGrid grid = equal_time_probe_grid(tracer, scene, probe_count, rays_per_probe, budget_ms, seed);
    MethodResult total, plus_direct;
    total.name = "probes";
    plus_direct.name = "probes+direct";
    auto t0 = Clock::now();
    for (const QueryPoint& q : points) total.E.push_back(reference::probe_irradiance(grid, tracer, q.p, q.n, false));
    total.ms = grid.ms + ms_since(t0);
    // Direct light from the tracer with its own light samples (exact for point and spot lights).
    reference::PointOptions direct_options;
    direct_options.spp = 64;
    direct_options.trace.max_bounces = 0;
    direct_options.trace.seed = seed + 7;
    direct_options.trace.progress = false;
    t0 = Clock::now();
    const auto direct = tracer.irradiance(points, direct_options);
    for (std::size_t i = 0; i < points.size(); ++i)
        plus_direct.E.push_back(direct[i].E + reference::probe_irradiance(grid, tracer, points[i].p, points[i].n, true));
    plus_direct.ms = grid.ms + ms_since(t0);
    const std::string detail = fmt::format("{} probes ({}x{}x{}), {} rays each", grid.count(), grid.dims.x, grid.dims.y,
                                           grid.dims.z, grid.rays_per_probe);
    total.detail = plus_direct.detail = detail;
    return {std::move(total), std::move(plus_direct)};
}

MethodSummary summarize_method(const MethodResult& method, const ReferenceSet& ref) {
    std::vector<double> factors;
    std::vector<std::uint8_t> over;
    std::array<std::vector<double>, 3> cf;
    std::array<std::vector<std::uint8_t>, 3> co;
    for (std::size_t i = 0; i < ref.points.size(); ++i) {
        if (!ref.usable[i]) continue;
        const double e = reference::luminance(method.E[i]), r = reference::luminance(ref.values[i].E);
        const double f = reference::factor_error(e, r);
        factors.push_back(f);
        over.push_back(e >= r ? 1 : 0);
        cf[std::size_t(ref.classes[i])].push_back(f);
        co[std::size_t(ref.classes[i])].push_back(e >= r ? 1 : 0);
    }
    MethodSummary s;
    s.all = reference::summarize(factors, over);
    for (std::size_t c = 0; c < 3; ++c) s.by_class[c] = reference::summarize(cf[c], co[c]);
    return s;
}

}  // namespace skelgi::cli
