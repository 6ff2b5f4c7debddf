// `skelgi sweep`: the speed-versus-accuracy trade as a picture. Heuristics over voxel resolutions, the
// probe grid at equal time, and the path tracer over sample counts, all judged against one reference at
// the same points; a CSV, an SVG plot (median factor error versus time, log axes) and the headline: how
// much longer the path tracer needs to reach each heuristic's median error. With --light-move, the trade
// after a light move instead (sweep_light_move.h).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/estimate_points.h"
#include "reference/svg_plot.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "tools/skelgi/compare_run.h"
#include "tools/skelgi/sweep_light_move.h"
#include "util/atomic_file.h"

namespace skelgi::cli {

namespace {

constexpr const char* kDefaultSweepOut = "skelgi-out/sweep";
constexpr const char* kSweepFiles[] = {"sweep.csv", "sweep.svg", "headline.md"};
constexpr const char* kDefaultLightMoveOut = "skelgi-out/sweep-light-move";
constexpr const char* kLightMoveFiles[] = {"light-move.json", "light-move.md", "light-move.svg", "light-move.png"};
constexpr const char* kDefaultBudgets = "0.25,1,4,16,64";

struct SweepArgs {
    std::string scene;
    std::string out = kDefaultSweepOut;
    std::string reference;  // a `compare --json` output to reuse instead of tracing a new reference
    std::size_t sample = 200;
    std::vector<int> res = {32, 64, 128, 256};
    std::vector<std::uint64_t> spp_list = {1, 4, 16, 64, 256, 1024, 4096};
    std::uint64_t spp = std::uint64_t(1) << 20;
    double rel_error = 0.02;
    std::uint64_t seed = 1;
    int threads = 0;
    double node_spacing = SkeletonOptions{}.node_spacing;
    bool force = false;
    // --light-move (sweep_light_move.h)
    bool light_move = false, json = false;
    std::string budgets = kDefaultBudgets, camera;
    LightMoveOptions move;
};

// "0.25,1,4,16": positive, finite milliseconds, at least one; sorted, repeats dropped.
Result<std::vector<double>> parse_budgets(const std::string& text) {
    const std::string usage = fmt::format("--budgets '{}': expected positive milliseconds separated by commas (e.g. {})",
                                          text, kDefaultBudgets);
    std::vector<double> out;
    std::size_t at = 0;
    while (at <= text.size()) {
        const std::size_t comma = std::min(text.find(',', at), text.size());
        const std::string item = text.substr(at, comma - at);
        char* end = nullptr;
        const double v = item.empty() ? 0.0 : std::strtod(item.c_str(), &end);
        if (item.empty() || end != item.c_str() + item.size() || !std::isfinite(v) || !(v > 0.0))
            return make_error(usage);
        out.push_back(v);
        at = comma + 1;
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

int run_light_move(SweepArgs a, bool res_given, bool spp_given) {
    Result<std::vector<double>> budgets = parse_budgets(a.budgets);
    if (!budgets) return fail(budgets.error());
    a.move.budgets_ms = std::move(*budgets);
    if (res_given && a.res.size() != 1) return fail("--res with --light-move: one resolution");
    a.move.pixel.res = res_given ? a.res.front() : 128;
    if (spp_given) {
        if (a.spp > 65536) return fail("--spp with --light-move: at most 65536 per pixel");
        a.move.pixel.spp = int(a.spp);
    }
    a.move.pixel.seed = a.seed;
    a.move.pixel.threads = a.threads;
    const std::string out = a.out == kDefaultSweepOut ? std::string(kDefaultLightMoveOut) : a.out;
    const OutputPolicy policy{a.force, kDefaultLightMoveOut};
    for (const char* file : kLightMoveFiles)
        if (auto ok = check_writable(std::filesystem::path(out) / file, policy); !ok) return fail(ok.error());
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    if (scene->lights.empty()) return fail_no_lights(*scene, "there is no light to move");
    const Camera* camera = a.camera.empty() ? (scene->cameras.empty() ? nullptr : &scene->cameras.front())
                                            : find_camera(*scene, a.camera);
    if (!camera)
        return fail(a.camera.empty() ? scene->source + ": no camera; pass --camera NAME of a scene with cameras"
                                     : fmt::format("{}: no camera named '{}'", scene->source, a.camera));
    Result<LightMoveReport> rep = sweep_light_move(*scene, *camera, a.move);
    if (!rep) return fail(rep.error());
    const nlohmann::json doc = light_move_json(*rep);
    const std::string md = light_move_markdown(*rep);
    Result<std::vector<unsigned char>> png = light_move_png(*rep);
    if (!png) return fail(png.error());
    const std::filesystem::path dir(out);
    if (auto ok = write_file_atomic(dir / "light-move.json", doc.dump(2) + "\n"); !ok) return fail(ok.error());
    if (auto ok = write_file_atomic(dir / "light-move.md", md); !ok) return fail(ok.error());
    if (auto ok = write_file_atomic(dir / "light-move.svg", light_move_svg(*rep)); !ok) return fail(ok.error());
    if (auto ok = write_file_atomic(dir / "light-move.png", *png); !ok) return fail(ok.error());
    if (a.json) fmt::print("{}\n", doc.dump(2));
    else fmt::print("{}wrote {}/light-move.json, light-move.md, light-move.svg, light-move.png\n", md, out);
    return 0;
}

struct Row {
    std::string method;
    std::string param;
    double ms = 0.0;
    reference::FactorSummary s;
};

// Time the path tracer's curve needs to reach `target` median factor, by log-log interpolation along it.
struct Match {
    enum Kind { Exact, AtMost, Never, NotComparable } kind = NotComparable;
    double ms = 0.0;  // Exact: the time; AtMost: the first curve point already at or below the target
};

Match tracer_time_to_reach(const std::vector<Row>& pt, double target) {
    if (!std::isfinite(target)) return {};  // a method that gives 0 where light arrives matches nothing
    for (std::size_t i = 0; i < pt.size(); ++i) {
        if (!(pt[i].s.median <= target)) continue;
        // Below every earlier point that had a finite median: only an upper bound on the time.
        if (i == 0 || !std::isfinite(pt[i - 1].s.median)) return {Match::AtMost, pt[i].ms};
        const Row& a = pt[i - 1];
        const Row& b = pt[i];
        const double t = (std::log(a.s.median) - std::log(target)) / (std::log(a.s.median) - std::log(b.s.median));
        return {Match::Exact, std::exp(std::log(a.ms) + t * (std::log(b.ms) - std::log(a.ms)))};
    }
    return {Match::Never, pt.empty() ? 0.0 : pt.back().ms};
}

std::string num(double v) {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return "inf";
    return fmt::format("{:.6g}", v);
}

int run_sweep(const SweepArgs& a) {
    if (auto ok = check_node_spacing(a.node_spacing); !ok) return fail(ok.error());
    // Refuse to replace earlier results before the (long) run, not after it.
    const OutputPolicy policy{a.force, kDefaultSweepOut};
    for (const char* file : kSweepFiles)
        if (auto ok = check_writable(std::filesystem::path(a.out) / file, policy); !ok) return fail(ok.error());
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    if (scene->lights.empty()) return fail_no_lights(*scene, "every reference value would be 0, so there is nothing to sweep");
    auto tracer = reference::Tracer::create(*scene);
    if (!tracer) return fail(tracer.error());

    ReferenceSet ref;
    if (!a.reference.empty()) {
        auto loaded = load_reference_json(a.reference);
        if (!loaded) return fail(loaded.error());
        ref = std::move(*loaded);
    } else {
        reference::PointOptions ro;
        ro.spp = a.spp;
        ro.rel_error = a.rel_error;
        ro.trace.seed = a.seed;
        ro.trace.threads = a.threads;
        std::string shortfall;
        ref = sample_reference(*tracer, *scene, a.sample, a.seed, ro, &shortfall);
        if (ref.points.empty()) return fail(scene->source + ": no lit surface points to sample");
        if (!shortfall.empty()) fmt::print(stderr, "skelgi: warning: {}\n", shortfall);
    }
    fmt::print(stderr, "sweep: reference at {} points ({:.1f} s)\n", ref.points.size(), ref.stats.seconds);

    std::vector<Row> rows;
    std::map<std::string, std::vector<Row>> by_method;
    auto add = [&](const MethodResult& m, std::string param, double ms) {
        Row r{m.name, std::move(param), ms, summarize_method(m, ref).all};
        by_method[m.name].push_back(r);
        rows.push_back(std::move(r));
    };
    for (int res : a.res) {
        SkeletonSetup setup;
        SkeletonOptions skeleton_options;
        skeleton_options.node_spacing = a.node_spacing;
        auto methods = run_heuristics(*scene, res, ref.points, &setup, skeleton_options);
        if (!methods) return fail(methods.error());
        double budget = 0.0;
        for (const MethodResult& m : *methods) {
            add(m, fmt::format("res {}", res), m.ms + m.shared_ms);
            budget = std::max(budget, m.ms + m.shared_ms);
        }
        for (const MethodResult& m : run_probes(*tracer, *scene, ref.points, setup.nodes, 0, budget, a.seed + 11))
            add(m, fmt::format("{} probes", setup.nodes), m.ms);
        fmt::print(stderr, "sweep: res {} done (node spacing {:g}, {} nodes, {} read by the points, skeleton {:.0f} ms)\n",
                   res, a.node_spacing, setup.nodes, setup.distinct_nodes, setup.voxelize_ms + setup.skeleton_ms);
    }
    for (std::uint64_t spp : a.spp_list) {
        reference::PointOptions o;
        o.spp = spp;
        o.trace.seed = a.seed + 1000 + spp;  // independent of the reference's samples
        o.trace.threads = a.threads;
        o.trace.progress = false;
        reference::TraceStats st;
        MethodResult m;
        m.name = "path tracer";
        for (const auto& v : tracer->irradiance(ref.points, o, &st)) m.E.push_back(v.E);
        add(m, fmt::format("{} spp", spp), st.seconds * 1e3);
    }

    std::string csv = "method,param,ms,median_factor,p90_factor,within_2x,upper_bound,points\n";
    for (const Row& r : rows)
        csv += fmt::format("{},{},{},{},{},{},{},{}\n", r.method, r.param, num(r.ms), num(r.s.median), num(r.s.p90),
                           num(r.s.within_2x), num(r.s.upper_bound), r.s.points);

    std::vector<reference::PlotSeries> series;
    for (const auto& [name, list] : by_method) {
        reference::PlotSeries s;
        s.name = name;
        for (const Row& r : list) {
            s.x.push_back(r.ms);
            s.y.push_back(r.s.median);
            s.labels.push_back(r.param);
        }
        series.push_back(std::move(s));
    }
    const std::string svg = reference::log_log_svg(
        {fmt::format("{}: median factor error vs time ({} points)", scene->source, ref.points.size()),
         "time for all points (ms, log)", "median factor error max(E/R, R/E) (log)", 900, 560},
        series);

    const std::vector<Row>& pt = by_method["path tracer"];
    std::string headline = fmt::format("Skeleton node spacing {:g} (maximal-ball radii).\n\n", a.node_spacing);
    headline += fmt::format(
        "| method | setting | median factor | time (ms) | path tracer time to match (ms) | ratio |\n|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
        if (r.method == "path tracer") continue;
        const Match m = tracer_time_to_reach(pt, r.s.median);
        std::string match = "-", ratio = "-";
        if (m.kind == Match::Never) {
            match = fmt::format("> {:.3g}", m.ms);
            ratio = fmt::format("> {:.3g}", m.ms / r.ms);
        } else if (m.kind == Match::AtMost) {
            match = fmt::format("<= {:.3g}", m.ms);
            ratio = fmt::format("<= {:.3g}", m.ms / r.ms);
        } else if (m.kind == Match::Exact) {
            match = fmt::format("{:.3g}", m.ms);
            ratio = fmt::format("{:.3g}", m.ms / r.ms);
        }
        headline += fmt::format("| {} | {} | {} | {:.1f} | {} | {} |\n", r.method, r.param, num(r.s.median), r.ms, match, ratio);
    }

    namespace fs = std::filesystem;
    const fs::path dir(a.out);
    for (const auto& [file, text] : {std::pair<std::string, const std::string*>{"sweep.csv", &csv},
                                     {"sweep.svg", &svg},
                                     {"headline.md", &headline}})
        if (auto ok = write_file_atomic(dir / file, *text); !ok) return fail(ok.error());
    fmt::print("{}", headline);
    fmt::print("wrote {}/sweep.csv, sweep.svg, headline.md\n", a.out);
    return 0;
}

}  // namespace

Command add_sweep_command(CLI::App& app) {
    auto args = std::make_shared<SweepArgs>();
    CLI::App* sub = app.add_subcommand("sweep", "Error versus time: heuristics over resolutions, path tracer over samples; "
                                                "--light-move: per-pixel error versus update time after a light move");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file")->required();
    sub->add_option("--out", args->out, "output folder (sweep.csv, sweep.svg, headline.md)")->capture_default_str();
    sub->add_option("--reference", args->reference, "reuse the points and reference of a `skelgi compare --json` output");
    sub->add_option("--sample", args->sample, "points sampled over the surfaces")
        ->check(CLI::Range(std::size_t(1), std::size_t(1000000)))
        ->capture_default_str();
    CLI::Option* res = sub->add_option("--res", args->res, "voxel resolutions (--light-move: one, default 128)")
                           ->delimiter(',')->check(CLI::Range(8, 1024))->capture_default_str();
    sub->add_option("--spp-list", args->spp_list, "path-tracer samples per point")
        ->delimiter(',')
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 30))
        ->capture_default_str();
    CLI::Option* spp = sub->add_option("--spp", args->spp, "reference sample cap per point (--light-move: samples per pixel in "
                                                           "each of the reference's two halves, default 256)")
                           ->check(CLI::Range(std::uint64_t(16), std::uint64_t(1) << 40));
    sub->add_option("--rel-error", args->rel_error, "reference target relative error")->check(CLI::Range(0.0, 1.0))->capture_default_str();
    sub->add_option("--seed", args->seed, "random seed")->capture_default_str();
    sub->add_option("--node-spacing", args->node_spacing,
                    "skeleton node spacing along chains, in maximal-ball radii (0: every lattice point a node)")
        ->capture_default_str();
    sub->add_option("--threads", args->threads, "path-tracer threads (default: all cores)")->check(CLI::Range(0, 1024));
    sub->add_flag("--force", args->force, "overwrite existing files outside the default folder");
    // The trade after a light move.
    auto* move = sub->add_flag("--light-move", args->light_move,
                               "move the first point or spot light in steps; per method its update time against the "
                               "per-pixel error of the frame after the move (light-move.json, .md, .svg, .png)");
    sub->add_option("--budgets", args->budgets, "--light-move: update budgets in ms, for the probes and the path tracer")
        ->needs(move)->capture_default_str();
    sub->add_option("--camera", args->camera, "--light-move: the scene's camera (default: its first)")->needs(move);
    sub->add_option("--width", args->move.pixel.width, "--light-move: image width")
        ->needs(move)->check(CLI::Range(8u, 4096u))->capture_default_str();
    sub->add_option("--height", args->move.pixel.height, "--light-move: image height")
        ->needs(move)->check(CLI::Range(8u, 4096u))->capture_default_str();
    sub->add_option("--steps", args->move.steps, "--light-move: light positions after the start")
        ->needs(move)->check(CLI::Range(1, 64))->capture_default_str();
    sub->add_option("--step", args->move.step_fraction, "--light-move: each step, as a fraction of the grid's diagonal")
        ->needs(move)->check(CLI::Range(1e-4, 0.5))->capture_default_str();
    sub->add_option("--repeats", args->move.repeats, "--light-move: timings per update (the median is kept)")
        ->needs(move)->check(CLI::Range(1, 100))->capture_default_str();
    sub->add_option("--transport-cell", args->move.pixel.transport_cell, "--light-move: the region transport's cell (voxels)")
        ->needs(move)->check(CLI::Range(1, 64))->capture_default_str();
    sub->add_option("--transport-light-rays", args->move.pixel.transport_light_rays,
                    "--light-move: the region transport's rays from the light per update (default 4096)")
        ->needs(move)->check(CLI::Range(1, 1 << 22))->capture_default_str();
    sub->add_option("--cache-dir", args->move.pixel.cache_dir, "--light-move: reference image cache")->needs(move);
    sub->add_flag("--json", args->json, "--light-move: print light-move.json to stdout")->needs(move);
    return {sub, [args, res, spp] {
                if (args->light_move) return run_light_move(*args, res->count() > 0, spp->count() > 0);
                return run_sweep(*args);
            }};
}

}  // namespace skelgi::cli
