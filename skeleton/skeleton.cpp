#include "skeleton/skeleton.h"

#include <algorithm>
#include <bit>
#include <chrono>
#include <cmath>
#include <numeric>
#include <string>
#include <unordered_set>

#include "skeleton/complex.h"
#include "skeleton/distance.h"
#include "skeleton/merge.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace skelgi {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

struct Flood {
    std::vector<std::uint64_t> seen;
    std::vector<std::uint32_t> stack;
    bool test_and_set(std::size_t i) {
        const std::uint64_t m = std::uint64_t(1) << (i & 63);
        if (seen[i >> 6] & m) return true;
        seen[i >> 6] |= m;
        return false;
    }
};

// Components of the void with 26-adjacency (closed unit cubes that share a corner are connected).
std::int64_t void_components(const VoxelGrid& grid) {
    const glm::ivec3 d = grid.dims;
    Flood f;
    f.seen.assign((grid.voxel_count() + 63) / 64, 0);
    std::int64_t comps = 0;
    for (std::size_t start = 0; start < grid.voxel_count(); ++start) {
        if (grid.solid(start) || f.test_and_set(start)) continue;
        ++comps;
        f.stack.assign(1, std::uint32_t(start));
        while (!f.stack.empty()) {
            const std::size_t q = f.stack.back();
            f.stack.pop_back();
            const int x = int(q % std::size_t(d.x)), y = int((q / std::size_t(d.x)) % std::size_t(d.y)),
                      z = int(q / (std::size_t(d.x) * std::size_t(d.y)));
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const glm::ivec3 v(x + dx, y + dy, z + dz);
                        if (!grid.inside(v)) continue;
                        const std::size_t j = grid.index(v.x, v.y, v.z);
                        if (grid.solid(j) || f.test_and_set(j)) continue;
                        f.stack.push_back(std::uint32_t(j));
                    }
        }
    }
    return comps;
}

