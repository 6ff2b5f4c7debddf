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
                                       std::span<const std::uint32_t> indices) {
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
        for (int z = lo.z; z <= hi.z; ++z)
            for (int y = lo.y; y <= hi.y; ++y)
                for (int x = lo.x; x <= hi.x; ++x) {
                    const glm::dvec3 c(double(x) + 0.5, double(y) + 0.5, double(z) + 0.5);
                    const glm::dvec3 q[3] = {p[0] - c, p[1] - c, p[2] - c};
                    if (separated(q[0].x, q[1].x, q[2].x, h) || separated(q[0].y, q[1].y, q[2].y, h) ||
                        separated(q[0].z, q[1].z, q[2].z, h))
                        continue;
                    const double d = (n.x * q[0].x + n.y * q[0].y) + n.z * q[0].z;
                    if (std::abs(d) > plane_r) continue;
                    bool sep = false;
                    for (int j = 0; j < 3 && !sep; ++j) {
                        const glm::dvec3& ej = e[j];
                        // u_x
                        sep = separated(ej.z * q[0].y - ej.y * q[0].z, ej.z * q[1].y - ej.y * q[1].z,
                                        ej.z * q[2].y - ej.y * q[2].z, h * (std::abs(ej.y) + std::abs(ej.z)));
                        if (sep) break;
                        // u_y
                        sep = separated(ej.x * q[0].z - ej.z * q[0].x, ej.x * q[1].z - ej.z * q[1].x,
                                        ej.x * q[2].z - ej.z * q[2].x, h * (std::abs(ej.x) + std::abs(ej.z)));
                        if (sep) break;
                        // u_z
                        sep = separated(ej.y * q[0].x - ej.x * q[0].y, ej.y * q[1].x - ej.x * q[1].y,
                                        ej.y * q[2].x - ej.x * q[2].y, h * (std::abs(ej.x) + std::abs(ej.y)));
                    }
                    if (!sep) grid.set_solid(grid.index(x, y, z));
                }
    }
    return skipped;
}

void voxelize_triangles(VoxelGrid& grid, std::span<const glm::vec3> positions,
                        std::span<const std::uint32_t> indices) {
    voxelize_triangles_counted(grid, positions, indices);
}

}  // namespace skelgi
