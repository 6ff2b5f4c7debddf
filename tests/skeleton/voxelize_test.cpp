#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "skeleton/skeleton.h"
#include "skeleton/voxelize_cpu.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

using test::Soup;

TEST(MakeGrid, FitsBoundsWithMarginAndCubicVoxels) {
    Aabb b{glm::dvec3(-1.0, 0.0, 2.0), glm::dvec3(3.0, 1.0, 2.5)};
    auto g = make_grid(b, 64, std::size_t(1) << 30);
    ASSERT_TRUE(g) << g.error().message;
    EXPECT_EQ(g->dims.x, 64);
    EXPECT_DOUBLE_EQ(g->voxel_size, 4.0 / 61.0);
    for (int a = 0; a < 3; ++a) {
        // strictly more than one voxel of margin on both sides
        EXPECT_GT(b.min[a] - g->origin[a], g->voxel_size);
        EXPECT_GT(g->origin[a] + g->voxel_size * g->dims[a] - b.max[a], g->voxel_size);
    }
    EXPECT_EQ(g->solid_bits.size(), (g->voxel_count() + 63) / 64);
}

TEST(MakeGrid, RefusesBadInputWithOneLineMessages) {
    Aabb unit{glm::dvec3(0.0), glm::dvec3(1.0)};
    for (int res : {1, 2, 3}) {
        auto g = make_grid(unit, res, std::size_t(1) << 30);
        ASSERT_FALSE(g);
        EXPECT_NE(g.error().message.find("too small"), std::string::npos);
    }
    auto big = make_grid(unit, 1024, std::size_t(1) << 30);
    ASSERT_FALSE(big);
    EXPECT_NE(big.error().message.find("bytes"), std::string::npos) << big.error().message;
    EXPECT_NE(big.error().message.find(std::to_string(estimated_build_bytes(glm::ivec3(1024)))), std::string::npos);
    EXPECT_FALSE(make_grid(Aabb{glm::dvec3(1e300), glm::dvec3(-1e300)}, 32, std::size_t(1) << 30));
    EXPECT_FALSE(make_grid(Aabb{glm::dvec3(1.0), glm::dvec3(1.0)}, 32, std::size_t(1) << 30));
    EXPECT_FALSE(make_grid(Aabb{glm::dvec3(0.0), glm::dvec3(NAN)}, 32, std::size_t(1) << 30));
    EXPECT_TRUE(make_grid(unit, 8, std::size_t(1) << 30));
    EXPECT_TRUE(make_grid(unit, 4, std::size_t(1) << 30));
}

TEST(MakeGrid, FlatSceneGetsThreeVoxelsAcross) {
    auto g = make_grid(Aabb{glm::dvec3(0.0), glm::dvec3(1.0, 0.0, 1.0)}, 16, std::size_t(1) << 30);
    ASSERT_TRUE(g);
    EXPECT_EQ(g->dims, glm::ivec3(16, 3, 16));
}

// Distance from point p to triangle abc (Ericson, Real-Time Collision Detection, 5.1.5).
double point_triangle_distance(glm::dvec3 p, glm::dvec3 a, glm::dvec3 b, glm::dvec3 c) {
    const glm::dvec3 ab = b - a, ac = c - a, ap = p - a;
    const glm::dvec3 n = glm::cross(ab, ac);
    if (glm::dot(n, n) < 1e-24) {  // degenerate: distance to the three segments
        auto seg = [&](glm::dvec3 u, glm::dvec3 v) {
            const glm::dvec3 d = v - u;
            const double l = glm::dot(d, d);
            const double t = l > 0 ? glm::clamp(glm::dot(p - u, d) / l, 0.0, 1.0) : 0.0;
            return glm::length(p - (u + t * d));
        };
        return std::min(seg(a, b), std::min(seg(b, c), seg(c, a)));
    }
    const double d1 = glm::dot(ab, ap), d2 = glm::dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return glm::length(p - a);
    const glm::dvec3 bp = p - b;
    const double d3 = glm::dot(ab, bp), d4 = glm::dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return glm::length(p - b);
    const double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return glm::length(p - (a + d1 / (d1 - d3) * ab));
    const glm::dvec3 cp = p - c;
    const double d5 = glm::dot(ab, cp), d6 = glm::dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return glm::length(p - c);
    const double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return glm::length(p - (a + d2 / (d2 - d6) * ac));
    const double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return glm::length(p - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b)));
    const double den = 1.0 / (va + vb + vc);
    return glm::length(p - (a + ab * (vb * den) + ac * (vc * den)));
}

