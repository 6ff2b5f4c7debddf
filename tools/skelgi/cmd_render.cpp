// `skelgi render`: one frame of the deferred renderer, offscreen, written as a PNG (and optionally a PFM
// of the HDR values before tone mapping).
#include <cmath>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "engine/pipeline/pipeline.h"
#include "engine/scene/scene.h"
#include "engine/vk/context.h"
#include "engine/vk/image_io.h"
#include "engine/vk/renderer.h"
#include "reference/irradiance_view.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "util/atomic_file.h"
#include "util/legend.h"

namespace skelgi::cli {

namespace {

struct RenderArgs {
    std::string scene;
    std::string out;
    std::string pfm;
    std::uint32_t width = 512, height = 512;
    std::string camera;
    std::string eye, target;
    float fov = 60.0f;
    std::string view = "final";
    float exposure = 0.0f;
    bool exposure_given = false;  // without --exposure: automatic (log-average luminance to middle grey)
    bool force = false;
    std::string heuristic = "backward";  // the measured best in closed rooms (docs/heuristics.md)
    int res = config::kDefaultDrawSkeletonRes;
    bool no_default_light = false;
    int spp = 64;              // --view reference: path-traced samples per pixel
    bool spp_given = false;
    std::string cache_dir;     // --view reference: where traced images are cached
    bool no_cache = false;
    std::string range;         // --view irradiance and reference: "MIN,MAX" in W/m^2; empty: percentiles
};

std::string range_note(Log10Range r, bool given) {
    return fmt::format("range {}..{} W/m^2 ({})", legend_number(std::pow(10.0, double(r.min))),
                       legend_number(std::pow(10.0, double(r.max))), given ? "--range" : "2nd-98th percentile");
}

// The path tracer's irradiance in the irradiance view's false colour (tools/reference/irradiance_view.h):
// no Vulkan, cached on disk so the second call is instant.
int run_reference_view(const RenderArgs& a, const Scene& scene, const Camera& camera) {
    reference::ReferenceViewOptions o;
    o.cache_dir = a.cache_dir;
    o.use_cache = !a.no_cache;
    Log10Range range;
    if (!a.range.empty()) {
        Result<Log10Range> r = parse_range(a.range);
        if (!r) return fail(r.error());
        range = *r;
        o.range = {range.min, range.max};
    }
    Result<reference::ReferenceView> view = reference::reference_irradiance_view(scene, camera, a.width, a.height, a.spp, o);
    if (!view) return fail(fmt::format("{}: {}", scene.source, view.error().message));
    if (a.range.empty()) {  // the default: the traced image's own percentiles
        std::vector<float> values;
        values.reserve(view->irradiance.pixels.size() * 3);
        for (const glm::vec3& e : view->irradiance.pixels) values.insert(values.end(), {e.r, e.g, e.b});
        range = percentile_range(values, 3);
        view->rgba8 = reference::irradiance_view_rgba8(view->irradiance, {range.min, range.max});
    }
    Result<std::vector<unsigned char>> png = vk::encode_png(view->width, view->height, view->rgba8);
    if (!png) return fail(png.error());
    if (Status s = write_file_atomic(a.out, *png); !s) return fail(s.error());
    if (!a.pfm.empty())
        if (Status s = write_file_atomic(a.pfm, reference::encode_pfm(view->irradiance)); !s) return fail(s.error());
    fmt::print("wrote {} ({}x{}, view reference, camera '{}', {} on the path tracer, {} spp, {}, {} in {:.2f} s{})\n",
               a.out, view->width, view->height, camera.name, scene.source, a.spp, range_note(range, !a.range.empty()),
               view->from_cache ? "cache hit" : "traced", view->seconds,
               view->cache_file.empty() ? ", not cached" : ", cache " + view->cache_file.string());
    return 0;
}

int run_render(const RenderArgs& a) {
    const bool reference_view = a.view == "reference";
    Result<vk::View> view = reference_view ? Result<vk::View>(vk::View::Irradiance) : vk::parse_view(a.view);
    if (!view) return fail(view.error().message + "; or reference (the path tracer's irradiance)");
    if (!reference_view && (a.spp_given || !a.cache_dir.empty() || a.no_cache))
        return fail("--spp, --cache-dir and --no-cache apply to --view reference only");
    if (!a.range.empty() && !reference_view && *view != vk::View::Irradiance)
        return fail("--range applies to --view irradiance and reference only");
    std::optional<Log10Range> range;
    if (!a.range.empty()) {
        Result<Log10Range> r = parse_range(a.range);
        if (!r) return fail(r.error());
        range = *r;
    }
    const std::optional<Heuristic> heuristic = parse_heuristic(a.heuristic);
    if (!heuristic) return fail(fmt::format("--heuristic {}: expected backward, forward, reflective or transport", a.heuristic));
    if (Status s = check_writable(a.out, {a.force, {}}); !s) return fail(s.error());
    if (!a.pfm.empty())
        if (Status s = check_writable(a.pfm, {a.force, {}}); !s) return fail(s.error());
    Result<Scene> scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    Result<Camera> chosen = choose_camera(*scene, a.camera, a.eye, a.target, a.fov);
    if (!chosen) return fail(chosen.error());
    const Camera camera = *chosen;
    light_dark_scene(*scene, camera, a.no_default_light);

    if (a.view == "reference") return run_reference_view(a, *scene, camera);

    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create();
    if (!ctx) return fail(ctx.error());
    Result<std::unique_ptr<vk::Renderer>> renderer = vk::Renderer::create(**ctx, *scene);
    if (!renderer) return fail(fmt::format("{}: {}", scene->source, renderer.error().message));
    // Views that read the skeleton get one built here, synchronously, the way `skelgi estimate` builds it.
    std::string skeleton_note = "no skeleton";
    if (vk::view_uses_skeleton(*view)) {
        Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, a.res, *heuristic, &embree_transport());
        if (!sk) return fail(fmt::format("{}: {}", scene->source, sk.error().message));
        for (const std::string& w : (*sk)->lighting.warnings) fmt::print(stderr, "skelgi: warning: {}\n", w);
        const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
        if (Status s = (*renderer)->set_skeleton((*sk)->grid, (*sk)->lookup_map(), (*sk)->lookup_graph(), lights); !s)
            return fail(s.error());
        skeleton_note = fmt::format("{} skeleton res {}, {} nodes, {:.0f} ms", a.heuristic, a.res,
                                    (*sk)->skeleton.graph.node_count(), (*sk)->build_ms);
    }
    vk::RenderSettings settings{a.width, a.height, *view, a.exposure};
    settings.auto_exposure = !a.exposure_given;
    settings.irradiance_auto_range = !range;
    if (range) {
        settings.irradiance_log10_min = range->min;
        settings.irradiance_log10_max = range->max;
    }
    Result<vk::RenderedImage> image = (*renderer)->render(camera, settings);
    if (!image) return fail(image.error());
    if (*view == vk::View::Irradiance)
        skeleton_note += ", " + range_note({image->irradiance_log10_min, image->irradiance_log10_max}, bool(range));

