// Edits (docs/skeleton.md, "Edits"): rebuild_skeleton replays the previous collapse wherever its steps still
// hold and collapses anew only around the changed voxels. Its skeleton must have the topology of a whole
// build of the edited grid, the same nodes as that build away from the faces it collapsed anew, and be
// what a whole build gives when nothing changed.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <string>

#include "engine/pipeline/scene_grid.h"
#include "engine/scene/scene.h"
#include "same_skeleton.h"
#include "skeleton/complex.h"
#include "skeleton/skeleton.h"

namespace skelgi {
namespace {

VoxelGrid grid_of(const std::string& spec, int res) {
    Result<Scene> scene = load_scene(spec, LoadOptions{});
    EXPECT_TRUE(scene) << scene.error().message;
    Result<VoxelGrid> grid = voxelize_scene(*scene, res);
    EXPECT_TRUE(grid) << grid.error().message;
    return *grid;
}

SkeletonOptions with_history() {
    SkeletonOptions o;
    o.keep_history = true;
    return o;
}

bool inside(const VoxelBox& b, glm::ivec3 v) {
    return v.x >= b.lo.x && v.y >= b.lo.y && v.z >= b.lo.z && v.x <= b.hi.x && v.y <= b.hi.y && v.z <= b.hi.z;
}

VoxelBox hull(const VoxelBox& a, const VoxelBox& b) {
    if (a.empty()) return b;
    if (b.empty()) return a;
    return VoxelBox{glm::min(a.lo, b.lo), glm::max(a.hi, b.hi)};
}

// Junctions and ends of `a` (nodes of degree other than 2: lattice points of the collapsed complex, where
// chain nodes are resampled along the whole chain) away from `box` (grown by 2 voxels: a node sits on a
// lattice point of the faces around it) that `b` does not have at the same position.
std::size_t nodes_missing_outside(const Skeleton& a, const Skeleton& b, const VoxelGrid& g, VoxelBox box) {
    box.lo -= 2;
    box.hi += 2;
    std::size_t missing = 0;
    for (std::uint32_t n = 0; n < a.graph.node_count(); ++n) {
        const glm::dvec3& p = a.graph.position[n];
        if (a.graph.adjacency_offset[n + 1] - a.graph.adjacency_offset[n] == 2 || inside(box, g.voxel_of(p))) continue;
        bool found = false;
        for (const glm::dvec3& q : b.graph.position) found = found || q == p;
        missing += found ? 0 : 1;
    }
    return missing;
}

// The edited skeleton against a whole build of the same grid: topology, and the nodes away from what was
// collapsed anew.
// `collapsed_anew`: where this edit and the edits before it (whose histories it replays) collapsed anew.
void expect_like_a_whole_build(const Skeleton& edited, const VoxelGrid& grid, const std::string& what,
                               VoxelBox collapsed_anew) {
    Result<Skeleton> whole = build_skeleton(grid, with_history());
    ASSERT_TRUE(whole) << whole.error().message;
    const SkeletonStats& e = edited.stats;
    EXPECT_EQ(e.complex_topology, whole->stats.complex_topology) << what;
    EXPECT_EQ(e.graph_components, whole->stats.graph_components) << what;
    EXPECT_EQ(e.graph_cycles, whole->stats.graph_cycles) << what;
    EXPECT_EQ(e.void_topology, whole->stats.void_topology) << what;
    EXPECT_EQ(e.unmapped_void_voxels, 0u) << what;
    const std::size_t missing =
        nodes_missing_outside(*whole, edited, grid, collapsed_anew) + nodes_missing_outside(edited, *whole, grid, collapsed_anew);
    EXPECT_EQ(missing, 0u) << what;
    std::printf("%s: %s, %zu changed voxels, %zu faces collapsed anew, %zu steps replayed; %u nodes (whole build %u); "
                "collapse %.1f ms (whole build %.1f ms)\n",
                what.c_str(), e.rebuild.incremental ? "replayed" : ("whole build: " + e.rebuild.fallback).c_str(),
                e.rebuild.changed.voxels(), e.rebuild.live_faces, e.rebuild.replayed, edited.graph.node_count(),
                whole->graph.node_count(), edited.timings.collapse, whole->timings.collapse);
}

TEST(Edit, TheDoorIsCollapsedAnewAroundItAndTheRestReplayed) {
    for (int res : {64, 128}) {
        const VoxelGrid open = grid_of("builtin:two-rooms", res), closed = grid_of("builtin:two-rooms?door=closed", res);
        Result<Skeleton> from_open = build_skeleton(open, with_history());
        Result<Skeleton> from_closed = build_skeleton(closed, with_history());
        ASSERT_TRUE(from_open && from_closed);
        Result<Skeleton> closing = rebuild_skeleton(*from_open, open, closed, with_history());
        Result<Skeleton> opening = rebuild_skeleton(*from_closed, closed, open, with_history());
        ASSERT_TRUE(closing && opening);
        for (const Skeleton* s : {&*closing, &*opening}) {
            EXPECT_TRUE(s->stats.rebuild.incremental) << s->stats.rebuild.fallback;
            EXPECT_FALSE(s->stats.rebuild.changed.empty());
            // Collapsed anew: a small part of the void complex's faces (about 8 per void voxel).
            EXPECT_LT(s->stats.rebuild.live_faces, s->stats.void_voxels) << "res " << res;
            ASSERT_TRUE(s->history);
        }
        expect_like_a_whole_build(*closing, closed, "two-rooms closing the door, res " + std::to_string(res),
                                  closing->stats.rebuild.recollapsed);
        expect_like_a_whole_build(*opening, open, "two-rooms opening the door, res " + std::to_string(res),
                                  opening->stats.rebuild.recollapsed);
        // The sealed room keeps a skeleton of its own: one more component than with the door open.
        EXPECT_EQ(closing->stats.graph_components, opening->stats.graph_components + 1);
        // And back: an edit of an edit, from the history the first edit kept.
        Result<Skeleton> back = rebuild_skeleton(*closing, closed, open, with_history());
        ASSERT_TRUE(back);
        EXPECT_TRUE(back->stats.rebuild.incremental) << back->stats.rebuild.fallback;
        expect_like_a_whole_build(*back, open, "two-rooms closed and opened again, res " + std::to_string(res),
                                  hull(closing->stats.rebuild.recollapsed, back->stats.rebuild.recollapsed));
    }
}

// An object moved: cornell's short block 0.25 m towards the red wall and back (res 64 here; at 128 the same
// holds, 575 nodes both ways, docs/skeleton.md "Edits").
TEST(Edit, AMovedBlockIsCollapsedAnewAroundBothPlaces) {
    Result<Scene> scene = load_scene("builtin:cornell", LoadOptions{});
    ASSERT_TRUE(scene);
    Scene moved = *scene;
    bool found = false;
    for (Mesh& m : moved.meshes)
        if (m.name == "short_block") {
            for (glm::vec3& p : m.positions) p.x -= 0.25f;
            found = true;
        }
    ASSERT_TRUE(found);
    for (int res : {64}) {
        Result<VoxelGrid> a = voxelize_scene(*scene, res), b = voxelize_scene(moved, res);
        ASSERT_TRUE(a && b);
        ASSERT_EQ(a->dims, b->dims);
        Result<Skeleton> before = build_skeleton(*a, with_history());
        ASSERT_TRUE(before);
        Result<Skeleton> there = rebuild_skeleton(*before, *a, *b, with_history());
        ASSERT_TRUE(there);
        EXPECT_TRUE(there->stats.rebuild.incremental) << there->stats.rebuild.fallback;
        expect_like_a_whole_build(*there, *b, "cornell, the short block moved, res " + std::to_string(res),
                                  there->stats.rebuild.recollapsed);
        Result<Skeleton> back = rebuild_skeleton(*there, *b, *a, with_history());
        ASSERT_TRUE(back);
        EXPECT_TRUE(back->stats.rebuild.incremental) << back->stats.rebuild.fallback;
        expect_like_a_whole_build(*back, *a, "cornell, the short block moved back, res " + std::to_string(res),
                                  hull(there->stats.rebuild.recollapsed, back->stats.rebuild.recollapsed));
    }
}

TEST(Edit, NothingChangedReplaysTheWholeCollapse) {
    const VoxelGrid g = grid_of("builtin:cornell", 48);
    Result<Skeleton> a = build_skeleton(g, with_history());
    ASSERT_TRUE(a);
    Result<Skeleton> b = rebuild_skeleton(*a, g, g, with_history());
    ASSERT_TRUE(b);
    EXPECT_TRUE(b->stats.rebuild.incremental);
    EXPECT_TRUE(b->stats.rebuild.changed.empty());
    EXPECT_EQ(b->stats.rebuild.live_faces, 0u);
    EXPECT_EQ(b->stats.rebuild.replayed, a->history->events.size());
    test::expect_same_skeleton(*a, *b);
    EXPECT_EQ(b->history->events, a->history->events);
}

TEST(Edit, WithoutAHistoryOrOnAnotherGridItIsAWholeBuild) {
    const VoxelGrid a = grid_of("builtin:two-rooms", 48), b = grid_of("builtin:two-rooms?door=closed", 48);
    Result<Skeleton> plain = build_skeleton(a);  // no history kept
    ASSERT_TRUE(plain);
    EXPECT_FALSE(plain->history);
    Result<Skeleton> r = rebuild_skeleton(*plain, a, b);
    ASSERT_TRUE(r);
    EXPECT_FALSE(r->stats.rebuild.incremental);
    EXPECT_NE(r->stats.rebuild.fallback.find("no collapse history"), std::string::npos) << r->stats.rebuild.fallback;
    test::expect_same_skeleton(*r, *build_skeleton(b));

    Result<Skeleton> kept = build_skeleton(a, with_history());
    const VoxelGrid other = grid_of("builtin:two-rooms", 40);
    Result<Skeleton> r2 = rebuild_skeleton(*kept, a, other, with_history());
    ASSERT_TRUE(r2);
    EXPECT_FALSE(r2->stats.rebuild.incremental);
    EXPECT_NE(r2->stats.rebuild.fallback.find("dimensions"), std::string::npos) << r2->stats.rebuild.fallback;
    test::expect_same_skeleton(*r2, *build_skeleton(other));

    SkeletonOptions tiny = with_history();
    tiny.history_budget = 1024;
    Result<Skeleton> refused = build_skeleton(a, tiny);
    ASSERT_TRUE(refused);
    EXPECT_FALSE(refused->history);
    EXPECT_NE(refused->stats.history_refused.find("over the budget"), std::string::npos);
}

// Random boxes filled or emptied, one edit after the other, each from the last one's history: every edit
// has the void's topology (a whole build's, else it says why it fell back) and a whole build's nodes
// away from what it collapsed anew.
TEST(Edit, RandomBoxesOneAfterTheOther) {
    for (const char* spec : {"builtin:cornell", "builtin:two-rooms"}) {
        VoxelGrid g = grid_of(spec, 48);
        Result<Skeleton> s = build_skeleton(g, with_history());
        ASSERT_TRUE(s);
        std::mt19937 rng(7);
        int replayed = 0;
        VoxelBox anew;
        for (int edit = 0; edit < 6; ++edit) {
            VoxelGrid next = g;
            glm::ivec3 size, lo;
            for (int a = 0; a < 3; ++a) {
                size[a] = 2 + int(rng() % 7u);
                lo[a] = 1 + int(rng() % unsigned(g.dims[a] - size[a] - 2));
            }
            const bool fill = rng() % 2u == 0;
            for (int z = lo.z; z < lo.z + size.z; ++z)
                for (int y = lo.y; y < lo.y + size.y; ++y)
                    for (int x = lo.x; x < lo.x + size.x; ++x) {
                        const std::size_t i = next.index(x, y, z);
                        if (fill) next.set_solid(i);
                        else next.solid_bits[i >> 6] &= ~(std::uint64_t(1) << (i & 63));
                    }
            Result<Skeleton> r = rebuild_skeleton(*s, g, next, with_history());
            ASSERT_TRUE(r) << r.error().message;
            replayed += r->stats.rebuild.incremental ? 1 : 0;
            anew = hull(anew, r->stats.rebuild.recollapsed);
            expect_like_a_whole_build(*r, next, std::string(spec) + (fill ? " filled" : " emptied") + " box " +
                                                    std::to_string(edit), anew);
            g = std::move(next);
            s = std::move(r);
        }
        EXPECT_GE(replayed, 5) << spec;
    }
}

}  // namespace
}  // namespace skelgi
