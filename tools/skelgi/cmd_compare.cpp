// `skelgi compare`: the poster's Table 1, generalised. The path-traced reference and every skeleton
// heuristic (and the equal-time probe grid) at the same surface points, with factor errors per point and
// summaries per method and per class of point.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/estimate_points.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/compare_pixels.h"
#include "tools/skelgi/compare_run.h"
#include "tools/skelgi/scene_setup.h"
#include "util/atomic_file.h"

namespace skelgi::cli {

namespace {

struct CompareArgs {
    std::string scene;
    std::string points;
    std::string reference;
    std::size_t sample = 200;
    int res = config::kDefaultSkeletonRes;
    std::uint64_t spp = std::uint64_t(1) << 20;
    std::uint64_t min_spp = 1024;
    double rel_error = 0.02;
    std::uint64_t seed = 1;
    int probe_rays = 0;
    double node_spacing = SkeletonOptions{}.node_spacing;
    bool no_probes = false;
    int threads = 0;
    std::string out;
    bool json = false;
    bool force = false;
    // --pixels: the per-pixel report (compare_pixels.h)
    bool pixels = false;
    std::string camera;
    PixelCompareOptions pixel;
    std::string images = "skelgi-out/compare-pixels";
};

std::string fmt_num(double v) {
    if (std::isnan(v)) return "-";
    if (std::isinf(v)) return "inf";
    return fmt::format("{:.3g}", v);
}

nlohmann::json num_json(double v) {
    if (std::isnan(v)) return nullptr;
    if (std::isinf(v)) return "inf";
    return v;
}

nlohmann::json summary_json(const reference::FactorSummary& s) {
    return {{"points", s.points},
            {"median_factor", num_json(s.median)},
            {"p90_factor", num_json(s.p90)},
            {"max_factor", num_json(s.max)},
            {"within_2x", num_json(s.within_2x)},
            {"upper_bound", num_json(s.upper_bound)},
            // The poster's claim for backward: E >= R on at least 90 % of points.
            {"upper_bound_fraction", num_json(s.upper_bound)}};
}

nlohmann::json vec_json(glm::dvec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

std::string command_line(const CompareArgs& a) {
    std::string s = "skelgi compare " + a.scene;
    if (!a.reference.empty()) s += " --reference " + a.reference;
    else if (!a.points.empty()) s += " --points " + a.points;
    else s += fmt::format(" --sample {}", a.sample);
    s += fmt::format(" --res {} --spp {} --min-spp {} --rel-error {} --seed {}", a.res, a.spp, a.min_spp, a.rel_error,
                     a.seed);
    s += fmt::format(" --node-spacing {:g}", a.node_spacing);
    if (a.probe_rays > 0) s += fmt::format(" --probe-rays {}", a.probe_rays);
    if (a.no_probes) s += " --no-probes";
    return s;
}

std::string markdown_report(const CompareArgs& a, const ReferenceSet& ref, const SkeletonSetup& setup,
                            const std::vector<MethodResult>& methods, const std::vector<MethodSummary>& summaries) {
    std::string md;
    md += fmt::format("# skelgi compare: {}\n\n`{}`\n\n", a.scene, command_line(a));
    std::size_t usable = 0, met = 0;
    std::array<std::size_t, 3> per_class{};
    std::vector<double> rel;
    for (std::size_t i = 0; i < ref.points.size(); ++i) {
        if (!ref.usable[i]) continue;
        ++usable;
        ++per_class[std::size_t(ref.classes[i])];
        const double r = ref.values[i].stderr_luminance / reference::luminance(ref.values[i].E);
        rel.push_back(r);
        met += r <= a.rel_error * 1.0001;
    }
    md += fmt::format(
        "Reference: {} points ({} unlit and left out: no light reaches them), {} direct / {} indirect / {} dark; "
        "median relative standard error {:.2f} %, {} points reached the {:.1f} % target (cap {} samples); "
        "{} samples, {:.1f} s.\n\n",
        usable, ref.points.size() - usable, per_class[0], per_class[1], per_class[2],
        100.0 * reference::quantile(rel, 0.5), met, 100.0 * a.rel_error, a.spp, ref.stats.samples, ref.stats.seconds);
    md += fmt::format(
        "Skeleton: res {}, node spacing {:g}, {} nodes ({} lattice points), {:.2f} MiB graph + map; the points read {} "
        "distinct nodes ({} reach none); voxelize {:.1f} ms, skeleton {:.1f} ms (shared by the heuristics).\n\n",
        setup.res, setup.node_spacing, setup.nodes, setup.lattice_nodes, double(setup.skeleton_bytes) / 1048576.0,
        setup.distinct_nodes, setup.points_without_node, setup.voxelize_ms, setup.skeleton_ms);
    md += "Factor error max(E/R, R/E) on luminance. `upper` = fraction of points where the method is >= the "
          "reference. Times: the method's own milliseconds (+ the shared skeleton build for heuristics).\n\n";
    md += "| method | median | p90 | max | within 2x | upper | ms | direct med / p90 | indirect med / p90 | dark med / p90 | setup |\n";
    md += "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < methods.size(); ++k) {
        const MethodSummary& s = summaries[k];
        md += fmt::format("| {} | {} | {} | {} | {:.0f} % | {:.0f} % | {:.1f}{} |", methods[k].name, fmt_num(s.all.median),
                          fmt_num(s.all.p90), fmt_num(s.all.max), 100.0 * s.all.within_2x, 100.0 * s.all.upper_bound,
                          methods[k].ms, methods[k].shared_ms > 0 ? fmt::format(" + {:.0f}", methods[k].shared_ms) : "");
        for (const auto& c : s.by_class) md += fmt::format(" {} / {} |", fmt_num(c.median), fmt_num(c.p90));
        md += fmt::format(" {} |\n", methods[k].detail);
    }
    md += "\n## Points\n\nR: reference luminance (W/m^2) and its relative standard error; then each method's factor error "
          "(> 1 means off by that factor; a leading + marks an over-estimate).\n\n| point | class | R | err |";
    for (const MethodResult& m : methods) md += " " + m.name + " |";
    md += "\n|---|---|---|---|";
    for (std::size_t k = 0; k < methods.size(); ++k) md += "---|";
    md += "\n";
    for (std::size_t i = 0; i < ref.points.size(); ++i) {
        const double r = reference::luminance(ref.values[i].E);
        md += fmt::format("| {} | {} | {:.4g} | {:.1f} % |", ref.points[i].name,
                          ref.usable[i] ? reference::kClassNames[std::size_t(ref.classes[i])] : "unlit", r,
                          r > 0 ? 100.0 * ref.values[i].stderr_luminance / r : 0.0);
        for (const MethodResult& m : methods) {
            const double e = reference::luminance(m.E[i]);
            md += fmt::format(" {}{} |", e >= r ? "+" : "", fmt_num(reference::factor_error(e, r)));
        }
        md += "\n";
    }
    return md;
}

int run_compare_pixels(const CompareArgs& a) {
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    if (scene->lights.empty()) return fail_no_lights(*scene, "every reference value would be 0, so there is nothing to compare");
    std::vector<Camera> cameras;
    if (!a.camera.empty()) {
        const Camera* c = find_camera(*scene, a.camera);
        if (!c) return fail(fmt::format("{}: no camera named '{}'", scene->source, a.camera));
        cameras.push_back(*c);
    } else {
        cameras = scene->cameras;
    }
    if (cameras.empty()) return fail(scene->source + ": no camera; pass --camera NAME of a scene with cameras");
    PixelCompareOptions o = a.pixel;
    o.res = a.res;
    o.seed = a.seed;
    o.threads = a.threads;
    o.probes = !a.no_probes;
    o.image_dir = a.images;
    auto reports = compare_pixels(*scene, cameras, o);
    if (!reports) return fail(reports.error());
    if (a.json) {
        fmt::print("{}\n", pixel_report_json(*scene, o, *reports).dump(2));
        return 0;
    }
    fmt::print("{}", pixel_report_text(*scene, o, *reports));
    return 0;
}

int run_compare(const CompareArgs& a) {
    if (a.pixels) return run_compare_pixels(a);
    if (auto ok = check_node_spacing(a.node_spacing); !ok) return fail(ok.error());
    if (!a.out.empty())
        if (auto ok = check_writable(a.out, OutputPolicy{a.force, {}}); !ok) return fail(ok.error());
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    if (scene->lights.empty()) return fail_no_lights(*scene, "every reference value would be 0, so there is nothing to compare");
    auto tracer = reference::Tracer::create(*scene);
    if (!tracer) return fail(tracer.error());

    ReferenceSet ref;
    if (!a.reference.empty()) {
        auto loaded = load_reference_json(a.reference);
        if (!loaded) return fail(loaded.error());
        ref = std::move(*loaded);
    }
    std::vector<QueryPoint> points;
    if (a.reference.empty() && !a.points.empty()) {
        auto loaded = load_points_csv(a.points);
        if (!loaded) return fail(loaded.error());
        points = std::move(*loaded);
    }

    reference::PointOptions ro;
    ro.spp = a.spp;
    ro.min_spp = a.min_spp;
    ro.rel_error = a.rel_error;
    ro.trace.seed = a.seed;
    ro.trace.threads = a.threads;
    if (a.reference.empty() && a.points.empty()) {
        std::string shortfall;
        ref = sample_reference(*tracer, *scene, a.sample, a.seed, ro, &shortfall);
        if (ref.points.empty()) return fail(scene->source + ": no lit surface points to sample");
        if (!shortfall.empty()) fmt::print(stderr, "skelgi: warning: {}\n", shortfall);
    } else if (a.reference.empty()) {
        ref = compute_reference(*tracer, std::move(points), ro);
    }

    SkeletonSetup setup;
    SkeletonOptions skeleton_options;
    skeleton_options.node_spacing = a.node_spacing;
    auto heuristics = run_heuristics(*scene, a.res, ref.points, &setup, skeleton_options);
    if (!heuristics) return fail(heuristics.error());
    std::vector<MethodResult> methods = std::move(*heuristics);
    double budget = 0.0;
    for (const MethodResult& m : methods) budget = std::max(budget, m.ms + m.shared_ms);
    if (!a.no_probes)
        for (MethodResult& m : run_probes(*tracer, *scene, ref.points, setup.nodes, a.probe_rays, budget, a.seed))
            methods.push_back(std::move(m));
    std::vector<MethodSummary> summaries;
    for (const MethodResult& m : methods) summaries.push_back(summarize_method(m, ref));

    if (!a.out.empty()) {
        if (auto ok = write_file_atomic(a.out, markdown_report(a, ref, setup, methods, summaries)); !ok)
            return fail(ok.error());
    }
    if (a.json) {
        nlohmann::json doc;
        doc["scene"] = scene->source;
        doc["command"] = command_line(a);
        doc["res"] = setup.res;
        doc["graph_nodes"] = setup.nodes;
        doc["options"] = {{"node_spacing", a.node_spacing}, {"probes", !a.no_probes}};
        doc["skeleton"] = {{"lattice_nodes", setup.lattice_nodes},
                           {"bytes", setup.skeleton_bytes},
                           {"distinct_nodes_read", setup.distinct_nodes},
                           {"points_without_node", setup.points_without_node}};
        doc["voxelize_ms"] = setup.voxelize_ms;
        doc["skeleton_ms"] = setup.skeleton_ms;
        doc["reference"] = {{"seconds", ref.stats.seconds}, {"samples", ref.stats.samples}, {"rays", ref.stats.rays}};
        nlohmann::json pts = nlohmann::json::array();
        for (std::size_t i = 0; i < ref.points.size(); ++i) {
            nlohmann::json p = {{"name", ref.points[i].name},
                                {"p", vec_json(ref.points[i].p)},
                                {"n", vec_json(ref.points[i].n)},
                                {"class", ref.usable[i] ? reference::kClassNames[std::size_t(ref.classes[i])] : "unlit"},
                                {"reference", {{"E", vec_json(ref.values[i].E)},
                                               {"stderr", vec_json(ref.values[i].stderr_E)},
                                               {"E_direct", vec_json(ref.values[i].E_direct)},
                                               {"stderr_luminance", ref.values[i].stderr_luminance},
                                               {"samples", ref.values[i].samples}}}};
            const double r = reference::luminance(ref.values[i].E);
            for (const MethodResult& m : methods)
                p[m.name] = {{"E", vec_json(m.E[i])},
                             {"factor", num_json(reference::factor_error(reference::luminance(m.E[i]), r))}};
            pts.push_back(std::move(p));
        }
        doc["points"] = std::move(pts);
        nlohmann::json summary = nlohmann::json::object();
        for (std::size_t k = 0; k < methods.size(); ++k) {
            nlohmann::json s = summary_json(summaries[k].all);
            s["ms"] = methods[k].ms;
            s["shared_ms"] = methods[k].shared_ms;
            s["detail"] = methods[k].detail;
            for (std::size_t c = 0; c < 3; ++c) s[std::string(reference::kClassNames[c])] = summary_json(summaries[k].by_class[c]);
            summary[methods[k].name] = std::move(s);
        }
        doc["summary"] = std::move(summary);
        fmt::print("{}\n", doc.dump(2));
        return 0;
    }
    std::size_t usable = std::size_t(std::count(ref.usable.begin(), ref.usable.end(), true));
    fmt::print("{}: {} points ({} unlit), reference {:.1f} s; res {}, node spacing {:g}, {} nodes ({} read by the "
               "points), skeleton {:.0f} ms\n",
               scene->source, usable, ref.points.size() - usable, ref.stats.seconds, setup.res, setup.node_spacing,
               setup.nodes, setup.distinct_nodes, setup.voxelize_ms + setup.skeleton_ms);
    fmt::print("{:<18} {:>8} {:>8} {:>8} {:>9} {:>7} {:>10}\n", "method", "median", "p90", "max", "within2x", "upper", "ms");
    for (std::size_t k = 0; k < methods.size(); ++k) {
        const auto& s = summaries[k].all;
        fmt::print("{:<18} {:>8} {:>8} {:>8} {:>8.0f}% {:>6.0f}% {:>10.1f}\n", methods[k].name, fmt_num(s.median),
                   fmt_num(s.p90), fmt_num(s.max), 100.0 * s.within_2x, 100.0 * s.upper_bound, methods[k].ms);
    }
    if (!a.out.empty()) fmt::print("wrote {}\n", a.out);
    return 0;
}

}  // namespace

Command add_compare_command(CLI::App& app) {
    auto args = std::make_shared<CompareArgs>();
    CLI::App* sub = app.add_subcommand("compare", "Skeleton heuristics and a probe grid against the path-traced reference");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file")->required();
    auto* pts = sub->add_option("--points", args->points, "query points CSV (default: sample the surfaces)");
    sub->add_option("--sample", args->sample, "points sampled over the surfaces, stratified by area")
        ->excludes(pts)
        ->check(CLI::Range(std::size_t(1), std::size_t(1000000)))
        ->capture_default_str();
    sub->add_option("--reference", args->reference, "reuse the points and reference of an earlier `compare --json`")
        ->excludes(pts);
    sub->add_option("--res", args->res, fmt::format("voxels along the scene's longest side (default {}, as skeleton, estimate and "
                                                    "bench; render, view and icache draw at {}: util/config.h)",
                                                    config::kDefaultSkeletonRes, config::kDefaultDrawSkeletonRes))
        ->check(CLI::Range(8, 1024));
    CLI::Option* spp = sub->add_option("--spp", args->spp, "reference samples per point (the cap with --rel-error); "
                                       "--pixels: per pixel in each of the reference's two halves (default 512)")
        ->check(CLI::Range(std::uint64_t(16), std::uint64_t(1) << 40))
        ->capture_default_str();
    sub->add_option("--min-spp", args->min_spp, "reference samples before a point may stop")
        ->check(CLI::Range(std::uint64_t(16), std::uint64_t(1) << 40))
        ->capture_default_str();
    sub->add_option("--rel-error", args->rel_error, "reference target relative error per point (0: fixed --spp)")
        ->check(CLI::Range(0.0, 1.0))
        ->capture_default_str();
    sub->add_option("--seed", args->seed, "random seed of the sampling and the reference")->capture_default_str();
    sub->add_option("--probe-rays", args->probe_rays, "rays per probe (default: as many as the skeleton's time allows)")
        ->check(CLI::Range(0, 1 << 20));
    sub->add_option("--node-spacing", args->node_spacing,
                    "skeleton node spacing along chains, in maximal-ball radii (0: every lattice point a node)")
        ->capture_default_str();
    sub->add_flag("--no-probes", args->no_probes, "leave out the equal-time probe grid (heuristics only)");
    sub->add_option("--threads", args->threads, "reference worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    sub->add_option("--out", args->out, "write a Markdown report here");
    sub->add_flag("--json", args->json, "print one JSON object with keys points and summary");
    sub->add_flag("--force", args->force, "overwrite an existing report");
    // The per-pixel report.
    auto* pixels = sub->add_flag("--pixels", args->pixels,
                                 "per pixel, as the renderer shows it: direct + each method's indirect against the "
                                 "path-traced irradiance at the same pixels (every camera, or --camera)");
    sub->add_option("--camera", args->camera, "--pixels: one camera of the scene (default: all)")->needs(pixels);
    sub->add_option("--width", args->pixel.width, "--pixels: image width")->needs(pixels)->check(CLI::Range(8u, 4096u))->capture_default_str();
    sub->add_option("--height", args->pixel.height, "--pixels: image height")->needs(pixels)->check(CLI::Range(8u, 4096u))->capture_default_str();
    sub->add_option("--block", args->pixel.block,
                    "--pixels: compare B x B blocks (0: the smallest power of two the reference resolves to 5 %)")
        ->needs(pixels)->check(CLI::IsMember({0, 1, 2, 4, 8, 16, 32}))->capture_default_str();
    sub->add_option("--images", args->images, "--pixels: folder of the side-by-side PNGs (method | reference | log2 error)")
        ->needs(pixels)->capture_default_str();
    sub->add_option("--transport-cell", args->pixel.transport_cell,
                    "--pixels: the region transport's cell, in voxels a side (docs/transport.md)")
        ->needs(pixels)->check(CLI::Range(1, 64))->capture_default_str();
    sub->add_option("--transport-coarse", args->pixel.transport_coarse,
                    "--pixels: the region transport's coarse level, cells in voxels a side (0: none; docs/transport.md)")
        ->needs(pixels)->check(CLI::Range(0, 4096))->capture_default_str();
    sub->add_option("--transport-seed", args->pixel.transport_seed,
                    "--pixels: the region transport's random numbers (receivers, gather and light rays), to see its own variance")
        ->needs(pixels)->capture_default_str();
    sub->add_option("--transport-light-rays", args->pixel.transport_light_rays,
                    "--pixels: the region transport's rays from each light per light change (default 4096; docs/transport.md)")
        ->needs(pixels)->check(CLI::Range(1, 1 << 22))->capture_default_str();
    sub->add_option("--edit-from", args->pixel.edit_from,
                    "--pixels: build the skeleton as an edit of this scene's (same bounds, e.g. builtin:two-rooms?door=closed; "
                    "docs/skeleton.md, \"Edits\") instead of from nothing")
        ->needs(pixels);
    sub->add_option("--cache-dir", args->pixel.cache_dir, "--pixels: reference image cache (default: the reference view's)")
        ->needs(pixels);
    return {sub, [args, spp] {
                if (args->pixels && spp->count() > 0) {
                    if (args->spp > 65536) return fail("--spp with --pixels: at most 65536 per pixel");
                    args->pixel.spp = int(args->spp);
                }
                return run_compare(*args);
            }};
}

}  // namespace skelgi::cli