// Every voxel whose inscribed ball meets the triangle must be solid; every solid voxel's circumscribed
// ball must meet it. Checked on random triangles, including slivers and degenerate ones.
TEST(Voxelize, ConservativeAndTightOnRandomTriangles) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.5f, 13.5f);
    for (int trial = 0; trial < 60; ++trial) {
        VoxelGrid g = test::grid_from(glm::ivec3(15, 14, 13), [](int, int, int) { return false; });
        glm::vec3 a(u(rng), u(rng), u(rng) * 0.9f), b(u(rng), u(rng), u(rng) * 0.9f), c(u(rng), u(rng), u(rng) * 0.9f);
        if (trial % 5 == 1) c = a + 0.37f * (b - a);  // collinear
        if (trial % 5 == 2) b = c = a;                // a point
        if (trial % 5 == 3) c = b + glm::vec3(1e-4f, 0.f, 0.f);  // sliver
        if (trial % 5 == 4) a.x = b.x = c.x = std::round(a.x);   // in a voxel face plane
        std::vector<glm::vec3> pos{a, b, c};
        std::vector<std::uint32_t> idx{0, 1, 2};
        voxelize_triangles(g, pos, idx);
        std::size_t solid = 0;
        for (int z = 0; z < 13; ++z)
            for (int y = 0; y < 14; ++y)
                for (int x = 0; x < 15; ++x) {
                    const double d = point_triangle_distance(glm::dvec3(x + 0.5, y + 0.5, z + 0.5), a, b, c);
                    const bool s = g.solid(x, y, z);
                    solid += s;
                    if (d < 0.5 - 1e-6) {
                        EXPECT_TRUE(s) << "trial " << trial << " voxel " << x << "," << y << "," << z;
                    }
                    if (d > std::sqrt(3.0) / 2 + 1e-6) {
                        EXPECT_FALSE(s) << "trial " << trial;
                    }
                }
        EXPECT_GT(solid, 0u) << "trial " << trial;
    }
}

