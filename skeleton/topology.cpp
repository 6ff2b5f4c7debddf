// Topology counts for docs/method.md steps 4-5 (topology.h).
#include "skeleton/topology.h"

#include <algorithm>
#include <array>
#include <bit>
#include <numeric>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/complex.h"

namespace skelgi {

namespace {

// The grid's rows (fixed y, z) as runs of voxels with the same solid bit, joined by union-find: a
// component count costs the runs, not the voxels times their neighbours.
class RowRuns {
public:
    RowRuns(const VoxelGrid& grid, bool solid) : d_(grid.dims) {
        row_start_.reserve(std::size_t(d_.y) * std::size_t(d_.z) + 1);
        for (int z = 0; z < d_.z; ++z)
            for (int y = 0; y < d_.y; ++y) {
                row_start_.push_back(std::uint32_t(runs_.size()));
                const std::size_t row = grid.index(0, y, z);
                for (int x = 0; x < d_.x;) {
                    if (grid.solid(row + std::size_t(x)) != solid) {
                        ++x;
                        continue;
                    }
                    const int x0 = x;
                    while (x < d_.x && grid.solid(row + std::size_t(x)) == solid) ++x;
                    runs_.push_back(Run{x0, x - 1});
                }
            }
        row_start_.push_back(std::uint32_t(runs_.size()));
        parent_.resize(runs_.size());
        std::iota(parent_.begin(), parent_.end(), 0u);
    }
    // Joins every run of row (y, z) with the runs of row (y + dy, z + dz) it touches: x ranges that
    // overlap, or (grow = 1) that come within one voxel of each other.
    void join_rows(int y, int z, int dy, int dz, int grow) {
        const int y2 = y + dy, z2 = z + dz;
        if (y2 < 0 || z2 < 0 || y2 >= d_.y || z2 >= d_.z) return;
        std::uint32_t i = row_start_[row(y, z)], j = row_start_[row(y2, z2)];
        const std::uint32_t ie = row_start_[row(y, z) + 1], je = row_start_[row(y2, z2) + 1];
        while (i < ie && j < je) {
            if (runs_[j].x1 + grow < runs_[i].x0) ++j;
            else if (runs_[i].x1 + grow < runs_[j].x0) ++i;
            else {
                unite(i, j);
                if (runs_[i].x1 < runs_[j].x1) ++i;
                else ++j;
            }
        }
    }
    // Components; with off_border, only those with no voxel on the grid's outer layer.
    std::int64_t count(bool off_border) {
        std::vector<std::uint8_t> border(runs_.size(), 0);
        if (off_border)
            for (int z = 0; z < d_.z; ++z)
                for (int y = 0; y < d_.y; ++y)
                    for (std::uint32_t i = row_start_[row(y, z)]; i < row_start_[row(y, z) + 1]; ++i)
                        if (z == 0 || y == 0 || z == d_.z - 1 || y == d_.y - 1 || runs_[i].x0 == 0 ||
                            runs_[i].x1 == d_.x - 1)
                            border[find(i)] = 1;
        std::int64_t n = 0;
        for (std::uint32_t i = 0; i < runs_.size(); ++i) n += (find(i) == i && !border[i]) ? 1 : 0;
        return n;
    }
    int rows_y() const { return d_.y; }
    int rows_z() const { return d_.z; }

private:
    struct Run {
        int x0, x1;  // inclusive
    };
    std::size_t row(int y, int z) const { return std::size_t(y) + std::size_t(d_.y) * std::size_t(z); }
    std::uint32_t find(std::uint32_t a) {
        while (parent_[a] != a) a = parent_[a] = parent_[parent_[a]];
        return a;
    }
    void unite(std::uint32_t a, std::uint32_t b) {
        a = find(a), b = find(b);
        if (a != b) parent_[std::max(a, b)] = std::min(a, b);
    }
    glm::ivec3 d_;
    std::vector<Run> runs_;
    std::vector<std::uint32_t> row_start_;
    std::vector<std::uint32_t> parent_;
};

// Components of the void with 26-adjacency (closed unit cubes that share a corner are connected): a run
// touches the runs within one voxel along x in the 8 neighbouring rows (4 of them earlier in the scan).
std::int64_t void_components(const VoxelGrid& grid) {
    RowRuns r(grid, false);
    for (int z = 0; z < r.rows_z(); ++z)
        for (int y = 0; y < r.rows_y(); ++y) {
            r.join_rows(y, z, -1, 0, 1);
            r.join_rows(y, z, -1, -1, 1);
            r.join_rows(y, z, 0, -1, 1);
            r.join_rows(y, z, 1, -1, 1);
        }
    return r.count(false);
}

// Components of the solid (6-adjacency, the dual of 26) that do not touch the grid border: cavities.
std::int64_t void_cavities(const VoxelGrid& grid) {
    RowRuns r(grid, true);
    for (int z = 0; z < r.rows_z(); ++z)
        for (int y = 0; y < r.rows_y(); ++y) {
            r.join_rows(y, z, -1, 0, 0);
            r.join_rows(y, z, 0, -1, 0);
        }
    return r.count(true);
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
    // Each byte's share of chi from a 256-entry table (no popcount per byte: the baseline x86-64 target
    // has no popcount instruction and calls a library routine for it).
    static constexpr auto kShare = [] {
        std::array<std::int8_t, 256> t{};
        for (unsigned b = 0; b < 256; ++b)
            t[b] = std::int8_t(((b & kPoint) ? 1 : 0) - std::popcount(b & unsigned(kEdgeX | kEdgeY | kEdgeZ)) +
                               std::popcount(b & unsigned(kSquareXY | kSquareYZ | kSquareXZ)) - ((b & kCube) ? 1 : 0));
        return t;
    }();
    std::int64_t chi = 0;
    for (std::uint8_t b : c.bits) chi += kShare[b];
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
