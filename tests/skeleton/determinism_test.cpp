// The skeleton is a contract (light tables, heuristics, the renderer and the goldens read it): the same
// grid gives the same graph and voxel->node map, bit for bit, run after run, and memory or speed work
// must not change them. The fingerprints below were taken with the sources before the memory rework of
// the build (commit 8084e62^, docs/skeleton.md "Memory") and hold after it; a change that alters them changes the output
// and belongs behind an option that is off by default.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "skeleton/skeleton.h"
#include "tests/skeleton/same_skeleton.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

using test::grid_from;

bool in_box(int x, int y, int z, glm::ivec3 lo, glm::ivec3 hi) {
    return x >= lo.x && y >= lo.y && z >= lo.z && x <= hi.x && y <= hi.y && z <= hi.z;
}

// Integers only (lattice coordinates, maxball in 1/32 voxel, edges, the map), so the fingerprint does
// not depend on how a compiler rounds the edge lengths.
std::uint64_t fingerprint(const VoxelGrid& g, const Skeleton& s) {
    std::uint64_t h = 1469598103934665603ull;
    auto mix = [&](std::int64_t v) {
        for (int b = 0; b < 8; ++b) h = (h ^ std::uint64_t((v >> (8 * b)) & 0xFF)) * 1099511628211ull;
    };
    mix(s.graph.node_count());
    for (std::uint32_t i = 0; i < s.graph.node_count(); ++i) {
        const glm::dvec3 p = (s.graph.position[i] - g.origin) / g.voxel_size;
        mix(std::llround(p.x)), mix(std::llround(p.y)), mix(std::llround(p.z));
        mix(std::llround(s.graph.maxball[i] / g.voxel_size * 32.0));
    }
    for (const auto& e : s.graph.edges) mix(e.a), mix(e.b);
    for (std::size_t v = 0; v < g.voxel_count(); ++v) mix(s.map.node_of(v));
    return h;
}

// A hall of 3 rooms: two pillars (loops), a floating block (a cavity, punched), a hollow closed box
// (a sealed void), doorways; 2 cavities, so the complement labels take 2 bits.
VoxelGrid hall() {
    return grid_from(glm::ivec3(96, 40, 44), [](int x, int y, int z) {
        if (x == 0 || y == 0 || z == 0 || x == 95 || y == 39 || z == 43) return true;
        if (x == 40 && !in_box(x, y, z, {40, 1, 18}, {40, 24, 27})) return true;             // wall with a door
        if (x == 70 && !in_box(x, y, z, {70, 1, 30}, {70, 12, 38})) return true;             // wall with a low door
        if (in_box(x, y, z, {14, 0, 10}, {17, 39, 13}) || in_box(x, y, z, {52, 0, 26}, {55, 39, 30})) return true;
        if (in_box(x, y, z, {22, 18, 26}, {30, 24, 34})) return true;                        // floating block
        return in_box(x, y, z, {78, 5, 6}, {90, 20, 20}) && !in_box(x, y, z, {80, 7, 8}, {88, 18, 18});
    });
}

// Random solid specks: thousands of cavities (16-bit complement labels) and tangled tunnels.
VoxelGrid specks() {
    std::uint64_t state = 12345;
    return grid_from(glm::ivec3(48, 40, 36), [&](int, int, int) {
        state = state * 6364136223846793005ull + 1442695040888963407ull;
        return (state >> 33) % 100 < 14;
    });
}

TEST(Determinism, SameGridSameSkeletonBitForBit) {
    for (const VoxelGrid& g : {hall(), specks()}) {
        auto a = build_skeleton(g), b = build_skeleton(g);
        ASSERT_TRUE(a && b);
        EXPECT_EQ(fingerprint(g, *a), fingerprint(g, *b));
        test::expect_same_skeleton(*a, *b);
    }
}

TEST(Determinism, OutputUnchangedByMemoryWork) {
    struct Case {
        const char* name;
        VoxelGrid grid;
        std::uint64_t expected;
    };
    const Case cases[] = {{"hall", hall(), 0x647d9091969727caull}, {"specks", specks(), 0x836fccc4d2f5aa64ull}};
    for (const Case& c : cases) {
        auto s = build_skeleton(c.grid);
        ASSERT_TRUE(s) << s.error().message;
        const std::uint64_t f = fingerprint(c.grid, *s);
        std::printf("%s: %u nodes, %zu edges, %zu punched, fingerprint 0x%016llx\n", c.name, s->graph.node_count(),
                    s->graph.edges.size(), s->stats.punched, (unsigned long long)f);
        EXPECT_EQ(f, c.expected) << c.name;
    }
}

// SkeletonOptions::threads splits the line-separable steps among workers: 1, 2 and 8 threads give the
// same skeleton bit for bit (and the fingerprint above), on grids whose line counts are not multiples
// of the thread counts.
TEST(Determinism, SameSkeletonAtEveryThreadCount) {
    for (const VoxelGrid& g : {hall(), specks()}) {
        SkeletonOptions one;
        one.threads = 1;
        auto a = build_skeleton(g, one);
        ASSERT_TRUE(a) << a.error().message;
        for (int threads : {2, 8}) {
            SkeletonOptions o;
            o.threads = threads;
            auto b = build_skeleton(g, o);
            ASSERT_TRUE(b) << b.error().message;
            EXPECT_EQ(fingerprint(g, *a), fingerprint(g, *b)) << threads << " threads";
            test::expect_same_skeleton(*a, *b);
            EXPECT_EQ(a->stats.void_topology, b->stats.void_topology);
            EXPECT_EQ(a->stats.complex_topology, b->stats.complex_topology);
        }
    }
    SkeletonOptions bad;
    bad.threads = -1;
    EXPECT_FALSE(build_skeleton(hall(), bad));
}

}  // namespace
}  // namespace skelgi
