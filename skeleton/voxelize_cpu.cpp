#include "skeleton/voxelize_cpu.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace skelgi {

namespace {

bool finite(glm::dvec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

std::string mib(std::size_t bytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / (1024.0 * 1024.0));
    return buf;
}

// Projections of the three vertices on an axis, against the box radius r.
bool separated(double a, double b, double c, double r) {
    const double lo = std::min(a, std::min(b, c));
    const double hi = std::max(a, std::max(b, c));
    return lo > r || hi < -r;
}

// Rows of at least this many voxels (less one) are bounded (bound_row) before their voxels are tested:
// below it the ten bounds per row cost more than the tests they save (the 122 892 small triangles of
// builtin:atrium?detail=7 voxelized 1.7x slower with every row bounded).
constexpr int kRowVoxels = 8;

// Rows of voxel centres c along grid axis `run`, the other two coordinates of c fixed at c1 (axis o1) and
// c2 (axis o2). Along a row, a separating axis A's projections A . (p_k - c) all move with slope -A[run].
struct RowAxes {
    int run, o1, o2;
};

// One separating axis along one row: narrows `outer` to the x whose voxels could pass it and `inner` to
// the x whose voxels surely pass it, over the projections of the vertices in [k0, k1] (the plane test
// projects vertex 0 only; the edge tests all three: "not separated" means min <= r and max >= -r). Both
// ends are moved by a bound on the rounding of the exact test's projections and of this computation (a
// few ulps of |A|_1 times the coordinates' size `size` per operation, taken 64 times over) plus a voxel:
// outward for `outer`, inward for `inner`. An axis that does not move along the row (A[run] = 0) is left
// to the exact test; one whose bounds overflow leaves `outer` alone and empties `inner`.
void bound_row(const glm::dvec3 (&p)[3], int k0, int k1, glm::dvec3 axis, double r, RowAxes ax, double c1, double c2,
               double size, double (&outer)[2], double (&inner)[2]) {
    const double s = axis[ax.run];
    if (s == 0.0) return;
    double lo = 0.0, hi = 0.0;
    for (int k = k0; k <= k1; ++k) {
        const double b = s * p[k][ax.run] + axis[ax.o1] * (p[k][ax.o1] - c1) + axis[ax.o2] * (p[k][ax.o2] - c2);
        lo = k == k0 ? b : std::min(lo, b);
        hi = k == k0 ? b : std::max(hi, b);
    }
    // In exact arithmetic the test passes for x + 0.5 between (lo - r) / s and (hi + r) / s.
    const double t1 = (lo - r) / s - 0.5, t2 = (hi + r) / s - 0.5;
    const double a1 = std::abs(axis.x) + std::abs(axis.y) + std::abs(axis.z);
    const double margin = 1.0 + 64.0 * std::numeric_limits<double>::epsilon() * size * (a1 / std::abs(s) + 1.0);
    const double l = std::floor(std::min(t1, t2) - margin), u = std::ceil(std::max(t1, t2) + margin);
    const double il = std::ceil(std::min(t1, t2) + margin), iu = std::floor(std::max(t1, t2) - margin);
    if (!std::isfinite(l) || !std::isfinite(u) || !std::isfinite(il) || !std::isfinite(iu)) {
        inner[0] = 1.0, inner[1] = 0.0;
        return;
    }
    outer[0] = std::max(outer[0], l), outer[1] = std::min(outer[1], u);
    inner[0] = std::max(inner[0], il), inner[1] = std::min(inner[1], iu);
}

// Bits [lo, hi] of a row of the grid along `run` set (a word at a time where the row runs along x).
void mark_run(VoxelGrid& grid, RowAxes ax, glm::ivec3 v, int lo, int hi) {
    if (ax.run == 0) {
        grid.set_solid_run(grid.index(lo, v.y, v.z), grid.index(hi, v.y, v.z));
        return;
    }
    for (v[ax.run] = lo; v[ax.run] <= hi; ++v[ax.run]) grid.set_solid(grid.index(v.x, v.y, v.z));
}

}  // namespace

std::size_t estimated_build_bytes(glm::ivec3 dims) {
    const std::size_t n = std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z);
    const std::size_t lattice = std::size_t(dims.x + 1) * std::size_t(dims.y + 1) * std::size_t(dims.z + 1);
    // Largest phase: squared distances (4 B/voxel) converted to 16-bit distances (2 B) while both live,
    // or the collapse (16-bit distance + opening and 1 B per lattice point); plus the solid bits.
    return std::max(6 * n, 4 * n + lattice) + n / 8 + 1;
}

