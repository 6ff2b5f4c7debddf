// Topology counts for docs/method.md steps 4-5 (topology.h).
#include "skeleton/topology.h"

#include <algorithm>
#include <bit>
#include <numeric>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/complex.h"

namespace skelgi {

namespace {

// Depth-first flood of the components of the voxels whose solid bit is `solid`, each from its lowest
// voxel. for_neighbours(v, push) offers push() the voxel's neighbours; a component counts unless
// counts(v) is false for one of its voxels.
template <class Neighbours, class Counts>
std::int64_t count_components(const VoxelGrid& grid, bool solid, Neighbours&& for_neighbours, Counts&& counts) {
    const glm::ivec3 d = grid.dims;
    std::vector<std::uint64_t> seen((grid.voxel_count() + 63) / 64, 0);
    std::vector<std::uint32_t> stack;
    auto test_and_set = [&](std::size_t i) {
        const std::uint64_t m = std::uint64_t(1) << (i & 63);
        if (seen[i >> 6] & m) return true;
        seen[i >> 6] |= m;
        return false;
    };
    auto push = [&](glm::ivec3 v) {
        if (!grid.inside(v)) return;
        const std::size_t j = grid.index(v.x, v.y, v.z);
        if (grid.solid(j) != solid || test_and_set(j)) return;
        stack.push_back(std::uint32_t(j));
    };
    std::int64_t components = 0;
    for (std::size_t start = 0; start < grid.voxel_count(); ++start) {
        if (grid.solid(start) != solid || test_and_set(start)) continue;
        bool counted = true;
        stack.assign(1, std::uint32_t(start));
        while (!stack.empty()) {
            const std::size_t q = stack.back();
            stack.pop_back();
            const glm::ivec3 v(int(q % std::size_t(d.x)), int((q / std::size_t(d.x)) % std::size_t(d.y)),
                               int(q / (std::size_t(d.x) * std::size_t(d.y))));
            if (!counts(v)) counted = false;
            for_neighbours(v, push);
        }
        if (counted) ++components;
    }
    return components;
}

// Components of the void with 26-adjacency (closed unit cubes that share a corner are connected).
std::int64_t void_components(const VoxelGrid& grid) {
    auto neighbours26 = [](glm::ivec3 v, auto&& push) {
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) push(glm::ivec3(v.x + dx, v.y + dy, v.z + dz));
    };
    return count_components(grid, false, neighbours26, [](glm::ivec3) { return true; });
}

// Components of the solid (6-adjacency, the dual of 26) that do not touch the grid border: cavities.
std::int64_t void_cavities(const VoxelGrid& grid) {
    const glm::ivec3 d = grid.dims;
    auto neighbours6 = [](glm::ivec3 v, auto&& push) {
        const int x = v.x, y = v.y, z = v.z;
        const glm::ivec3 nb[6] = {{x - 1, y, z}, {x + 1, y, z}, {x, y - 1, z},
                                  {x, y + 1, z}, {x, y, z - 1}, {x, y, z + 1}};
        for (const glm::ivec3& w : nb) push(w);
    };
    auto off_border = [&](glm::ivec3 v) {
        return !(v.x == 0 || v.y == 0 || v.z == 0 || v.x == d.x - 1 || v.y == d.y - 1 || v.z == d.z - 1);
    };
    return count_components(grid, true, neighbours6, off_border);
}

}  // namespace

Topology void_topology_with_euler(const VoxelGrid& grid, std::int64_t euler) {
    Topology t;
    t.euler = euler;
    t.components = void_components(grid);
    t.cavities = void_cavities(grid);
    t.tunnels = t.components + t.cavities - t.euler;
    return t;
}

Topology void_topology(const VoxelGrid& grid) {
    return void_topology_with_euler(grid, euler_characteristic(void_complex(grid)));
}

std::int64_t euler_characteristic(const CubicalComplex& c) {
    std::int64_t chi = 0;
    for (std::uint8_t b : c.bits) {
        chi += (b & kPoint) ? 1 : 0;
        chi -= std::popcount(unsigned(b & (kEdgeX | kEdgeY | kEdgeZ)));
        chi += std::popcount(unsigned(b & (kSquareXY | kSquareYZ | kSquareXZ)));
        chi -= (b & kCube) ? 1 : 0;
    }
    return chi;
}

