#include "scene_grid.h"

#include <fmt/core.h>

#include "skeleton/voxelize_cpu.h"

namespace skelgi {

Result<VoxelGrid> voxelize_scene(const Scene& scene, int res, std::size_t memory_budget) {
    if (scene.triangle_count() == 0) return make_error(scene.source + ": the scene has no triangles to voxelize");
    Result<VoxelGrid> grid = make_grid(scene.bounds(), res, memory_budget);
    if (!grid) return make_error(scene.source + ": " + grid.error().message);
    for (const Mesh& m : scene.meshes) voxelize_triangles(*grid, m.positions, m.indices);
    return grid;
}

Result<ResolutionChoice> choose_resolution(const Scene& scene, int max_res, std::size_t memory_budget) {
    ResolutionChoice choice;
    auto trial = [&](int res) -> Result<Topology> {
        for (const ResolutionTrial& t : choice.trials)
            if (t.res == res) return t.topology;
        Result<VoxelGrid> g = voxelize_scene(scene, res, memory_budget);
        if (!g) return g.error();
        const Topology t = void_topology(*g);
        choice.trials.push_back({res, t});
        return t;
    };
    for (int r = 16; 2 * r <= max_res; r *= 2) {
        Result<Topology> a = trial(r);
        if (!a) return a.error();
        Result<Topology> b = trial(2 * r);
        if (!b) return b.error();
        if (a->components == b->components && a->tunnels == b->tunnels) {
            choice.res = r;
            choice.reason = fmt::format(
                "res {}: its void has the same components ({}) and tunnels ({}) as at res {}", r, a->components,
                a->tunnels, 2 * r);
            return choice;
        }
    }
    choice.res = max_res;
    choice.reason = fmt::format("res {}: no coarser resolution kept the topology of twice its resolution", max_res);
    return choice;
}

}  // namespace skelgi
