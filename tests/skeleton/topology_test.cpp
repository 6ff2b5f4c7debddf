#include <gtest/gtest.h>

#include <random>

#include "skeleton/complex.h"
#include "skeleton/distance.h"
#include "skeleton/skeleton.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

using test::grid_from;

// A closed room (walls on the grid border) of 20x14x12 voxels with features inside.
VoxelGrid room(const std::function<bool(int, int, int)>& feature) {
    return grid_from(glm::ivec3(22, 16, 14), [&](int x, int y, int z) {
        return x == 0 || y == 0 || z == 0 || x == 21 || y == 15 || z == 13 || feature(x, y, z);
    });
}

bool in_box(int x, int y, int z, glm::ivec3 lo, glm::ivec3 hi) {
    return x >= lo.x && y >= lo.y && z >= lo.z && x <= hi.x && y <= hi.y && z <= hi.z;
}

Topology topo(std::int64_t b0, std::int64_t b1, std::int64_t b2) { return Topology{b0 - b1 + b2, b0, b1, b2}; }

struct Case {
    const char* name;
    VoxelGrid grid;
    Topology expected;
};

std::vector<Case> cases() {
    std::vector<Case> c;
    c.push_back({"empty room", room([](int, int, int) { return false; }), topo(1, 0, 0)});
    c.push_back({"pillar", room([](int x, int, int z) { return in_box(x, 0, z, {9, 0, 6}, {11, 0, 8}); }), topo(1, 1, 0)});
    c.push_back({"two pillars", room([](int x, int, int z) {
                     return in_box(x, 0, z, {5, 0, 6}, {6, 0, 7}) || in_box(x, 0, z, {14, 0, 6}, {15, 0, 7});
                 }),
                 topo(1, 2, 0)});
    c.push_back({"floating cube", room([](int x, int y, int z) { return in_box(x, y, z, {8, 6, 5}, {12, 9, 8}); }),
                 topo(1, 0, 1)});
    c.push_back({"hollow box", room([](int x, int y, int z) {
                     return in_box(x, y, z, {5, 4, 3}, {15, 11, 10}) && !in_box(x, y, z, {7, 6, 5}, {13, 9, 8});
                 }),
                 topo(2, 0, 1)});
    c.push_back({"two rooms, door open", room([](int x, int y, int z) {
                     return x == 10 && !in_box(x, y, z, {10, 1, 5}, {10, 7, 8});
                 }),
                 topo(1, 0, 0)});
    c.push_back({"two rooms, door closed", room([](int x, int, int) { return x == 10; }), topo(2, 0, 0)});
    // a ring-shaped corridor around a block: one tunnel; open scene (no walls on the grid border)
    c.push_back({"open ring", grid_from(glm::ivec3(18, 10, 18), [](int x, int y, int z) {
                     return in_box(x, y, z, {2, 2, 2}, {15, 7, 15}) && !in_box(x, y, z, {4, 3, 4}, {13, 6, 13});
                 }),
                 topo(2, 0, 1)});
    return c;
}

TEST(VoidTopology, KnownShapes) {
    for (const Case& k : cases()) EXPECT_EQ(void_topology(k.grid), k.expected) << k.name;
}

// Random grids whose rows straddle 64-bit words in every way (x from 1 to 130 voxels).
std::vector<VoxelGrid> random_grids() {
    std::vector<VoxelGrid> v;
    for (unsigned seed = 1; seed <= 24; ++seed) {
        std::mt19937 rng(seed);
        std::bernoulli_distribution solid(0.1 + 0.05 * (seed % 9));
        const glm::ivec3 dims(1 + int(seed * 37 % 130), 1 + int(seed % 7) * 3, 1 + int(seed % 5) * 4);
        v.push_back(grid_from(dims, [&](int, int, int) { return solid(rng); }));
    }
    return v;
}

TEST(VoidTopology, EulerFromBitsEqualsTheComplexs) {
    for (const Case& k : cases()) EXPECT_EQ(void_euler(k.grid), euler_characteristic(void_complex(k.grid))) << k.name;
    for (const VoxelGrid& g : random_grids())
        EXPECT_EQ(void_euler(g), euler_characteristic(void_complex(g))) << g.dims.x << "x" << g.dims.y << "x" << g.dims.z;
    EXPECT_EQ(void_euler(grid_from(glm::ivec3(70, 3, 2), [](int, int, int) { return true; })), 0);   // all solid
    EXPECT_EQ(void_euler(grid_from(glm::ivec3(70, 3, 2), [](int, int, int) { return false; })), 1);  // one box
}

