// `skelgi icache`: a view rendered from an irradiance cache of N records placed by Ward's criterion,
// uniformly, or by the skeleton's density, its record overlay and, with --json, its error
// against the reference tracer at the same pixels.
#include <chrono>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/scene/scene.h"
#include "engine/vk/image_io.h"
#include "icache/icache.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/skeleton.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "util/atomic_file.h"
#include "util/timing.h"

namespace skelgi::cli {

namespace {

using Clock = std::chrono::steady_clock;

struct IcacheArgs {
    std::string scene;
    std::size_t records = 0;
    std::string placement;
    std::string camera;
    int width = 160, height = 120;
    std::string out;
    bool json = false;
    std::uint64_t record_spp = 256;
    std::uint64_t reference_spp = 1024;
    std::string reference;  // PFM cache of the reference image
    int res = config::kDefaultDrawSkeletonRes;
    std::string heuristic = "forward";
    int neighbours = 4;
    std::uint64_t seed = 1;
    int threads = 0;
    bool force = false;
};

struct SkeletonTiming {
    double ms = 0.0;
    std::uint32_t nodes = 0;
};

// Per pixel the skeleton's node, per node its estimate (all lights), and the density from them.
Result<std::vector<double>> skeleton_density_for(const Scene& scene, const icache::ViewSurfaces& view,
                                                 const IcacheArgs& a, SkeletonTiming& timing) {
    const auto t0 = Clock::now();
    const std::optional<Heuristic> h = parse_heuristic(a.heuristic);
    if (!h) return make_error("icache: --heuristic must be backward or forward (reflective needs reflectivity)");
    if (*h == Heuristic::Reflective) return make_error("icache: --heuristic reflective is not supported here");
    GeometryOptions geometry;
    geometry.res = a.res;
    // A tiny pass-through (far below a voxel) makes the opening flood mark the voxels it visits, which
    // bounds it: with 0 the flood grows without end on the corridor, the Veach door and two-rooms
    // (std::bad_alloc in opening_map). Its effect on the opening is nil at this size.
    geometry.skeleton.opening_pass_through = 1e-3;
    Result<SceneGeometry> g = build_geometry(scene, geometry);
    if (!g) return g.error();
    const VoxelGrid* grid = &g->grid;
    const Skeleton* skeleton = &g->skeleton;
    const SkeletonGraph& graph = skeleton->graph;
    HeuristicSettings settings;
    settings.heuristic = *h;
    Result<SceneLighting> lighting = light_scene(scene, *grid, *skeleton, settings);
    if (!lighting) return lighting.error();
    const NodeIrradiance total = total_irradiance(lighting->lights, graph.node_count());
    std::vector<double> node_E(graph.node_count(), 0.0);
    for (std::size_t n = 0; n < node_E.size(); ++n) node_E[n] = reference::luminance(glm::dvec3(total.irradiance[n]));
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (const SkeletonGraph::Edge& e : graph.edges) edges.emplace_back(e.a, e.b);
    std::vector<std::uint32_t> pixel_node(view.pixels.size(), kNoNode);
    for (std::size_t i = 0; i < view.pixels.size(); ++i)
        if (view.pixels[i].hit)
            pixel_node[i] = node_for_surface_point(*grid, skeleton->map, view.pixels[i].p, view.pixels[i].n);
    icache::SkeletonDensityOptions o;
    o.records = a.records;
    std::vector<double> density =
        icache::skeleton_density(view, pixel_node, {graph.position, node_E, edges}, o);
    timing.ms = ms_since(t0);
    timing.nodes = graph.node_count();
    return density;
}

Result<std::vector<unsigned char>> read_bytes(const std::filesystem::path& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) return make_error(path.string() + ": cannot open");
    return std::vector<unsigned char>(std::istreambuf_iterator<char>(in), {});
}

// The reference at the view's pixels, read from --reference when that file was made for the same
// scene, camera, size, samples and seed (recorded in <file>.json), otherwise traced and written there.
Result<reference::Image> load_or_trace_reference(const reference::Tracer& tracer, const icache::ViewSurfaces& view,
                                                 const Camera& camera, const IcacheArgs& a, bool& traced,
                                                 double& noise) {
    const nlohmann::json key = {{"scene", a.scene},       {"camera", camera.name}, {"width", a.width},
                                {"height", a.height},     {"spp", a.reference_spp}, {"seed", a.seed},
                                {"points", "pixel centres"}};
    const std::filesystem::path file(a.reference), sidecar(a.reference + ".json");
    traced = false;
    if (!a.reference.empty() && std::filesystem::exists(file) && std::filesystem::exists(sidecar)) {
        auto meta = read_bytes(sidecar);
        nlohmann::json stored = meta ? nlohmann::json::parse(meta->begin(), meta->end(), nullptr, false) : nlohmann::json();
        double stored_noise = -1.0;
        if (stored.is_object() && stored.contains("noise") && stored["noise"].is_number()) {
            stored_noise = stored["noise"].get<double>();
            stored.erase("noise");
        }
        if (stored == key && stored_noise >= 0.0) {
            auto bytes = read_bytes(file);
            if (!bytes) return bytes.error();
            auto img = reference::decode_pfm(*bytes);
            if (!img) return make_error(a.reference + ": " + img.error().message);
            noise = stored_noise;
            if (img->width == view.width && img->height == view.height) return img;
        }
    }
    reference::Image img = icache::reference_image(tracer, view, a.reference_spp, a.seed + 7919, a.threads, &noise);
    traced = true;
    if (!a.reference.empty()) {
        nlohmann::json meta = key;
        meta["noise"] = noise;
        if (auto ok = write_file_atomic(file, reference::encode_pfm(img)); !ok) return ok.error();
        if (auto ok = write_file_atomic(sidecar, meta.dump(2) + "\n"); !ok) return ok.error();
    }
    return img;
}

Status write_png(const std::filesystem::path& path, int w, int h, const std::vector<std::uint8_t>& rgba) {
    auto png = vk::encode_png(std::uint32_t(w), std::uint32_t(h), rgba);
    if (!png) return png.error();
    return write_file_atomic(path, *png);
}

int run_icache(const IcacheArgs& a) {
    const std::optional<icache::Placement> placement = icache::parse_placement(a.placement);
    if (!placement) return fail("icache: --placement must be skeleton, ward or uniform");
    if (a.records == 0) return fail("icache: --records must be at least 1");
    const std::filesystem::path out(a.out);
    const std::filesystem::path overlay = out.parent_path() / (out.stem().string() + "-records.png");
    const OutputPolicy policy{a.force, {}};
    for (const auto& p : {out, overlay})
        if (auto ok = check_writable(p, policy); !ok) return fail(ok.error());
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    warn_no_lights(*scene, "the cache holds only zeros (skelgi render lights such a scene with a default light)");
    const Result<Camera> chosen = choose_camera(*scene, a.camera, {}, {}, 0.0f);
    if (!chosen) return fail(chosen.error());
    const Camera* camera = &*chosen;
    auto tracer = reference::Tracer::create(*scene);
    if (!tracer) return fail(tracer.error());

    const auto t_start = Clock::now();
    icache::ViewOptions vo;
    vo.width = a.width;
    vo.height = a.height;
    vo.seed = a.seed;
    vo.threads = a.threads;
    auto view = icache::view_surfaces(*tracer, *camera, vo);
    if (!view) return fail(view.error());

    const icache::RadiusClamp clamp;
    auto t0 = Clock::now();
    SkeletonTiming skel;
    std::vector<std::uint32_t> pixels;
    switch (*placement) {
        case icache::Placement::Ward: pixels = icache::place_ward(*view, a.records, clamp); break;
        case icache::Placement::Uniform: {
            const std::vector<double> flat(view->pixels.size(), 1.0);
            pixels = icache::place_by_density(*view, flat, a.records, a.seed);
            break;
        }
        case icache::Placement::Skeleton: {
            auto density = skeleton_density_for(*scene, *view, a, skel);
            if (!density) return fail(density.error());
            pixels = icache::place_by_density(*view, *density, a.records, a.seed);
            break;
        }
    }
    const double placement_ms = ms_since(t0);
    t0 = Clock::now();
    icache::RecordOptions ro;
    ro.spp = a.record_spp;
    ro.seed = a.seed;
    ro.threads = a.threads;
    ro.clamp = clamp;
    const std::vector<icache::Record> records = icache::compute_records(*tracer, *view, pixels, ro);
    const double records_ms = ms_since(t0);
    t0 = Clock::now();
    const reference::Image image = icache::interpolate(*view, records, {a.neighbours, a.threads});
    const double interpolate_ms = ms_since(t0);
    const double total_ms = ms_since(t_start);

    std::optional<reference::Image> ref;
    bool traced = false;
    double noise = 0.0;
    if (a.json) {
        auto r = load_or_trace_reference(*tracer, *view, *camera, a, traced, noise);
        if (!r) return fail(r.error());
        ref = std::move(*r);
    }
    // One exposure for every image of a view (the reference's when there is one) so they compare by eye.
    const double exposure = icache::auto_exposure(*view, ref ? *ref : image);
    if (auto ok = write_png(out, a.width, a.height, icache::tone_map(image, exposure)); !ok) return fail(ok.error());
    if (auto ok = write_png(overlay, a.width, a.height, icache::record_overlay(image, exposure, records)); !ok)
        return fail(ok.error());

    if (ref) {
        const std::filesystem::path ref_png = out.parent_path() / (out.stem().string() + "-reference.png");
        const std::filesystem::path error_png = out.parent_path() / (out.stem().string() + "-error.png");
        for (const auto& p : {ref_png, error_png})
            if (auto ok = check_writable(p, policy); !ok) return fail(ok.error());
        if (auto ok = write_png(ref_png, a.width, a.height, icache::tone_map(*ref, exposure)); !ok) return fail(ok.error());
        if (auto ok = write_png(error_png, a.width, a.height, icache::error_map(*view, image, *ref, records)); !ok)
            return fail(ok.error());
    }
    if (!a.json) {
        fmt::print("wrote {} (irradiance from {} {} records) and {} in {:.0f} ms\n", out.string(), records.size(),
                   a.placement, overlay.string(), total_ms);
        return 0;
    }
    auto err = icache::image_error(*view, image, *ref);
    if (!err) return fail(err.error());
    nlohmann::json j = {{"scene", a.scene},
                        {"camera", camera->name},
                        {"placement", a.placement},
                        {"width", a.width},
                        {"height", a.height},
                        {"records", records.size()},
                        {"record_spp", a.record_spp},
                        {"reference_spp", a.reference_spp},
                        {"neighbours", a.neighbours},
                        {"relative_l2", err->relative_l2},
                        {"mean_relative", err->mean_relative},
                        {"ssim", err->ssim},
                        {"ms", total_ms},
                        {"image", "irradiance (W/m^2), tone-mapped x/(1+x) at the reference's exposure"},
                        {"timings_ms",
                         {{"view", view->ms},
                          {"placement", placement_ms},
                          {"skeleton", skel.ms},
                          {"records", records_ms},
                          {"interpolate", interpolate_ms}}},
                        {"reference_traced", traced},
                        {"reference_noise", noise}};
    if (*placement == icache::Placement::Skeleton) {
        j["skeleton_res"] = a.res;
        j["skeleton_nodes"] = skel.nodes;
        j["heuristic"] = a.heuristic;
    }
    fmt::print("{}\n", j.dump(2));
    return 0;
}

}  // namespace

