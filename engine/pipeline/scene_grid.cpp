#include "engine/pipeline/scene_grid.h"

#include <chrono>
#include <map>
#include <optional>
#include <utility>

#include <fmt/core.h>

#include "engine/scene/alpha.h"
#include "skeleton/topology.h"
#include "skeleton/voxelize_cpu.h"
#include "util/timing.h"

namespace skelgi {

Result<VoxelGrid> voxelize_scene(const Scene& scene, int res, std::size_t memory_budget) {
    if (scene.triangle_count() == 0) return make_error(scene.source + ": the scene has no triangles to voxelize");
    Result<VoxelGrid> grid = make_grid(scene.bounds(), res, memory_budget);
    if (!grid) return make_error(scene.source + ": " + grid.error().message);
    // Cut-out (alpha-masked) surfaces are voxelized where they exist only (engine/scene/alpha.h).
    const VoxelSurfaces surfaces = voxel_surfaces(scene, grid->voxel_size);
    for (const VoxelSurfaces::Soup& s : surfaces.soups) voxelize_triangles(*grid, s.positions, s.indices);
    return grid;
}

namespace {

// The topology of the lit void: the void components that hold a point light, a spot light or a camera
// (from its voxel), or touch an area light (from the void voxels around its centre: its quad is solid),
// 26-adjacency, with every other void voxel made solid. Sealed interiors (a wall slab's inside) and rooms
// no light and no camera reach drop out. nullopt when no light and no camera lies in or beside the void.
// in_solid counts the point lights, spot lights and cameras whose voxel is solid: at that resolution the
// walls have swallowed them.
std::optional<Topology> lit_void_topology(const Scene& scene, const VoxelGrid& g, int& in_solid) {
    std::vector<std::pair<glm::dvec3, bool>> at;  // position, is an area light
    bool sun = false;  // a directional light reaches the void outside the scene: the grid's border layer
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Directional) {
            sun = true;
        } else if (l.type != LightType::Area) {
            at.emplace_back(glm::dvec3(l.position), false);
        } else if (l.mesh < scene.meshes.size() && !scene.meshes[l.mesh].positions.empty()) {
            glm::dvec3 c(0.0);
            for (const glm::vec3& p : scene.meshes[l.mesh].positions) c += glm::dvec3(p);
            at.emplace_back(c / double(scene.meshes[l.mesh].positions.size()), true);
        }
    }
    for (const Camera& c : scene.cameras) at.emplace_back(glm::dvec3(c.eye), false);
    in_solid = 0;
    std::vector<std::size_t> seeds;
    auto seed = [&](glm::ivec3 v) {
        if (g.inside(v) && !g.solid(v.x, v.y, v.z)) seeds.push_back(g.index(v.x, v.y, v.z));
    };
    for (const auto& [p, area] : at) {
        glm::ivec3 v = g.voxel_of(p);
        // Outside the grid all is void: such a light or camera reaches the grid's border layer (always
        // void: make_grid's margin) at the voxel nearest it.
        if (!g.inside(v)) v = glm::clamp(v, glm::ivec3(0), g.dims - 1);
        if (!g.solid(v.x, v.y, v.z)) {
            seed(v);
        } else if (area) {
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) seed(v + glm::ivec3(dx, dy, dz));
        } else {
            ++in_solid;
        }
    }
    if (sun) seed(glm::ivec3(0));  // the border layer is always void (make_grid's margin) and connected
    if (seeds.empty()) return std::nullopt;
    return reached_void_topology(g, seeds);
}

}  // namespace

Result<ResolutionChoice> choose_resolution(const Scene& scene, int max_res, std::size_t memory_budget) {
    ResolutionChoice choice;
    std::map<int, VoxelGrid> grids;  // each trial's grid, until the choice takes its own
    auto trial = [&](int res) -> Result<Topology> {
        for (const ResolutionTrial& t : choice.trials)
            if (t.res == res) return t.topology;
        auto t0 = std::chrono::steady_clock::now();
        Result<VoxelGrid> g = voxelize_scene(scene, res, memory_budget);
        if (!g) return g.error();
        const double voxelize_ms = ms_since(t0);
        t0 = std::chrono::steady_clock::now();
        int in_solid = 0;
        const std::optional<Topology> lit = lit_void_topology(scene, *g, in_solid);
        if (lit) choice.lit = true;
        const Topology t = lit ? *lit : void_topology(*g);
        choice.trials.push_back({res, t, in_solid, voxelize_ms, ms_since(t0)});
        grids.emplace(res, std::move(*g));
        return t;
    };
    // The chosen resolution's grid: a trial's (every choice below max_res was tried), else voxelized now.
    auto take_grid = [&](int res) -> Status {
        if (auto it = grids.find(res); it != grids.end()) {
            choice.grid = std::move(it->second);
            return Ok{};
        }
        Result<VoxelGrid> g = voxelize_scene(scene, res, memory_budget);
        if (!g) return g.error();
        choice.grid = std::move(*g);
        return Ok{};
    };
    // A doorway narrower than about two voxels at 2r is closed at r and at 2r alike, so one doubling can
    // agree on the wrong topology; r must agree with 4r too where 4r <= max_res.
    auto in_solid_at = [&](int res) {
        for (const ResolutionTrial& t : choice.trials)
            if (t.res == res) return t.in_solid;
        return 0;
    };
    auto same = [](const Topology& x, const Topology& y) { return x.components == y.components && x.tunnels == y.tunnels; };
    for (int r = 16; 2 * r <= max_res; r *= 2) {
        Result<Topology> a = trial(r);
        if (!a) return a.error();
        Result<Topology> b = trial(2 * r);
        if (!b) return b.error();
        if (!same(*a, *b) || in_solid_at(r) > 0) continue;
        if (4 * r <= max_res) {
            Result<Topology> c = trial(4 * r);
            if (!c) return c.error();
            if (!same(*a, *c)) continue;
        }
        choice.res = r;
        choice.reason = fmt::format("res {}: its {} has the same components ({}) and tunnels ({}) as at res {}{}", r,
                                    choice.lit ? "lit void (the void around its lights and cameras)" : "void",
                                    a->components, a->tunnels, 2 * r,
                                    4 * r <= max_res ? fmt::format(" and {}", 4 * r) : std::string());
        if (Status st = take_grid(r); !st) return st.error();
        return choice;
    }
    choice.res = max_res;
    choice.reason = fmt::format("res {}: no coarser resolution kept the topology of twice its resolution", max_res);
    if (Status st = take_grid(max_res); !st) return st.error();
    return choice;
}

}  // namespace skelgi