// The bounded rows (voxelize_cpu.h, "Cost") must give the bits of testing every voxel of every box: random
// triangles big and small, in and beyond grids whose rows straddle 64-bit words, lying in lattice planes,
// nearly axis-aligned (an axis that moves along the row by 1e-7 of a voxel), on the lattice, degenerate,
// and with vertices 1e30 away.
TEST(Voxelize, BoundedRowsGiveTheBitsOfTheWholeBox) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(-0.2f, 1.2f);
    std::uniform_int_distribution<int> kind(0, 9);
    std::size_t solid = 0;
    for (int g = 0; g < 120; ++g) {
        const glm::ivec3 dims = g < 60 ? glm::ivec3(9 + g % 37, 3 + g % 23, 4 + g % 29) : glm::ivec3(60 + g % 90, 3 + g % 13, 9 + g % 11);
        VoxelGrid a = test::grid_from(dims, [](int, int, int) { return false; });
        a.origin = glm::dvec3(-0.3 * (g % 3), 0.1, 0.7);
        a.voxel_size = 0.05 + 0.01 * (g % 7);
        VoxelGrid b = a;
        std::vector<glm::vec3> pos;
        std::vector<std::uint32_t> idx;
        const glm::vec3 ext = glm::vec3(dims) * float(a.voxel_size), org = glm::vec3(a.origin);
        const float vs = float(a.voxel_size);
        for (int t = 0; t < 40; ++t) {
            glm::vec3 p[3];
            for (glm::vec3& q : p) q = org + ext * glm::vec3(u(rng), u(rng), u(rng));
            switch (kind(rng)) {
                case 0: break;
                case 1: p[1].x = p[2].x = p[0].x; break;                                  // facing x
                case 2: p[1].x = p[0].x + 1e-7f; p[2].x = p[0].x - 2e-7f; break;          // nearly facing x
                case 3: p[1].y = p[2].y = p[0].y; break;                                  // facing y
                case 4: for (glm::vec3& q : p) q = glm::floor((q - org) / vs) * vs + org; break;  // on the lattice
                case 5: p[1] = p[0] + (p[1] - p[0]) * 1e-4f; p[2] = p[0] + (p[2] - p[0]) * 1e-4f; break;  // tiny
                case 6: p[2] = p[0] + 1000.0f * (p[1] - p[0]); break;                      // long, far beyond
                case 7: p[1] = p[2] = p[0]; break;                                         // a point
                case 8: p[1].z = p[2].z = p[0].z; p[2].x = p[0].x; break;                  // right angle in z
                default: p[0] *= 1e30f; break;                                             // a far vertex
            }
            for (const glm::vec3& q : p) {
                idx.push_back(std::uint32_t(pos.size()));
                pos.push_back(q);
            }
        }
        voxelize_triangles_counted(a, pos, idx, true);
        voxelize_triangles_counted(b, pos, idx, false);
        EXPECT_EQ(a.solid_bits, b.solid_bits) << "grid " << g;
        for (std::size_t i = 0; i < a.voxel_count(); ++i) solid += a.solid(i) ? 1 : 0;
    }
    EXPECT_GT(solid, 100000u);  // the triangles do mark voxels
}

TEST(Voxelize, TouchingRuleMarksBothSidesOfAFaceAndAllAroundACorner) {
    VoxelGrid g = test::grid_from(glm::ivec3(6), [](int, int, int) { return false; });
    // a small triangle inside the plane x = 3 (a voxel face), covering part of voxel rows y,z in [2,3]
    std::vector<glm::vec3> pos{{3.f, 2.2f, 2.2f}, {3.f, 2.8f, 2.2f}, {3.f, 2.2f, 2.8f}};
    std::vector<std::uint32_t> idx{0, 1, 2};
    voxelize_triangles(g, pos, idx);
    EXPECT_TRUE(g.solid(2, 2, 2));
    EXPECT_TRUE(g.solid(3, 2, 2));
    EXPECT_FALSE(g.solid(1, 2, 2));
    EXPECT_FALSE(g.solid(4, 2, 2));
    // a degenerate triangle at a lattice corner marks the 8 voxels sharing it
    VoxelGrid h = test::grid_from(glm::ivec3(6), [](int, int, int) { return false; });
    std::vector<glm::vec3> corner{{3.f, 3.f, 3.f}, {3.f, 3.f, 3.f}, {3.f, 3.f, 3.f}};
    voxelize_triangles(h, corner, idx);
    std::size_t n = 0;
    for (std::size_t i = 0; i < h.voxel_count(); ++i) n += h.solid(i);
    EXPECT_EQ(n, 8u);
}

TEST(Voxelize, SkipsBadTrianglesWithoutCrashing) {
    VoxelGrid g = test::grid_from(glm::ivec3(4), [](int, int, int) { return false; });
    std::vector<glm::vec3> pos{{1.f, 1.f, 1.f}, {NAN, 1.f, 1.f}, {2.f, 2.f, 2.f}, {100.f, 100.f, 100.f}};
    std::vector<std::uint32_t> idx{0, 1, 2, 0, 2, 9, 3, 3, 3};
    EXPECT_EQ(voxelize_triangles_counted(g, pos, idx), 2u);
    for (std::size_t i = 0; i < g.voxel_count(); ++i) EXPECT_FALSE(g.solid(i));
}

