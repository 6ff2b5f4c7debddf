#include "tools/skelgi/sweep_light_move.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <map>
#include <memory>

#include <fmt/core.h>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/vk/context.h"
#include "engine/vk/renderer.h"
#include "reference/surface_rays.h"
#include "reference/tracer.h"
#include "tools/skelgi/compare_run.h"
#include "tools/skelgi/pixel_frame.h"

namespace skelgi::cli {
namespace {

// The process's CPU time in ms. Every update runs on one thread while the process's other threads (the
// renderer's, Embree's) sit idle, so this is that update's CPU time, unlike wall time not inflated by other
// work on a shared machine.
double cpu_ms() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) * 1e3 + double(ts.tv_nsec) * 1e-6;
}

double median_of(std::vector<double> v) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Runs `update` `repeats` times; the median CPU time in ms. `update` keeps its last result.
template <class F>
double timed(int repeats, F&& update) {
    std::vector<double> ms;
    for (int r = 0; r < std::max(1, repeats); ++r) {
        const double t0 = cpu_ms();
        update();
        ms.push_back(cpu_ms() - t0);
    }
    return median_of(ms);
}

Result<LightMovePath> plan_path(const Scene& scene, const VoxelGrid& grid, const reference::Tracer& tracer,
                                const LightMoveOptions& o) {
    LightMovePath path;
    auto it = std::find_if(scene.lights.begin(), scene.lights.end(),
                           [](const Light& l) { return l.type == LightType::Point || l.type == LightType::Spot; });
    if (it == scene.lights.end())  // an area light: its mesh moves
        it = std::find_if(scene.lights.begin(), scene.lights.end(), [](const Light& l) { return l.type == LightType::Area; });
    if (it == scene.lights.end())
        return make_error(scene.source + (scene.lights.empty() ? ": no light to move"
                                                               : ": its only lights are suns, which have no position "
                                                                 "(the sweep moves point, spot and area lights)"));
    path.light = std::size_t(it - scene.lights.begin());
    path.light_name = it->name.empty() ? fmt::format("light {}", path.light) : it->name;
    path.start = light_sources(scene)[path.light].position;  // an area light's centre
    path.grid_diagonal = glm::length(glm::dvec3(grid.dims)) * grid.voxel_size;
    // An area light's emitter reaches this far from its centre along each axis: the whole of it must stay
    // clear of the wall, not only its centre.
    glm::dvec3 reach(0.0);
    if (it->type == LightType::Area && it->mesh < scene.meshes.size())
        for (const glm::vec3& q : scene.meshes[it->mesh].positions) reach = glm::max(reach, glm::abs(glm::dvec3(q) - path.start));
    const std::pair<const char*, glm::dvec3> axes[] = {
        {"+x", {1, 0, 0}}, {"-x", {-1, 0, 0}}, {"+z", {0, 0, 1}}, {"-z", {0, 0, -1}}};
    path.free_distance = -1.0;
    for (const auto& [name, dir] : axes) {
        const reference::Tracer::RayHit hit = tracer.first_hit(path.start, dir);
        const double free = (hit.distance < 0.0 ? path.grid_diagonal : hit.distance) - glm::dot(reach, glm::abs(dir));
        if (free > path.free_distance) {
            path.free_distance = free;
            path.axis = name;
            path.direction = dir;
        }
    }
    if (!(path.free_distance > 0.0))
        return make_error(fmt::format("{}: '{}' has no room to move along x or z", scene.source, path.light_name));
    path.step_length = o.step_fraction * path.grid_diagonal;
    if (o.steps * path.step_length > 0.5 * path.free_distance) {
        path.step_length = 0.5 * path.free_distance / o.steps;
        path.shortened = true;
    }
    for (int k = 1; k <= o.steps; ++k) path.positions.push_back(path.start + double(k) * path.step_length * path.direction);
    return path;
}

// The scene with light `li` moved by `offset`: a point or spot light's position, an area light's emitting
// mesh (its triangles are part of the tracer's scene and of the renderer's shadow casters).
Scene moved_scene(const Scene& scene0, std::size_t li, glm::dvec3 offset) {
    Scene scene = scene0;
    Light& light = scene.lights[li];
    if (light.type == LightType::Area)
        for (glm::vec3& p : scene.meshes[light.mesh].positions) p += glm::vec3(offset);
    else
        light.position += glm::vec3(offset);
    return scene;
}

