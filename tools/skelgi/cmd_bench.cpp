// skelgi bench SCENE [--res N] [--runs K] [--json]: timings (medians over K runs) and memory of each
// stage, one JSON section per module (tools/skelgi/bench.h).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include <fmt/core.h>

#include "engine/pipeline/scene_grid.h"
#include "skeleton/distance.h"
#include "skeleton/export.h"
#include "skeleton/voxelize_cpu.h"
#include "tools/skelgi/bench.h"
#include "tools/skelgi/bench_lights.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "util/parallel.h"
#include "util/timing.h"

namespace skelgi::cli {

double median(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t m = v.size() / 2;
    return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

namespace {

using Clock = std::chrono::steady_clock;

// Resident and peak resident set of this process, bytes (Linux /proc/self/status).
struct Rss {
    std::size_t now = 0, peak = 0;
};
Rss read_rss() {
    Rss r;
    std::ifstream in("/proc/self/status");
    std::string key;
    while (in >> key) {
        std::size_t kb = 0;
        if (key == "VmRSS:" && in >> kb) r.now = kb * 1024;
        else if (key == "VmHWM:" && in >> kb) r.peak = kb * 1024;
    }
    return r;
}
// Resets the peak (VmHWM) to the current resident size, so a peak can be read per stage.
void reset_peak_rss() {
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
}

struct BenchArgs {
    std::string scene;
    int res = config::kDefaultSkeletonRes;
    int runs = 5;
    bool json = false;
    int frames = 0;
    std::uint32_t width = 1280, height = 720;
    int transport_cell = TransportOptions{}.cell_voxels;
    int transport_coarse = TransportOptions{}.coarse_cell_voxels;
    int transport_light_rays = TransportOptions{}.light_rays;
};

}  // namespace

nlohmann::json bench_skeleton(BenchContext& ctx) {
    nlohmann::json out;
    // Distance map alone, for the comparison with the edt package (tools/bench/compare_edt.py).
    std::vector<double> edt_ms;
    for (int r = 0; r < ctx.runs; ++r) {
        const auto t0 = Clock::now();
        const std::vector<std::uint32_t> d2 = squared_distance_map(ctx.grid);
        edt_ms.push_back(ms_since(t0));
        if (d2.empty()) return {{"error", "empty distance map"}};
    }
    const double voxels = double(ctx.grid.voxel_count());
    out["distance_map_ms"] = median(edt_ms);
    out["distance_map_mvoxel_per_s"] = voxels / (median(edt_ms) * 1e3);

    // The build at one thread (timings_ms, memory) and at every count of skeleton_threads, interleaved
    // round by round so that load changes hit every count alike.
    std::vector<int> counts = {1, 2, resolve_thread_count(0)};
    std::sort(counts.begin(), counts.end());
    counts.erase(std::unique(counts.begin(), counts.end()), counts.end());
    std::vector<std::vector<double>> t(counts.size() * 6);
    std::size_t peak_bytes = 0, resident_bytes = 0;
    bool same_across_threads = true;
    for (int r = 0; r < ctx.runs; ++r)
        for (std::size_t c = 0; c < counts.size(); ++c) {
            SkeletonOptions options = ctx.options;
            options.threads = counts[c];
            if (counts[c] == 1) ctx.skeleton.reset();
            const Rss before = read_rss();
            reset_peak_rss();
            Result<Skeleton> s = build_skeleton(ctx.grid, options);
            const Rss after = read_rss();
            if (!s) return {{"error", s.error().message}};
            const SkeletonTimings& k = s->timings;
            const double v[6] = {k.distance, k.opening, k.collapse, k.graph, k.mapping, k.total};
            for (int i = 0; i < 6; ++i) t[c * 6 + std::size_t(i)].push_back(v[i]);
            if (counts[c] == 1) {
                // the peak above the resident set before the build (grid and scene excluded), clear_refs permitting
                peak_bytes = std::max(peak_bytes, after.peak > before.now ? after.peak - before.now : 0);
                resident_bytes = after.now > before.now ? after.now - before.now : 0;
                ctx.skeleton.emplace(std::move(s).value());
            } else if (ctx.skeleton) {
                const Skeleton& one = *ctx.skeleton;
                bool same = s->graph.position == one.graph.position && s->graph.maxball == one.graph.maxball &&
                            s->graph.edges.size() == one.graph.edges.size() &&
                            s->map.palette_index == one.map.palette_index && s->map.palette == one.map.palette;
                for (std::size_t e = 0; same && e < one.graph.edges.size(); ++e)
                    same = s->graph.edges[e].a == one.graph.edges[e].a && s->graph.edges[e].b == one.graph.edges[e].b;
                same_across_threads = same_across_threads && same;
            }
        }
    nlohmann::json stats = nlohmann::json::parse(skeleton_stats_json(ctx.grid, *ctx.skeleton));
    stats.update(out);
    out = std::move(stats);
    const char* names[6] = {"distance", "opening", "collapse", "graph", "mapping", "total"};
    for (int i = 0; i < 6; ++i) out["timings_ms"][names[i]] = median(t[std::size_t(i)]);
    out["skeleton_threads"] = counts;
    for (std::size_t c = 0; c < counts.size(); ++c)
        for (int i = 0; i < 6; ++i)
            out["timings_ms_by_threads"][std::to_string(counts[c])][names[i]] = median(t[c * 6 + std::size_t(i)]);
    out["same_skeleton_across_threads"] = same_across_threads;
    out["memory_bytes"]["build_peak_rss"] = peak_bytes;
    out["memory_bytes"]["resident_rss_growth"] = resident_bytes;
    out["memory_bytes"]["resident"] = ctx.grid.solid_bits.size() * 8 + ctx.skeleton->memory.skeleton;
    return out;
}

namespace {

int run_bench(const BenchArgs& a) {
    if (a.runs < 1) return fail("--runs: must be at least 1");
    Result<Scene> scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    warn_no_lights(*scene, "the lights and frame_ms sections are skipped (add a light to time them)");
    BenchContext ctx;
    ctx.scene = &*scene;
    ctx.res = a.res;
    ctx.runs = a.runs;
    ctx.frames = a.frames;
    ctx.width = a.width;
    ctx.transport_cell = a.transport_cell;
    ctx.transport_coarse = a.transport_coarse;
    ctx.transport_light_rays = a.transport_light_rays;
    ctx.height = a.height;
    ctx.memory_budget = config::kGridMemoryBudget;
    nlohmann::json report;
    report["scene"] = scene->source;
    report["runs"] = a.runs;
    report["triangles"] = scene->triangle_count();
    {
        std::vector<double> ms;
        for (int r = 0; r < a.runs; ++r) {
            const auto t0 = Clock::now();
            Result<VoxelGrid> g = voxelize_scene(*scene, a.res, ctx.memory_budget);
            ms.push_back(ms_since(t0));
            if (!g) return fail(g.error());
            ctx.grid = std::move(g).value();
        }
        report["voxelize_cpu_ms"] = median(ms);
    }
    report["resolution"] = {ctx.grid.dims.x, ctx.grid.dims.y, ctx.grid.dims.z};
    // Sections, in order; later ones may use what earlier ones left in the context.
    const std::vector<std::pair<const char*, std::function<nlohmann::json(BenchContext&)>>> sections = {
        {"skeleton", bench_skeleton},
        {"door_edit", bench_door_edit},
        {"lights",
         [](BenchContext& c) {
             const int counts[] = {1, 8, 64};
             TransportSetup setup = embree_transport();
             setup.options.cell_voxels = c.transport_cell;
             setup.options.coarse_cell_voxels = c.transport_coarse;
             setup.options.light_rays = c.transport_light_rays;
             Result<SceneTransport> t = build_scene_transport(*c.scene, c.grid, *c.skeleton, setup);
             nlohmann::json j = bench_lights_case(*c.scene, c.grid, *c.skeleton, c.runs, counts, t ? &*t : nullptr);
             if (!t) j["transport_error"] = t.error().message;
             return j;
         }},
        {"voxelize", bench_voxelize},
        {"frame_ms", bench_frames},
        //@bench-sections
    };
    for (const auto& [name, run] : sections) {
        if (scene->lights.empty() && (std::string_view(name) == "lights" || std::string_view(name) == "frame_ms")) {
            report[name] = {{"skipped", "the scene has no lights"}};
            continue;
        }
        nlohmann::json j = run(ctx);
        if (j.contains("error")) return fail(scene->source + ": bench " + name + ": " + j["error"].get<std::string>());
        report[name] = j;
    }
    if (a.json) {
        fmt::print("{}\n", report.dump(2));
        return 0;
    }
    const nlohmann::json& s = report["skeleton"];
    fmt::print("scene {} at {} ({} x {} x {}), medians of {} runs\n", scene->source, a.res, ctx.grid.dims.x, ctx.grid.dims.y,
               ctx.grid.dims.z, a.runs);
    fmt::print("voxelize (CPU)  {:.1f} ms\n", report["voxelize_cpu_ms"].get<double>());
    fmt::print("distance map    {:.1f} ms ({:.1f} Mvoxel/s)\n", s["distance_map_ms"].get<double>(),
               s["distance_map_mvoxel_per_s"].get<double>());
    for (const char* k : {"distance", "opening", "collapse", "graph", "mapping", "total"})
        fmt::print("skeleton {:<9} {:.1f} ms\n", k, s["timings_ms"][k].get<double>());
    fmt::print("memory          build peak {:.1f} MiB (RSS), resident {:.1f} MiB\n",
               double(s["memory_bytes"]["build_peak_rss"].get<std::size_t>()) / 1048576.0,
               double(s["memory_bytes"]["resident"].get<std::size_t>()) / 1048576.0);
    for (const auto& [name, j] : report.items())
        if (name != "skeleton" && j.is_object() && j.contains("per_light_ms")) fmt::print("{}: {}\n", name, j.dump());
    if (report.contains("voxelize")) fmt::print("voxelize: {}\n", report["voxelize"].dump());
    return 0;
}

}  // namespace

Command add_bench_command(CLI::App& app) {
    auto args = std::make_shared<BenchArgs>();
    CLI::App* cmd = app.add_subcommand("bench", "Time each stage on a scene (medians over runs) and report memory");
    cmd->add_option("scene", args->scene, "builtin:<name> or a .gltf, .glb, .obj or .json scene file")->required();
    cmd->add_option("--res", args->res, fmt::format("Voxels along the longest side (default {}, as skeleton, estimate and compare; "
                                                    "render, view and icache draw at {}: util/config.h)",
                                                    config::kDefaultSkeletonRes, config::kDefaultDrawSkeletonRes));
    cmd->add_option("--runs", args->runs, "Runs per measurement; the median is reported (default 5)");
    cmd->add_flag("--json", args->json, "Print one JSON object");
    cmd->add_option("--frames", args->frames, "Frames per phase of the frame_ms section (default 0: skipped)")->check(CLI::Range(1, 100000));
    cmd->add_option("--transport-cell", args->transport_cell,
                    "the region transport's cell, in voxels a side (default 8; docs/transport.md)")->check(CLI::Range(1, 64));
    cmd->add_option("--transport-coarse", args->transport_coarse,
                    "the region transport's coarse level, cells in voxels a side (default 32, 0: none; docs/transport.md)")
        ->check(CLI::Range(0, 4096));
    cmd->add_option("--transport-light-rays", args->transport_light_rays,
                    "the region transport's rays from each light per light change (default 4096; docs/transport.md)")
        ->check(CLI::Range(1, 1 << 22));
    cmd->add_option("--width", args->width, "frame_ms image width (default 1280)")->check(CLI::Range(1u, 16384u));
    cmd->add_option("--height", args->height, "frame_ms image height (default 720)")->check(CLI::Range(1u, 16384u));
    return {cmd, [args]() { return run_bench(*args); }};
}

}  // namespace skelgi::cli
