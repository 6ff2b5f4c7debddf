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
    // A doorway narrower than about two voxels at 2r is closed at r and at 2r alike, so one doubling can
    // agree on the wrong topology; r must agree with 4r too where 4r <= max_res.
    auto same = [](const Topology& x, const Topology& y) { return x.components == y.components && x.tunnels == y.tunnels; };
    for (int r = 16; 2 * r <= max_res; r *= 2) {
        Result<Topology> a = trial(r);
        if (!a) return a.error();
        Result<Topology> b = trial(2 * r);
        if (!b) return b.error();
        if (!same(*a, *b)) continue;
        if (4 * r <= max_res) {
            Result<Topology> c = trial(4 * r);
            if (!c) return c.error();
            if (!same(*a, *c)) continue;
        }
        choice.res = r;
        choice.reason = fmt::format("res {}: its void has the same components ({}) and tunnels ({}) as at res {}{}", r,
                                    a->components, a->tunnels, 2 * r,
                                    4 * r <= max_res ? fmt::format(" and {}", 4 * r) : std::string());
        return choice;
    }
    choice.res = max_res;
    choice.reason = fmt::format("res {}: no coarser resolution kept the topology of twice its resolution", max_res);
    return choice;
}

}  // namespace skelgi
