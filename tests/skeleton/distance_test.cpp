#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "skeleton/complex.h"
#include "skeleton/distance.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

VoxelGrid random_grid(glm::ivec3 dims, double density, unsigned seed) {
    std::mt19937 rng(seed);
    std::bernoulli_distribution solid(density);
    return test::grid_from(dims, [&](int, int, int) { return solid(rng); });
}

std::uint32_t brute_d2(const VoxelGrid& g, int x, int y, int z) {
    std::uint32_t best = kNoSolid;
    for (int c = 0; c < g.dims.z; ++c)
        for (int b = 0; b < g.dims.y; ++b)
            for (int a = 0; a < g.dims.x; ++a)
                if (g.solid(a, b, c)) {
                    const std::uint32_t d = std::uint32_t((a - x) * (a - x) + (b - y) * (b - y) + (c - z) * (c - z));
                    best = std::min(best, d);
                }
    return best;
}

TEST(DistanceMap, ExactAgainstBruteForce) {
    for (unsigned seed = 1; seed <= 4; ++seed) {
        // sparse solids leave long empty rows and columns: the border is not a wall
        const VoxelGrid g = random_grid(glm::ivec3(17, 11, 9), seed == 1 ? 0.002 : 0.03 * seed, seed);
        const auto d2 = squared_distance_map(g);
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x)
                    ASSERT_EQ(d2[g.index(x, y, z)], brute_d2(g, x, y, z)) << x << "," << y << "," << z << " seed " << seed;
    }
}

TEST(DistanceMap, NoSolidGivesSentinel) {
    const VoxelGrid g = test::grid_from(glm::ivec3(5), [](int, int, int) { return false; });
    for (std::uint32_t v : squared_distance_map(g)) EXPECT_EQ(v, kNoSolid);
}

// Opening = max D(c) over balls B(c, D(c)) covering p. Ours is a lower bound never below D; measure how
// often and how far it falls short of the exact value on random rooms with pillars.
TEST(OpeningMap, LowerBoundCloseToExact) {
    for (double pass : {-1.0, 1e9})
    for (unsigned seed = 1; seed <= 3; ++seed) {
        std::mt19937 rng(seed);
        std::uniform_int_distribution<int> pos(2, 20);
        std::vector<glm::ivec3> pillars;
        for (int k = 0; k < 6; ++k) pillars.push_back({pos(rng), pos(rng), pos(rng)});
        const VoxelGrid g = test::grid_from(glm::ivec3(24, 23, 22), [&](int x, int y, int z) {
            if (x == 0 || y == 0 || x == 23 || y == 22) return true;  // walls on 4 sides, open in z
            for (glm::ivec3 p : pillars)
                if (std::abs(x - p.x) <= 1 && std::abs(y - p.y) <= 1 && std::abs(z - p.z) <= 2) return true;
            return false;
        });
        const auto d2 = squared_distance_map(g);
        std::vector<std::uint16_t> d16(d2.size());
        for (std::size_t i = 0; i < d2.size(); ++i) d16[i] = std::uint16_t(std::lround(std::sqrt(double(d2[i])) * kDistanceScale));
        const auto centres = maximal_ball_centres(g, d2);
        auto o16 = opening_map(g, d16, centres, std::max(pass, 0.0));
        if (pass < 0) {  // what build_skeleton uses: the larger of the power opening and the plain flood
            std::vector<std::uint16_t> pw;
            power_opening(g, centres, pw);
            for (std::size_t i = 0; i < o16.size(); ++i) o16[i] = std::max(o16[i], pw[i]);
        }
        std::size_t voids = 0, exact = 0;
        double worst = 0.0;
        for (int z = 0; z < g.dims.z; ++z)
            for (int y = 0; y < g.dims.y; ++y)
                for (int x = 0; x < g.dims.x; ++x) {
                    const std::size_t i = g.index(x, y, z);
                    if (g.solid(i)) continue;
                    ++voids;
                    std::uint32_t best = 0;
                    for (std::size_t c = 0; c < d2.size(); ++c) {
                        if (d2[c] <= best) continue;
                        const int cx = int(c % 24), cy = int((c / 24) % 23), cz = int(c / (24 * 23));
                        const std::uint32_t r = std::uint32_t((cx - x) * (cx - x) + (cy - y) * (cy - y) + (cz - z) * (cz - z));
                        if (r < d2[c]) best = d2[c];
                    }
                    const double o = double(o16[i]) / kDistanceScale, ex = std::sqrt(double(best));
                    ASSERT_GE(o16[i], d16[i]);
                    ASSERT_LE(o, ex + 1.0 / kDistanceScale);
                    exact += (ex - o) < 1.0 / kDistanceScale;
                    worst = std::max(worst, ex - o);
                }
        const double frac = double(exact) / double(voids);
        std::printf("opening pass %g seed %u: %.2f%% of %zu void voxels exact, worst shortfall %.3f voxels\n", pass, seed, 100.0 * frac,
                    voids, worst);
        // measured (docs/skeleton.md): the linear-time default (power opening and plain flood, the larger)
        // is exact on 52-65 % of void voxels with a worst shortfall of 6 voxels; unlimited crossing is exact.
        EXPECT_GT(frac, pass > 1e6 ? 0.9999 : 0.5);
        EXPECT_LT(worst, pass > 1e6 ? 1.0 / kDistanceScale : 6.5);
    }
}

}  // namespace
}  // namespace skelgi
