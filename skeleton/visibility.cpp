// Amanatides-Woo voxel traversal made conservative: where the segment crosses two or three voxel planes at
// once (it passes through an edge or a corner) every voxel around that edge or corner is tested, and an axis
// the segment runs exactly on (a face plane) is tested on both sides. Only the open segment counts: its
// endpoints may touch solid voxels, since skeleton nodes sit on lattice points that can border a wall.
#include "skeleton/visibility.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace skelgi {
namespace {

constexpr double kOnPlane = 1e-7;   // voxel units: a coordinate this close to an integer lies on a plane
constexpr double kSameTime = 1e-9;  // segment parameter: crossings this close happen at once

// Up to two lanes per non-moving axis (a segment on a face plane touches the voxels on both sides).
struct Lanes {
    std::array<int, 2> v{0, 0};
    int count = 1;
};

}  // namespace

bool segment_visible(const VoxelGrid& grid, glm::dvec3 a, glm::dvec3 b) {
    if (grid.voxel_size <= 0.0 || grid.dims.x <= 0 || grid.dims.y <= 0 || grid.dims.z <= 0) return true;
    const glm::dvec3 A = (a - grid.origin) / grid.voxel_size;
    const glm::dvec3 d = (b - grid.origin) / grid.voxel_size - A;
    const glm::ivec3 dims = grid.dims;

    // Clip to the grid box; outside it is void.
    double t0 = 0.0, t1 = 1.0;
    bool moving[3];
    for (int i = 0; i < 3; ++i) {
        moving[i] = std::abs(d[i]) > 1e-12;
        if (!moving[i]) {
            if (A[i] <= 0.0 - kOnPlane || A[i] >= dims[i] + kOnPlane) return true;
            continue;
        }
        const double ta = (0.0 - A[i]) / d[i], tb = (dims[i] - A[i]) / d[i];
        t0 = std::max(t0, std::min(ta, tb));
        t1 = std::min(t1, std::max(ta, tb));
    }
    if (t0 >= t1 - kSameTime) return true;
    const glm::dvec3 P0 = A + d * t0;

    glm::ivec3 v{0};
    glm::ivec3 step{0};
    glm::dvec3 t_max{1e300}, t_delta{1e300};
    Lanes lanes[3];
    for (int i = 0; i < 3; ++i) {
        const double r = std::round(P0[i]);
        const bool on_plane = std::abs(P0[i] - r) < kOnPlane;
        if (!moving[i]) {
            if (on_plane) {
                lanes[i].v = {int(r) - 1, int(r)};
                lanes[i].count = 2;
            } else {
                lanes[i].v[0] = int(std::floor(P0[i]));
            }
            continue;
        }
        step[i] = d[i] > 0.0 ? 1 : -1;
        int vi = on_plane ? (d[i] > 0.0 ? int(r) : int(r) - 1) : int(std::floor(P0[i]));
        vi = std::clamp(vi, 0, dims[i] - 1);
        v[i] = vi;
        const double boundary = d[i] > 0.0 ? vi + 1.0 : double(vi);
        t_max[i] = (boundary - A[i]) / d[i];
        t_delta[i] = 1.0 / std::abs(d[i]);
    }

    // A voxel of the traversal, expanded over the lanes of the non-moving axes.
    auto blocked = [&](glm::ivec3 c) {
        for (int lx = 0; lx < (moving[0] ? 1 : lanes[0].count); ++lx)
            for (int ly = 0; ly < (moving[1] ? 1 : lanes[1].count); ++ly)
                for (int lz = 0; lz < (moving[2] ? 1 : lanes[2].count); ++lz) {
                    const glm::ivec3 q{moving[0] ? c.x : lanes[0].v[lx], moving[1] ? c.y : lanes[1].v[ly],
                                       moving[2] ? c.z : lanes[2].v[lz]};
                    if (grid.inside(q) && grid.solid(q.x, q.y, q.z)) return true;
                }
        return false;
    };

    for (;;) {
        if (blocked(v)) return false;
        const double t_next = std::min({t_max.x, t_max.y, t_max.z});
        if (t_next >= t1 - kSameTime) return true;
        int crossing[3];
        int n = 0;
        for (int i = 0; i < 3; ++i)
            if (moving[i] && t_max[i] <= t_next + kSameTime) crossing[n++] = i;
        if (n > 1) {
            // Through an edge (n = 2) or a corner (n = 3): the voxels stepped along a proper subset of the
            // crossing axes touch the segment too.
            for (int mask = 1; mask < (1 << n) - 1; ++mask) {
                glm::ivec3 c = v;
                for (int k = 0; k < n; ++k)
                    if (mask & (1 << k)) c[crossing[k]] += step[crossing[k]];
                if (blocked(c)) return false;
            }
        }
        for (int k = 0; k < n; ++k) {
            const int i = crossing[k];
            v[i] += step[i];
            t_max[i] += t_delta[i];
        }
        // Leaving the grid: the rest is void.
        if (!grid.inside(glm::ivec3{moving[0] ? v.x : 0, moving[1] ? v.y : 0, moving[2] ? v.z : 0})) return true;
    }
}

}  // namespace skelgi
