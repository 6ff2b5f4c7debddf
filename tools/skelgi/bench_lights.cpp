#include "tools/skelgi/bench_lights.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/transport.h"
#include "skeleton/bounce.h"
#include "skeleton/heuristics.h"
#include "skeleton/light_table.h"
#include "util/timing.h"

namespace skelgi {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
    if (v.empty()) return -1.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct StepTimes {
    double table = 0, backward = 0, forward = 0, reflective = 0, indirect_share = 0;
    std::uint64_t visibility_tests = 0;
    std::size_t reachable = 0;
};

// One light through every step, each timed on its own (the reflective step recomputes its chain, as a
// renderer running only that heuristic would).
StepTimes time_light(const Skeleton& sk, const VoxelGrid& grid, const LightSource& light, const NodeReflectivity& refl,
                     const BounceGather& bounce, bool& ok) {
    StepTimes t;
    auto t0 = Clock::now();
    auto table = build_light_table(sk, grid, light);
    t.table = ms_since(t0);
    ok = bool(table);
    if (!ok) return t;
    t.reachable = table->order.size();
    t0 = Clock::now();
    const BackwardChain chain = backward_chain(sk.graph, grid, *table);
    const NodeIrradiance b = backward_irradiance(sk.graph, *table, light, chain);
    t.backward = ms_since(t0);
    t.visibility_tests = chain.visibility_tests;
    t0 = Clock::now();
    const NodeIrradiance f = forward_irradiance(sk.graph, grid, *table, light);
    t.forward = ms_since(t0);
    t0 = Clock::now();
    const NodeIrradiance r = reflective_irradiance(sk.graph, *table, light, backward_chain(sk.graph, grid, *table), refl);
    t.reflective = ms_since(t0);
    // What every heuristic's values go through before the renderer shows them (timed on backward's).
    t0 = Clock::now();
    const NodeIrradiance share = indirect_share(bounce, sk.graph, grid, *table, b);
    t.indirect_share = ms_since(t0);
    // Keep the optimiser from dropping the work it times.
    ok = !b.irradiance.empty() && !f.irradiance.empty() && !r.irradiance.empty() && !share.irradiance.empty();
    return t;
}

// total: what one light costs as the renderer uses it, table + the slowest heuristic + the indirect share.
nlohmann::json times_json(double table, double backward, double forward, double reflective, double share) {
    return {{"table", table},
            {"backward", backward},
            {"forward", forward},
            {"reflective", reflective},
            {"indirect_share", share},
            {"total", table + std::max({backward, forward, reflective}) + share}};
}

// The ray queries one at a time (SurfaceRays' default batch loops), to time the batched ones against.
class OneRayAtATime final : public SurfaceRays {
public:
    explicit OneRayAtATime(const SurfaceRays& rays) : rays_(rays) {}
    Hit closest(glm::dvec3 origin, glm::dvec3 dir) const override { return rays_.closest(origin, dir); }
    bool visible(glm::dvec3 p, glm::dvec3 q) const override { return rays_.visible(p, q); }

private:
    const SurfaceRays& rays_;
};

// The region transport: its build (one thread, as the job runs it) and, per light move, the step that
// recomputes a light's terms (light rays, bounces, fit), beside the light table the move also needs.
void bench_transport(nlohmann::json& j, const Skeleton& skeleton, const VoxelGrid& grid, const LightSource& light,
                     const SceneTransport& setup, int runs) {
    const RegionTransport& tr = *setup.transport;
    auto table = build_light_table(skeleton, grid, light);
    if (!table) return;
    std::vector<double> step;
    TransportLightStats stats;
    for (int i = 0; i < std::max(1, runs); ++i) {
        const NodeIrradiance e = transport_irradiance(tr, *setup.rays, *table, light, &stats);
        step.push_back(stats.ms);
        if (e.irradiance.empty()) return;
    }
    j["per_light_ms"]["transport"] = median(step);
    j["per_light_ms"]["transport_total"] = j["per_light_ms"]["table"].get<double>() + median(step);
    // The light's rays traced as batches (the default) and one at a time, interleaved run by run.
    {
        const OneRayAtATime single(*setup.rays);
        std::vector<double> batched, one;
        for (int i = 0; i < std::max(1, runs); ++i)
            for (const SurfaceRays* r : {setup.rays.get(), static_cast<const SurfaceRays*>(&single)}) {
                TransportLightStats s;
                const NodeIrradiance e = transport_irradiance(tr, *r, *table, light, &s);
                (r == &single ? one : batched).push_back(s.rays_ms);
                if (e.irradiance.empty()) return;
            }
        j["transport_light_rays_ms"] = {{"batched", median(batched)}, {"one_at_a_time", median(one)}};
    }
    // A move as the walkthrough makes it (point and spot lights; area lights do not move): 1 % of the
    // grid's diagonal along +x (a sun: turned as far at half the diagonal), the solve started from the
    // light's solution before the move.
    if (light.kind != LightKind::Area) {
        const NodeIrradiance before = transport_irradiance(tr, *setup.rays, *table, light);
        LightSource moved = light;
        nudge_light(moved, 0.01 * tr.grid_diagonal, 0.5 * tr.grid_diagonal);
        auto moved_table = build_light_table(skeleton, grid, moved);
        if (moved_table) {
            std::vector<double> move;
            TransportLightStats move_stats;
            for (int i = 0; i < std::max(1, runs); ++i) {
                const NodeIrradiance e = transport_irradiance(tr, *setup.rays, *moved_table, moved, &move_stats, &before);
                move.push_back(move_stats.ms);
                if (e.irradiance.empty()) return;
            }
            j["per_light_ms"]["transport_move"] = median(move);
            j["transport_move_sweeps"] = move_stats.iterations;
            j["transport_move_coarse_corrections"] = move_stats.coarse_corrections;
        }
    }
    j["transport_build_ms"] = tr.build_ms + setup.rays_ms;
    const RegionTransport::BuildPhases& ph = tr.phases;
    j["transport_build_phases_ms"] = {{"embree_scene", setup.rays_ms}, {"regions", ph.regions},
                                      {"receivers", ph.receivers},     {"patches", ph.patches},
                                      {"form_factors", ph.form_factors}, {"rows", ph.rows},
                                      {"coarse", ph.coarse},           {"emitters", ph.emitters}};
    j["transport_bytes"] = tr.bytes();
    j["transport"] = {{"regions", tr.region_count},
                      {"regions_with_receivers", tr.regions},
                      {"patches", tr.patch_count},
                      {"receivers", tr.receivers},
                      {"transfer_entries", tr.transfer_entries()},
                      {"build_rays", tr.build_rays},
                      {"embree_scene_ms", setup.rays_ms},
                      {"light_rays", stats.light_rays},
                      {"sweeps", stats.iterations},
                      {"coarse_corrections", stats.coarse_corrections},
                      {"coarse_patches", tr.coarse_count},
                      {"coarse_entries", tr.coarse_column.size()},
                      {"step_ms", {{"light_rays", stats.rays_ms}, {"bounces", stats.solve_ms}, {"terms", stats.terms_ms}}},
                      {"lost_gather_fraction", tr.lost_gather_fraction}};
}

}  // namespace

