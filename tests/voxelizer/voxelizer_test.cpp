// GPU voxelizer == CPU reference, bit for bit: real scenes, adversarial triangles, the chunked paths.
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <unistd.h>

#include "engine/pipeline/scene_grid.h"
#include "engine/scene/alpha.h"
#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"
#include "tests/support/cutout_obj.h"
#include "tests/voxelizer/vox_test.h"

namespace skelgi::vk::test {
namespace {

constexpr std::size_t kBudget = std::size_t(1) << 34;

bool shared_scenes_present() { return std::filesystem::exists(SKELGI_SHARED_SCENES "/corridor/corridor.obj"); }

// Voxelizes the soups on both sides and compares; returns the GPU stats.
VoxelizeGpuStats expect_same(const GpuVoxelizer& gpu, const VoxelGrid& empty, const std::vector<Soup>& soups,
                             const GpuVoxelizeOptions& options = {}) {
    VoxelGrid cpu = empty;
    std::size_t cpu_skipped = 0;
    std::vector<TriangleSoup> views;
    for (const Soup& s : soups) {
        cpu_skipped += voxelize_triangles_counted(cpu, s.positions, s.indices);
        views.push_back(s.view());
    }
    VoxelizeGpuStats stats;
    Result<VoxelGrid> g = gpu.voxelize(empty, views, &stats, options);
    EXPECT_TRUE(g) << g.error().message;
    if (!g) return stats;
    EXPECT_EQ(grid_difference(*g, cpu), "");
    EXPECT_EQ(stats.skipped, cpu_skipped);
    return stats;
}

std::size_t solid_count(const VoxelGrid& g) {
    std::size_t n = 0;
    for (std::uint64_t w : g.solid_bits) n += std::size_t(std::popcount(w));
    return n;
}

// ---- Scenes

struct SceneCase {
    const char* spec;
    int res;
    bool shared;  // needs /work/shared/scenes
};

class SceneMatch : public VoxelizerTest, public ::testing::WithParamInterface<SceneCase> {};

TEST_P(SceneMatch, GpuEqualsCpu) {
    const SceneCase& c = GetParam();
    if (c.shared && !shared_scenes_present()) GTEST_SKIP() << "shared scenes not found at " SKELGI_SHARED_SCENES;
    LoadOptions lo;
    lo.shared_root = SKELGI_SHARED_SCENES;
    Result<Scene> scene = load_scene(c.spec, lo);
    ASSERT_TRUE(scene) << scene.error().message;
    Result<VoxelGrid> empty = make_grid(scene->bounds(), c.res, kBudget);
    ASSERT_TRUE(empty) << empty.error().message;
    // What voxelize_scene and voxelize_scene_gpu voxelize: cut-out (alpha-masked) parts left out.
    const VoxelSurfaces surfaces = voxel_surfaces(*scene, empty->voxel_size);
    std::vector<Soup> soups;
    std::size_t triangles = 0;
    for (const VoxelSurfaces::Soup& s : surfaces.soups) {
        soups.push_back({{s.positions.begin(), s.positions.end()}, {s.indices.begin(), s.indices.end()}});
        triangles += s.indices.size() / 3;
    }
    const VoxelizeGpuStats stats = expect_same(*gpu, *empty, soups);
    EXPECT_EQ(stats.triangles, triangles);
    if (surfaces.cut_triangles == 0) {
        EXPECT_EQ(triangles, scene->triangle_count());
    }
    // The discrete-GPU path (staging copies) too; on lavapipe the default is the unified-memory one.
    GpuVoxelizeOptions staging;
    staging.force_staging = true;
    EXPECT_FALSE(expect_same(*gpu, *empty, soups, staging).direct);
    // The one-shot form over meshes gives the same grid, and it is not empty.
    Result<VoxelGrid> g = voxelize_gpu(*ctx, *empty, scene->meshes);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_GT(solid_count(*g), std::size_t(c.res) * std::size_t(c.res));
}

// Every scene at every resolution: the GPU takes well under a second even at 256, the CPU a few.
const SceneCase kScenes[] = {
    {"builtin:cornell", 32, false},          {"builtin:cornell", 128, false},
    {"builtin:cornell", 256, false},         {"builtin:two-rooms", 32, false},
    {"builtin:two-rooms", 128, false},       {"builtin:two-rooms", 256, false},
    {"builtin:two-rooms?door=closed", 128, false},
    {"builtin:corridor", 32, false},         {"builtin:corridor", 128, false},
    {"builtin:corridor", 256, false},
    {"builtin:atrium", 128, false},
    {"builtin:thin-wall?shift=0.032", 128, false}, {"builtin:thin-wall?tilt=20", 128, false},
    {"builtin:thin-wall?tilt=7&wall=0.01", 128, false},
    {"builtin:cutout", 32, false},           {"builtin:cutout", 128, false},
    {"builtin:cutout", 256, false},
    {SKELGI_TEST_SCENES "/corridor.json", 32, true},   {SKELGI_TEST_SCENES "/corridor.json", 128, true},
    {SKELGI_TEST_SCENES "/corridor.json", 256, true},  {SKELGI_TEST_SCENES "/veach-door.json", 32, true},
    {SKELGI_TEST_SCENES "/veach-door.json", 128, true}, {SKELGI_TEST_SCENES "/veach-door.json", 256, true},
};

// gtest prints the case in failure messages.
void PrintTo(const SceneCase& c, std::ostream* os) { *os << c.spec << " at res " << c.res; }

std::string scene_case_name(const ::testing::TestParamInfo<SceneCase>& info) {
    std::string s = std::filesystem::path(info.param.spec).filename().string();
    std::string out;
    for (char ch : s) out += std::isalnum(static_cast<unsigned char>(ch)) ? ch : '_';
    return out + "_" + std::to_string(info.param.res);
}

INSTANTIATE_TEST_SUITE_P(Scenes, SceneMatch, ::testing::ValuesIn(kScenes), scene_case_name);

// ---- Adversarial triangles on a grid with 1-unit voxels: grid coordinate g is world g - 1.5, exact in float.

VoxelGrid unit_grid() {
    Result<VoxelGrid> g = make_grid(Aabb{glm::dvec3(0.0), glm::dvec3(16.0)}, 19, kBudget);
    EXPECT_TRUE(g);
    EXPECT_EQ(g->voxel_size, 1.0);
    EXPECT_EQ(g->origin, glm::dvec3(-1.5));
    return *g;
}
glm::vec3 G(float x, float y, float z) { return {x - 1.5f, y - 1.5f, z - 1.5f}; }

struct Named {
    const char* name;
    Soup soup;
};

std::vector<Named> adversarial() {
    std::vector<Named> cases;
    auto add = [&](const char* name) -> Soup& { return cases.emplace_back(Named{name, {}}).soup; };
    add("on a voxel face").quad(G(3, 3, 8), G(12, 3, 8), G(12, 12, 8), G(3, 12, 8));
    add("on a face, half-integer corners").triangle(G(3.5f, 4.5f, 9), G(11.5f, 5.5f, 9), G(6.5f, 12.5f, 9));
    add("edge on a voxel edge").triangle(G(5, 7, 2), G(5, 7, 12), G(5, 11, 7));
    add("plane through lattice corners").triangle(G(6, 6, 6), G(9, 6, 3), G(6, 9, 3));
    add("vertex on a lattice corner").triangle(G(7, 7, 7), G(9.3f, 7.6f, 8.1f), G(8.2f, 9.7f, 6.4f));
    add("point on a lattice corner").triangle(G(7, 7, 7), G(7, 7, 7), G(7, 7, 7));
    add("point inside a voxel").triangle(G(7.25f, 7.5f, 7.75f), G(7.25f, 7.5f, 7.75f), G(7.25f, 7.5f, 7.75f));
    add("collinear along a diagonal").triangle(G(3, 3, 3), G(10, 10, 10), G(6.5f, 6.5f, 6.5f));
    add("segment on a voxel edge").triangle(G(2, 5, 5), G(12, 5, 5), G(2, 5, 5));
    {
        Soup& s = add("axis-aligned walls");
        s.quad(G(4, 2, 2), G(4, 14, 2), G(4, 14, 14), G(4, 2, 14));
        s.quad(G(2, 9.5f, 2), G(14, 9.5f, 2), G(14, 9.5f, 14), G(2, 9.5f, 14));
        s.quad(G(2, 2, 13.001f), G(14, 2, 13.001f), G(14, 14, 13.001f), G(2, 14, 13.001f));
    }
    {
        Soup& s = add("45-degree walls");
        s.quad(G(3, 3, 2), G(13, 13, 2), G(13, 13, 14), G(3, 3, 14));              // x - y = 0 through edges
        s.quad(G(3.5f, 3, 2), G(13.5f, 13, 2), G(13.5f, 13, 14), G(3.5f, 3, 14));  // x - y = 0.5
        s.quad(G(2, 2, 14), G(14, 2, 2), G(14, 14, 2), G(2, 14, 14));              // x + z = 16
    }
    {
        Soup& s = add("larger than the grid");
        s.quad({-1000, -1000, 6.75f}, {1000, -1000, 6.75f}, {1000, 1000, 6.75f}, {-1000, 1000, 6.75f});
        s.triangle({-3000, -2000, -1000}, {4000, 100, 2000}, {-500, 3000, 900});
        s.triangle(G(8, 8, -500), G(8, 8, 500), G(-400, 300, 8));
    }
    {
        Soup& s = add("slivers");
        s.triangle(G(2, 2, 2), G(14, 13, 12), G(14.001f, 13, 12));
        s.triangle(G(2, 14, 3), G(14, 2.0001f, 13), G(14, 2, 13));
        s.triangle(G(5, 5, 5), G(5.001f, 5, 5), G(5, 5.001f, 5));   // tiny, at a lattice corner
        s.triangle(G(9.999f, 3, 3), G(10, 14, 3), G(10, 3, 14));     // just short of a voxel face
        s.triangle(G(3, 6, 6), G(14, 6, 6.00001f), G(14, 6.00001f, 6));
    }
    {
        Soup& s = add("skipped: NaN, infinity, index out of range");
        const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
        s.triangle(G(3, 3, 3), {nan, 4, 4}, G(5, 8, 3));
        s.triangle(G(3, 3, 3), G(9, 4, 4), {2, -inf, 5});
        s.triangle(G(3, 9, 3), G(9, 4, 4), G(5, 8, 3));  // a normal one among them
        s.indices.insert(s.indices.end(), {0, 1, 1000});
        s.indices.push_back(2);  // a trailing partial triangle is not a triangle
    }
    add("outside the grid").triangle(G(30, 30, 30), G(40, 30, 30), G(30, 40, 35));
    add("on the grid's outer face").triangle(G(0, 0, 0), G(19, 0, 0), G(0, 19, 0));
    {
        // Coordinates on a quarter-voxel lattice: many vertices, edges and planes exactly on voxel
        // boundaries, where an off-by-one-ulp difference would show.
        Soup& s = add("random on a quarter lattice");
        std::mt19937 rng(12345);
        std::uniform_int_distribution<int> q(-8, 80);
        auto v = [&] { return G(0.25f * float(q(rng)), 0.25f * float(q(rng)), 0.25f * float(q(rng))); };
        for (int i = 0; i < 1500; ++i) s.triangle(v(), v(), v());
    }
    {
        Soup& s = add("random small and large");
        std::mt19937 rng(777);
        std::uniform_real_distribution<float> u(-2.0f, 18.0f), d(-1.0f, 1.0f);
        std::uniform_real_distribution<float> scale(-3.0f, 1.5f);
        for (int i = 0; i < 3000; ++i) {
            const glm::vec3 a = G(u(rng), u(rng), u(rng));
            const float r = std::pow(10.0f, scale(rng));
            s.triangle(a, a + r * glm::vec3(d(rng), d(rng), d(rng)), a + r * glm::vec3(d(rng), d(rng), d(rng)));
        }
    }
    return cases;
}

TEST_F(VoxelizerTest, AdversarialTrianglesMatchCpu) {
    const VoxelGrid empty = unit_grid();
    for (const Named& c : adversarial()) {
        SCOPED_TRACE(c.name);
        expect_same(*gpu, empty, {c.soup});
        GpuVoxelizeOptions staging;
        staging.force_staging = true;
        expect_same(*gpu, empty, {c.soup}, staging);
    }
}

TEST_F(VoxelizerTest, AdversarialCasesAreNotTrivial) {
    // Guards the test above: the cases that should mark voxels do, on the CPU, where the contract says.
    const VoxelGrid empty = unit_grid();
    auto cpu = [&](const Soup& s) {
        VoxelGrid g = empty;
        voxelize_triangles(g, s.positions, s.indices);
        return g;
    };
    for (const Named& c : adversarial()) {
        const VoxelGrid g = cpu(c.soup);
        const std::string name = c.name;
        if (name == "point on a lattice corner") {
            EXPECT_EQ(solid_count(g), 8u);  // the 8 voxels sharing the corner
            for (int k = 0; k < 8; ++k) EXPECT_TRUE(g.solid(6 + (k & 1), 6 + (k >> 1 & 1), 6 + (k >> 2)));
        } else if (name == "point inside a voxel") {
            EXPECT_EQ(solid_count(g), 1u);
        } else if (name == "on a voxel face") {
            EXPECT_EQ(solid_count(g), 2u * 11u * 11u);  // both sides of z = 8; voxels 2..12 touch [3, 12]
        } else if (name == "outside the grid") {
            EXPECT_EQ(solid_count(g), 0u);
        } else {
            EXPECT_GT(solid_count(g), 0u) << name;
        }
    }
}

TEST_F(VoxelizerTest, OverflowingProductsMatchCpu) {
    // Voxels of 1e-117 and float-sized coordinates: p ~ 3e155, so the separating-axis products overflow
    // to infinity and inf - inf gives NaN. The GPU must compare those NaNs exactly as the CPU does.
    Result<VoxelGrid> empty = make_grid(Aabb{glm::dvec3(0.0), glm::dvec3(5e-117)}, 8, kBudget);
    ASSERT_TRUE(empty) << empty.error().message;
    Soup s;
    s.triangle({0, 0, 0}, {3e38f, 3e38f, 0}, {0, 3e38f, 3e38f});
    s.triangle({-3e38f, 1e38f, 0}, {3e38f, -2e38f, 1e37f}, {1e30f, 3e38f, -3e38f});
    s.triangle({0, 0, 0}, {1e-45f, 0, 0}, {0, 0, 1e-45f});
    expect_same(*gpu, *empty, {s});
}

TEST_F(VoxelizerTest, ChunkedWindowsAndDispatchesMatchCpu) {
    // Windows of 4 KiB and 2 workgroups per dispatch force many slabs, batches (a triangle's tiles split
    // across batches) and dispatches; the bits must not change.
    Result<Scene> scene = load_scene("builtin:two-rooms");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<VoxelGrid> empty = make_grid(scene->bounds(), 64, kBudget);
    ASSERT_TRUE(empty);
    std::vector<Soup> soups;
    for (const Mesh& m : scene->meshes) soups.push_back({m.positions, m.indices});
    GpuVoxelizeOptions small;
    small.max_window_bytes = 4096;
    small.max_groups_per_dispatch = 2;
    for (bool staging : {false, true}) {
        small.force_staging = staging;
        const VoxelizeGpuStats stats = expect_same(*gpu, *empty, soups, small);
        EXPECT_GT(stats.batches, 4u);
        EXPECT_GT(stats.dispatches, stats.batches);
        EXPECT_GT(stats.tiles, 4096u / 20u);  // more tiles than one window holds
    }
}

TEST_F(VoxelizerTest, KeepsBitsAlreadySet) {
    VoxelGrid start = unit_grid();
    start.set_solid(start.index(1, 2, 3));
    start.set_solid(start.index(18, 18, 18));  // the last voxel
    Soup s;
    s.triangle(G(3, 3, 8), G(12, 3, 8), G(3, 12, 8.5f));
    expect_same(*gpu, start, {s});
    GpuVoxelizeOptions staging;
    staging.force_staging = true;
    expect_same(*gpu, start, {s}, staging);
}

TEST_F(VoxelizerTest, NoTrianglesGivesTheGridBack) {
    const VoxelGrid empty = unit_grid();
    VoxelizeGpuStats stats;
    Result<VoxelGrid> g = gpu->voxelize(empty, {}, &stats);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ(g->solid_bits, empty.solid_bits);
    EXPECT_EQ(stats.dispatches, 0u);
}

TEST_F(VoxelizerTest, SceneGridMatchesTheCpuSceneGrid) {
    Result<Scene> scene = load_scene("builtin:corridor");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<VoxelGrid> cpu = make_grid(scene->bounds(), 96, kBudget);
    ASSERT_TRUE(cpu);
    for (const Mesh& m : scene->meshes) voxelize_triangles(*cpu, m.positions, m.indices);
    VoxelizeGpuStats stats;
    Result<VoxelGrid> g = voxelize_scene_gpu(*gpu, *scene, 96, kBudget, &stats);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ(g->origin, cpu->origin);
    EXPECT_EQ(g->voxel_size, cpu->voxel_size);
    EXPECT_EQ(grid_difference(*g, *cpu), "");
    EXPECT_EQ(stats.triangles, scene->triangle_count());

    Scene none;
    none.source = "test:empty";
    g = voxelize_scene_gpu(*gpu, none, 96, kBudget);
    ASSERT_FALSE(g);
    EXPECT_NE(g.error().message.find("test:empty: the scene has no triangles"), std::string::npos) << g.error().message;
    g = voxelize_scene_gpu(*gpu, *scene, 3, kBudget);
    ASSERT_FALSE(g);
    EXPECT_NE(g.error().message.find("too small"), std::string::npos) << g.error().message;
}

// The grille of builtin:cutout (engine/scene/builtin.cpp): bars on every fourth of 16 texels over
// [-0.8, 0.8]^2 at y = 1.2 and 1.21, holes between. On both voxelizers through the scene entry points: a
// hole's centre voxel is void, a bar's is solid, the BLEND panel (alpha 0.3) leaves no voxel; with the
// grille opaque the hole's voxel is solid.
TEST_F(VoxelizerTest, CutoutHolesAreVoidOnBoth) {
    Result<Scene> scene = load_scene("builtin:cutout");
    ASSERT_TRUE(scene) << scene.error().message;
    const auto texel_centre = [](int t) { return -0.8 + 1.6 * (t + 0.5) / 16.0; };
    for (int res : {64, 128}) {
        SCOPED_TRACE(res);
        Result<VoxelGrid> cpu = voxelize_scene(*scene, res);
        ASSERT_TRUE(cpu) << cpu.error().message;
        Result<VoxelGrid> g = voxelize_scene_gpu(*gpu, *scene, res, kBudget);
        ASSERT_TRUE(g) << g.error().message;
        EXPECT_EQ(grid_difference(*g, *cpu), "");
        const auto solid_at = [&](const VoxelGrid& grid, double x, double y, double z) {
            const glm::ivec3 v = grid.voxel_of({x, y, z});
            return grid.solid(v.x, v.y, v.z);
        };
        int holes = 0, bars = 0;
        for (int tx = 1; tx < 16; tx += 4)      // hole texels 1..3, 5..7, ...: centres at texel 2 + 4k
            for (int tz = 1; tz < 16; tz += 4) {
                holes += !solid_at(*g, texel_centre(tx + 1), 1.205, texel_centre(tz + 1));
                bars += solid_at(*g, texel_centre(tx - 1), 1.205, texel_centre(tz + 1));  // texel 4k: a bar
            }
        EXPECT_EQ(holes, 16);
        EXPECT_EQ(bars, 16);
        // The BLEND panel's middle (box [-0.5, 0.5] x [0, 0.9] x [-0.45, -0.4]) is void.
        EXPECT_FALSE(solid_at(*g, 0.0, 0.45, -0.425));
    }
    for (Material& m : scene->materials) m.alpha_mode = AlphaMode::Opaque;
    Result<VoxelGrid> cpu = voxelize_scene(*scene, 64);
    Result<VoxelGrid> g = voxelize_scene_gpu(*gpu, *scene, 64, kBudget);
    ASSERT_TRUE(cpu && g);
    EXPECT_EQ(grid_difference(*g, *cpu), "");
    const glm::ivec3 hole = g->voxel_of({texel_centre(2), 1.205, texel_centre(2)});
    const glm::ivec3 panel = g->voxel_of({0.0, 0.45, -0.425});
    EXPECT_TRUE(g->solid(hole.x, hole.y, hole.z));
    EXPECT_TRUE(g->solid(panel.x, panel.y, panel.z));
}

// builtin:cutout written as OBJ + MTL (map_d for the grille, Tr for the panel; tests/support/cutout_obj.h)
// voxelizes to the built-in scene's grid on both voxelizers: the MTL cut-outs are the glTF-style ones.
TEST_F(VoxelizerTest, ObjCutoutVoxelizesAsTheBuiltinOnBoth) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("skelgi_vox_objcut_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    Result<Scene> obj = load_scene(skelgi::test::write_cutout_obj(dir).string());
    Result<Scene> builtin = load_scene("builtin:cutout");
    ASSERT_TRUE(obj && builtin) << (obj ? builtin.error().message : obj.error().message);
    for (int res : {64, 128}) {
        SCOPED_TRACE(res);
        Result<VoxelGrid> cpu = voxelize_scene(*obj, res);
        Result<VoxelGrid> g = voxelize_scene_gpu(*gpu, *obj, res, kBudget);
        Result<VoxelGrid> b = voxelize_scene(*builtin, res);
        ASSERT_TRUE(cpu && g && b);
        EXPECT_EQ(grid_difference(*g, *cpu), "");
        EXPECT_EQ(grid_difference(*cpu, *b), "");
    }
    std::filesystem::remove_all(dir);
}

// builtin:atrium at res 128, walls of 0.6-0.9 voxel: on both voxelizers the void is one piece from the
// courtyard to the galleries, the side rooms and the sky (the grid's top layer), and each camera's voxel is
// void; with the courtyard doorways and the gallery arcades walled up (test boxes over them) the side rooms
// and the galleries are cut off, so the doorways and arches are what connects them.
TEST_F(VoxelizerTest, AtriumRoomsConnectThroughThinWallsOpenings) {
    Result<Scene> scene = load_scene("builtin:atrium");
    ASSERT_TRUE(scene) << scene.error().message;
    const auto reached = [](const VoxelGrid& g, glm::dvec3 from) {
        std::vector<bool> seen(g.voxel_count(), false);
        std::vector<glm::ivec3> stack = {g.voxel_of(from)};
        while (!stack.empty()) {
            const glm::ivec3 v = stack.back();
            stack.pop_back();
            if (!g.inside(v) || g.solid(v.x, v.y, v.z) || seen[g.index(v.x, v.y, v.z)]) continue;
            seen[g.index(v.x, v.y, v.z)] = true;
            for (int a = 0; a < 3; ++a)
                for (int d : {-1, 1}) {
                    glm::ivec3 w = v;
                    w[a] += d;
                    stack.push_back(w);
                }
        }
        return seen;
    };
    Result<VoxelGrid> cpu = voxelize_scene(*scene, 128);
    Result<VoxelGrid> g = voxelize_scene_gpu(*gpu, *scene, 128, kBudget);
    ASSERT_TRUE(cpu && g);
    EXPECT_EQ(grid_difference(*g, *cpu), "");
    const glm::dvec3 courtyard(scene->cameras[0].eye), gallery(find_camera(*scene, "gallery")->eye),
        room(find_camera(*scene, "side_room")->eye);
    const auto at = [&](const std::vector<bool>& seen, glm::dvec3 p) {
        const glm::ivec3 v = g->voxel_of(p);
        return bool(seen[g->index(v.x, v.y, v.z)]);
    };
    const std::vector<bool> open = reached(*g, courtyard);
    EXPECT_TRUE(at(open, courtyard));
    EXPECT_TRUE(at(open, gallery));
    EXPECT_TRUE(at(open, room));
    EXPECT_TRUE(at(open, {0.0, g->origin.y + (g->dims.y - 0.5) * g->voxel_size, 0.0}));  // the sky: the top layer
    // Wall up the +x side room's doorways and the north arcade's arches.
    Scene closed = *scene;
    Mesh& plugs = closed.meshes.emplace_back();
    plugs.name = "plugs";
    add_box_minmax(plugs, {5.9f, -0.1f, -0.7f}, {6.2f, 2.5f, 0.7f});
    add_box_minmax(plugs, {5.9f, -0.1f, 3.6f}, {6.2f, 2.5f, 5.0f});
    add_box_minmax(plugs, {-6.0f, -0.1f, 2.95f}, {6.0f, 8.1f, 3.15f});
    Result<VoxelGrid> gc = voxelize_scene_gpu(*gpu, closed, 128, kBudget);
    ASSERT_TRUE(gc);
    const std::vector<bool> cut = reached(*gc, courtyard);
    EXPECT_FALSE(at(cut, gallery));
    EXPECT_FALSE(at(cut, room));
}

TEST_F(VoxelizerTest, RejectsBadInput) {
    VoxelGrid broken = unit_grid();
    broken.solid_bits.pop_back();
    Result<VoxelGrid> g = gpu->voxelize(broken, {});
    ASSERT_FALSE(g);
    EXPECT_NE(g.error().message.find("bits do not match"), std::string::npos) << g.error().message;
    GpuVoxelizeOptions tiny;
    tiny.max_window_bytes = 64;
    g = gpu->voxelize(unit_grid(), {}, nullptr, tiny);
    ASSERT_FALSE(g);
    EXPECT_NE(g.error().message.find("too small"), std::string::npos) << g.error().message;
}

}  // namespace
}  // namespace skelgi::vk::test
