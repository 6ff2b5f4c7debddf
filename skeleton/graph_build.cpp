// docs/method.md step 5: the graph (graph_build.h).
#include "skeleton/graph_build.h"

#include <algorithm>
#include <cstddef>
#include <numeric>
#include <unordered_set>
#include <utility>

#include "skeleton/complex.h"
#include "skeleton/distance.h"

namespace skelgi {

namespace {

// The graph read off the collapsed complex: lattice points in no square, edges in no square.
struct LatticeGraph {
    std::vector<std::size_t> point;  // padded lattice index, increasing
    std::vector<std::uint32_t> offset, adj;
    std::uint32_t id(std::size_t p) const {
        auto it = std::lower_bound(point.begin(), point.end(), p);
        return (it != point.end() && *it == p) ? std::uint32_t(it - point.begin()) : kNoNode;
    }
};

LatticeGraph lattice_graph(const CubicalComplex& c, bool squares_remain) {
    const std::size_t s[3] = {1, c.layout.sy, c.layout.sz};
    // A square with normal n anchored at q contains p when q = p minus any of its two spanning axes.
    auto in_square_point = [&](std::size_t p) {
        for (int n = 0; n < 3; ++n) {
            const std::uint8_t sb = square_bit(n);
            const std::size_t u = s[(n + 1) % 3], v = s[(n + 2) % 3];
            if ((c.bits[p] & sb) || (c.bits[p - u] & sb) || (c.bits[p - v] & sb) || (c.bits[p - u - v] & sb))
                return true;
        }
        return false;
    };
    auto in_square_edge = [&](std::size_t p, int a) {
        const int b = (a + 1) % 3, cc = (a + 2) % 3;
        // squares with normal c at p, p - s[b]; with normal b at p, p - s[c]
        const std::uint8_t nb_c = square_bit(cc);
        const std::uint8_t nb_b = square_bit(b);
        return (c.bits[p] & nb_c) || (c.bits[p - s[b]] & nb_c) || (c.bits[p] & nb_b) || (c.bits[p - s[cc]] & nb_b);
    };
    LatticeGraph g;
    for (std::size_t p = 0; p < c.bits.size(); ++p)
        if ((c.bits[p] & kPoint) && !(squares_remain && in_square_point(p))) g.point.push_back(p);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::uint32_t i = 0; i < g.point.size(); ++i)
        for (int a = 0; a < 3; ++a) {
            const std::size_t p = g.point[i];
            if (!(c.bits[p] & edge_bit(a))) continue;
            if (squares_remain && in_square_edge(p, a)) continue;
            const std::uint32_t j = g.id(p + s[a]);
            if (j != kNoNode) edges.emplace_back(i, j);
        }
    g.offset.assign(g.point.size() + 1, 0);
    for (auto [a, b] : edges) ++g.offset[a + 1], ++g.offset[b + 1];
    std::partial_sum(g.offset.begin(), g.offset.end(), g.offset.begin());
    g.adj.resize(g.offset.back());
    std::vector<std::uint32_t> fill(g.offset.begin(), g.offset.end() - 1);
    for (auto [a, b] : edges) g.adj[fill[a]++] = b, g.adj[fill[b]++] = a;
    return g;
}

}  // namespace

void build_adjacency(SkeletonGraph& graph) {
    const std::size_t n = graph.position.size();
    graph.adjacency_offset.assign(n + 1, 0);
    for (const auto& e : graph.edges) ++graph.adjacency_offset[e.a + 1], ++graph.adjacency_offset[e.b + 1];
    std::partial_sum(graph.adjacency_offset.begin(), graph.adjacency_offset.end(), graph.adjacency_offset.begin());
    graph.adjacency.resize(graph.adjacency_offset.back());
    graph.adjacency_edge.resize(graph.adjacency_offset.back());
    std::vector<std::uint32_t> fill(graph.adjacency_offset.begin(), graph.adjacency_offset.end() - 1);
    for (std::uint32_t k = 0; k < graph.edges.size(); ++k) {
        const auto& e = graph.edges[k];
        graph.adjacency[fill[e.a]] = e.b, graph.adjacency_edge[fill[e.a]++] = k;
        graph.adjacency[fill[e.b]] = e.a, graph.adjacency_edge[fill[e.b]++] = k;
    }
}

