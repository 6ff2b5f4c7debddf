// Optional merging of nodes whose maximal balls overlap (skeleton/merge.h): off by default, fewer nodes
// when on, the same components and cycles, and a voxel -> node map that follows the merge.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "skeleton/merge.h"
#include "skeleton/skeleton.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

using test::grid_from;

bool in_box(int x, int y, int z, glm::ivec3 lo, glm::ivec3 hi) {
    return x >= lo.x && y >= lo.y && z >= lo.z && x <= hi.x && y <= hi.y && z <= hi.z;
}

// Two rooms joined by a door, a pillar in each (two loops), a floating block (a punched cavity).
VoxelGrid rooms() {
    return grid_from(glm::ivec3(80, 30, 40), [](int x, int y, int z) {
        if (x == 0 || y == 0 || z == 0 || x == 79 || y == 29 || z == 39) return true;
        if (x == 40 && !in_box(x, y, z, {40, 1, 16}, {40, 20, 23})) return true;
        if (in_box(x, y, z, {16, 0, 18}, {19, 29, 21}) || in_box(x, y, z, {58, 0, 10}, {61, 29, 13})) return true;
        return in_box(x, y, z, {24, 12, 28}, {29, 17, 33});
    });
}

SkeletonGraph graph_of(const std::vector<glm::dvec3>& pos, const std::vector<double>& ball,
                       const std::vector<std::pair<std::uint32_t, std::uint32_t>>& edges) {
    SkeletonGraph g;
    g.position = pos;
    g.maxball = ball;
    for (auto [a, b] : edges) g.edges.push_back({a, b, glm::length(pos[a] - pos[b])});
    build_adjacency(g);
    return g;
}

TEST(Merge, ContractsCloseNodesButNeverATriangle) {
    // A chain 0-1-2-3 with 1 inside 0's ball, and a triangle 3-4-5 whose nodes all overlap: the chain
    // loses node 1, the triangle keeps its three nodes (its cycle).
    SkeletonGraph g = graph_of({{0, 0, 0}, {1, 0, 0}, {4, 0, 0}, {8, 0, 0}, {8.5, 0.5, 0}, {8.5, -0.5, 0}},
                               {2.0, 1.0, 1.0, 3.0, 3.0, 3.0}, {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {3, 5}, {4, 5}});
    const std::vector<std::uint32_t> id = merge_overlapping_nodes(g, 1.0);
    EXPECT_EQ(g.node_count(), 5u);
    EXPECT_EQ(id[0], id[1]);                 // 1 lies inside 0's ball (1 < 2): merged into 0 (larger ball)
    EXPECT_EQ(g.position[id[0]], glm::dvec3(0, 0, 0));
    EXPECT_NE(id[1], id[2]);                 // 0-2 is 4 apart, more than the larger ball (2)
    EXPECT_EQ(g.edges.size(), 5u);           // E - V + C: 6 - 6 + 1 = 1 before, 5 - 5 + 1 = 1 after
    EXPECT_NE(id[3], id[4]);
    EXPECT_NE(id[4], id[5]);
    for (const auto& e : g.edges) EXPECT_DOUBLE_EQ(e.length, glm::length(g.position[e.a] - g.position[e.b]));
}

TEST(Merge, OffByDefaultAndRefusesBadFractions) {
    EXPECT_EQ(SkeletonOptions{}.merge_fraction, 0.0);
    const VoxelGrid g = rooms();
    for (double bad : {-1.0, std::nan(""), double(INFINITY)}) {
        SkeletonOptions o;
        o.merge_fraction = bad;
        EXPECT_FALSE(build_skeleton(g, o)) << bad;
    }
}

TEST(Merge, FewerNodesSameTopologyAndTheMapFollows) {
    const VoxelGrid g = rooms();
    auto plain = build_skeleton(g);
    ASSERT_TRUE(plain) << plain.error().message;
    EXPECT_EQ(plain->stats.merged_nodes, 0u);
    for (double fraction : {1.0, 2.0}) {
        SkeletonOptions o;
        o.merge_fraction = fraction;
        auto m = build_skeleton(g, o);
        ASSERT_TRUE(m) << m.error().message;
        std::printf("merge %.1f: %u -> %u nodes, %zu -> %zu edges, cycles %lld\n", fraction, plain->graph.node_count(),
                    m->graph.node_count(), plain->graph.edges.size(), m->graph.edges.size(),
                    (long long)m->stats.graph_cycles);
        EXPECT_LT(m->graph.node_count(), plain->graph.node_count()) << fraction;
        EXPECT_EQ(m->stats.merged_nodes, plain->graph.node_count() - m->graph.node_count());
        EXPECT_EQ(m->stats.graph_components, plain->stats.graph_components);
        EXPECT_EQ(m->stats.graph_cycles, plain->stats.graph_cycles);
        EXPECT_EQ(m->stats.graph_cycles, 2);  // the two pillars
        EXPECT_EQ(m->stats.unmapped_void_voxels, 0u);
        // Every void voxel maps to a surviving node, and the merged map is the plain one seen through
        // the merge: each plain node's voxels all go to one merged node.
        std::map<std::uint32_t, std::uint32_t> through;
        for (std::size_t v = 0; v < g.voxel_count(); ++v) {
            const std::uint32_t a = plain->map.node_of(v), b = m->map.node_of(v);
            ASSERT_EQ(a == kNoNode, b == kNoNode) << v;
            if (a == kNoNode) continue;
            ASSERT_LT(b, m->graph.node_count());
            auto [it, fresh] = through.emplace(a, b);
            EXPECT_EQ(it->second, b) << "plain node " << a << " split by the merge";
        }
        // A merged node is one of the plain nodes it absorbed (same position, same maximal ball).
        for (const auto& [a, b] : through) {
            (void)a;
            bool found = false;
            for (std::uint32_t k = 0; k < plain->graph.node_count() && !found; ++k)
                found = plain->graph.position[k] == m->graph.position[b] && plain->graph.maxball[k] == m->graph.maxball[b];
            EXPECT_TRUE(found) << "merged node " << b;
        }
    }
}

}  // namespace
}  // namespace skelgi