Result<VoxelGrid> make_grid(const Aabb& b, int res, std::size_t memory_budget_bytes) {
    if (b.empty() || !finite(b.min) || !finite(b.max))
        return make_error("grid: the scene has no finite bounds (no geometry and no light)");
    if (res < 4)
        return make_error("grid: resolution " + std::to_string(res) +
                          " is too small (need at least 4: one voxel of void margin on each side)");
    const glm::dvec3 extent = b.max - b.min;
    const double longest = std::max(extent.x, std::max(extent.y, extent.z));
    if (!(longest > 0.0)) return make_error("grid: the scene bounds have zero size");
    VoxelGrid grid;
    grid.voxel_size = longest / double(res - 3);
    if (!(grid.voxel_size > 0.0) || !std::isfinite(grid.voxel_size))
        return make_error("grid: voxel size underflows for a scene " + std::to_string(longest) + " wide");
    for (int a = 0; a < 3; ++a) {
        double cells = std::floor(extent[a] / grid.voxel_size);
        if (extent[a] == longest) cells = double(res - 3);
        const int d = int(std::min(cells, double(res - 3))) + 3;
        grid.dims[a] = d;
        const double center = 0.5 * (b.min[a] + b.max[a]);
        grid.origin[a] = center - 0.5 * double(d) * grid.voxel_size;
    }
    const double voxels = double(grid.dims.x) * double(grid.dims.y) * double(grid.dims.z);
    if (voxels > double(std::numeric_limits<std::int32_t>::max())) {
        // Name the memory it would take too, so that a refused resolution (2048) says how many bytes it needs.
        const std::string need = voxels < 0x1p60 ? std::to_string(estimated_build_bytes(grid.dims)) + " bytes (" +
                                                       mib(estimated_build_bytes(grid.dims)) + ")"
                                                 : std::string("more than 2^63 bytes");
        return make_error("grid: resolution " + std::to_string(res) + " (" + std::to_string(grid.dims.x) + "x" +
                          std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) +
                          " voxels) is more than 2^31 voxels, the grid limit; it would need " + need + " to build");
    }
    const std::size_t need = estimated_build_bytes(grid.dims);
    if (need > memory_budget_bytes)
        return make_error("grid: resolution " + std::to_string(res) + " (" + std::to_string(grid.dims.x) + "x" +
                          std::to_string(grid.dims.y) + "x" + std::to_string(grid.dims.z) + ") needs " +
                          std::to_string(need) + " bytes (" + mib(need) + ") to build, over the budget of " +
                          std::to_string(memory_budget_bytes) + " bytes (" + mib(memory_budget_bytes) + ")");
    grid.solid_bits.assign((grid.voxel_count() + 63) / 64, 0);
    return grid;
}

