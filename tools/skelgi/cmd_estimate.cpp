// `skelgi estimate SCENE --points FILE.csv`: skeleton irradiance estimates at surface points, per light and
// in total, with the direction light arrives from, for one heuristic or all of them.
#include <algorithm>
#include <cstdio>
#include <exception>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/estimate_points.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_grid.h"
#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "skeleton/skeleton.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"

namespace skelgi::cli {
namespace {

struct EstimateArgs {
    std::string scene;
    std::string points;
    std::string heuristic = "all";
    std::string terms = "direct+indirect";  // measured best (docs/heuristics.md)
    std::string res = std::to_string(config::kDefaultSkeletonRes);
    double node_spacing = SkeletonOptions{}.node_spacing;
    bool split = false;
    bool json = false;
};

nlohmann::json vec(glm::dvec3 v) { return nlohmann::json::array({v.x, v.y, v.z}); }

int run_estimate(const EstimateArgs& a) {
    if (auto ok = check_node_spacing(a.node_spacing); !ok) return fail(ok.error());
    std::vector<Heuristic> heuristics;
    if (a.heuristic == "all") {
        heuristics = {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport};
    } else if (auto h = parse_heuristic(a.heuristic)) {
        heuristics = {*h};
    } else {
        return fail(fmt::format("--heuristic {}: expected backward, forward, reflective, transport or all", a.heuristic));
    }
    EstimateOptions options;
    if (a.terms == "heuristic") {
        options.terms = EstimateTerms::HeuristicOnly;
    } else if (a.terms == "direct+indirect") {
        options.terms = EstimateTerms::ExactDirectPlusIndirect;
    } else {
        return fail(fmt::format("--terms {}: expected heuristic or direct+indirect", a.terms));
    }
    options.forward.split_at_branches = a.split;
    options.transport = &embree_transport();

    auto points = load_points_csv(a.points);
    if (!points) return fail(points.error());
    auto scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    if (scene->lights.empty()) return fail_no_lights(*scene, "every estimate would be 0");
    int res = 0;
    std::optional<VoxelGrid> trial_grid;  // --res auto: the chosen resolution's trial grid, built on as it is
    if (a.res == "auto") {
        auto choice = choose_resolution(*scene);
        if (!choice) return fail(choice.error());
        fmt::print(stderr, "skelgi: --res auto: {} ({})\n", choice->res, choice->reason);
        res = choice->res;
        trial_grid = std::move(choice->grid);
    } else {
        std::size_t used = 0;
        try {
            res = std::stoi(a.res, &used);
        } catch (const std::exception&) {
            used = 0;
        }
        if (used != a.res.size() || used == 0) return fail(fmt::format("--res {}: expected a whole number or auto", a.res));
    }
    GeometryOptions geometry;
    geometry.res = res;
    geometry.skeleton.node_spacing = a.node_spacing;
    if (trial_grid)
        geometry.voxelize = reuse_trial_grid(trial_grid, res, [&](const Scene& s, int r) {
            return voxelize_scene(s, r, geometry.memory_budget);
        });
    Result<SceneGeometry> g = build_geometry(*scene, geometry);
    if (!g) return fail(g.error());
    const VoxelGrid* grid = &g->grid;
    const Skeleton* skeleton = &g->skeleton;

    nlohmann::json doc;
    doc["scene"] = scene->source;
    doc["resolution"] = {grid->dims.x, grid->dims.y, grid->dims.z};
    doc["voxel_size"] = grid->voxel_size;
    doc["graph_nodes"] = skeleton->graph.node_count();
    doc["options"] = {{"node_spacing", a.node_spacing}};
    doc["terms"] = a.terms;
    doc["skeleton_ms"] = skeleton->timings.total;
    nlohmann::json lights = nlohmann::json::array();
    for (const Light& l : scene->lights) lights.push_back(l.name);
    doc["lights"] = lights;
    std::vector<std::vector<PointEstimate>> results;
    nlohmann::json timings = nlohmann::json::object();
    std::vector<std::string> warnings;
    for (Heuristic h : heuristics) {
        EstimateTimings t;
        auto r = estimate_points(*scene, *grid, *skeleton, *points, h, options, &t);
        if (!r) return fail(r.error());
        results.push_back(std::move(*r));
        timings[std::string(heuristic_name(h))] = {{"light_tables", t.light_tables_ms}, {"heuristic", t.heuristic_ms},
                                                   {"reflectivity", t.reflectivity_ms}, {"transport", t.transport_ms},
                                                   {"query", t.query_ms},
                                                   {"total", t.total_ms}};
        for (const std::string& w : t.warnings)
            if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) warnings.push_back(w);
    }
    for (const std::string& w : warnings) fmt::print(stderr, "skelgi: warning: {}\n", w);

