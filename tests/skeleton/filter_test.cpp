// The lifespan filter, measured: endpoints (spurs) of a room with a pillar, with and without random
// one-voxel bumps on its walls. Loops are topology and must always survive.
#include <gtest/gtest.h>

#include <random>

#include "skeleton/skeleton.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

VoxelGrid pillar_room(int n, bool bumps) {
    std::mt19937 rng(3);
    std::bernoulli_distribution bump(0.03);
    const int W = n + 2, H = n / 2 + 2, D = n / 3 + 2;
    return test::grid_from(glm::ivec3(W, H, D), [&](int x, int y, int z) {
        if (x == 0 || y == 0 || z == 0 || x == W - 1 || y == H - 1 || z == D - 1) return true;
        const bool next_to_wall = x == 1 || y == 1 || z == 1 || x == W - 2 || y == H - 2 || z == D - 2;
        if (bumps && next_to_wall && bump(rng)) return true;
        return std::abs(x - W / 2) <= 2 && std::abs(z - D / 2) <= 2;
    });
}

TEST(LifespanFilter, BumpsAddFewSpursAndTheLoopStays) {
    for (int n : {32, 64}) {
        std::size_t endpoints[2] = {0, 0};
        for (int bumps = 0; bumps < 2; ++bumps) {
            SkeletonOptions opt;
            opt.node_spacing = 0.0;  // count on the lattice graph itself
            auto s = build_skeleton(pillar_room(n, bumps == 1), opt);
            ASSERT_TRUE(s) << s.error().message;
            EXPECT_EQ(s->stats.graph_cycles, 1) << "n " << n << " bumps " << bumps;
            EXPECT_EQ(s->stats.graph_components, 1u);
            endpoints[bumps] = s->stats.endpoints;
            std::printf("pillar room n=%d bumps=%d: %zu endpoints, %zu lattice nodes\n", n, bumps, s->stats.endpoints,
                        s->stats.lattice_nodes);
        }
        // measured (lifespan_scale 1, grassfire time on sheets and curves): 0 endpoints with and without bumps
        EXPECT_LE(endpoints[1], endpoints[0] + endpoints[0] / 4 + 4) << "n " << n;
    }
}

}  // namespace
}  // namespace skelgi
