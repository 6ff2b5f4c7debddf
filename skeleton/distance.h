// Distance map and opening map of the void (docs/method.md steps 2-3).
//
// Metric: Euclidean distance between voxel centres, D(p) = min over solid voxels s of |p - s|, in voxels.
// The squared map is exact (integers, separable lower-envelope transform of Felzenszwalb & Huttenlocher,
// linear time). The grid border is not a wall: voxels beyond the grid count as void, so an open scene's
// distances keep growing toward the open side.
// Opening: O(p) = max { D(c) : |p - c| < D(c) }, the radius of the largest void ball B(c, D(c)) covering p
// (the ball's voxels are void by construction). Computed by flooding each maximal ball from its centre in
// decreasing order of radius through voxels not yet claimed by a larger ball. A voxel reachable from a
// ball's centre only through voxels claimed by balls more than 4 voxels larger keeps a smaller value, so
// O is a lower bound of the exact opening, never below D. Measured against the brute-force definition on
// rooms with pillars (tests/skeleton/distance_test.cpp): 98.9-99.9 % of void voxels exact, the worst
// shortfall 3 voxels.
#pragma once
#include <atomic>
#include <cstdint>
#include <vector>

#include "skeleton/grid.h"

namespace skelgi {

inline constexpr std::uint32_t kNoSolid = 0xFFFFFFFFu;  // squared distance where the grid has no solid
inline constexpr double kDistanceScale = 32.0;           // 16-bit fixed-point maps: value = voxels * 32

// Per voxel: squared distance in voxels^2 (0 on solid voxels, kNoSolid when the grid has no solid voxel).
// `cancel` (SkeletonOptions::cancel): checked between passes (and every 1024 balls in opening_map); once
// it is true the functions below return early with an unfinished result that the caller discards.
// threads (SkeletonOptions::threads; 0: all hardware threads): the passes' lines are split among them; the
// map is the same at every count.
std::vector<std::uint32_t> squared_distance_map(const VoxelGrid& grid, const std::atomic<bool>* cancel = nullptr,
                                                int threads = 1);

// Centres of maximal balls: void voxels whose ball is not inside a face neighbour's ball
// (D(q) >= D(c) + 1), sorted by decreasing squared distance, ties by increasing index. Stored as 4-byte
// indices in runs of equal squared radius (a full 256^3 grid of a box has ~8 M centres: 32 MB, where
// packed 8-byte pairs and their sort took 64 MB and 100 MB while growing).
struct BallCentres {
    struct Run {
        std::uint32_t d2;   // squared radius of index[previous run's end .. end)
        std::uint32_t end;
    };
    std::vector<std::uint32_t> index;  // voxel indices (the caller may remap them to another layout)
    std::vector<Run> runs;             // decreasing d2
    std::size_t size() const { return index.size(); }
    std::uint32_t max_d2() const { return runs.empty() ? 0 : runs.front().d2; }
    template <class F>
    void for_each(F&& f) const {  // f(index, d2) in order
        std::size_t k = 0;
        for (const Run& r : runs)
            for (; k < r.end; ++k) f(index[k], r.d2);
    }
};
BallCentres maximal_ball_centres(const VoxelGrid& grid, const std::vector<std::uint32_t>& d2);

// The power-diagram opening: for each voxel, the radius of the maximal ball B(c, D(c)) that maximises the
// power D(c)^2 - |p - c|^2 (> 0 exactly when the ball covers p). A covering ball, so a lower bound of the
// opening; exact separable transform (three passes of upper envelopes of parabolas), linear time.
// Needs only the centres (their squared radii are packed in them), so the caller may free the distance
// map first; the working buffer is 2 bytes per voxel while every squared radius fits 16 bits (radii
// under 256 voxels), else 4. radius: fixed point, voxel layout, 0 when uncovered.
void power_opening(const VoxelGrid& grid, const BallCentres& centres, std::vector<std::uint16_t>& radius,
                   const std::atomic<bool>* cancel = nullptr, int threads = 1);

// round(sqrt(d2) * kDistanceScale), saturated at 65535.
std::vector<std::uint16_t> fixed_distance_map(const std::vector<std::uint32_t>& d2);

// Opening map in the same fixed point, from the fixed distance map and maximal_ball_centres. A ball's
// flood crosses voxels already claimed by balls at most `pass_through` voxels larger than itself and stops
// at larger ones: 0 is fastest and least exact, infinity is the exact (and cubic-cost) painting.
std::vector<std::uint16_t> opening_map(const VoxelGrid& grid, const std::vector<std::uint16_t>& distance,
                                       const BallCentres& centres, double pass_through = 4.0, const std::atomic<bool>* cancel = nullptr);

}  // namespace skelgi