// A closed box at any resolution and a fixed set of rotations never lets its inside void reach the outside.
TEST(Voxelize, ClosedBoxIsWatertight) {
    const float angles[] = {0.f, 0.1f, 0.7853982f, 1.1f};
    for (int res : {8, 13, 32, 64}) {
        for (float ang : angles) {
            Soup s;
            const glm::mat3 rot = glm::mat3(glm::vec3(std::cos(ang), std::sin(ang), 0.f),
                                            glm::vec3(-std::sin(ang), std::cos(ang), 0.f), glm::vec3(0.f, 0.f, 1.f)) *
                                  glm::mat3(glm::vec3(1.f, 0.f, 0.f), glm::vec3(0.f, std::cos(ang * 0.5f), std::sin(ang * 0.5f)),
                                            glm::vec3(0.f, -std::sin(ang * 0.5f), std::cos(ang * 0.5f)));
            s.box(glm::vec3(-1.f), glm::vec3(1.f), rot);
            VoxelGrid g = test::voxelize(s, res);
            const Topology t = void_topology(g);
            // the inside (if any voxel stays void there) is its own component; the outside wraps the box
            const glm::ivec3 c = g.voxel_of(glm::dvec3(0.0));
            if (!g.solid(c.x, c.y, c.z)) {
                EXPECT_EQ(t.components, 2) << "res " << res << " angle " << ang;
            } else {
                EXPECT_EQ(t.components, 1);
            }
        }
    }
}

TEST(Voxelize, TinyAndHugeScenesGiveTheSameBits) {
    auto bits_at = [](float scale) {
        Soup s;
        s.box(glm::vec3(-1.f) * scale, glm::vec3(1.f, 0.5f, 0.75f) * scale);
        s.box(glm::vec3(-0.3f) * scale, glm::vec3(0.2f) * scale);
        return test::voxelize(s, 32);
    };
    const VoxelGrid a = bits_at(1.f), b = bits_at(1e-4f), c = bits_at(1e5f);
    ASSERT_EQ(a.dims, b.dims);
    ASSERT_EQ(a.dims, c.dims);
    // scaling by a power of two would be exact; 1e-4 and 1e5 are not, so allow a handful of voxels to differ
    auto diff = [](const VoxelGrid& x, const VoxelGrid& y) {
        std::size_t d = 0;
        for (std::size_t i = 0; i < x.voxel_count(); ++i) d += x.solid(i) != y.solid(i);
        return d;
    };
    EXPECT_LE(diff(a, b), a.voxel_count() / 1000);
    EXPECT_LE(diff(a, c), a.voxel_count() / 1000);
    EXPECT_EQ(void_topology(a), void_topology(b));
    EXPECT_EQ(void_topology(a), void_topology(c));
}

// voxel_of must be defined for any input: NaN and far-away points map outside the grid (converting them
// to int directly is undefined behaviour, which UBSan reported through node_for_surface_point).
TEST(MakeGrid, VoxelOfNonFiniteAndFarPointsIsOutsideTheGrid) {
    const Aabb b{glm::dvec3(0.0), glm::dvec3(1.0)};
    auto g = make_grid(b, 16, std::size_t(1) << 30);
    ASSERT_TRUE(g) << g.error().message;
    const double nan = std::nan(""), inf = INFINITY;
    for (glm::dvec3 p : {glm::dvec3(nan, 0.5, 0.5), glm::dvec3(0.5, inf, 0.5), glm::dvec3(0.5, 0.5, -inf),
                         glm::dvec3(1e300, 0.5, 0.5), glm::dvec3(-1e300, -1e300, -1e300)}) {
        const glm::ivec3 v = g->voxel_of(p);
        EXPECT_FALSE(g->inside(v));
        // Callers step a few voxels around the result: that must not overflow.
        EXPECT_FALSE(g->inside(v + glm::ivec3(-3)));
        EXPECT_FALSE(g->inside(v + glm::ivec3(3)));
    }
    EXPECT_EQ(g->voxel_of(g->voxel_center(glm::ivec3(3, 4, 5))), glm::ivec3(3, 4, 5));
}

}  // namespace
}  // namespace skelgi
