// skelgi bench, section door_edit: the door of builtin:two-rooms closed and opened again, each edit built
// both ways on the same grids: rebuild_skeleton from the other state's skeleton (its collapse replayed away
// from the door) and build_skeleton from nothing, interleaved run by run.
#include <string>
#include <vector>

#include "engine/pipeline/scene_grid.h"
#include "tools/skelgi/bench.h"

namespace skelgi::cli {

nlohmann::json bench_door_edit(BenchContext& ctx) {
    const std::string& source = ctx.scene->source;
    if (source.rfind("builtin:two-rooms", 0) != 0) return {{"skipped", "the scene has no door (builtin:two-rooms has one)"}};
    const bool closed = source.find("door=closed") != std::string::npos;
    Result<Scene> other = load_scene(closed ? "builtin:two-rooms" : "builtin:two-rooms?door=closed");
    if (!other) return {{"error", other.error().message}};
    Result<VoxelGrid> other_grid = voxelize_scene(*other, ctx.res, ctx.memory_budget);
    if (!other_grid) return {{"error", other_grid.error().message}};
    const VoxelGrid* grids[2] = {&ctx.grid, &*other_grid};  // [0]: the scene's door state, [1]: the other
    SkeletonOptions options = ctx.options;
    options.keep_history = true;
    Result<Skeleton> start[2] = {build_skeleton(*grids[0], options), build_skeleton(*grids[1], options)};
    for (const Result<Skeleton>& s : start)
        if (!s) return {{"error", s.error().message}};
    // Edit e goes from grids[e] to grids[1 - e]: e = 0 toggles the scene's door, e = 1 toggles it back.
    std::vector<double> inc[2], full[2], inc_collapse[2], full_collapse[2];
    bool same_topology = true, all_incremental = true;
    nlohmann::json edits = nlohmann::json::array();
    for (int r = 0; r < ctx.runs; ++r)
        for (int e = 0; e < 2; ++e) {
            const VoxelGrid& to = *grids[1 - e];
            Result<Skeleton> whole = build_skeleton(to, options);
            Result<Skeleton> edited = rebuild_skeleton(*start[e], *grids[e], to, options);
            if (!whole || !edited) return {{"error", !whole ? whole.error().message : edited.error().message}};
            full[e].push_back(whole->timings.total);
            inc[e].push_back(edited->timings.total);
            full_collapse[e].push_back(whole->timings.collapse);
            inc_collapse[e].push_back(edited->timings.collapse);
            const SkeletonStats& a = edited->stats;
            const SkeletonStats& b = whole->stats;
            same_topology = same_topology && a.complex_topology == b.complex_topology &&
                            a.graph_components == b.graph_components && a.graph_cycles == b.graph_cycles;
            all_incremental = all_incremental && a.rebuild.incremental;
            if (r == 0) {
                edits.push_back({{"to", closed == (e == 0) ? "open" : "closed"},
                                 {"changed_voxels", a.rebuild.changed.voxels()},
                                 {"faces_collapsed_anew", a.rebuild.live_faces},
                                 {"steps_replayed", a.rebuild.replayed},
                                 {"nodes", edited->graph.node_count()},
                                 {"nodes_whole_build", whole->graph.node_count()},
                                 {"fallback", a.rebuild.fallback}});
            }
        }
    auto both = [](const std::vector<double>* v) {
        std::vector<double> all = v[0];
        all.insert(all.end(), v[1].begin(), v[1].end());
        return median(all);
    };
    nlohmann::json out;
    out["door_edit_ms"] = {{"incremental", both(inc)}, {"full", both(full)}};
    out["door_edit_collapse_ms"] = {{"incremental", both(inc_collapse)}, {"full", both(full_collapse)}};
    out["door_edit_same_topology"] = same_topology;
    out["door_edit_incremental"] = all_incremental;
    out["history_bytes"] = start[0]->memory.history;
    out["edits"] = edits;
    return out;
}

}  // namespace skelgi::cli
