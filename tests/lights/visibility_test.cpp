#include <gtest/gtest.h>

#include "skeleton/visibility.h"
#include "tests/lights/fixtures.h"

namespace skelgi {
namespace {

using test::fill;
using test::make_grid;

TEST(Visibility, OpenVoidIsVisibleAndAWallBlocks) {
    VoxelGrid g = make_grid({10, 10, 10}, false);
    EXPECT_TRUE(segment_visible(g, {0.5, 0.5, 0.5}, {9.5, 8.2, 7.1}));
    fill(g, {5, 0, 0}, {6, 10, 10}, true);  // a wall at x in [5, 6)
    EXPECT_FALSE(segment_visible(g, {0.5, 0.5, 0.5}, {9.5, 8.2, 7.1}));
    EXPECT_FALSE(segment_visible(g, {9.5, 8.2, 7.1}, {0.5, 0.5, 0.5}));
    EXPECT_TRUE(segment_visible(g, {0.5, 0.5, 0.5}, {4.5, 9.5, 9.5}));  // stays on one side
}

TEST(Visibility, ASingleSolidVoxelOnTheLineBlocks) {
    VoxelGrid g = make_grid({8, 8, 8}, false);
    fill(g, {3, 4, 5}, {4, 5, 6}, true);
    EXPECT_FALSE(segment_visible(g, {0.5, 1.5, 2.5}, {6.5, 7.5, 8.0 - 0.5}));  // through (3,4,5)'s centre
    EXPECT_FALSE(segment_visible(g, {3.5, 4.5, 0.5}, {3.5, 4.5, 7.5}));  // axis-aligned through it
    EXPECT_TRUE(segment_visible(g, {2.5, 4.5, 0.5}, {2.5, 4.5, 7.5}));   // the next column
}

TEST(Visibility, GrazingAFaceIsBlocked) {
    // A segment lying exactly on the plane y = 4 touches voxels with y = 3 and y = 4.
    VoxelGrid g = make_grid({8, 8, 8}, false);
    fill(g, {4, 3, 3}, {5, 4, 4}, true);  // only below the plane
    EXPECT_FALSE(segment_visible(g, {0.5, 4.0, 3.5}, {7.5, 4.0, 3.5}));
    EXPECT_TRUE(segment_visible(g, {0.5, 4.25, 3.5}, {7.5, 4.25, 3.5}));
}

TEST(Visibility, PassingThroughAnEdgeBetweenDiagonalSolidsIsBlocked) {
    // Two solid voxels touching only along an edge: a diagonal line through that edge squeezes through
    // no void, so it must be blocked (the conservative answer).
    VoxelGrid g = make_grid({6, 6, 1}, false);
    fill(g, {2, 3, 0}, {3, 4, 0 + 1}, true);
    fill(g, {3, 2, 0}, {4, 3, 1}, true);
    EXPECT_FALSE(segment_visible(g, {1.5, 1.5, 0.5}, {4.5, 4.5, 0.5}));
    EXPECT_FALSE(segment_visible(g, {4.5, 4.5, 0.5}, {1.5, 1.5, 0.5}));
    // The other diagonal runs through the solid voxels themselves.
    EXPECT_FALSE(segment_visible(g, {1.5, 4.5, 0.5}, {4.5, 1.5, 0.5}));
    EXPECT_TRUE(segment_visible(g, {0.5, 5.5, 0.5}, {5.5, 5.5, 0.5}));
}

TEST(Visibility, SegmentsLeavingTheGridSeeVoidOutside) {
    VoxelGrid g = make_grid({4, 4, 4}, false);
    fill(g, {1, 1, 1}, {3, 3, 3}, true);
    EXPECT_TRUE(segment_visible(g, {-5.0, 0.5, 0.5}, {9.0, 0.5, 0.5}));
    EXPECT_TRUE(segment_visible(g, {-5.0, -5.0, -5.0}, {-1.0, 9.0, 2.0}));
    EXPECT_FALSE(segment_visible(g, {-5.0, 2.0, 2.0}, {9.0, 2.0, 2.0}));
}

TEST(Visibility, EndpointsOnLatticePointsNextToAWallStillSee) {
    // Nodes sit on lattice points; the corner they share with a wall voxel is not part of the open segment.
    VoxelGrid g = make_grid({6, 6, 6}, false);
    fill(g, {0, 0, 0}, {1, 6, 6}, true);  // wall at x in [0, 1)
    EXPECT_TRUE(segment_visible(g, {1.0, 1.0, 1.0}, {5.0, 3.0, 2.0}));
    EXPECT_TRUE(segment_visible(g, {1.0, 1.0, 1.0}, {1.0 + 1e-3, 5.0, 5.0}));
}

TEST(Visibility, DegenerateSegmentAndScaleInvariance) {
    VoxelGrid g = make_grid({6, 6, 6}, false, 1e-4, glm::dvec3(-3e-4));
    fill(g, {3, 0, 0}, {4, 6, 6}, true);
    EXPECT_TRUE(segment_visible(g, {-2.5e-4, 0.0, 0.0}, {-2.5e-4, 0.0, 0.0}));
    EXPECT_FALSE(segment_visible(g, {-2.5e-4, 0.5e-4, 0.5e-4}, {2.5e-4, 0.5e-4, 0.5e-4}));
    VoxelGrid big = make_grid({6, 6, 6}, false, 1e5, glm::dvec3(-3e5));
    fill(big, {3, 0, 0}, {4, 6, 6}, true);
    EXPECT_FALSE(segment_visible(big, {-2.5e5, 0.5e5, 0.5e5}, {2.5e5, 0.5e5, 0.5e5}));
    EXPECT_TRUE(segment_visible(big, {-2.5e5, 0.5e5, 0.5e5}, {-0.5e5, 2.5e5, 0.5e5}));
}

}  // namespace
}  // namespace skelgi