Command add_icache_command(CLI::App& app) {
    auto args = std::make_shared<IcacheArgs>();
    CLI::App* sub = app.add_subcommand("icache", "Irradiance cache view with ward, uniform or skeleton record placement");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file")->required();
    sub->add_option("--records", args->records, "record budget N")->required()->check(CLI::Range(std::size_t(1), std::size_t(1) << 24));
    sub->add_option("--placement", args->placement, "skeleton, ward or uniform")->required();
    sub->add_option("--camera", args->camera, "camera name (default: the scene's first)");
    sub->add_option("--width", args->width, "image width")->check(CLI::Range(1, 4096));
    sub->add_option("--height", args->height, "image height")->check(CLI::Range(1, 4096));
    sub->add_option("--out", args->out, "PNG of the cached irradiance; <stem>-records.png gets the overlay")->required();
    sub->add_flag("--json", args->json,
                  "print the error against the reference and the timings as JSON (and write <stem>-reference.png and "
                  "<stem>-error.png: log2 cached / reference, records as black dots)");
    sub->add_option("--record-spp", args->record_spp, "reference paths per record (its hemisphere gather)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 24));
    sub->add_option("--reference-spp", args->reference_spp, "paths per pixel of the reference (--json)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 24));
    sub->add_option("--reference", args->reference,
                    "PFM file caching the reference image (reused when <file>.json matches, else written)");
    sub->add_option("--res", args->res, fmt::format("skeleton voxels along the longest side, skeleton placement (default {}, as "
                                                    "render and view: util/config.h)", config::kDefaultDrawSkeletonRes))->check(CLI::Range(8, 512));
    sub->add_option("--heuristic", args->heuristic, "skeleton estimate for the density: forward or backward");
    sub->add_option("--neighbours", args->neighbours, "records blended per pixel (K)")->check(CLI::Range(1, 64));
    sub->add_option("--seed", args->seed, "random seed");
    sub->add_option("--threads", args->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    sub->add_flag("--force", args->force, "overwrite existing files");
    return {sub, [args]() -> int { return run_icache(*args); }};
}

}  // namespace skelgi::cli
