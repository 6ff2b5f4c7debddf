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

// Row (y, z) of a grid as bits 0 .. dims.x - 1 of `out` (w words, the bits above dims.x clear): bit x set
// when voxel x is solid (`solid`) or void (!`solid`).
void grid_row(const VoxelGrid& g, int y, int z, bool solid, std::uint64_t* out, std::size_t w) {
    const std::size_t start = g.index(0, y, z), n = std::size_t(g.dims.x), words = g.solid_bits.size();
    for (std::size_t k = 0; k < w; ++k) {
        const std::size_t bit = start + 64 * k;
        std::uint64_t v = 0;
        if (64 * k < n) {
            const std::size_t wi = bit >> 6, sh = bit & 63;
            v = g.solid_bits[wi] >> sh;
            if (sh != 0 && wi + 1 < words) v |= g.solid_bits[wi + 1] << (64 - sh);
            if (!solid) v = ~v;
            const std::size_t left = n - 64 * k;
            if (left < 64) v &= (std::uint64_t(1) << left) - 1;
        }
        out[k] = v;
    }
}

// The first bit at or after `from` that is set (`set`) or clear (!`set`) in w words; w * 64 when none.
int next_bit(const std::uint64_t* bits, std::size_t w, int from, bool set) {
    std::size_t k = std::size_t(from) >> 6;
    if (k >= w) return int(64 * w);
    std::uint64_t m = (set ? bits[k] : ~bits[k]) & (~std::uint64_t(0) << (from & 63));
    while (m == 0) {
        if (++k == w) return int(64 * w);
        m = set ? bits[k] : ~bits[k];
    }
    return int(64 * k) + std::countr_zero(m);
}