nlohmann::json bench_lights_case(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton, int runs,
                                 std::span<const int> light_counts, const SceneTransport* transport) {
    nlohmann::json j;
    const std::vector<LightSource> sources = light_sources(scene);
    j["graph_nodes"] = skeleton.graph.node_count();
    if (sources.empty()) {
        j["error"] = "the scene has no lights";
        return j;
    }
    auto t0 = Clock::now();
    const NodeReflectivity refl = scene_reflectivity(scene, grid, skeleton.map, skeleton.graph.node_count());
    j["reflectivity_ms"] = ms_since(t0);
    t0 = Clock::now();
    const BounceGather bounce = bounce_gather(skeleton.graph, grid, refl);
    j["bounce_gather_ms"] = ms_since(t0);

    std::vector<double> table, backward, forward, reflective, share;
    StepTimes last;
    for (int i = 0; i < std::max(1, runs); ++i) {
        bool ok = false;
        last = time_light(skeleton, grid, sources.front(), refl, bounce, ok);
        if (!ok) {
            auto err = build_light_table(skeleton, grid, sources.front());
            j["error"] = err ? std::string("heuristic produced no output") : err.error().message;
            return j;
        }
        table.push_back(last.table);
        backward.push_back(last.backward);
        forward.push_back(last.forward);
        reflective.push_back(last.reflective);
        share.push_back(last.indirect_share);
    }
    j["reachable_nodes"] = last.reachable;
    j["visibility_tests_per_node"] = last.reachable ? double(last.visibility_tests) / double(last.reachable) : 0.0;
    j["per_light_ms"] = times_json(median(table), median(backward), median(forward), median(reflective), median(share));
    j["runs"] = std::max(1, runs);

    // More lights: copies of the first one moved onto reachable nodes spread along its table, so every
    // light has a real table to build. Each count is timed `runs` times; medians of the totals.
    auto base = build_light_table(skeleton, grid, sources.front());
    nlohmann::json counts = nlohmann::json::array();
    for (int count : light_counts) {
        if (count < 1 || !base) continue;
        std::vector<LightSource> lights;
        for (int k = 0; k < count; ++k) {
            LightSource l = sources.front();
            if (l.kind == LightKind::Area) {  // extra lights as points of the same flux: no emitter to sit on
                l.kind = LightKind::Point;
                l.intensity = emitted_flux(l) / (4.0 * 3.14159265358979323846);
            }
            const std::size_t at = base->order.size() * std::size_t(k) / std::size_t(count);
            if (k > 0) l.position = skeleton.graph.position[base->order[at]];
            lights.push_back(l);
        }
        std::vector<double> tt, tb, tf, tr, ts;
        for (int i = 0; i < std::max(1, runs); ++i) {
            StepTimes sum;
            for (const LightSource& l : lights) {
                bool ok = false;
                const StepTimes s = time_light(skeleton, grid, l, refl, bounce, ok);
                sum.table += s.table;
                sum.backward += s.backward;
                sum.forward += s.forward;
                sum.reflective += s.reflective;
                sum.indirect_share += s.indirect_share;
            }
            tt.push_back(sum.table);
            tb.push_back(sum.backward);
            tf.push_back(sum.forward);
            tr.push_back(sum.reflective);
            ts.push_back(sum.indirect_share);
        }
        const double n = double(count);
        counts.push_back({{"count", count},
                          {"total_ms", times_json(median(tt), median(tb), median(tf), median(tr), median(ts))},
                          {"per_light_ms", times_json(median(tt) / n, median(tb) / n, median(tf) / n, median(tr) / n,
                                                      median(ts) / n)}});
    }
    j["lights"] = counts;
    if (transport) bench_transport(j, skeleton, grid, sources.front(), *transport, runs);
    return j;
}

}  // namespace skelgi
