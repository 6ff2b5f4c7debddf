// skelgi skeleton SCENE [--res N|auto] [--out DIR] [--json]: build the curvilinear skeleton of a scene's
// void and print its statistics; --out writes skeleton.json, skeleton.ply and grid.vti.
#include <charconv>
#include <filesystem>
#include <optional>

#include <fmt/core.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_grid.h"
#include "engine/scene/scene.h"
#include "skeleton/export.h"
#include "skeleton/skeleton.h"
#include "tools/skelgi/commands.h"
#include "tools/skelgi/scene_setup.h"
#include "tools/skelgi/scene_grid_gpu.h"
#include "util/atomic_file.h"

namespace skelgi::cli {
namespace {

struct SkeletonArgs {
    std::string scene;
    std::string res = std::to_string(config::kDefaultSkeletonRes);
    std::string out;
    bool json = false;
    bool force = false;
    bool no_punch = false;
    bool cpu_voxelizer = false;
    double lifespan_scale = SkeletonOptions{}.lifespan_scale;
    double node_spacing = SkeletonOptions{}.node_spacing;
    double opening_pass_through = SkeletonOptions{}.opening_pass_through;
    bool merge = false;
    double merge_fraction = 1.0;
    std::size_t memory_mib = config::kGridMemoryBudget >> 20;
    int threads = 1;
};

int run_skeleton(const SkeletonArgs& a) {
    // Refuse to replace earlier outputs before the voxelization and skeleton, not after them.
    namespace fs = std::filesystem;
    const fs::path dir(a.out);
    const fs::path files[3] = {dir / "skeleton.json", dir / "skeleton.ply", dir / "grid.vti"};
    if (!a.out.empty())
        for (const fs::path& f : files)
            if (Status s = check_writable(f, OutputPolicy{a.force, {}}); !s) return fail(s.error());
    Result<Scene> scene = load_scene(a.scene);
    if (!scene) return fail(scene.error());
    print_scene_warnings(*scene);
    warn_no_lights(*scene, "the skeleton does not need them (its outputs are the same)");
    const std::size_t budget = a.memory_mib << 20;
    int res = 0;
    std::string chosen;
    std::optional<VoxelGrid> trial_grid;  // --res auto: the chosen resolution's trial grid, built on as it is
    nlohmann::json trials = nlohmann::json::array();
    if (a.res == "auto") {
        Result<ResolutionChoice> c = choose_resolution(*scene, 256, budget);
        if (!c) return fail(c.error());
        res = c->res;
        chosen = c->reason;
        trial_grid = std::move(c->grid);
        for (const ResolutionTrial& t : c->trials)
            trials.push_back({{"res", t.res}, {"components", t.topology.components}, {"tunnels", t.topology.tunnels},
                              {"in_solid", t.in_solid}, {"voxelize_ms", t.voxelize_ms}, {"topology_ms", t.topology_ms}});
        if (!a.json) fmt::print("resolution auto: {}\n", chosen);
    } else {
        const char* end = a.res.data() + a.res.size();
        auto [p, ec] = std::from_chars(a.res.data(), end, res);
        if (ec != std::errc() || p != end) return fail("--res: expected a whole number or 'auto', got '" + a.res + "'");
    }
    SceneGridChoice voxelizer{a.cpu_voxelizer, {}};  // the GPU grid by default: the same bits as the CPU one
    GeometryOptions geometry;
    geometry.res = res;
    geometry.memory_budget = budget;
    // --res auto builds on the CPU voxelizer's grid from its resolution trial (the GPU one has the same bits).
    if (trial_grid) voxelizer.used = "cpu (the --res auto trial's grid)";
    geometry.voxelize = reuse_trial_grid(trial_grid, res, [&](const Scene& s, int r) {
        return voxelize_scene_with(s, r, budget, voxelizer);
    });
    geometry.skeleton.lifespan_scale = a.lifespan_scale;
    geometry.skeleton.threads = a.threads;
    geometry.skeleton.node_spacing = a.node_spacing;
    geometry.skeleton.opening_pass_through = a.opening_pass_through;
    geometry.skeleton.punch_cavities = !a.no_punch;
    geometry.skeleton.merge_fraction = a.merge ? a.merge_fraction : 0.0;
    geometry.skeleton.keep_fields = !a.out.empty();
    Result<SceneGeometry> built = build_geometry(*scene, geometry);
    if (!built) return fail(built.error());
    const VoxelGrid* grid = &built->grid;
    const Skeleton* sk = &built->skeleton;

    if (!a.out.empty()) {
        if (Status s = write_file_atomic(files[0], skeleton_json(*grid, *sk)); !s) return fail(s.error());
        if (Status s = write_file_atomic(files[1], skeleton_ply(*sk)); !s) return fail(s.error());
        const std::vector<unsigned char> vti = grid_vti(*grid, *sk);
        if (Status s = write_file_atomic(files[2], std::span<const unsigned char>(vti)); !s) return fail(s.error());
    }

    nlohmann::json j = nlohmann::json::parse(skeleton_stats_json(*grid, *sk));
    j["scene"] = scene->source;
    if (!chosen.empty()) {
        j["resolution_choice"] = chosen;
        j["resolution_trials"] = trials;  // each trial's lit-void counts and times
    }
    j["voxelizer"] = voxelizer.used;
    if (a.json) {
        fmt::print("{}\n", j.dump(2));
        return 0;
    }
    const auto& st = sk->stats;
    fmt::print("scene        {}\n", scene->source);
    fmt::print("voxelizer    {}\n", voxelizer.used);
    fmt::print("grid         {} x {} x {} voxels of {:.4g}, {} void\n", grid->dims.x, grid->dims.y, grid->dims.z,
               grid->voxel_size, st.void_voxels);
    fmt::print("void         {} components, {} tunnels, {} cavities (euler {})\n", st.void_topology.components,
               st.void_topology.tunnels, st.void_topology.cavities, st.void_topology.euler);
    fmt::print("collapse     {} cavity sheets punched, {} squares left, {} curve edges kept by the lifespan filter\n",
               st.punched, st.remaining_squares, st.protected_edges);
    fmt::print("graph        {} nodes ({} lattice points), {} edges, {} components, {} cycles, {} endpoints\n",
               sk->graph.node_count(), st.lattice_nodes, sk->graph.edges.size(), st.graph_components, st.graph_cycles,
               st.endpoints);
    const auto& t = sk->timings;
    if (a.merge) fmt::print("merge        {} nodes merged away (fraction {})\n", st.merged_nodes, a.merge_fraction);
    fmt::print("time (ms)    distance {:.1f}, opening {:.1f}, collapse {:.1f}, graph {:.1f}, mapping {:.1f}, total {:.1f}\n",
               t.distance, t.opening, t.collapse, t.graph, t.mapping, t.total);
    fmt::print("memory       grid {:.2f} MiB, skeleton + map {:.2f} MiB\n", double(sk->memory.grid) / 1048576.0,
               double(sk->memory.skeleton) / 1048576.0);
    if (st.unmapped_void_voxels) fmt::print("unmapped     {} void voxels reach no node\n", st.unmapped_void_voxels);
    if (!a.out.empty()) fmt::print("wrote        {}/skeleton.json, skeleton.ply, grid.vti\n", a.out);
    return 0;
}

}  // namespace

Command add_skeleton_command(CLI::App& app) {
    auto args = std::make_shared<SkeletonArgs>();
    CLI::App* cmd = app.add_subcommand("skeleton", "Build the curvilinear skeleton of a scene's void and report it");
    cmd->add_option("scene", args->scene, "builtin:<name> or a .gltf, .glb, .obj or .json scene file")->required();
    cmd->add_option("--res", args->res, fmt::format("Voxels along the longest side, or 'auto' (default {}, as estimate, compare "
                                                    "and bench; render, view and icache draw at {}: util/config.h)",
                                                    config::kDefaultSkeletonRes, config::kDefaultDrawSkeletonRes));
    cmd->add_option("--out", args->out, "Folder for skeleton.json, skeleton.ply and grid.vti");
    cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
    cmd->add_flag("--force", args->force, "Overwrite existing output files");
    cmd->add_option("--lifespan-scale", args->lifespan_scale, "Lifespan filter scale (1 = the authors' rule)");
    cmd->add_option("--node-spacing", args->node_spacing, "Node spacing along chains, in maximal-ball radii (0: every lattice point)");
    cmd->add_option("--opening-pass-through", args->opening_pass_through,
                    "Opening map: cross voxels claimed by balls up to this many voxels larger (0: linear time)");
    cmd->add_flag("--no-punch", args->no_punch, "Keep cavity sheets instead of punching them");
    cmd->add_flag("--merge", args->merge,
                  "Merge nodes whose maximal balls overlap (keeps components and cycles; off by default)");
    cmd->add_option("--merge-fraction", args->merge_fraction,
                    "With --merge: contract edges shorter than this x the larger maximal ball (default 1)")
        ->check(CLI::PositiveNumber);
    cmd->add_flag("--cpu-voxelizer", args->cpu_voxelizer,
                  "Voxelize with the CPU reference instead of the GPU (the grids are identical)");
    cmd->add_option("--memory-mib", args->memory_mib, "Memory budget for the build, MiB");
    cmd->add_option("--threads", args->threads,
                    "Threads of the build's line-separable steps (default 1, 0: all hardware threads; same output)")
        ->check(CLI::Range(0, 4096));
    return {cmd, [args]() { return run_skeleton(*args); }};
}

}  // namespace skelgi::cli