    if (a.json) {
        nlohmann::json pts = nlohmann::json::array();
        for (std::size_t i = 0; i < points->size(); ++i) {
            const PointEstimate& first = results.front()[i];
            nlohmann::json p = {{"name", first.name}, {"p", vec(first.p)}, {"n", vec(first.n)}};
            p["node"] = first.node == kNoNode ? nlohmann::json(nullptr) : nlohmann::json(first.node);
            for (std::size_t k = 0; k < heuristics.size(); ++k) {
                const PointEstimate& e = results[k][i];
                nlohmann::json per_light = nlohmann::json::array();
                for (glm::dvec3 v : e.E_per_light) per_light.push_back(vec(v));
                p[std::string(heuristic_name(heuristics[k]))] = {{"E", vec(e.E)}, {"E_per_light", per_light}, {"direction", vec(e.direction)}};
            }
            pts.push_back(std::move(p));
        }
        doc["points"] = std::move(pts);
        doc["timings_ms"] = timings;
        doc["warnings"] = warnings;
        fmt::print("{}\n", doc.dump(2));
        return 0;
    }
    fmt::print("{}: {} x {} x {} voxels, node spacing {:g}, {} nodes, {} lights, terms: {}\n", scene->source, grid->dims.x,
               grid->dims.y, grid->dims.z, a.node_spacing, skeleton->graph.node_count(), scene->lights.size(), a.terms);
    fmt::print("{:<16} {:>8}", "point", "node");
    for (Heuristic h : heuristics) fmt::print("  {:>36}", fmt::format("{} E (W/m^2 RGB)", heuristic_name(h)));
    fmt::print("  direction ({})\n", heuristic_name(heuristics.front()));
    for (std::size_t i = 0; i < points->size(); ++i) {
        const PointEstimate& first = results.front()[i];
        fmt::print("{:<16} {:>8}", first.name, first.node == kNoNode ? std::string("-") : std::to_string(first.node));
        for (std::size_t k = 0; k < heuristics.size(); ++k) {
            const glm::dvec3 E = results[k][i].E;
            fmt::print("  {:>36}", fmt::format("{:.4g} {:.4g} {:.4g}", E.x, E.y, E.z));
        }
        fmt::print("  {:.3f} {:.3f} {:.3f}\n", first.direction.x, first.direction.y, first.direction.z);
    }
    for (Heuristic h : heuristics) {
        const auto& t = timings[std::string(heuristic_name(h))];
        fmt::print("{}: tables {:.3f} ms, heuristic {:.3f} ms, reflectivity {:.3f} ms, query {:.3f} ms\n", heuristic_name(h),
                   t["light_tables"].get<double>(), t["heuristic"].get<double>(), t["reflectivity"].get<double>(),
                   t["query"].get<double>());
    }
    return 0;
}

}  // namespace

Command add_estimate_command(CLI::App& app) {
    auto args = std::make_shared<EstimateArgs>();
    CLI::App* sub = app.add_subcommand("estimate", "Skeleton irradiance estimates at surface points (CSV x,y,z,nx,ny,nz[,name])");
    sub->add_option("scene", args->scene, "builtin:<name> or a scene file")->required();
    sub->add_option("--points", args->points, "query points CSV")->required();
    sub->add_option("--heuristic", args->heuristic, "backward, forward, reflective, transport or all")->capture_default_str();
    sub->add_option("--res", args->res, fmt::format("voxels along the scene's longest side, or auto (default {}, as skeleton, "
                                                    "compare and bench; render, view and icache draw at {}: util/config.h)",
                                                    config::kDefaultSkeletonRes, config::kDefaultDrawSkeletonRes));
    sub->add_option("--terms", args->terms,
                    "heuristic: the node's estimate is the whole value; direct+indirect: exact direct light "
                    "(voxel shadow rays) plus the node's estimate bounced once off its surroundings")
        ->capture_default_str();
    sub->add_option("--node-spacing", args->node_spacing,
                    "skeleton node spacing along chains, in maximal-ball radii (0: every lattice point a node)")
        ->capture_default_str();
    sub->add_flag("--split", args->split, "forward: also share flux among branches by cross-section");
    sub->add_flag("--json", args->json, "print one JSON object");
    return {sub, [args] { return run_estimate(*args); }};
}

}  // namespace skelgi::cli
