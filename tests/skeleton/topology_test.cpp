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