std::size_t voxelize_triangles_counted(VoxelGrid& grid, std::span<const glm::vec3> positions,
                                       std::span<const std::uint32_t> indices, bool bound_rows) {
    std::size_t skipped = 0;
    const double h = 0.5;
    for (std::size_t t = 0; t + 2 < indices.size(); t += 3) {
        if (indices[t] >= positions.size() || indices[t + 1] >= positions.size() ||
            indices[t + 2] >= positions.size()) {
            ++skipped;
            continue;
        }
        glm::dvec3 p[3];
        for (int k = 0; k < 3; ++k) {
            const glm::vec3 v = positions[indices[t + std::size_t(k)]];
            for (int a = 0; a < 3; ++a) p[k][a] = (double(v[a]) - grid.origin[a]) / grid.voxel_size;
        }
        if (!finite(p[0]) || !finite(p[1]) || !finite(p[2])) {
            ++skipped;
            continue;
        }
        const glm::dvec3 e[3] = {p[1] - p[0], p[2] - p[1], p[0] - p[2]};
        const glm::dvec3 f = p[2] - p[0];
        const glm::dvec3 n(e[0].y * f.z - e[0].z * f.y, e[0].z * f.x - e[0].x * f.z, e[0].x * f.y - e[0].y * f.x);
        const double plane_r = h * (std::abs(n.x) + std::abs(n.y) + std::abs(n.z));
        glm::ivec3 lo, hi;
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
            const double mn = std::min(p[0][a], std::min(p[1][a], p[2][a]));
            const double mx = std::max(p[0][a], std::max(p[1][a], p[2][a]));
            const double l = std::max(std::ceil(mn) - 1.0, 0.0);
            const double u = std::min(std::floor(mx), double(grid.dims[a] - 1));
            if (u < l) {
                outside = true;
                break;
            }
            lo[a] = int(l);
            hi[a] = int(u);
        }
        if (outside) continue;
        // The exact test of one voxel: the box axes, the plane, the nine edge axes.
        auto overlaps = [&](int x, int y, int z) {
            const glm::dvec3 c(double(x) + 0.5, double(y) + 0.5, double(z) + 0.5);
            const glm::dvec3 q[3] = {p[0] - c, p[1] - c, p[2] - c};
            if (separated(q[0].x, q[1].x, q[2].x, h) || separated(q[0].y, q[1].y, q[2].y, h) ||
                separated(q[0].z, q[1].z, q[2].z, h))
                return false;
            const double d = (n.x * q[0].x + n.y * q[0].y) + n.z * q[0].z;
            if (std::abs(d) > plane_r) return false;
            for (int j = 0; j < 3; ++j) {
                const glm::dvec3& ej = e[j];
                // u_x
                if (separated(ej.z * q[0].y - ej.y * q[0].z, ej.z * q[1].y - ej.y * q[1].z,
                              ej.z * q[2].y - ej.y * q[2].z, h * (std::abs(ej.y) + std::abs(ej.z))))
                    return false;
                // u_y
                if (separated(ej.x * q[0].z - ej.z * q[0].x, ej.x * q[1].z - ej.z * q[1].x,
                              ej.x * q[2].z - ej.z * q[2].x, h * (std::abs(ej.x) + std::abs(ej.z))))
                    return false;
                // u_z
                if (separated(ej.y * q[0].x - ej.x * q[0].y, ej.y * q[1].x - ej.x * q[1].y,
                              ej.y * q[2].x - ej.x * q[2].y, h * (std::abs(ej.x) + std::abs(ej.y))))
                    return false;
            }
            return true;
        };
        // Rows along the box's longest axis. Per row, each axis whose projections move along it (the
        // plane, the edge axes; bound_row) gives the voxels that could pass it (outer) and those that
        // surely pass it (inner). Outside the outer range no voxel can be marked. Inside the inner range
        // every such axis passes, the box axes pass (the box holds the voxels whose cube touches the
        // triangle's bounds on every axis, and rounding p_k - c keeps that), and every other axis gives
        // the same value at every voxel of the row (its projection does not read the row's coordinate),
        // so the exact test has one answer there: it is taken at one voxel and the range marked or not.
        // The voxels between the two ranges take the exact test each. The grid is the one testing every
        // voxel of the box gives.
        const glm::ivec3 ext = hi - lo;
        const int run = ext.x >= ext.y && ext.x >= ext.z ? 0 : (ext.y >= ext.z ? 1 : 2);
        if (!bound_rows || ext[run] < kRowVoxels) {  // short rows: bounding costs more than it saves
            for (int z = lo.z; z <= hi.z; ++z)
                for (int y = lo.y; y <= hi.y; ++y)
                    for (int x = lo.x; x <= hi.x; ++x)
                        if (overlaps(x, y, z)) grid.set_solid(grid.index(x, y, z));
            continue;
        }
        const RowAxes ax{run, (run + 1) % 3, (run + 2) % 3};
        double size = 1.0;  // bounds every |p_k - c| component over the grid
        for (int k = 0; k < 3; ++k)
            for (int a = 0; a < 3; ++a) size = std::max(size, std::abs(p[k][a]) + double(grid.dims[a]) + 1.0);
        glm::dvec3 axes[9];
        double radii[9];
        for (int j = 0; j < 3; ++j) {  // the exact test's u_x, u_y and u_z projections of edge j
            const glm::dvec3& ej = e[j];
            axes[3 * j] = glm::dvec3(0.0, ej.z, -ej.y);
            radii[3 * j] = h * (std::abs(ej.y) + std::abs(ej.z));
            axes[3 * j + 1] = glm::dvec3(-ej.z, 0.0, ej.x);
            radii[3 * j + 1] = h * (std::abs(ej.x) + std::abs(ej.z));
            axes[3 * j + 2] = glm::dvec3(ej.y, -ej.x, 0.0);
            radii[3 * j + 2] = h * (std::abs(ej.x) + std::abs(ej.y));
        }
        glm::ivec3 v;
        for (v[ax.o2] = lo[ax.o2]; v[ax.o2] <= hi[ax.o2]; ++v[ax.o2])
            for (v[ax.o1] = lo[ax.o1]; v[ax.o1] <= hi[ax.o1]; ++v[ax.o1]) {
                const double c1 = double(v[ax.o1]) + 0.5, c2 = double(v[ax.o2]) + 0.5;
                double outer[2] = {double(lo[run]), double(hi[run])}, inner[2] = {double(lo[run]), double(hi[run])};
                bound_row(p, 0, 0, n, plane_r, ax, c1, c2, size, outer, inner);
                for (int k = 0; k < 9; ++k) bound_row(p, 0, 2, axes[k], radii[k], ax, c1, c2, size, outer, inner);
                if (!(outer[0] <= outer[1])) continue;
                const int o0 = int(outer[0]), o1 = int(outer[1]);
                int i0 = o1 + 1, i1 = o1;  // empty unless the inner range lies within the outer one
                if (inner[0] <= inner[1]) {
                    i0 = std::max(int(inner[0]), o0);
                    i1 = std::min(int(inner[1]), o1);
                    if (i0 > i1) i0 = o1 + 1, i1 = o1;
                }
                auto test = [&](int x) {
                    v[run] = x;
                    if (overlaps(v.x, v.y, v.z)) grid.set_solid(grid.index(v.x, v.y, v.z));
                };
                for (int x = o0; x < std::min(i0, o1 + 1); ++x) test(x);
                if (i0 <= i1) {
                    v[run] = i0;
                    if (overlaps(v.x, v.y, v.z)) mark_run(grid, ax, v, i0, i1);
                }
                for (int x = std::max(i1 + 1, o0); x <= o1; ++x) test(x);
            }
    }
    return skipped;
}

void voxelize_triangles(VoxelGrid& grid, std::span<const glm::vec3> positions,
                        std::span<const std::uint32_t> indices) {
    voxelize_triangles_counted(grid, positions, indices);
}

}  // namespace skelgi
