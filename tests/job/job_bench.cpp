// Skeleton-job benchmark (not a test): full rebuild time, and latency from a light-move request to the
// snapshot that carries it. Usage and results: docs/skeleton_job.md.
//   job_bench [--moves N] [--rebuilds N] [--lights N] [--heuristic backward|forward|reflective] SCENE:RES ...
// --lights N: copies of the scene's first light (0.1 apart) up to N lights, to show that a move costs only
// the moved light.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/skeleton_job.h"

namespace {

using namespace skelgi;
using Clock = std::chrono::steady_clock;

double ms(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double quantile(std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];
}

int bench(const std::string& spec, int res, int moves, int rebuilds, int light_count, Heuristic h) {
    Result<Scene> scene = load_scene(spec);
    if (!scene) {
        std::fprintf(stderr, "%s\n", scene.error().message.c_str());
        return 1;
    }
    std::vector<LightSource> lights = light_sources(*scene);
    if (lights.empty()) {
        std::fprintf(stderr, "%s: no lights\n", spec.c_str());
        return 1;
    }
    for (int i = 1; int(lights.size()) < light_count; ++i) {
        LightSource copy = lights[0];
        copy.position.x += 0.1 * i;
        lights.push_back(copy);
    }
    JobOptions o;
    o.res = res;
    o.heuristic.heuristic = h;
    o.incremental_edits = false;  // the rebuilds below are of the same scene: each a whole build
    SkeletonJob job(o);
    std::vector<LightId> ids;
    for (const LightSource& l : lights) ids.push_back(job.add_light(l).id);

    // Full rebuilds: request -> published, and the job's own split of the work.
    std::vector<double> wall, vox, skel, refl, lit;
    for (int i = 0; i < rebuilds; ++i) {
        const auto t0 = Clock::now();
        const Ticket t = job.set_scene(*scene);
        if (!job.wait(t, std::chrono::minutes(10))) return 1;
        const auto t1 = Clock::now();
        const auto snap = job.latest();
        if (!snap->error.empty()) {
            std::fprintf(stderr, "%s\n", snap->error.c_str());
            return 1;
        }
        wall.push_back(ms(t0, t1));
        vox.push_back(snap->timings.voxelize);
        skel.push_back(snap->timings.skeleton);
        refl.push_back(snap->timings.reflectivity);
        lit.push_back(snap->timings.lights);
    }
    const auto snap = job.latest();
    const SnapshotLight* first = snap->light(ids[0]);
    if (!first->table) {
        std::fprintf(stderr, "%s: %s\n", spec.c_str(), first->error.c_str());
        return 1;
    }

    // Light moves: the first light on a small circle around where it starts (every move a real move),
    // each request waited for before the next, as a user dragging a light sees it.
    const LightSource base = snap->light(ids[0])->source;
    const double radius = 0.3;
    std::vector<double> latency, published, compute, total;
    for (int i = 0; i < moves; ++i) {
        LightSource l = base;
        const double a = 2.0 * 3.141592653589793 * i / 16.0;
        l.position += glm::dvec3(radius * std::cos(a), 0.0, radius * std::sin(a));
        const auto t0 = Clock::now();
        const Ticket t = job.update_light(ids[0], l);
        if (!job.wait(t, std::chrono::minutes(1))) return 1;
        latency.push_back(ms(t0, Clock::now()));
        const auto moved = job.latest();
        published.push_back(ms(t0, moved->published_at));
        compute.push_back(moved->timings.lights);
        total.push_back(moved->timings.total);
    }
    std::printf("%s res %d: %u nodes (%zu graph components, %zu reached by the first light), %zu lights, %s\n",
                spec.c_str(), res, snap->skeleton->graph.node_count(), snap->skeleton->stats.graph_components,
                first->table->order.size(), lights.size(), std::string(heuristic_name(h)).c_str());
    std::printf("  rebuild p50 %.1f ms (voxelize %.1f, skeleton %.1f, reflectivity %.1f, lights %.2f)\n",
                quantile(wall, 0.5), quantile(vox, 0.5), quantile(skel, 0.5), quantile(refl, 0.5), quantile(lit, 0.5));
    std::printf("  move -> published p50 %.3f ms p90 %.3f ms; -> waiter woken p50 %.3f ms p90 %.3f ms max %.3f ms; "
                "worker batch p50 %.3f ms (lights %.3f ms)\n",
                quantile(published, 0.5), quantile(published, 0.9), quantile(latency, 0.5), quantile(latency, 0.9),
                quantile(latency, 1.0), quantile(total, 0.5), quantile(compute, 0.5));
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    int moves = 200, rebuilds = 3, light_count = 1;
    Heuristic h = Heuristic::Backward;
    std::vector<std::string> runs;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--moves" && i + 1 < argc) {
            moves = std::atoi(argv[++i]);
        } else if (a == "--lights" && i + 1 < argc) {
            light_count = std::atoi(argv[++i]);
        } else if (a == "--rebuilds" && i + 1 < argc) {
            rebuilds = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--heuristic" && i + 1 < argc) {
            auto p = parse_heuristic(argv[++i]);
            if (!p) {
                std::fprintf(stderr, "unknown heuristic %s\n", argv[i]);
                return 1;
            }
            h = *p;
        } else {
            runs.push_back(a);
        }
    }
    if (runs.empty()) runs = {"builtin:two-rooms:64", "builtin:two-rooms:128", "builtin:corridor:64", "builtin:corridor:128"};
    for (const std::string& r : runs) {
        const std::size_t colon = r.rfind(':');
        const int res = colon == std::string::npos ? 0 : std::atoi(r.c_str() + colon + 1);
        if (res < 4) {
            std::fprintf(stderr, "expected SCENE:RES, got %s\n", r.c_str());
            return 1;
        }
        if (bench(r.substr(0, colon), res, moves, rebuilds, light_count, h) != 0) return 1;
    }
    return 0;
}