Topology complex_topology(const CubicalComplex& c) {
    Topology t;
    t.euler = euler_characteristic(c);
    // b0: union-find over the present points, compacted.
    std::vector<std::size_t> points;
    bool has_squares = false;
    for (std::size_t p = 0; p < c.bits.size(); ++p) {
        if (c.bits[p] & kPoint) points.push_back(p);
        if (c.bits[p] & (kSquareXY | kSquareYZ | kSquareXZ)) has_squares = true;
    }
    std::vector<std::uint32_t> parent(points.size());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    auto id_of = [&](std::size_t p) {
        return std::uint32_t(std::lower_bound(points.begin(), points.end(), p) - points.begin());
    };
    const std::size_t s[3] = {1, c.layout.sy, c.layout.sz};
    for (std::size_t i = 0; i < points.size(); ++i)
        for (int a = 0; a < 3; ++a)
            if (c.bits[points[i]] & edge_bit(a)) {
                const std::uint32_t u = find(std::uint32_t(i)), v = find(id_of(points[i] + s[a]));
                if (u != v) parent[u] = v;
            }
    for (std::size_t i = 0; i < points.size(); ++i) t.components += find(std::uint32_t(i)) == i ? 1 : 0;
    // b2: bounded components of R^3 minus the complex. Open cells of the doubled lattice, one extra layer
    // of outside cells around it; cells are adjacent when one is a facet of the other (6-neighbours).
    if (has_squares) {
        const glm::ivec3 lat = c.layout.dims - 2;  // lattice points per axis: voxels + 1
        const glm::ivec3 dd = 2 * lat + 1;          // doubled coords -1 .. 2 * lat - 1, shifted by 1
        const std::size_t total = std::size_t(dd.x) * std::size_t(dd.y) * std::size_t(dd.z);
        std::vector<std::uint64_t> seen((total + 63) / 64, 0);
        auto in_complex = [&](int i, int j, int k) {
            i -= 1, j -= 1, k -= 1;
            if (i < 0 || j < 0 || k < 0 || i > 2 * (lat.x - 1) || j > 2 * (lat.y - 1) || k > 2 * (lat.z - 1))
                return false;
            const int ox = i & 1, oy = j & 1, oz = k & 1;
            std::uint8_t bit;
            const int code = ox | (oy << 1) | (oz << 2);
            switch (code) {
                case 0: bit = kPoint; break;
                case 1: bit = kEdgeX; break;
                case 2: bit = kEdgeY; break;
                case 4: bit = kEdgeZ; break;
                case 3: bit = kSquareXY; break;
                case 6: bit = kSquareYZ; break;
                case 5: bit = kSquareXZ; break;
                default: bit = kCube; break;
            }
            return (c.bits[c.layout.index(i >> 1, j >> 1, k >> 1)] & bit) != 0;
        };
        std::int64_t comps = 0;
        std::vector<std::size_t> stack;
        for (std::size_t start = 0; start < total; ++start) {
            if ((seen[start >> 6] >> (start & 63)) & 1) continue;
            const int sx = int(start % std::size_t(dd.x)), sy = int((start / std::size_t(dd.x)) % std::size_t(dd.y)),
                      sz = int(start / (std::size_t(dd.x) * std::size_t(dd.y)));
            if (in_complex(sx, sy, sz)) continue;
            ++comps;
            seen[start >> 6] |= std::uint64_t(1) << (start & 63);
            stack.assign(1, start);
            while (!stack.empty()) {
                const std::size_t q = stack.back();
                stack.pop_back();
                const int qx = int(q % std::size_t(dd.x)), qy = int((q / std::size_t(dd.x)) % std::size_t(dd.y)),
                          qz = int(q / (std::size_t(dd.x) * std::size_t(dd.y)));
                const int nb[6][3] = {{qx - 1, qy, qz}, {qx + 1, qy, qz}, {qx, qy - 1, qz},
                                      {qx, qy + 1, qz}, {qx, qy, qz - 1}, {qx, qy, qz + 1}};
                for (const auto& m : nb) {
                    if (m[0] < 0 || m[1] < 0 || m[2] < 0 || m[0] >= dd.x || m[1] >= dd.y || m[2] >= dd.z) continue;
                    const std::size_t j = std::size_t(m[0]) + std::size_t(dd.x) * (std::size_t(m[1]) + std::size_t(dd.y) * std::size_t(m[2]));
                    if ((seen[j >> 6] >> (j & 63)) & 1) continue;
                    if (in_complex(m[0], m[1], m[2])) continue;
                    seen[j >> 6] |= std::uint64_t(1) << (j & 63);
                    stack.push_back(j);
                }
            }
        }
        t.cavities = comps - 1;  // the component of the outside layer is unbounded
    }
    t.tunnels = t.components + t.cavities - t.euler;
    return t;
}

GraphTopology graph_topology(const SkeletonGraph& g) {
    GraphTopology t;
    std::vector<std::uint32_t> parent(g.node_count());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](std::uint32_t a) {
        while (parent[a] != a) a = parent[a] = parent[parent[a]];
        return a;
    };
    for (const auto& e : g.edges) parent[find(e.a)] = find(e.b);
    for (std::uint32_t i = 0; i < g.node_count(); ++i) {
        t.components += find(i) == i ? 1 : 0;
        t.endpoints += (g.adjacency_offset[i + 1] - g.adjacency_offset[i]) == 1 ? 1 : 0;
    }
    t.cycles = std::int64_t(g.edges.size()) - std::int64_t(g.node_count()) + std::int64_t(t.components);
    return t;
}

}  // namespace skelgi