// A fitted setting from a calibrated cost per unit: as many units as fit the budget, at least 1.
int fit(double budget_ms, double ms_per_unit, int most) {
    return int(std::clamp(std::floor(budget_ms / std::max(ms_per_unit, 1e-9)), 1.0, double(most)));
}

void summarize_steps(LightMovePoint& p) {
    std::vector<double> t, m, q;
    for (const StepFigures& s : p.steps) {
        t.push_back(s.time_ms);
        m.push_back(s.median);
        q.push_back(s.p90);
    }
    p.time_ms = median_of(t);
    p.median = median_of(m);
    p.p90 = median_of(q);
}

}  // namespace

Result<LightMoveReport> sweep_light_move(const Scene& scene0, const Camera& camera, const LightMoveOptions& o) {
    LightMoveReport rep;
    rep.scene = scene0.source;
    rep.camera = camera.name;
    rep.options = o;
    const PixelCompareOptions& px = o.pixel;

    Result<reference::Tracer> tracer0 = reference::Tracer::create(scene0);
    if (!tracer0) return tracer0.error();
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create();
    if (!ctx) return ctx.error();
    Result<std::unique_ptr<vk::Renderer>> renderer = vk::Renderer::create(**ctx, scene0);
    if (!renderer) return make_error(scene0.source + ": " + renderer.error().message);

    // Per geometry, before the move and not part of any update: the skeleton, its enclosures, the transport.
    GeometryOptions geometry;
    geometry.res = px.res;
    Result<SceneGeometry> g = build_geometry(scene0, geometry);
    if (!g) return g.error();
    const VoxelGrid& grid = g->grid;
    const Skeleton& skeleton = g->skeleton;
    const NodeReflectivity reflectivity = scene_reflectivity(scene0, grid, skeleton.map, skeleton.graph.node_count());
    const BounceGather bounce = bounce_gather(skeleton.graph, grid, reflectivity);
    TransportSetup ts;
    ts.rays = reference::make_surface_rays;
    ts.options.threads = px.threads;
    ts.options.cell_voxels = px.transport_cell;
    ts.options.coarse_cell_voxels = px.transport_coarse;
    ts.options.light_rays = px.transport_light_rays;
    Result<SceneTransport> transport = build_scene_transport(scene0, grid, skeleton, ts);
    if (!transport) return transport.error();
    const RegionTransport& tr = *transport->transport;
    const RegionPartition& regions = *tr.partition;

    Result<LightMovePath> path = plan_path(scene0, grid, *tracer0, o);
    if (!path) return path.error();
    rep.path = *path;
    const std::size_t li = rep.path.light;

    // Every light at the start: the values a step replaces the moved light's entry of, and the transport's
    // solution the first step starts from.
    const std::vector<LightSource> sources0 = light_sources(scene0);
    const Heuristic kPoster[] = {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective};
    std::map<Heuristic, std::vector<NodeIrradiance>> indirect;
    auto settings_for = [&](Heuristic h) {
        HeuristicSettings hs;
        hs.heuristic = h;
        hs.reflectivity = &reflectivity;
        hs.bounce = &bounce;
        return hs;
    };
    for (Heuristic h : kPoster)
        for (const LightSource& s : sources0) {
            Result<LitLight> lit = light_skeleton(skeleton, grid, s, settings_for(h));
            if (!lit) return lit.error();
            indirect[h].push_back(std::move(lit->indirect));
        }
    std::vector<NodeIrradiance> transported;
    for (std::size_t l = 0; l < sources0.size(); ++l) {
        Result<LightTable> table = build_light_table(skeleton, grid, sources0[l]);
        if (!table) return table.error();
        const double ms = timed(1, [&] { transported.push_back(transport_irradiance(tr, *transport->rays, *table, sources0[l])); });
        if (l == li) rep.transport_cold_ms = ms;
    }

    // Calibrations at the start position (not counted): one ray per probe, one sample per pixel, one thread.
    rep.probes = skeleton.graph.node_count();
    const std::uint64_t probe_seed = px.seed + 11;
    {
        // A first pass warms the caches and the thread pool up and is not counted; then the median of a few.
        constexpr int kCalibrationRays = 16;
        const int calibrations = std::max(3, o.repeats);
        std::vector<double> per_ray;
        for (int i = 0; i <= calibrations; ++i)
            per_ray.push_back(timed(1, [&] { equal_time_probe_grid(*tracer0, scene0, rep.probes, kCalibrationRays, 0.0, probe_seed, 1); }) /
                              kCalibrationRays);
        per_ray.erase(per_ray.begin());
        rep.ms_per_probe_ray = median_of(per_ray);
        reference::ImageOptions io;
        io.width = int(px.width);
        io.height = int(px.height);
        io.spp = 1;
        io.trace.threads = 1;
        io.trace.progress = false;
        io.trace.seed = px.seed + 999;
        Result<reference::RenderedImages> warm = tracer0->render(camera, io);
        if (!warm) return warm.error();
        rep.ms_per_spp = timed(calibrations, [&] { warm = tracer0->render(camera, io); });
    }
    constexpr int kMostProbeRays = 16384, kMostSpp = 65536;

    std::vector<LightMovePoint> fixed(4);
    for (int m = 0; m < 3; ++m) fixed[std::size_t(m)].method = std::string(heuristic_name(kPoster[m]));
    fixed[3].method = "transport";
    std::vector<LightMovePoint> probes, traced;
    for (double b : o.budgets_ms) {
        probes.push_back({"probes", b, fit(b, rep.ms_per_probe_ray, kMostProbeRays), {}, 0, 0, 0});
        traced.push_back({"path_tracer", b, fit(b, rep.ms_per_spp, kMostSpp), {}, 0, 0, 0});
    }

    vk::RenderSettings settings{px.width, px.height, vk::View::Indirect};
    settings.irradiance_output = true;
    auto render_indirect = [&](const VoxelNodeMap& map, const SkeletonGraph& graph,
                               const std::vector<NodeIrradiance>& values) -> Result<std::vector<double>> {
        vk::Renderer& r = **renderer;
        std::vector<const NodeIrradiance*> ptrs;
        for (const NodeIrradiance& v : values) ptrs.push_back(&v);
        if (Status s = r.set_skeleton(grid, map, graph, ptrs); !s) return s.error();
        Result<vk::RenderedImage> img = r.render(camera, settings);
        if (!img) return img.error();
        return luminance_of(*img, nullptr);
    };

    for (std::size_t k = 0; k < rep.path.positions.size(); ++k) {
        const Scene scene = moved_scene(scene0, li, rep.path.positions[k] - rep.path.start);
        Result<reference::Tracer> tracer = reference::Tracer::create(scene);
        if (!tracer) return tracer.error();
        if (scene.lights[li].type == LightType::Area) {  // its casters come from the mesh the renderer was made with
            Result<std::unique_ptr<vk::Renderer>> moved = vk::Renderer::create(**ctx, scene);
            if (!moved) return make_error(scene.source + ": " + moved.error().message);
            renderer = std::move(moved);
        } else if (Status s = (*renderer)->set_lights(scene.lights); !s) {
            return s.error();
        }
        vk::Renderer& r = **renderer;
        Result<PixelFrame> frame = prepare_pixel_frame(scene, *tracer, r, camera, px);
        if (!frame) return frame.error();
        rep.frames.push_back(frame->report);
        const LightSource source = light_sources(scene)[li];
        fmt::print(stderr, "sweep --light-move: step {} of {}, light at ({:.3f}, {:.3f}, {:.3f}), reference {:.1f} s, block {}\n",
                   k + 1, rep.path.positions.size(), source.position.x, source.position.y, source.position.z,
                   frame->report.reference_seconds, frame->report.block);

        for (int m = 0; m < 3; ++m) {
            const Heuristic h = kPoster[m];
            Result<LitLight> lit = make_error("not run");
            StepFigures f;
            f.time_ms = timed(o.repeats, [&] { lit = light_skeleton(skeleton, grid, source, settings_for(h)); });
            if (!lit) return lit.error();
            indirect[h][li] = std::move(lit->indirect);
            Result<std::vector<double>> shown = render_indirect(skeleton.map, skeleton.graph, indirect[h]);
            if (!shown) return shown.error();
            const PixelMethodStats s = judge_indirect(*frame, fixed[std::size_t(m)].method, *shown);
            f.median = s.median_factor;
            f.p90 = s.p90_factor;
            fixed[std::size_t(m)].steps.push_back(f);
        }
        {
            // Every repeat starts from the solution at the previous position, as the job's next move would.
            const NodeIrradiance previous = transported[li];
            NodeIrradiance solved;
            TransportLightStats st;
            Status failed = Ok{};
            StepFigures f;
            f.time_ms = timed(o.repeats, [&] {
                Result<LightTable> table = build_light_table(skeleton, grid, source);
                if (!table) {
                    failed = table.error();
                    return;
                }
                solved = transport_irradiance(tr, *transport->rays, *table, source, &st, &previous);
            });
            if (!failed) return failed.error();
            f.sweeps = st.iterations;
            transported[li] = std::move(solved);
            Result<std::vector<double>> shown = render_indirect(regions.map, regions.graph, transported);
            if (!shown) return shown.error();
            const PixelMethodStats s = judge_indirect(*frame, "transport", *shown);
            f.median = s.median_factor;
            f.p90 = s.p90_factor;
            fixed[3].steps.push_back(f);
        }
        // Budgets that fit the same setting share one measurement.
        std::map<int, StepFigures> probe_done, traced_done;
        for (LightMovePoint& p : probes) {
            if (auto it = probe_done.find(p.setting); it != probe_done.end()) {
                p.steps.push_back(it->second);
                continue;
            }
            reference::ProbeGrid pg;
            const double ms =
                timed(o.repeats, [&] { pg = equal_time_probe_grid(*tracer, scene, rep.probes, p.setting, 0.0, probe_seed, 1); });
            Result<std::vector<double>> ind = probe_indirect_pixels(pg, *tracer, camera, px);
            if (!ind) return ind.error();
            const PixelMethodStats s = judge_indirect(*frame, "probes", *ind);
            p.steps.push_back({ms, s.median_factor, s.p90_factor, 0});
            probe_done[p.setting] = p.steps.back();
        }
        for (LightMovePoint& p : traced) {
            if (auto it = traced_done.find(p.setting); it != traced_done.end()) {
                p.steps.push_back(it->second);
                continue;
            }
            reference::ImageOptions io;
            io.width = int(px.width);
            io.height = int(px.height);
            io.spp = p.setting;
            io.trace.threads = 1;
            io.trace.progress = false;
            // Independent of the reference's halves (seed, seed + 1) and its direct part (seed + 2).
            io.trace.seed = px.seed + 1000 + 101 * std::uint64_t(k) + std::uint64_t(p.setting);
            Result<reference::RenderedImages> img = make_error("not run");
            const double ms = timed(o.repeats, [&] { img = tracer->render(camera, io); });
            if (!img) return img.error();
            std::vector<double> total(img->irradiance.pixels.size()), ind(total.size());
            for (std::size_t i = 0; i < total.size(); ++i) {
                total[i] = frame->surface[i] ? reference::luminance(glm::dvec3(img->irradiance.pixels[i])) : 0.0;
                ind[i] = std::max(0.0, total[i] - frame->direct[i]);
            }
            const PixelMethodStats s = judge_pixels(*frame, "path_tracer", total, ind);
            p.steps.push_back({ms, s.median_factor, s.p90_factor, 0});
            traced_done[p.setting] = p.steps.back();
        }
    }
    if ((*ctx)->validation_counts().errors > 0)
        return make_error(fmt::format("{} Vulkan validation errors", (*ctx)->validation_counts().errors));
    for (auto* list : {&fixed, &probes, &traced})
        for (LightMovePoint& p : *list) {
            summarize_steps(p);
            rep.points.push_back(std::move(p));
        }
    return rep;
}

}  // namespace skelgi::cli