// Components of the solid (6-adjacency, the dual of 26) that do not touch the grid border: cavities.
std::int64_t void_cavities(const VoxelGrid& grid) {
    const glm::ivec3 d = grid.dims;
    Flood f;
    f.seen.assign((grid.voxel_count() + 63) / 64, 0);
    std::int64_t cavities = 0;
    for (std::size_t start = 0; start < grid.voxel_count(); ++start) {
        if (!grid.solid(start) || f.test_and_set(start)) continue;
        bool border = false;
        f.stack.assign(1, std::uint32_t(start));
        while (!f.stack.empty()) {
            const std::size_t q = f.stack.back();
            f.stack.pop_back();
            const int x = int(q % std::size_t(d.x)), y = int((q / std::size_t(d.x)) % std::size_t(d.y)),
                      z = int(q / (std::size_t(d.x) * std::size_t(d.y)));
            if (x == 0 || y == 0 || z == 0 || x == d.x - 1 || y == d.y - 1 || z == d.z - 1) border = true;
            const glm::ivec3 nb[6] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                                      {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
            for (const glm::ivec3& v : nb) {
                if (!grid.inside(v)) continue;
                const std::size_t j = grid.index(v.x, v.y, v.z);
                if (!grid.solid(j) || f.test_and_set(j)) continue;
                f.stack.push_back(std::uint32_t(j));
            }
        }
        if (!border) ++cavities;
    }
    return cavities;
}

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
    auto square_bit_of = [](int n) -> std::uint8_t { return n == 0 ? kSquareYZ : n == 1 ? kSquareXZ : kSquareXY; };
    // A square with normal n anchored at q contains p when q = p minus any of its two spanning axes.
    auto in_square_point = [&](std::size_t p) {
        for (int n = 0; n < 3; ++n) {
            const std::uint8_t sb = square_bit_of(n);
            const std::size_t u = s[(n + 1) % 3], v = s[(n + 2) % 3];
            if ((c.bits[p] & sb) || (c.bits[p - u] & sb) || (c.bits[p - v] & sb) || (c.bits[p - u - v] & sb))
                return true;
        }
        return false;
    };
    auto in_square_edge = [&](std::size_t p, int a) {
        const int b = (a + 1) % 3, cc = (a + 2) % 3;
        // squares with normal c at p, p - s[b]; with normal b at p, p - s[c]
        const std::uint8_t nb_c = cc == 0 ? kSquareYZ : cc == 1 ? kSquareXZ : kSquareXY;
        const std::uint8_t nb_b = b == 0 ? kSquareYZ : b == 1 ? kSquareXZ : kSquareXY;
        return (c.bits[p] & nb_c) || (c.bits[p - s[b]] & nb_c) || (c.bits[p] & nb_b) || (c.bits[p - s[cc]] & nb_b);
    };
    LatticeGraph g;
    for (std::size_t p = 0; p < c.bits.size(); ++p)
        if ((c.bits[p] & kPoint) && !(squares_remain && in_square_point(p))) g.point.push_back(p);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> edges;
    for (std::uint32_t i = 0; i < g.point.size(); ++i)
        for (int a = 0; a < 3; ++a) {
            const std::size_t p = g.point[i];
            if (!(c.bits[p] & std::uint8_t(kEdgeX << a))) continue;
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

Topology void_topology(const VoxelGrid& grid) {
    Topology t;
    t.euler = euler_characteristic(void_complex(grid));
    t.components = void_components(grid);
    t.cavities = void_cavities(grid);
    t.tunnels = t.components + t.cavities - t.euler;
    return t;
}

Result<Skeleton> build_skeleton(const VoxelGrid& grid, const SkeletonOptions& options) {
    const auto t_total = Clock::now();
    const glm::ivec3 dims = grid.dims;
    if (dims.x < 1 || dims.y < 1 || dims.z < 1 || grid.solid_bits.size() != (grid.voxel_count() + 63) / 64 ||
        !(grid.voxel_size > 0.0) || !std::isfinite(grid.voxel_size))
        return make_error("skeleton: the voxel grid is malformed (dimensions, voxel size or bit storage)");
    const PaddedLayout layout(dims);
    if (layout.size() * 8 >= (std::size_t(1) << 32))
        return make_error("skeleton: grid of " + std::to_string(grid.voxel_count()) +
                          " voxels is too large for 32-bit face ids");
    if (!(options.lifespan_scale >= 0.0) || !(options.node_spacing >= 0.0) || !std::isfinite(options.lifespan_scale) ||
        !std::isfinite(options.node_spacing))
        return make_error("skeleton: lifespan_scale and node_spacing must be finite and >= 0");
    if (!(options.merge_fraction >= 0.0) || !std::isfinite(options.merge_fraction))
        return make_error("skeleton: merge_fraction must be finite and >= 0 (0: no merging)");
    std::size_t solid = 0;
    for (std::uint64_t w : grid.solid_bits) solid += std::size_t(std::popcount(w));
    // bits past the last voxel are never set by the voxelizer; count only real voxels
    if (solid == 0) return make_error("skeleton: the grid has no solid voxel (no geometry inside it)");
    if (solid >= grid.voxel_count()) return make_error("skeleton: the grid has no void voxel (every voxel is solid)");

    Skeleton sk;
    sk.stats.void_voxels = grid.voxel_count() - solid;
    const std::size_t n = grid.voxel_count();
    std::size_t peak = 0;

    // Distance map (exact squared), maximal balls, then 16-bit fixed point in the padded layout.
    auto t0 = Clock::now();
    std::vector<std::uint16_t> dist(layout.size(), 0), open;
    {
        std::vector<std::uint32_t> d2 = squared_distance_map(grid);
        std::uint32_t max_d2 = 0;
        for (std::uint32_t v : d2) max_d2 = std::max(max_d2, v);
        if (std::sqrt(double(max_d2)) * kDistanceScale > 65535.0)
            return make_error("skeleton: distances over 2047 voxels do not fit the 16-bit maps (grid too large)");
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) {
                    const std::uint32_t v = d2[grid.index(x, y, z)];
                    dist[layout.index(x, y, z)] = std::uint16_t(std::lround(std::sqrt(double(v)) * kDistanceScale));
                }
        sk.timings.distance = ms_since(t0);
        t0 = Clock::now();
        BallCentres centres = maximal_ball_centres(grid, d2);
        peak = std::max(peak, 4 * n + 2 * layout.size() + 4 * centres.size());
        std::vector<std::uint32_t>().swap(d2);  // the centres carry the squared radii the rest needs
        // Two linear-time lower bounds of the opening, the larger kept: the power-diagram ball and the
        // flood of maximal balls (skeleton/distance.h).
        std::vector<std::uint16_t> power;
        power_opening(grid, centres, power);
        peak = std::max(peak, 2 * layout.size() + (max_d2 <= 0xFFFFu ? 4 : 6) * n + 4 * centres.size());
        for (std::uint32_t& i : centres.index) {  // voxel indices -> padded layout
            const int x = int(i % std::uint32_t(dims.x)), y = int((i / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                      z = int(i / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
            i = std::uint32_t(layout.index(x, y, z));
        }
        VoxelGrid padded;  // opening_map floods in whatever layout its grid argument describes
        padded.dims = layout.dims;
        open = opening_map(padded, dist, centres, options.opening_pass_through);
        peak = std::max(peak, 2 * n + 4 * layout.size() + 4 * centres.size() +
                                  (options.opening_pass_through > 0 ? 2 * layout.size() : 0));
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) {
                    std::uint16_t& o = open[layout.index(x, y, z)];
                    o = std::max(o, power[grid.index(x, y, z)]);
                }
    }
    sk.timings.opening = ms_since(t0);

    // Collapse.
    t0 = Clock::now();
    CubicalComplex cx = void_complex(grid);
    sk.stats.void_topology.euler = euler_characteristic(cx);
    const CollapseResult cr = collapse(cx, dist, open, options);
    sk.timings.collapse = ms_since(t0);
    peak = std::max(peak, 4 * layout.size() + cx.bits.size() + cr.working_bytes);
    sk.stats.punched = cr.punched;
    sk.stats.remaining_squares = cr.remaining_squares;
    sk.stats.protected_edges = cr.protected_edges;

    // Graph.
    t0 = Clock::now();
    const LatticeGraph lg = lattice_graph(cx, cr.remaining_squares > 0);
    sk.stats.complex_topology = complex_topology(cx);
    std::vector<std::uint8_t>().swap(cx.bits);
    const std::size_t ln = lg.point.size();
    sk.stats.lattice_nodes = ln;
    std::vector<glm::ivec3> lcoord(ln);
    std::vector<double> lball(ln);  // voxels
    const std::size_t s[3] = {1, layout.sy, layout.sz};
    for (std::size_t i = 0; i < ln; ++i) {
        const std::size_t p = lg.point[i];
        lcoord[i] = layout.coords(p);
        std::uint16_t m = 0;
        for (int k = 0; k < 8; ++k)
            m = std::max(m, dist[p - ((k & 1) ? s[0] : 0) - ((k & 2) ? s[1] : 0) - ((k & 4) ? s[2] : 0)]);
        lball[i] = double(m) / kDistanceScale;
    }
    if (options.keep_fields) {
        sk.distance.assign(n, 0.f);
        sk.opening.assign(n, 0.f);
        for (int z = 0; z < dims.z; ++z)
            for (int y = 0; y < dims.y; ++y)
                for (int x = 0; x < dims.x; ++x) {
                    const std::size_t p = layout.index(x, y, z), i = grid.index(x, y, z);
                    sk.distance[i] = float(double(dist[p]) / kDistanceScale);
                    sk.opening[i] = float(double(open[p]) / kDistanceScale);
                }
    }
    std::vector<std::uint16_t>().swap(dist);
    std::vector<std::uint16_t>().swap(open);

    // Resample chains of degree-2 points.
    std::vector<std::uint32_t> final_id(ln, kNoNode), owner(ln, kNoNode);
    std::vector<std::uint8_t> keep(ln, 0);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> out_edges;  // lattice ids of kept endpoints
    auto degree = [&](std::uint32_t i) { return lg.offset[i + 1] - lg.offset[i]; };
    for (std::uint32_t i = 0; i < ln; ++i) keep[i] = degree(i) != 2 || options.node_spacing == 0.0;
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
            const double spacing = std::max(2.0, options.node_spacing * lball[chain[j]]);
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
    SkeletonGraph& g = sk.graph;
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
    std::vector<std::uint32_t> merged_id;  // input node -> merged node, empty when not merging
    if (options.merge_fraction > 0.0) {
        const std::uint32_t before = g.node_count();
        merged_id = merge_overlapping_nodes(g, options.merge_fraction);
        sk.stats.merged_nodes = before - g.node_count();
    }
    sk.timings.graph = ms_since(t0);

    // Void topology from the grid (components, cavities) and the complex before collapse (chi); its
    // floods run here, once the collapse's per-point arrays are gone, so their stacks add to less.
    sk.stats.void_topology.components = void_components(grid);
    sk.stats.void_topology.cavities = void_cavities(grid);
    sk.stats.void_topology.tunnels =
        sk.stats.void_topology.components + sk.stats.void_topology.cavities - sk.stats.void_topology.euler;

    // Graph statistics.
    {
        std::vector<std::uint32_t> parent(g.node_count());
        std::iota(parent.begin(), parent.end(), 0u);
        auto find = [&](std::uint32_t a) {
            while (parent[a] != a) a = parent[a] = parent[parent[a]];
            return a;
        };
        for (const auto& e : g.edges) parent[find(e.a)] = find(e.b);
        for (std::uint32_t i = 0; i < g.node_count(); ++i) {
            sk.stats.graph_components += find(i) == i ? 1 : 0;
            sk.stats.endpoints += (g.adjacency_offset[i + 1] - g.adjacency_offset[i]) == 1 ? 1 : 0;
        }
        sk.stats.graph_cycles =
            std::int64_t(g.edges.size()) - std::int64_t(g.node_count()) + std::int64_t(sk.stats.graph_components);
    }

    // Voxel -> node map: multi-source breadth-first search through the void (26-adjacency), seeded by
    // the void voxels around every lattice node.
    t0 = Clock::now();
    std::vector<std::uint32_t> label(n, kNoNode);
    std::vector<std::uint32_t> frontier, next;
    for (std::uint32_t i = 0; i < ln; ++i) {
        std::uint32_t node = keep[i] ? final_id[i] : owner[i] == kNoNode ? kNoNode : final_id[owner[i]];
        if (node == kNoNode) continue;
        if (!merged_id.empty()) node = merged_id[node];
        for (int k = 0; k < 8; ++k) {
            const glm::ivec3 v = lcoord[i] - glm::ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
            if (!grid.inside(v)) continue;
            const std::size_t j = grid.index(v.x, v.y, v.z);
            if (grid.solid(j) || label[j] != kNoNode) continue;
            label[j] = node;
            frontier.push_back(std::uint32_t(j));
        }
    }
    while (!frontier.empty()) {
        next.clear();
        for (std::uint32_t q : frontier) {
            const int x = int(q % std::uint32_t(dims.x)), y = int((q / std::uint32_t(dims.x)) % std::uint32_t(dims.y)),
                      z = int(q / (std::uint32_t(dims.x) * std::uint32_t(dims.y)));
            const bool interior = x > 0 && y > 0 && z > 0 && x + 1 < dims.x && y + 1 < dims.y && z + 1 < dims.z;
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        if (!interior && !grid.inside(glm::ivec3(x + dx, y + dy, z + dz))) continue;
                        const std::size_t j = grid.index(x + dx, y + dy, z + dz);
                        if (label[j] != kNoNode || grid.solid(j)) continue;
                        label[j] = label[q];
                        next.push_back(std::uint32_t(j));
                    }
        }
        frontier.swap(next);
    }
    peak = std::max(peak, 4 * n + n + 8 * ln);
    VoxelNodeMap& map = sk.map;
    map.dims = dims;
    map.block_dims = (dims + VoxelNodeMap::kBlock - 1) / VoxelNodeMap::kBlock;
    map.palette_index.assign(n, VoxelNodeMap::kNoPaletteEntry);
    const std::size_t blocks = std::size_t(map.block_dims.x) * std::size_t(map.block_dims.y) * std::size_t(map.block_dims.z);
    map.palette_offset.assign(blocks + 1, 0);
    std::vector<std::uint32_t> local;
    std::size_t b = 0;
    for (int bz = 0; bz < map.block_dims.z; ++bz)
        for (int by = 0; by < map.block_dims.y; ++by)
            for (int bx = 0; bx < map.block_dims.x; ++bx, ++b) {
                map.palette_offset[b] = std::uint32_t(map.palette.size());
                local.clear();
                for (int z = bz * 4; z < std::min(dims.z, bz * 4 + 4); ++z)
                    for (int y = by * 4; y < std::min(dims.y, by * 4 + 4); ++y)
                        for (int x = bx * 4; x < std::min(dims.x, bx * 4 + 4); ++x) {
                            const std::size_t i = grid.index(x, y, z);
                            const std::uint32_t node = label[i];
                            if (node == kNoNode) {
                                if (!grid.solid(i)) ++sk.stats.unmapped_void_voxels;
                                continue;
                            }
                            auto it = std::find(local.begin(), local.end(), node);
                            if (it == local.end()) {
                                local.push_back(node);
                                it = local.end() - 1;
                            }
                            map.palette_index[i] = std::uint8_t(it - local.begin());
                        }
                map.palette.insert(map.palette.end(), local.begin(), local.end());
            }
    map.palette_offset[blocks] = std::uint32_t(map.palette.size());
    std::vector<std::uint32_t>().swap(label);
    sk.timings.mapping = ms_since(t0);

    sk.memory.grid = grid.solid_bits.size() * 8;
    sk.memory.skeleton = map.memory_bytes() + g.position.size() * (sizeof(glm::dvec3) + sizeof(double)) +
                         g.edges.size() * sizeof(SkeletonGraph::Edge) +
                         4 * (g.adjacency_offset.size() + g.adjacency.size() + g.adjacency_edge.size());
    sk.memory.peak_estimate = peak + sk.memory.grid;
#if defined(__GLIBC__)
    // The phases' freed arrays sit in the C heap in pieces the allocator keeps (measured: RSS 66 MiB above
    // the 20 MiB result at 256^3); hand them back so what stays resident is the result.
    malloc_trim(0);
#endif
    sk.timings.total = ms_since(t_total);
    return sk;
}

std::uint32_t node_for_surface_point(const VoxelGrid& grid, const VoxelNodeMap& map, glm::dvec3 p, glm::dvec3 n) {
    if (map.palette_index.empty() || grid.voxel_size <= 0.0) return kNoNode;
    const double len = glm::length(n);
    const glm::dvec3 dir = (len > 0.0 && std::isfinite(len)) ? n / len : glm::dvec3(0.0);
    auto lookup = [&](glm::ivec3 v) -> std::uint32_t {
        if (!grid.inside(v)) return kNoNode;
        const std::size_t i = grid.index(v.x, v.y, v.z);
        return grid.solid(i) ? kNoNode : map.node_at(v.x, v.y, v.z);
    };
    for (int k = 0; k <= 16; ++k) {
        const std::uint32_t node = lookup(grid.voxel_of(p + dir * (0.25 * double(k) * grid.voxel_size)));
        if (node != kNoNode) return node;
    }
    // Fallback (grazing normals, thick walls): nearest voxel centre with a node within 3 voxels, on the
    // normal's side of the surface.
    const glm::ivec3 c = grid.voxel_of(p);
    std::uint32_t best = kNoNode;
    double best_d = 1e300;
    for (int dz = -3; dz <= 3; ++dz)
        for (int dy = -3; dy <= 3; ++dy)
            for (int dx = -3; dx <= 3; ++dx) {
                const glm::ivec3 v = c + glm::ivec3(dx, dy, dz);
                const glm::dvec3 w = grid.voxel_center(v) - p;
                if (glm::dot(w, dir) < 0.0) continue;
                const std::uint32_t node = lookup(v);
                if (node == kNoNode) continue;
                const double d = glm::dot(w, w);
                if (d < best_d) best_d = d, best = node;
            }
    return best;
}

}  // namespace skelgi
