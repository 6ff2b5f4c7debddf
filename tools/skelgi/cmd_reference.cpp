// `skelgi reference`: the Embree path tracer's irradiance at query points, or its images.
#include <cmath>
#include <cstdio>
#include <string>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "reference/tracer.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "util/atomic_file.h"

namespace skelgi::cli {

namespace {

struct ReferenceArgs {
    std::string scene;
    std::string points;
    std::uint64_t spp = 0;  // 0: 4096 fixed, or a cap of 2^22 when adaptive
    std::uint64_t min_spp = 1024;
    int bounces = -1;       // -1: unlimited (Russian roulette ends paths)
    double rel_error = 0.0;
    std::uint64_t seed = 1;
    int threads = 0;
    bool json = false;
    bool force = false;
    bool single_rays = false;
    std::string image;
    std::string irradiance_image;
    std::string camera;
    int width = 640, height = 480;
};

nlohmann::json vec_json(glm::dvec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

int run_points(const reference::Tracer& tracer, const ReferenceArgs& a) {
    auto points = load_points_csv(a.points);
    if (!points) return fail(points.error());
    reference::PointOptions o;
    o.trace.max_bounces = a.bounces < 0 ? reference::kUnlimitedBounces : a.bounces;
    o.trace.seed = a.seed;
    o.trace.threads = a.threads;
    o.trace.streams = !a.single_rays;
    o.rel_error = a.rel_error;
    o.min_spp = a.min_spp;
    o.spp = a.spp != 0 ? a.spp : (a.rel_error > 0.0 ? (std::uint64_t(1) << 22) : 4096);
    reference::TraceStats stats;
    const auto result = tracer.irradiance(*points, o, &stats);
    const double mrays = stats.seconds > 0.0 ? double(stats.rays) / stats.seconds * 1e-6 : 0.0;
    if (a.json) {
        nlohmann::json out;
        out["points"] = nlohmann::json::array();
        for (std::size_t i = 0; i < result.size(); ++i) {
            const QueryPoint& q = (*points)[i];
            const reference::PointIrradiance& r = result[i];
            out["points"].push_back({{"name", q.name},
                                     {"p", vec_json(q.p)},
                                     {"n", vec_json(q.n)},
                                     {"E", vec_json(r.E)},
                                     {"stderr", vec_json(r.stderr_E)},
                                     {"E_direct", vec_json(r.E_direct)},
                                     {"samples", r.samples}});
        }
        out["seconds"] = stats.seconds;
        out["samples"] = stats.samples;
        out["rays"] = stats.rays;
        out["mrays_per_s"] = mrays;
        fmt::print("{}\n", out.dump(2));
    } else {
        fmt::print("{:<16} {:>38} {:>9} {:>10} {:>7}\n", "point", "E (W/m^2, RGB)", "rel.err", "samples", "direct");
        for (std::size_t i = 0; i < result.size(); ++i) {
            const reference::PointIrradiance& r = result[i];
            const double l = reference::luminance(r.E);
            const double rel = l > 0.0 ? r.stderr_luminance / l : 0.0;
            const double direct = l > 0.0 ? reference::luminance(r.E_direct) / l : 0.0;
            fmt::print("{:<16} {:>12.5g} {:>12.5g} {:>12.5g} {:>8.2f}% {:>10} {:>6.1f}%\n", (*points)[i].name, r.E.x, r.E.y,
                       r.E.z, 100.0 * rel, r.samples, 100.0 * direct);
        }
    }
    fmt::print(stderr, "reference: {} points, {} samples, {} rays in {:.2f} s ({:.1f} Mrays/s)\n", result.size(),
               stats.samples, stats.rays, stats.seconds, mrays);
    return 0;
}

int run_image(const Scene& scene, const reference::Tracer& tracer, const ReferenceArgs& a) {
    if (scene.cameras.empty() && a.camera.empty()) return fail(scene.source + ": no camera to render from");
    const Camera* camera = a.camera.empty() ? &scene.cameras[0] : find_camera(scene, a.camera);
    if (!camera) return fail(fmt::format("{}: no camera named '{}'", scene.source, a.camera));
    std::string irr = a.irradiance_image;
    if (irr.empty()) {
        const std::filesystem::path p(a.image);
        irr = (p.parent_path() / (p.stem().string() + "-irradiance.pfm")).string();
    }
    const OutputPolicy policy{a.force, {}};
    for (const std::string& path : {a.image, irr})
        if (auto ok = check_writable(path, policy); !ok) return fail(ok.error());
    reference::ImageOptions o;
    o.trace.max_bounces = a.bounces < 0 ? reference::kUnlimitedBounces : a.bounces;
    o.trace.seed = a.seed;
    o.trace.threads = a.threads;
    o.trace.streams = !a.single_rays;
    o.width = a.width;
    o.height = a.height;
    o.spp = a.spp != 0 ? int(std::min<std::uint64_t>(a.spp, 1u << 20)) : 64;
    reference::TraceStats stats;
    auto images = tracer.render(*camera, o, &stats);
    if (!images) return fail(images.error());
    if (auto ok = write_file_atomic(a.image, reference::encode_pfm(images->radiance)); !ok) return fail(ok.error());
    if (auto ok = write_file_atomic(irr, reference::encode_pfm(images->irradiance)); !ok) return fail(ok.error());
    fmt::print("wrote {} (radiance) and {} (irradiance), {}x{} at {} spp from camera '{}' in {:.2f} s\n", a.image, irr,
               o.width, o.height, o.spp, camera->name, stats.seconds);
    return 0;
}

}  // namespace

Command add_reference_command(CLI::App& app) {
    auto args = std::make_shared<ReferenceArgs>();
    CLI::App* sub = app.add_subcommand("reference", "Embree path-traced reference irradiance at points, or images");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file")->required();
    auto* points = sub->add_option("--points", args->points, "query points CSV: x,y,z,nx,ny,nz[,name]");
    auto* image = sub->add_option("--image", args->image, "render a radiance image (PFM) instead of points");
    points->excludes(image);
    sub->add_option("--irradiance-image", args->irradiance_image,
                    "where the per-pixel irradiance PFM goes (default: <image>-irradiance.pfm)")
        ->needs(image);
    sub->add_option("--camera", args->camera, "camera name for --image (default: the scene's first)")->needs(image);
    sub->add_option("--width", args->width, "image width")->needs(image)->check(CLI::Range(1, 16384));
    sub->add_option("--height", args->height, "image height")->needs(image)->check(CLI::Range(1, 16384));
    sub->add_option("--spp", args->spp,
                    "samples per point (default 4096; the cap with --rel-error, default 2^22) or per pixel (64)")
        ->check(CLI::Range(std::uint64_t(1), std::uint64_t(1) << 40));
    sub->add_option("--min-spp", args->min_spp, "samples before --rel-error may stop a point")
        ->check(CLI::Range(std::uint64_t(16), std::uint64_t(1) << 40));
    sub->add_option("--bounces", args->bounces, "maximum reflections (default: unlimited, Russian roulette)")
        ->check(CLI::Range(0, reference::kUnlimitedBounces));
    sub->add_option("--rel-error", args->rel_error,
                    "adaptive: stop each point when stderr/E of its luminance is below this")
        ->check(CLI::Range(0.0, 1.0));
    sub->add_option("--seed", args->seed, "random seed (results are identical for a seed)");
    sub->add_option("--threads", args->threads, "worker threads (default: all cores)")->check(CLI::Range(0, 1024));
    sub->add_flag("--single-rays", args->single_rays,
                  "one rtcIntersect1/rtcOccluded1 call per ray instead of batched streams (same samples; for timing)");
    sub->add_flag("--json", args->json, "print the points as JSON");
    sub->add_flag("--force", args->force, "overwrite existing image files");
    return {sub, [args]() -> int {
                if (args->points.empty() && args->image.empty()) return fail("reference: give --points or --image");
                auto scene = load_scene(args->scene);
                if (!scene) return fail(scene.error());
                print_scene_warnings(*scene);
                warn_no_lights(*scene, "every traced value is 0");
                auto tracer = reference::Tracer::create(*scene);
                if (!tracer) return fail(tracer.error());
                if (!args->image.empty()) return run_image(*scene, *tracer, *args);
                return run_points(*tracer, *args);
            }};
}

}  // namespace skelgi::cli