    Result<std::vector<unsigned char>> png = vk::encode_png(image->width, image->height, image->rgba8);
    if (!png) return fail(png.error());
    if (Status s = write_file_atomic(a.out, *png); !s) return fail(s.error());
    if (!a.pfm.empty())
        if (Status s = write_file_atomic(a.pfm, vk::encode_pfm(image->width, image->height, image->rgb)); !s) return fail(s.error());
    std::string passes;
    for (const vk::PassTiming& p : image->passes) passes += fmt::format(" {} {:.2f}", p.pass, p.gpu_ms);
    fmt::print("wrote {} ({}x{}, view {}, camera '{}', {} on {}, {}, exposure {:+.2f} EV{}); GPU ms:{}\n", a.out,
               image->width, image->height, a.view, camera.name, scene->source, (*ctx)->properties.deviceName,
               skeleton_note, image->exposure_ev, a.exposure_given ? "" : " (auto)", passes);
    if ((*ctx)->validation_counts().errors > 0)
        return fail(fmt::format("{} Vulkan validation errors (see above)", (*ctx)->validation_counts().errors));
    return 0;
}

}  // namespace

Command add_render_command(CLI::App& app) {
    auto args = std::make_shared<RenderArgs>();
    CLI::App* sub = app.add_subcommand("render", "render one frame offscreen to a PNG (no window needed)");
    sub->add_option("scene", args->scene, "builtin:<name> or a .gltf/.glb/.obj/.json scene file")->required();
    sub->add_option("--out", args->out, "PNG file to write")->required();
    sub->add_option("--pfm", args->pfm, "also write the HDR values before tone mapping as a PFM file");
    sub->add_option("--width", args->width, "image width in pixels")->check(CLI::Range(1u, 16384u));
    sub->add_option("--height", args->height, "image height in pixels")->check(CLI::Range(1u, 16384u));
    CLI::Option* camera = sub->add_option("--camera", args->camera, "a camera of the scene (default: its first; none: one that frames the bounds)");
    CLI::Option* eye = sub->add_option("--eye", args->eye, "camera position x,y,z")->excludes(camera);
    CLI::Option* target = sub->add_option("--target", args->target, "point looked at x,y,z")->excludes(camera);
    eye->needs(target);
    target->needs(eye);
    sub->add_option("--fov", args->fov, "vertical field of view in degrees (with --eye)")->needs(eye)->check(CLI::Range(1.0f, 179.0f));
    sub->add_option("--view", args->view, "final, direct, indirect, irradiance, nodes, skeleton, direction, albedo, normal, depth, or reference (the path "
                    "tracer's irradiance in the irradiance view's colours)");
    sub->add_option("--heuristic", args->heuristic, "skeleton method for the indirect light: backward, forward, reflective or transport");
    sub->add_option("--res", args->res, fmt::format("skeleton voxels along the scene's longest side (default {}, as view and icache; "
                                                    "skeleton, estimate, compare and bench use {}: util/config.h)",
                                                    config::kDefaultDrawSkeletonRes, config::kDefaultSkeletonRes))
        ->check(CLI::Range(8, 512));
    sub->add_flag("--no-default-light", args->no_default_light,
                  "a scene without lights stays unlit (default: a point light at the camera, docs/scenes.md)");
    CLI::Option* exposure = sub->add_option("--exposure", args->exposure,
                                            "exposure in EV (radiance times 2^EV before tone mapping; default: automatic, "
                                            "the log-average luminance to middle grey)")
                                ->check(CLI::Range(-64.0f, 64.0f));
    CLI::Option* spp = sub->add_option("--spp", args->spp, "--view reference: path-traced samples per pixel (default 64)")
                           ->check(CLI::Range(1, 65536));
    sub->add_option("--cache-dir", args->cache_dir,
                    "--view reference: cache folder (default $XDG_CACHE_HOME/skelgi/reference or ~/.cache/skelgi/reference)");
    sub->add_flag("--no-cache", args->no_cache, "--view reference: trace even when a cached image exists, store nothing");
    sub->add_option("--range", args->range,
                    "--view irradiance and reference: the colour scale MIN,MAX in W/m^2 (default: the image's 2nd and 98th "
                    "percentiles); the legend strip labels its decades");
    sub->add_flag("--force", args->force, "overwrite existing files");
    return {sub, [args, spp, exposure] {
                args->spp_given = spp->count() > 0;
                args->exposure_given = exposure->count() > 0;
                return run_render(*args);
            }};
}

}  // namespace skelgi::cli
