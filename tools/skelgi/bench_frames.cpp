// skelgi bench --frames N: the renderer's frame loop offscreen (1280x720 by default) while the skeleton
// job rebuilds in the background; snapshots are swapped in when the job's generation changes.
#include "tools/skelgi/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <memory>

#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/skeleton_job.h"
#include "engine/vk/context.h"
#include "engine/vk/renderer.h"
#include "util/timing.h"

namespace skelgi::cli {
namespace {

using Clock = std::chrono::steady_clock;

double percentile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];  // nearest rank
}

// Uploads what changed since `uploaded` (null: nothing yet): the whole skeleton when the geometry
// generation changed, otherwise only the per-light values (Renderer::set_skeleton_lights).
Status upload(vk::Renderer& r, const SkeletonSnapshot* uploaded, const SkeletonSnapshot& s) {
    std::vector<const NodeIrradiance*> lights;
    for (const SnapshotLight& l : s.lights)
        if (l.indirect) lights.push_back(l.indirect.get());
    if (changes_between(uploaded, s).geometry) return r.set_skeleton(*s.grid, s.lookup_map(), s.lookup_graph(), lights);
    return r.set_skeleton_lights(lights);
}

}  // namespace

nlohmann::json bench_frames(BenchContext& ctx) {
    if (ctx.frames <= 0) return {{"skipped", "pass --frames N"}};
    const Scene& scene = *ctx.scene;
    if (scene.cameras.empty()) return {{"error", "the scene has no camera"}};
    if (scene.lights.empty()) return {{"error", "the scene has no light"}};
    Result<std::unique_ptr<vk::Context>> vctx = vk::Context::create();
    if (!vctx) return {{"skipped", vctx.error().message}};
    Result<std::unique_ptr<vk::Renderer>> renderer = vk::Renderer::create(**vctx, scene);
    if (!renderer) return {{"error", renderer.error().message}};
    vk::Renderer& r = **renderer;
    const Camera& camera = scene.cameras.front();
    // gpu: the frame's passes by their timestamps, the readback (an offscreen cost a window does not have) left out.
    auto frame = [&](vk::View view, std::vector<double>& out, std::vector<double>* gpu = nullptr) -> Status {
        const auto t0 = Clock::now();
        Result<vk::RenderedImage> img = r.render(camera, {ctx.width, ctx.height, view, 0.0f});
        if (!img) return img.error();
        out.push_back(ms_since(t0));
        if (gpu) {
            double sum = 0.0;
            for (const vk::PassTiming& p : img->passes)
                if (p.pass != "readback") sum += p.gpu_ms;
            gpu->push_back(sum);
        }
        return Ok{};
    };

    JobOptions options;
    options.res = ctx.res;
    SkeletonJob job(options);
    auto shared_scene = std::make_shared<const Scene>(scene);
    job.set_geometry({shared_scene, nullptr});
    const std::vector<LightSource> sources = light_sources(scene);
    std::vector<LightId> ids;
    Ticket last = 0;
    for (const LightSource& s : sources) {
        SkeletonJob::Added a = job.add_light(s);
        ids.push_back(a.id);
        last = a.ticket;
    }
    if (!job.wait(last, std::chrono::minutes(10))) return {{"error", "the skeleton job did not finish: " + job.last_error()}};
    std::shared_ptr<const SkeletonSnapshot> snap = job.latest();
    if (!snap) return {{"error", "no snapshot: " + job.last_error()}};
    if (Status s = upload(r, nullptr, *snap); !s) return {{"error", s.error().message}};
    std::shared_ptr<const SkeletonSnapshot> uploaded = snap;

    // Warm-up (shadow maps, pipelines' first use), then direct-only and final frames with nothing running,
    // interleaved (direct, final, direct, final, ...) so that each final frame is compared with the direct
    // frame drawn just before it on the same, equally loaded machine: the indirect light's overhead is the
    // median of those pairs' ratios, not a ratio of two medians taken at different times.
    std::vector<double> warm, direct, idle, rebuild, direct_gpu, idle_gpu, overhead, overhead_gpu;
    for (int i = 0; i < 3; ++i)
        if (Status s = frame(vk::View::Final, warm); !s) return {{"error", s.error().message}};
    for (int i = 0; i < ctx.frames; ++i) {
        if (Status s = frame(vk::View::Direct, direct, &direct_gpu); !s) return {{"error", s.error().message}};
        if (Status s = frame(vk::View::Final, idle, &idle_gpu); !s) return {{"error", s.error().message}};
        overhead.push_back(idle.back() / direct.back() - 1.0);
        if (direct_gpu.back() > 0.0) overhead_gpu.push_back(idle_gpu.back() / direct_gpu.back() - 1.0);
    }

    // Frames while the job rebuilds the geometry again and again. A newer generation is prepared for the
    // renderer on a helper thread (Renderer::prepare_skeleton: the lookup field) while frames keep drawing
    // the old one; the first frame after it is ready swaps it in (set_skeleton: buffers only; its time
    // includes that).
    std::uint64_t shown = snap->generation;
    Ticket pending = job.set_geometry({shared_scene, nullptr});
    int swaps = 0;
    std::future<Result<std::shared_ptr<const vk::PreparedSkeleton>>> preparing;
    std::shared_ptr<const SkeletonSnapshot> being_prepared;
    for (int i = 0; i < ctx.frames; ++i) {
        const auto t0 = Clock::now();
        if (!preparing.valid() && job.published_generation() != shown) {
            being_prepared = job.latest();
            shown = being_prepared->generation;
            preparing = std::async(std::launch::async, [s = being_prepared] {
                std::vector<const NodeIrradiance*> lights;
                for (const SnapshotLight& l : s->lights)
                    if (l.indirect) lights.push_back(l.indirect.get());
                return vk::Renderer::prepare_skeleton(*s->grid, s->lookup_map(), s->lookup_graph(), lights);
            });
        }
        if (preparing.valid() && preparing.wait_for(std::chrono::seconds(0)) == std::future_status::ready) {
            Result<std::shared_ptr<const vk::PreparedSkeleton>> prepared = preparing.get();
            if (!prepared) return {{"error", prepared.error().message}};
            if (Status s = r.set_skeleton(**prepared); !s) return {{"error", s.error().message}};
            uploaded = being_prepared;
            ++swaps;
            if (being_prepared->ticket >= pending) pending = job.set_geometry({shared_scene, nullptr});
        }
        Result<vk::RenderedImage> img = r.render(camera, {ctx.width, ctx.height, vk::View::Final, 0.0f});
        if (!img) return {{"error", img.error().message}};
        rebuild.push_back(ms_since(t0));
    }
    if (preparing.valid()) preparing.wait();
    job.wait(pending, std::chrono::minutes(10));
    snap = job.latest();
    shown = snap->generation;
    if (Status s = upload(r, uploaded.get(), *snap); !s) return {{"error", s.error().message}};
    uploaded = snap;

    // Light moves: request -> the first finished frame that shows the new skeleton values (frames in
    // between keep drawing the old snapshot). The light moves by 2 % of the scene diagonal and back; a point
    // or spot light moves in the renderer too (set_lights: direct light and shadow maps follow at once),
    // an area light is a mesh of the scene and only moves in the skeleton job.
    const bool renderer_moves = scene.lights[0].type != LightType::Area;
    const Aabb b = scene.bounds();
    const double step = 0.02 * glm::length(glm::dvec3(b.max - b.min));
    std::vector<double> latency, latency_frames;
    for (int k = 0; k < 5; ++k) {
        LightSource moved = sources[0];
        std::vector<Light> lights = scene.lights;
        const double half = 0.5 * glm::length(glm::dvec3(b.max - b.min));
        nudge_light(moved, k % 2 == 0 ? step : 0.0, half);
        nudge_light(lights[0], k % 2 == 0 ? step : 0.0, half);
        const auto t0 = Clock::now();
        const Ticket t = job.update_light(ids[0], moved);
        if (renderer_moves)
            if (Status s = r.set_lights(lights); !s) return {{"error", s.error().message}};
        int frames = 0;
        for (;;) {
            ++frames;
            std::shared_ptr<const SkeletonSnapshot> latest = job.latest();
            const bool fresh = latest && latest->ticket >= t;
            if (fresh) {
                if (Status s = upload(r, uploaded.get(), *latest); !s) return {{"error", s.error().message}};
                uploaded = latest;
            }
            Result<vk::RenderedImage> img = r.render(camera, {ctx.width, ctx.height, vk::View::Final, 0.0f});
            if (!img) return {{"error", img.error().message}};
            if (fresh) break;
            if (ms_since(t0) > 60000.0) return {{"error", "a light move took over 60 s to show"}};
        }
        latency.push_back(ms_since(t0));
        latency_frames.push_back(double(frames));
    }
    nlohmann::json out;
    out["width"] = ctx.width;
    out["height"] = ctx.height;
    out["frames"] = ctx.frames;
    out["device"] = (*vctx)->properties.deviceName;
    out["direct_p50"] = percentile(direct, 0.5);
    out["final_p50"] = percentile(idle, 0.5);
    out["direct_gpu_p50"] = percentile(direct_gpu, 0.5);
    out["final_gpu_p50"] = percentile(idle_gpu, 0.5);
    // (final - direct) / direct, median over the interleaved pairs: wall time, and the passes' GPU time.
    out["indirect_overhead_p50"] = percentile(overhead, 0.5);
    out["indirect_overhead_gpu_p50"] = percentile(overhead_gpu, 0.5);
    out["indirect_overhead_p10_p90"] = {percentile(overhead, 0.1), percentile(overhead, 0.9)};
    out["p99_idle"] = percentile(idle, 0.99);
    out["p99_rebuild"] = percentile(rebuild, 0.99);
    out["rebuild_p50"] = percentile(rebuild, 0.5);
    out["snapshot_swaps_during_rebuild"] = swaps;
    out["light_update_latency_ms"] = percentile(latency, 0.5);
    out["light_update_latency_frames"] = percentile(latency_frames, 0.5);
    out["renderer_light_moved"] = renderer_moves;
    return out;
}

}  // namespace skelgi::cli
