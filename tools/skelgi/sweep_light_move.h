// `skelgi sweep SCENE --light-move`: what each method pays to update after a light moves, against the
// per-pixel error (compare_pixels.h) of the frame it then shows. The scene's first point or spot light (else
// its first area light, whose emitting mesh moves with it) moves in a few equal steps along a line through
// the room; at every new position each method updates from where it was, its update is timed on one thread,
// and its frame is judged against the path-traced reference at that position (cached, as compare --pixels
// caches it). The skeleton and the transport stay those of the start: a moved area light's own thin mesh
// is not voxelized again, and the transport lights from a disc of its area at its new centre (transport.h:
// its emitter points are those of the mesh where it was built).
//
// What is an update (the skeleton, the enclosures and the transport's per-geometry build do not change when
// a light moves, so none of them is counted):
//   backward, forward, reflective  the moved light's table, heuristic and indirect share (light_skeleton);
//   transport                      its table and the transport's solve, started from the solution at the
//                                  light's previous position, as the job starts it (transport.h, `previous`);
//   probes                         the probe grid re-traced (DDGI-style: as many probes as the skeleton has
//                                  nodes, at the same positions), rays per probe = budget / the measured cost
//                                  of one ray per probe (at least 1);
//   path tracer                    the frame traced with samples per pixel = budget / the measured cost of one
//                                  sample per pixel (at least 1).
// The first four have a fixed cost; the last two are fitted to each budget (their own times are measured
// and reported, and may exceed a budget their cheapest setting cannot meet).
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "engine/scene/scene.h"
#include "tools/skelgi/compare_pixels.h"
#include "util/result.h"

namespace skelgi::cli {

struct LightMoveOptions {
    // Image, reference samples, skeleton res, seed, cache, transport cell; threads: the reference's and the
    // builds' (the updates always run on one thread). Defaults: the per-pixel report's docs/accuracy.md settings.
    PixelCompareOptions pixel = [] {
        PixelCompareOptions p;
        p.width = 160;
        p.height = 120;
        p.spp = 256;
        return p;
    }();
    std::vector<double> budgets_ms = {0.25, 1.0, 4.0, 16.0, 64.0};
    int steps = 4;
    double step_fraction = 0.02;  // of the voxel grid's diagonal, per step
    int repeats = 3;              // each update timed this often, the median kept
};

// The scripted move: from the light's position along the horizontal axis direction (+-x, +-z) with the most
// free room in front of it (a ray from the light; for an area light, less its emitter's reach from its
// centre along that axis), `steps` equal steps of step_fraction of the grid's diagonal, shortened so that
// the last position stays at most half way through that room.
struct LightMovePath {
    std::size_t light = 0;  // index in Scene::lights
    std::string light_name, axis;
    glm::dvec3 start{0.0}, direction{0.0};
    double grid_diagonal = 0.0, free_distance = 0.0, step_length = 0.0;
    bool shortened = false;
    std::vector<glm::dvec3> positions;  // after each step
};

// One method at one light position.
struct StepFigures {
    double time_ms = 0.0;  // the update's CPU time, median over the repeats
    double median = 0.0, p90 = 0.0;  // per-pixel factor error of the frame after it
    int sweeps = 0;        // transport only: Gauss-Seidel sweeps of the warm-started solve
};

// One point of the plot: a fixed-cost method, or a budgeted method at one budget.
struct LightMovePoint {
    std::string method;     // backward, forward, reflective, transport, probes, path_tracer
    double budget_ms = 0.0; // 0 for the fixed-cost methods
    int setting = 0;        // probes: rays per probe; path tracer: samples per pixel
    std::vector<StepFigures> steps;
    double time_ms = 0.0, median = 0.0, p90 = 0.0;  // medians over the steps
};

struct LightMoveReport {
    std::string scene, camera;
    LightMoveOptions options;
    LightMovePath path;
    std::vector<PixelCameraReport> frames;  // per step: the reference's block, noise and time (no methods)
    std::size_t probes = 0;                 // in the grid
    double ms_per_probe_ray = 0.0;          // one ray per probe over the whole grid, one thread (calibration)
    double ms_per_spp = 0.0;                // one sample per pixel over the frame, one thread (calibration)
    double transport_cold_ms = 0.0;         // the transport's solve at the start position from nothing (CPU)
    std::vector<LightMovePoint> points;
};

// Errors: no light, the camera's, the renderer's, the tracer's and the builds'.
Result<LightMoveReport> sweep_light_move(const Scene& scene, const Camera& camera, const LightMoveOptions& options);

// Per budget, the method with the lowest median (and p90) factor error among those that fit it: each
// fixed-cost method whose update took at most the budget, and the probes and the path tracer at that
// budget's setting when their measured time is within kBudgetSlack of it.
inline constexpr double kBudgetSlack = 1.25;
struct BudgetWinner {
    double budget_ms = 0.0;
    std::string by_median, by_p90;  // "-" when nothing fits
    double median = 0.0, p90 = 0.0;
    std::vector<std::string> candidates;
};
std::vector<BudgetWinner> budget_winners(const LightMoveReport& report);

nlohmann::json light_move_json(const LightMoveReport& report);
// The table of every point and the winners per budget, Markdown.
std::string light_move_markdown(const LightMoveReport& report);
// Median factor error versus update time, log-log: fixed-cost methods as single points, the probes and the
// path tracer as curves over the budgets.
std::string light_move_svg(const LightMoveReport& report);
Result<std::vector<unsigned char>> light_move_png(const LightMoveReport& report);

}  // namespace skelgi::cli
