// Two skeletons equal bit for bit: graph positions, maximal balls, edges and the voxel -> node map.
#pragma once
#include <gtest/gtest.h>

#include "skeleton/skeleton.h"

namespace skelgi::test {

inline void expect_same_skeleton(const Skeleton& a, const Skeleton& b) {
    EXPECT_EQ(a.graph.position, b.graph.position);
    EXPECT_EQ(a.graph.maxball, b.graph.maxball);
    ASSERT_EQ(a.graph.edges.size(), b.graph.edges.size());
    for (std::size_t e = 0; e < a.graph.edges.size(); ++e) {
        EXPECT_EQ(a.graph.edges[e].a, b.graph.edges[e].a);
        EXPECT_EQ(a.graph.edges[e].b, b.graph.edges[e].b);
        EXPECT_EQ(a.graph.edges[e].length, b.graph.edges[e].length);
    }
    EXPECT_EQ(a.map.palette_index, b.map.palette_index);
    EXPECT_EQ(a.map.palette, b.map.palette);
}

}  // namespace skelgi::test
