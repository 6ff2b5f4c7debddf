// `skelgi view`: the walkthrough. With a display it opens a window driven by the asynchronous skeleton job
// (viewer_app.h; --script replays input events, replay.h); without one, or with --headless, it renders the
// scene's default views into a folder and says what it did and how long each step took.
#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>

#include <fmt/core.h>

#include "engine/pipeline/pipeline.h"
#include "engine/scene/scene.h"
#include "engine/vk/context.h"
#include "engine/vk/image_io.h"
#include "engine/vk/renderer.h"
#include "engine/vk/viewer.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "tools/walkthrough/replay.h"
#include "tools/walkthrough/viewer_app.h"
#include "util/atomic_file.h"
#include "util/timing.h"

namespace skelgi::cli {
using namespace walkthrough;

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr const char* kDefaultOut = "skelgi-out";
constexpr vk::View kHeadlessViews[] = {vk::View::Final,  vk::View::Direct, vk::View::Indirect,
                                       vk::View::Nodes,  vk::View::Albedo, vk::View::Normal};

struct ViewArgs {
    std::string scene = "builtin:two-rooms";
    std::string out = kDefaultOut;
    bool headless = false;
    bool force = false;
    std::uint32_t width = 640, height = 480;
    int frames = 0;  // window: quit after this many frames (0: run until closed)
    std::string heuristic = "backward";
    int res = config::kDefaultDrawSkeletonRes;
    std::string script;      // window: replay these input events (replay.h)
    int reference_spp = 16;  // window: the reference view's samples per pixel
    bool incremental_edits = true;
    std::string eye, target;  // a camera from the command line instead of the scene's
    float fov = 60.0f;
    bool no_default_light = false;
    std::string range;  // window: the irradiance and reference views' range, "MIN,MAX" W/m^2
};


// A file-name-safe version of a scene spec or camera name.
std::string file_part(std::string s) {
    if (s.rfind("builtin:", 0) == 0) s = s.substr(8);
    s = fs::path(s).stem().string();
    for (char& c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_')) c = '_';
    return s.empty() ? "scene" : s;
}

bool have_display() {
    const char* x = std::getenv("DISPLAY");
    const char* w = std::getenv("WAYLAND_DISPLAY");
    return (x && *x) || (w && *w);
}

int run_headless(const ViewArgs& a, const Scene& scene, double load_ms) {
    const Clock::time_point total = Clock::now();
    const std::vector<Camera>& cameras = scene.cameras;  // run_view put the one to use first when there were none
    const OutputPolicy policy{a.force, kDefaultOut};

    Clock::time_point t = Clock::now();
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create();
    if (!ctx) return fail(ctx.error());
    const double context_ms = ms_since(t);
    t = Clock::now();
    Result<std::unique_ptr<vk::Renderer>> renderer = vk::Renderer::create(**ctx, scene);
    if (!renderer) return fail(fmt::format("{}: {}", scene.source, renderer.error().message));
    const double upload_ms = ms_since(t);
    const std::optional<Heuristic> heuristic = parse_heuristic(a.heuristic);
    if (!heuristic) return fail(fmt::format("--heuristic {}: expected backward, forward, reflective or transport", a.heuristic));
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(scene, a.res, *heuristic, &embree_transport());
    if (!sk) return fail(fmt::format("{}: {}", scene.source, sk.error().message));
    for (const std::string& w : (*sk)->lighting.warnings) fmt::print(stderr, "skelgi: warning: {}\n", w);
    t = Clock::now();
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    if (Status s = (*renderer)->set_skeleton((*sk)->grid, (*sk)->lookup_map(), (*sk)->lookup_graph(), lights); !s)
        return fail(s.error());
    const double skeleton_upload_ms = ms_since(t);

    fmt::print("skelgi view {}: headless ({}), {}x{} into {}/\n", scene.source,
               a.headless ? "--headless" : "no DISPLAY or WAYLAND_DISPLAY", a.width, a.height, a.out);
    fmt::print("  scene      {} triangles, {} lights ({} shadow casters), {} cameras\n", scene.triangle_count(),
               scene.lights.size(), (*renderer)->caster_count(), cameras.size());
    fmt::print("  device     {} ({})\n", (*ctx)->properties.deviceName, (*ctx)->driver_name);
    fmt::print("  load       {:8.1f} ms\n", load_ms);
    fmt::print("  context    {:8.1f} ms\n", context_ms);
    fmt::print("  upload     {:8.1f} ms  (geometry, textures, pipelines, shadow maps)\n", upload_ms);
    fmt::print("  skeleton   {:8.1f} ms  ({} res {}, {} nodes; upload {:.1f} ms)\n", (*sk)->build_ms, a.heuristic, a.res,
               (*sk)->skeleton.graph.node_count(), skeleton_upload_ms);
    int images = 0;
    for (const Camera& camera : cameras) {
        // One exposure per camera, picked automatically on its first (final) image, so that the views of a
        // camera can be compared with each other.
        std::optional<float> camera_ev;
        for (vk::View view : kHeadlessViews) {
            const fs::path file = fs::path(a.out) / fmt::format("{}_{}_{}.png", file_part(scene.source), file_part(camera.name),
                                                                vk::view_name(view));
            if (Status s = check_writable(file, policy); !s) return fail(s.error());
            vk::RenderSettings settings{a.width, a.height, view, camera_ev.value_or(0.0f)};
            settings.auto_exposure = !camera_ev;
            Result<vk::RenderedImage> img = (*renderer)->render(camera, settings);
            if (!img) return fail(img.error());
            if (!camera_ev) camera_ev = img->exposure_ev;
            t = Clock::now();
            Result<std::vector<unsigned char>> png = vk::encode_png(img->width, img->height, img->rgba8);
            if (!png) return fail(png.error());
            if (Status s = write_file_atomic(file, *png); !s) return fail(s.error());
            const double write_ms = ms_since(t);
            std::string passes;
            for (const vk::PassTiming& p : img->passes) passes += fmt::format(" {} {:.1f}", p.pass, p.gpu_ms);
            fmt::print("  {:<10} {:<7} GPU ms:{}; frame {:.1f} ms, readback {:.1f} ms, write {:.1f} ms, {:+.2f} EV -> {}\n",
                       camera.name, vk::view_name(view), passes, img->frame_ms, img->readback_ms, write_ms,
                       img->exposure_ev, file.string());
            ++images;
        }
    }
    const vk::ValidationCounts counts = (*ctx)->validation_counts();
    fmt::print("  total      {:8.1f} ms for {} images{}\n", ms_since(total) + load_ms, images,
               (*ctx)->validation ? fmt::format(" ({} validation errors, {} warnings)", counts.errors, counts.warnings) : "");
    if (counts.errors > 0) return fail(fmt::format("{} Vulkan validation errors (see above)", counts.errors));
    return 0;
}

int run_view(const ViewArgs& a) {
    const Clock::time_point t = Clock::now();
    Result<Scene> scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    const double load_ms = ms_since(t);
    print_scene_warnings(*scene);
    // --eye/--target: that camera only; a scene without cameras: the default one (it starts the window too).
    if (!a.eye.empty() || scene->cameras.empty()) {
        Result<Camera> camera = choose_camera(*scene, {}, a.eye, a.target, a.fov);
        if (!camera) return fail(camera.error());
        scene->cameras = {*camera};
    }
    light_dark_scene(*scene, scene->cameras.front(), a.no_default_light);
    const std::optional<Heuristic> heuristic = parse_heuristic(a.heuristic);
    if (!heuristic) return fail(fmt::format("--heuristic {}: expected backward, forward, reflective or transport", a.heuristic));
    WalkthroughOptions wo;
    if (!a.range.empty()) {
        Result<Log10Range> r = parse_range(a.range);
        if (!r) return fail(r.error());
        wo.range = *r;
    }
    if (!a.script.empty()) {
        Result<std::vector<ReplayEvent>> events = load_replay(a.script);
        if (!events) return fail(events.error());
        wo.script = std::move(events).value();
        wo.script_name = fs::path(a.script).filename().string();
        // Everything that depends on the scene and the output folder, before any window opens.
        if (Status s = check_replay(wo.script, wo.script_name, {&*scene, a.out, {a.force, kDefaultOut}}); !s)
            return fail(s.error());
    }
    if (a.headless || !have_display()) {
        if (!a.script.empty())
            return fail(fmt::format("--script {}: a replay needs a display (none: {})", a.script,
                                    a.headless ? "--headless" : "no DISPLAY or WAYLAND_DISPLAY"));
        return run_headless(a, *scene, load_ms);
    }
    wo.scene = std::make_shared<const Scene>(std::move(scene).value());
    wo.res = a.res;
    wo.heuristic = *heuristic;
    wo.out = a.out;
    wo.force = a.force;
    wo.reference_spp = a.reference_spp;
    wo.incremental_edits = a.incremental_edits;
    wo.max_frames = a.frames;
    Walkthrough app(std::move(wo));
    vk::ViewerOptions options;
    options.width = a.width;
    options.height = a.height;
    options.title = "skelgi: " + a.scene;
    if (!a.script.empty()) options.max_minimised_ticks = 500;  // a replay must end
    if (Status s = vk::run_viewer(app, options); !s) return fail(s.error());
    if (!a.script.empty())
        fmt::print("skelgi view: replay {} done, {} screenshots; {}\n", a.script, app.screenshots_written(), app.stats());
    return 0;
}

}  // namespace

Command add_view_command(CLI::App& app) {
    auto args = std::make_shared<ViewArgs>();
    CLI::App* sub = app.add_subcommand("view", "walk through a scene (a window; headless: render its default views)");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file (default builtin:two-rooms)");
    sub->add_option("--out", args->out, "folder for the headless images (default skelgi-out)");
    sub->add_flag("--headless", args->headless, "render the default views to --out even when a display is present");
    sub->add_option("--width", args->width, "image or window width")->check(CLI::Range(1u, 16384u));
    sub->add_option("--height", args->height, "image or window height")->check(CLI::Range(1u, 16384u));
    sub->add_option("--frames", args->frames, "window: quit after this many frames (for scripted runs)")->check(CLI::NonNegativeNumber);
    sub->add_flag("--force", args->force, "overwrite existing images outside the default folder");
    sub->add_option("--heuristic", args->heuristic, "skeleton heuristic (backward, forward, reflective) or transport");
    sub->add_option("--res", args->res, fmt::format("skeleton voxels along the scene's longest side (default {}, as render and "
                                                    "icache; skeleton, estimate, compare and bench use {}: util/config.h)",
                                                    config::kDefaultDrawSkeletonRes, config::kDefaultSkeletonRes))->check(CLI::Range(8, 512));
    sub->add_option("--script", args->script, "window: replay the input events of FILE (docs/walkthrough.md)");
    sub->add_option("--reference-spp", args->reference_spp, "window: samples per pixel of the reference view")
        ->check(CLI::Range(1, 4096));
    sub->add_flag("--incremental-edits,!--whole-edits", args->incremental_edits,
                  "window: a door or a moved emitter re-collapses the skeleton only around the change, then the job "
                  "builds it whole when idle (default); --whole-edits: only the whole build (docs/skeleton_job.md)");
    CLI::Option* eye = sub->add_option("--eye", args->eye, "camera position x,y,z (the only camera headless; the start in a window)");
    CLI::Option* target = sub->add_option("--target", args->target, "point looked at x,y,z (with --eye)");
    eye->needs(target);
    target->needs(eye);
    sub->add_option("--fov", args->fov, "vertical field of view in degrees (with --eye)")->needs(eye)->check(CLI::Range(1.0f, 179.0f));
    sub->add_option("--range", args->range,
                    "window: the irradiance and reference views' range MIN,MAX in W/m^2 (default: fitted to the "
                    "2nd-98th percentile of the view when it is entered, and on R)");
    sub->add_flag("--no-default-light", args->no_default_light,
                  "a scene without lights stays unlit (default: a point light at the first camera, docs/scenes.md)");
    return {sub, [args] { return run_view(*args); }};
}

}  // namespace skelgi::cli