// The grid's rows (fixed y, z) as runs of voxels with the same solid bit, joined by union-find: a
// component count costs the runs, not the voxels times their neighbours.
class RowRuns {
public:
    RowRuns(const VoxelGrid& grid, bool solid) : d_(grid.dims) {
        row_start_.reserve(std::size_t(d_.y) * std::size_t(d_.z) + 1);
        const std::size_t w = (std::size_t(d_.x) + 63) / 64;
        std::vector<std::uint64_t> bits(w);
        for (int z = 0; z < d_.z; ++z)
            for (int y = 0; y < d_.y; ++y) {
                row_start_.push_back(std::uint32_t(runs_.size()));
                grid_row(grid, y, z, solid, bits.data(), w);  // a word at a time: the bits above dims.x clear
                for (int x = next_bit(bits.data(), w, 0, true); x < d_.x;) {
                    const int end = std::min(next_bit(bits.data(), w, x, false), d_.x);
                    runs_.push_back(Run{x, end - 1});
                    x = next_bit(bits.data(), w, end, true);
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
    // The run holding voxel (x, y, z); -1 when that voxel is not of the runs' kind.
    std::int64_t run_at(int x, int y, int z) const {
        const auto b = runs_.begin() + row_start_[row(y, z)], e = runs_.begin() + row_start_[row(y, z) + 1];
        const auto it = std::partition_point(b, e, [&](const Run& r) { return r.x1 < x; });
        return (it != e && it->x0 <= x) ? std::int64_t(it - runs_.begin()) : -1;
    }
    std::uint32_t root(std::uint32_t i) { return find(i); }
    std::uint32_t run_count() const { return std::uint32_t(runs_.size()); }
    // f(run, x0, x1, y, z) for every run, row after row.
    template <class F>
    void for_each_run(F&& f) const {
        for (int z = 0; z < d_.z; ++z)
            for (int y = 0; y < d_.y; ++y)
                for (std::uint32_t i = row_start_[row(y, z)]; i < row_start_[row(y, z) + 1]; ++i)
                    f(i, runs_[i].x0, runs_[i].x1, y, z);
    }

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

// The void's runs joined with 26-adjacency (closed unit cubes that share a corner are connected): a run
// touches the runs within one voxel along x in the 8 neighbouring rows (4 of them earlier in the scan).
void join_void_runs(RowRuns& r) {
    for (int z = 0; z < r.rows_z(); ++z)
        for (int y = 0; y < r.rows_y(); ++y) {
            r.join_rows(y, z, -1, 0, 1);
            r.join_rows(y, z, -1, -1, 1);
            r.join_rows(y, z, 0, -1, 1);
            r.join_rows(y, z, 1, -1, 1);
        }
}

std::int64_t void_components(const VoxelGrid& grid) {
    RowRuns r(grid, false);
    join_void_runs(r);
    return r.count(false);
}

// Population count by the parallel bit sums of Hacker's Delight (Warren, section 5-1): the baseline x86-64
// target has no popcount instruction, and std::popcount would call a library routine.
int bit_count(std::uint64_t v) {
    v -= (v >> 1) & 0x5555555555555555ull;
    v = (v & 0x3333333333333333ull) + ((v >> 2) & 0x3333333333333333ull);
    v = (v + (v >> 4)) & 0x0f0f0f0f0f0f0f0full;
    return int((v * 0x0101010101010101ull) >> 56);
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

Topology void_topology(const VoxelGrid& grid) { return void_topology_with_euler(grid, void_euler(grid)); }

std::int64_t void_euler(const VoxelGrid& grid) {
    // A cell of the lattice belongs to the union of the closed void cubes when one of the voxels it
    // bounds is void. Lattice row (y, z), 0 <= y <= dims.y, 0 <= z <= dims.z, sits between voxel rows
    // a = (y-1, z-1), b = (y, z-1), c = (y-1, z) and d = (y, z) (outside the grid: solid); bit x of a
    // row is voxel x, and OR-ing a row with itself shifted up by one gives, at bit x, "voxel x-1 or x":
    //   cubes at x: d;  squares: xy (normal z) b | d, xz (normal y) c | d, yz (normal x) d | d << 1;
    //   edges: along x a | b | c | d, along y (b | d) | << 1, along z (c | d) | << 1;
    //   points: (a | b | c | d) | << 1.
    const glm::ivec3 d = grid.dims;
    if (d.x <= 0 || d.y <= 0 || d.z <= 0) return 0;
    const std::size_t w = (std::size_t(d.x) + 1 + 63) / 64;  // lattice points along x: dims.x + 1
    std::vector<std::uint64_t> rows(std::size_t(d.y) * std::size_t(d.z) * w);
    for (int z = 0; z < d.z; ++z)
        for (int y = 0; y < d.y; ++y) grid_row(grid, y, z, false, &rows[(std::size_t(y) + std::size_t(d.y) * std::size_t(z)) * w], w);
    const std::vector<std::uint64_t> zero(w, 0);
    auto row = [&](int y, int z) {
        return (y < 0 || z < 0 || y >= d.y || z >= d.z) ? zero.data()
                                                        : &rows[(std::size_t(y) + std::size_t(d.y) * std::size_t(z)) * w];
    };
    std::int64_t chi = 0;
    for (int z = 0; z <= d.z; ++z)
        for (int y = 0; y <= d.y; ++y) {
            const std::uint64_t *ra = row(y - 1, z - 1), *rb = row(y, z - 1), *rc = row(y - 1, z), *rd = row(y, z);
            std::uint64_t carry_d = 0, carry_bd = 0, carry_cd = 0, carry_all = 0;  // bit 63 of the word below
            for (std::size_t k = 0; k < w; ++k) {
                const std::uint64_t vd = rd[k], bd = rb[k] | vd, cd = rc[k] | vd, all = ra[k] | bd | cd;
                auto up = [](std::uint64_t v, std::uint64_t& carry) {
                    const std::uint64_t s = v | (v << 1) | carry;
                    carry = v >> 63;
                    return s;
                };
                chi += bit_count(up(all, carry_all));                                              // points
                chi -= bit_count(all) + bit_count(up(bd, carry_bd)) + bit_count(up(cd, carry_cd));  // edges
                chi += bit_count(bd) + bit_count(cd) + bit_count(up(vd, carry_d));                 // squares
                chi -= bit_count(vd);                                                              // cubes
            }
        }
    return chi;
}

namespace {

// void_reached_from into `out`; returns the number of void components the seeds reach.
std::int64_t reach(const VoxelGrid& grid, std::span<const std::size_t> seeds, VoxelGrid& out) {
    RowRuns r(grid, false);
    join_void_runs(r);
    std::vector<std::uint8_t> reached(r.run_count(), 0);
    std::int64_t components = 0;
    const std::size_t wx = std::size_t(grid.dims.x), wy = std::size_t(grid.dims.y);
    for (std::size_t s : seeds) {
        const std::int64_t run = r.run_at(int(s % wx), int((s / wx) % wy), int(s / (wx * wy)));
        if (run < 0) continue;
        std::uint8_t& root = reached[r.root(std::uint32_t(run))];
        components += root == 0 ? 1 : 0;
        root = 1;
    }
    out = grid;
    r.for_each_run([&](std::uint32_t i, int x0, int x1, int y, int z) {
        if (!reached[r.root(i)]) out.set_solid_run(grid.index(x0, y, z), grid.index(x1, y, z));
    });
    return components;
}

}  // namespace

VoxelGrid void_reached_from(const VoxelGrid& grid, std::span<const std::size_t> seeds) {
    VoxelGrid out;
    reach(grid, seeds, out);
    return out;
}

Topology reached_void_topology(const VoxelGrid& grid, std::span<const std::size_t> seeds) {
    VoxelGrid reached;
    Topology t;
    t.components = reach(grid, seeds, reached);  // from the union-find that found them: no second count
    t.euler = void_euler(reached);
    t.cavities = void_cavities(reached);
    t.tunnels = t.components + t.cavities - t.euler;
    return t;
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
