#include "skeleton/merge.h"

#include <algorithm>
#include <numeric>

#include "skeleton/skeleton.h"

namespace skelgi {

std::vector<std::uint32_t> merge_overlapping_nodes(SkeletonGraph& g, double fraction) {
    const std::uint32_t n = g.node_count();
    std::vector<std::uint32_t> parent(n);
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    // Neighbour lists of the merged nodes (indexed by their representative), in input node ids.
    std::vector<std::vector<std::uint32_t>> nbrs(n);
    for (const auto& e : g.edges) nbrs[e.a].push_back(e.b), nbrs[e.b].push_back(e.a);
    auto larger_ball = [&](std::uint32_t a, std::uint32_t b) {
        return g.maxball[a] != g.maxball[b] ? g.maxball[a] > g.maxball[b] : a < b;
    };
    std::vector<std::uint32_t> order(g.edges.size());
    std::iota(order.begin(), order.end(), 0u);
    auto ratio = [&](std::uint32_t k) {
        const auto& e = g.edges[k];
        return e.length / std::max(g.maxball[e.a], g.maxball[e.b]);
    };
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t l, std::uint32_t r) { return ratio(l) < ratio(r); });
    std::vector<std::uint32_t> around_a, around_b;
    for (std::uint32_t k : order) {
        const std::uint32_t a = find(g.edges[k].a), b = find(g.edges[k].b);
        if (a == b) continue;
        if (!(glm::length(g.position[a] - g.position[b]) < fraction * std::max(g.maxball[a], g.maxball[b]))) continue;
        // Merged nodes around a and around b; one edge between them and no common neighbour.
        auto gather = [&](std::uint32_t r, std::vector<std::uint32_t>& out) {
            out.clear();
            for (std::uint32_t x : nbrs[r]) out.push_back(find(x));
            std::sort(out.begin(), out.end());
        };
        gather(a, around_a);
        gather(b, around_b);
        if (std::count(around_a.begin(), around_a.end(), b) != 1) continue;
        around_a.erase(std::unique(around_a.begin(), around_a.end()), around_a.end());
        around_b.erase(std::unique(around_b.begin(), around_b.end()), around_b.end());
        bool common = false;
        for (std::size_t i = 0, j = 0; i < around_a.size() && j < around_b.size();) {
            if (around_a[i] == around_b[j]) {
                if (around_a[i] != a && around_a[i] != b) {
                    common = true;
                    break;
                }
                ++i, ++j;
            } else if (around_a[i] < around_b[j]) {
                ++i;
            } else {
                ++j;
            }
        }
        if (common) continue;
        const std::uint32_t keep = larger_ball(a, b) ? a : b, gone = keep == a ? b : a;
        parent[gone] = keep;
        nbrs[keep].insert(nbrs[keep].end(), nbrs[gone].begin(), nbrs[gone].end());
        std::vector<std::uint32_t>().swap(nbrs[gone]);
        // Drop the edges now inside the merged node so the lists stay the size of its boundary.
        std::erase_if(nbrs[keep], [&](std::uint32_t x) { return find(x) == keep; });
    }
    std::vector<std::uint32_t> remap(n, kNoNode);
    SkeletonGraph out;
    for (std::uint32_t i = 0; i < n; ++i)
        if (find(i) == i) {
            remap[i] = out.node_count();
            out.position.push_back(g.position[i]);
            out.maxball.push_back(g.maxball[i]);
        }
    for (std::uint32_t i = 0; i < n; ++i) remap[i] = remap[find(i)];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    for (const auto& e : g.edges) {
        std::uint32_t u = remap[e.a], v = remap[e.b];
        if (u == v) continue;
        if (u > v) std::swap(u, v);
        pairs.emplace_back(u, v);
    }
    std::sort(pairs.begin(), pairs.end());
    pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
    for (auto [u, v] : pairs) out.edges.push_back({u, v, glm::length(out.position[u] - out.position[v])});
    build_adjacency(out);
    g = std::move(out);
    return remap;
}

}  // namespace skelgi