// void_reached_from against a plain 26-neighbour flood from the same seeds.
VoxelGrid flood_from(const VoxelGrid& g, const std::vector<std::size_t>& seeds) {
    std::vector<std::uint8_t> seen(g.voxel_count(), 0);
    std::vector<glm::ivec3> stack;
    const std::size_t wx = std::size_t(g.dims.x), wy = std::size_t(g.dims.y);
    for (std::size_t s : seeds)
        if (!g.solid(s)) stack.push_back(glm::ivec3(int(s % wx), int((s / wx) % wy), int(s / (wx * wy))));
    while (!stack.empty()) {
        const glm::ivec3 v = stack.back();
        stack.pop_back();
        if (!g.inside(v) || g.solid(v.x, v.y, v.z) || seen[g.index(v.x, v.y, v.z)]) continue;
        seen[g.index(v.x, v.y, v.z)] = 1;
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) stack.push_back(v + glm::ivec3(dx, dy, dz));
    }
    VoxelGrid out = g;
    for (std::size_t i = 0; i < g.voxel_count(); ++i)
        if (!seen[i]) out.set_solid(i);
    return out;
}

TEST(VoidTopology, ReachedFromSeedsEqualsAFlood) {
    std::vector<VoxelGrid> grids = random_grids();
    for (const Case& k : cases()) grids.push_back(k.grid);
    unsigned n = 0;
    for (const VoxelGrid& g : grids) {
        std::mt19937 rng(++n);
        std::uniform_int_distribution<std::size_t> voxel(0, g.voxel_count() - 1);
        for (int count : {0, 1, 3}) {
            std::vector<std::size_t> seeds;
            for (int i = 0; i < count; ++i) seeds.push_back(voxel(rng));
            const VoxelGrid got = void_reached_from(g, seeds), want = flood_from(g, seeds);
            EXPECT_EQ(got.solid_bits, want.solid_bits) << "grid " << n << ", " << count << " seeds";
            EXPECT_EQ(reached_void_topology(g, seeds), void_topology(want)) << "grid " << n << ", " << count << " seeds";
        }
    }
    // Two rooms with the door closed, one seed in each room in turn: only that room stays void.
    const VoxelGrid closed = room([](int x, int, int) { return x == 10; });
    for (int x : {4, 15}) {
        const std::size_t seed[] = {closed.index(x, 7, 7)};
        const VoxelGrid r = void_reached_from(closed, seed);
        EXPECT_EQ(void_topology(r).components, 1) << x;
        EXPECT_FALSE(r.solid(x, 7, 7));
        EXPECT_TRUE(r.solid(x < 10 ? 15 : 4, 7, 7));
    }
}

// The collapse alone (no punching) must preserve the homotopy type exactly.
TEST(Collapse, PreservesTopologyExactly) {
    SkeletonOptions opt;
    opt.punch_cavities = false;
    for (const Case& k : cases()) {
        auto s = build_skeleton(k.grid, opt);
        ASSERT_TRUE(s) << k.name << ": " << s.error().message;
        EXPECT_EQ(s->stats.void_topology, k.expected) << k.name;
        EXPECT_EQ(s->stats.complex_topology, k.expected) << k.name;
        EXPECT_EQ(s->stats.punched, 0u);
    }
}

// With punching, every cavity sheet is opened once: b0 and b1 stay, b2 drops by the punches, no square is
// left, and the graph carries the void's components and tunnels.
TEST(Collapse, PunchingRemovesOnlyCavities) {
    for (const Case& k : cases()) {
        auto s = build_skeleton(k.grid, {});
        ASSERT_TRUE(s) << k.name << ": " << s.error().message;
        const Topology& v = s->stats.void_topology;
        const Topology& c = s->stats.complex_topology;
        EXPECT_EQ(c.components, v.components) << k.name;
        EXPECT_EQ(c.tunnels, v.tunnels) << k.name;
        EXPECT_EQ(c.cavities, 0) << k.name;
        EXPECT_EQ(std::int64_t(s->stats.punched), v.cavities) << k.name;
        EXPECT_EQ(std::int64_t(s->stats.graph_components), v.components) << k.name;
        EXPECT_EQ(s->stats.graph_cycles, v.tunnels) << k.name;
    }
}

TEST(Collapse, RandomVoidsKeepTheirTopology) {
    for (unsigned seed = 1; seed <= 12; ++seed) {
        std::mt19937 rng(seed);
        std::bernoulli_distribution solid(0.08 + 0.03 * (seed % 5));
        const VoxelGrid g = grid_from(glm::ivec3(14, 12, 11), [&](int, int, int) { return solid(rng); });
        for (bool punch : {false, true}) {
            SkeletonOptions opt;
            opt.punch_cavities = punch;
            auto s = build_skeleton(g, opt);
            ASSERT_TRUE(s) << s.error().message;
            const Topology v = void_topology(g);
            EXPECT_EQ(s->stats.void_topology, v);
            Topology want = v;
            want.cavities -= std::int64_t(s->stats.punched);
            want.euler -= std::int64_t(s->stats.punched);
            EXPECT_EQ(s->stats.complex_topology, want) << "seed " << seed << " punch " << punch;
            if (punch) {
                EXPECT_EQ(std::int64_t(s->stats.graph_components), v.components) << "seed " << seed;
                EXPECT_EQ(s->stats.graph_cycles, v.tunnels) << "seed " << seed;
            }
        }
    }
}

}  // namespace
}  // namespace skelgi