GraphBuild build_graph(CubicalComplex&& collapsed, bool squares_remain, std::vector<std::uint16_t>&& distance,
                       const VoxelGrid& grid, double node_spacing) {
    const PaddedLayout layout = collapsed.layout;
    const LatticeGraph lg = lattice_graph(collapsed, squares_remain);
    std::vector<std::uint8_t>().swap(collapsed.bits);
    GraphBuild out;
    const std::size_t ln = lg.point.size();
    std::vector<glm::ivec3> lcoord(ln);
    std::vector<double> lball(ln);  // voxels
    const std::size_t s[3] = {1, layout.sy, layout.sz};
    for (std::size_t i = 0; i < ln; ++i) {
        const std::size_t p = lg.point[i];
        lcoord[i] = layout.coords(p);
        std::uint16_t m = 0;
        for (int k = 0; k < 8; ++k)
            m = std::max(m, distance[p - ((k & 1) ? s[0] : 0) - ((k & 2) ? s[1] : 0) - ((k & 4) ? s[2] : 0)]);
        lball[i] = double(m) / kDistanceScale;
    }
    std::vector<std::uint16_t>().swap(distance);

    // Resample chains of degree-2 points.
    std::vector<std::uint32_t> final_id(ln, kNoNode), owner(ln, kNoNode);
    std::vector<std::uint8_t> keep(ln, 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out_edges;  // lattice ids of kept endpoints
    auto degree = [&](std::uint32_t i) { return lg.offset[i + 1] - lg.offset[i]; };
    for (std::uint32_t i = 0; i < ln; ++i) keep[i] = degree(i) != 2 || node_spacing == 0.0;
    std::vector<std::uint8_t> edge_done(lg.adj.size(), 0);
    std::unordered_set<std::uint64_t> emitted;
    std::vector<std::uint32_t> chain;
    auto mark_edge = [&](std::uint32_t a, std::uint32_t b) {
        for (std::uint32_t k = lg.offset[a]; k < lg.offset[a + 1]; ++k)
            if (lg.adj[k] == b && !edge_done[k]) {
                edge_done[k] = 1;
                break;
            }
        for (std::uint32_t k = lg.offset[b]; k < lg.offset[b + 1]; ++k)
            if (lg.adj[k] == a && !edge_done[k]) {
                edge_done[k] = 1;
                break;
            }
    };
    auto walk = [&](std::uint32_t start, std::uint32_t k0) {
        chain.assign(1, start);
        std::uint32_t prev = start, cur = lg.adj[k0];
        mark_edge(prev, cur);
        chain.push_back(cur);
        while (!keep[cur] && cur != start) {
            std::uint32_t nxt = kNoNode;
            for (std::uint32_t k = lg.offset[cur]; k < lg.offset[cur + 1]; ++k)
                if (!edge_done[k]) {
                    nxt = lg.adj[k];
                    break;
                }
            if (nxt == kNoNode) break;
            mark_edge(cur, nxt);
            prev = cur, cur = nxt;
            chain.push_back(cur);
        }
        // choose kept interior points about node_spacing * maxball apart (>= 2 voxels)
        const std::size_t m = chain.size();
        std::vector<std::size_t> kept_at{0};
        double acc = 0.0;
        for (std::size_t j = 1; j + 1 < m; ++j) {
            acc += 1.0;
            const double spacing = std::max(2.0, node_spacing * lball[chain[j]]);
            if (acc >= spacing && double(m - 1 - j) >= 1.0) {
                kept_at.push_back(j);
                acc = 0.0;
            }
        }
        const std::uint32_t end = chain.back();
        if (end == start && kept_at.size() < 3 && m >= 4) kept_at = {0, (m - 1) / 3, 2 * (m - 1) / 3};
        if (kept_at.size() == 1 && m >= 3) {
            const std::uint64_t key = (std::uint64_t(std::min(start, end)) << 32) | std::max(start, end);
            if (!emitted.insert(key).second) kept_at.push_back((m - 1) / 2);
        }
        kept_at.push_back(m - 1);
        for (std::size_t j : kept_at) keep[chain[j]] = 1;
        for (std::size_t q = 0; q + 1 < kept_at.size(); ++q) {
            out_edges.emplace_back(chain[kept_at[q]], chain[kept_at[q + 1]]);
            // dropped points belong to the nearer kept end
            for (std::size_t j = kept_at[q] + 1; j < kept_at[q + 1]; ++j)
                owner[chain[j]] = (j - kept_at[q] <= kept_at[q + 1] - j) ? chain[kept_at[q]] : chain[kept_at[q + 1]];
        }
    };
    for (std::uint32_t i = 0; i < ln; ++i)
        if (keep[i])
            for (std::uint32_t k = lg.offset[i]; k < lg.offset[i + 1]; ++k)
                if (!edge_done[k]) walk(i, k);
    for (std::uint32_t i = 0; i < ln; ++i)  // cycles made only of degree-2 points
        for (std::uint32_t k = lg.offset[i]; k < lg.offset[i + 1]; ++k)
            if (!edge_done[k]) {
                keep[i] = 1;
                walk(i, k);
            }
    SkeletonGraph& g = out.graph;
    for (std::uint32_t i = 0; i < ln; ++i)
        if (keep[i]) {
            final_id[i] = g.node_count();
            g.position.push_back(grid.origin + grid.voxel_size * glm::dvec3(lcoord[i]));
            g.maxball.push_back(lball[i] * grid.voxel_size);
        }
    for (auto [a, b] : out_edges) {
        std::uint32_t u = final_id[a], v = final_id[b];
        if (u == v) continue;
        if (u > v) std::swap(u, v);
        g.edges.push_back({u, v, glm::length(g.position[u] - g.position[v])});
    }
    build_adjacency(g);
    out.lattice_node.assign(ln, kNoNode);
    for (std::uint32_t i = 0; i < ln; ++i)
        out.lattice_node[i] = keep[i] ? final_id[i] : owner[i] == kNoNode ? kNoNode : final_id[owner[i]];
    out.lattice_coord = std::move(lcoord);
    return out;
}

}  // namespace skelgi
