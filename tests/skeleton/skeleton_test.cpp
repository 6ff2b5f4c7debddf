#include <gtest/gtest.h>

#include <atomic>
#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

#include "skeleton/export.h"
#include "skeleton/skeleton.h"
#include "tests/skeleton/same_skeleton.h"
#include "tests/skeleton/soup.h"

namespace skelgi {
namespace {

using test::grid_from;

bool in_box(int x, int y, int z, glm::ivec3 lo, glm::ivec3 hi) {
    return x >= lo.x && y >= lo.y && z >= lo.z && x <= hi.x && y <= hi.y && z <= hi.z;
}

// A room with a hollow closed box in it (sealed interior) and a floating cube.
VoxelGrid room_with_objects() {
    return grid_from(glm::ivec3(30, 18, 16), [](int x, int y, int z) {
        if (x == 0 || y == 0 || z == 0 || x == 29 || y == 17 || z == 15) return true;
        if (in_box(x, y, z, {3, 3, 3}, {12, 12, 12}) && !in_box(x, y, z, {5, 5, 5}, {10, 10, 10})) return true;
        return in_box(x, y, z, {19, 7, 6}, {23, 10, 9});
    });
}

TEST(Skeleton, RefusesGridsWithoutVoidOrSolid) {
    auto all_solid = build_skeleton(grid_from(glm::ivec3(4), [](int, int, int) { return true; }));
    ASSERT_FALSE(all_solid);
    EXPECT_NE(all_solid.error().message.find("no void"), std::string::npos);
    auto no_solid = build_skeleton(grid_from(glm::ivec3(4), [](int, int, int) { return false; }));
    ASSERT_FALSE(no_solid);
    EXPECT_NE(no_solid.error().message.find("no solid"), std::string::npos);
    EXPECT_FALSE(build_skeleton(VoxelGrid{}));
}

// SkeletonOptions::cancel: a flag that stays false changes nothing (bit for bit); a set one stops the
// build with kSkeletonCancelled. (How soon it stops at res 256: SkeletonJob's destructor test.)
TEST(Skeleton, ACancelFlagLeftFalseChangesNothingAndASetOneStops) {
    const VoxelGrid g = room_with_objects();
    const Result<Skeleton> plain = build_skeleton(g);
    ASSERT_TRUE(plain);
    std::atomic<bool> flag{false};
    SkeletonOptions opt;
    opt.cancel = &flag;
    const Result<Skeleton> watched = build_skeleton(g, opt);
    ASSERT_TRUE(watched);
    test::expect_same_skeleton(*watched, *plain);
    flag = true;
    const Result<Skeleton> cancelled = build_skeleton(g, opt);
    ASSERT_FALSE(cancelled);
    EXPECT_EQ(cancelled.error().message, kSkeletonCancelled);
}

TEST(Skeleton, TinyGridsWork) {
    for (int n : {1, 2, 3}) {
        // one void voxel surrounded by nothing but the grid border, plus a solid one
        auto s = build_skeleton(grid_from(glm::ivec3(n + 1, n, n), [](int x, int, int) { return x == 0; }));
        ASSERT_TRUE(s) << s.error().message;
        EXPECT_GE(s->graph.node_count(), 1u);
        EXPECT_EQ(s->stats.graph_components, 1u);
        EXPECT_EQ(s->stats.unmapped_void_voxels, 0u);
    }
}

TEST(Skeleton, GraphIsWellFormed) {
    const VoxelGrid g = room_with_objects();
    auto s = build_skeleton(g);
    ASSERT_TRUE(s) << s.error().message;
    const SkeletonGraph& gr = s->graph;
    ASSERT_GT(gr.node_count(), 0u);
    for (std::uint32_t i = 0; i < gr.node_count(); ++i) {
        EXPECT_GT(gr.maxball[i], 0.0);
        EXPECT_TRUE(std::isfinite(gr.position[i].x));
    }
    for (const auto& e : gr.edges) {
        EXPECT_LT(e.a, e.b);
        EXPECT_NEAR(e.length, glm::length(gr.position[e.a] - gr.position[e.b]), 1e-12);
        EXPECT_GT(e.length, 0.0);
    }
    ASSERT_EQ(gr.adjacency_offset.size(), gr.node_count() + 1u);
    EXPECT_EQ(gr.adjacency.size(), 2 * gr.edges.size());
    // the room (around the floating cube and the hollow box) is one component, the sealed interior another
    EXPECT_EQ(s->stats.void_topology.components, 2);
    EXPECT_EQ(s->stats.graph_components, 2u);
    EXPECT_EQ(s->stats.unmapped_void_voxels, 0u);
}

TEST(Skeleton, MapStaysInsideEachVoidComponent) {
    const VoxelGrid g = room_with_objects();
    auto s = build_skeleton(g);
    ASSERT_TRUE(s);
    auto inside_hollow = [](glm::dvec3 p) {
        return p.x >= 5 && p.y >= 5 && p.z >= 5 && p.x <= 11 && p.y <= 11 && p.z <= 11;
    };
    std::size_t inner = 0, outer = 0;
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x) {
                const std::uint32_t node = s->map.node_at(x, y, z);
                if (g.solid(x, y, z)) {
                    EXPECT_EQ(node, kNoNode);
                    continue;
                }
                ASSERT_NE(node, kNoNode) << x << "," << y << "," << z;
                ASSERT_EQ(node, s->map.node_of(g.index(x, y, z)));
                const bool sealed = in_box(x, y, z, {5, 5, 5}, {10, 10, 10});
                EXPECT_EQ(inside_hollow(s->graph.position[node]), sealed) << x << "," << y << "," << z;
                (sealed ? inner : outer)++;
            }
    EXPECT_GT(inner, 0u);
    EXPECT_GT(outer, 0u);
}

TEST(Skeleton, SurfacePointFindsTheVoidInFrontOfIt) {
    const VoxelGrid g = room_with_objects();
    auto s = build_skeleton(g);
    ASSERT_TRUE(s);
    auto in_hollow = [&](std::uint32_t n) {
        const glm::dvec3 p = s->graph.position[n];
        return p.x >= 5 && p.y >= 5 && p.z >= 5 && p.x <= 11 && p.y <= 11 && p.z <= 11;
    };
    // the hollow box's wall at x = 3..4: outside face at x = 3 looks at -x, inside face at x = 5 at +x
    const std::uint32_t out = node_for_surface_point(g, s->map, {3.0, 8.0, 8.0}, {-1.0, 0.0, 0.0});
    const std::uint32_t in = node_for_surface_point(g, s->map, {5.0, 8.0, 8.0}, {1.0, 0.0, 0.0});
    ASSERT_NE(out, kNoNode);
    ASSERT_NE(in, kNoNode);
    EXPECT_FALSE(in_hollow(out));
    EXPECT_TRUE(in_hollow(in));
    EXPECT_EQ(node_for_surface_point(g, s->map, {-50.0, 8.0, 8.0}, {-1.0, 0.0, 0.0}), kNoNode);
    EXPECT_EQ(node_for_surface_point(g, s->map, {NAN, 8.0, 8.0}, {1.0, 0.0, 0.0}), kNoNode);
}

TEST(Skeleton, DeterministicAndMirrorDependenceMeasured) {
    // a room with an off-centre pillar: the loop around it is the skeleton
    const VoxelGrid g = grid_from(glm::ivec3(40, 20, 16), [](int x, int y, int z) {
        return x == 0 || y == 0 || z == 0 || x == 39 || y == 19 || z == 15 || in_box(x, y, z, {12, 0, 6}, {15, 19, 9});
    });
    const VoxelGrid m = grid_from(g.dims, [&](int x, int y, int z) { return g.solid(g.dims.x - 1 - x, y, z); });
    SkeletonOptions lattice;  // compare lattice points, not the resampled chains
    lattice.node_spacing = 0.0;
    auto a = build_skeleton(g, lattice), b = build_skeleton(g, lattice), c = build_skeleton(m, lattice);
    ASSERT_TRUE(a && b && c);
    EXPECT_EQ(a->graph.position, b->graph.position);
    // the mirror image has the same topology; report how far its nodes are from the mirrored ones
    EXPECT_EQ(a->stats.graph_components, c->stats.graph_components);
    EXPECT_EQ(a->stats.graph_cycles, c->stats.graph_cycles);
    double worst = 0.0, sum = 0.0;
    for (const glm::dvec3& p : c->graph.position) {
        const glm::dvec3 q(double(g.dims.x) - p.x, p.y, p.z);
        double best = 1e300;
        for (const glm::dvec3& r : a->graph.position) best = std::min(best, glm::length(r - q));
        worst = std::max(worst, best);
        sum += best;
    }
    std::printf("mirror: %u vs %u nodes, mean distance to the mirrored skeleton %.2f voxels, worst %.2f\n",
                a->graph.node_count(), c->graph.node_count(), sum / double(c->graph.node_count()), worst);
    // measured: 50 vs 52 nodes, mean 0.08 voxel, worst 1 voxel
    EXPECT_LT(sum / double(c->graph.node_count()), 1.5);
}

// The exports parse back to what was built.
TEST(Export, FilesParseBack) {
    VoxelGrid g = room_with_objects();
    g.origin = glm::dvec3(-1.5, 2.0, 0.25);
    g.voxel_size = 0.5;
    SkeletonOptions opt;
    opt.keep_fields = true;
    auto s = build_skeleton(g, opt);
    ASSERT_TRUE(s);
    // skeleton.json
    const nlohmann::json j = nlohmann::json::parse(skeleton_json(g, *s));
    ASSERT_EQ(j["positions"].size(), s->graph.node_count());
    ASSERT_EQ(j["edges"].size(), s->graph.edges.size());
    EXPECT_DOUBLE_EQ(j["positions"][0][1].get<double>(), s->graph.position[0].y);
    EXPECT_DOUBLE_EQ(j["maxball"][0].get<double>(), s->graph.maxball[0]);
    // stats
    const nlohmann::json st = nlohmann::json::parse(skeleton_stats_json(g, *s));
    for (const char* key : {"resolution", "voxel_size", "void_voxels", "void_components", "void_tunnels", "void_cavities",
                            "graph_nodes", "graph_edges", "graph_components", "graph_cycles", "endpoints", "timings_ms",
                            "memory_bytes"})
        EXPECT_TRUE(st.contains(key)) << key;
    for (const char* key : {"distance", "opening", "collapse", "graph", "mapping", "total"})
        EXPECT_TRUE(st["timings_ms"].contains(key)) << key;
    EXPECT_EQ(st["graph_nodes"].get<std::uint32_t>(), s->graph.node_count());
    // skeleton.ply
    std::istringstream ply(skeleton_ply(*s));
    std::string line;
    std::size_t vertices = 0, edges = 0;
    while (std::getline(ply, line) && line != "end_header") {
        if (line.rfind("element vertex ", 0) == 0) vertices = std::stoul(line.substr(15));
        if (line.rfind("element edge ", 0) == 0) edges = std::stoul(line.substr(13));
    }
    EXPECT_EQ(vertices, s->graph.node_count());
    EXPECT_EQ(edges, s->graph.edges.size());
    double x, y, z, r;
    ply >> x >> y >> z >> r;
    EXPECT_NEAR(x, s->graph.position[0].x, 1e-6);
    EXPECT_NEAR(r, s->graph.maxball[0], 1e-6);
    // grid.vti: header offsets, then raw arrays with 8-byte sizes
    const std::vector<unsigned char> vti = grid_vti(g, *s);
    const std::string text(vti.begin(), vti.end());
    const std::size_t data = text.find("<AppendedData encoding=\"raw\">");
    ASSERT_NE(data, std::string::npos);
    const std::size_t base = text.find('_', data) + 1;
    auto array_at = [&](const std::string& name) -> std::size_t {
        const std::size_t at = text.find("Name=\"" + name + "\"");
        EXPECT_NE(at, std::string::npos) << name;
        const std::size_t off = text.find("offset=\"", at) + 8;
        return base + std::stoul(text.substr(off, text.find('"', off) - off));
    };
    const std::size_t n = g.voxel_count();
    auto size_at = [&](std::size_t at) {
        std::uint64_t v;
        std::memcpy(&v, vti.data() + at, 8);
        return v;
    };
    const std::size_t solid = array_at("solid"), node = array_at("node"), dist = array_at("distance");
    ASSERT_EQ(size_at(solid), n);
    ASSERT_EQ(size_at(node), 4 * n);
    ASSERT_EQ(size_at(dist), 4 * n);
    for (std::size_t i = 0; i < n; ++i) {
        ASSERT_EQ(vti[solid + 8 + i] != 0, g.solid(i));
        std::int32_t id;
        std::memcpy(&id, vti.data() + node + 8 + 4 * i, 4);
        const std::uint32_t want = s->map.node_of(i);
        ASSERT_EQ(id, want == kNoNode ? -1 : std::int32_t(want));
        float d;
        std::memcpy(&d, vti.data() + dist + 8 + 4 * i, 4);
        ASSERT_NEAR(d, s->distance[i] * 0.5, 1e-5);
    }
    EXPECT_NE(text.find("Spacing=\"0.5 0.5 0.5\""), std::string::npos);
}

}  // namespace
}  // namespace skelgi
