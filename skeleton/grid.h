// The voxel grid of docs/method.md step 1: a box around the scene, cubic voxels, 1 solid bit per voxel.
// This layout is a contract: the CPU and GPU voxelizers must produce identical bits.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "util/result.h"

namespace skelgi {

struct Aabb {
    glm::dvec3 min{0.0};
    glm::dvec3 max{0.0};
    bool empty() const { return !(min.x <= max.x && min.y <= max.y && min.z <= max.z); }
};

// A box of voxels, inclusive corners (an edit's changed voxels, the part of a grid it re-collapses).
struct VoxelBox {
    glm::ivec3 lo{0}, hi{-1};
    bool empty() const { return hi.x < lo.x || hi.y < lo.y || hi.z < lo.z; }
    std::size_t voxels() const {
        return empty() ? 0 : std::size_t(hi.x - lo.x + 1) * std::size_t(hi.y - lo.y + 1) * std::size_t(hi.z - lo.z + 1);
    }
};

// Voxel (x, y, z) covers [origin + voxel_size * (x,y,z), origin + voxel_size * (x+1,y+1,z+1)].
// Linear index: x + dims.x * (y + dims.y * z). Bit i lives in word i / 64 at bit i % 64.
struct VoxelGrid {
    glm::ivec3 dims{0};
    glm::dvec3 origin{0.0};
    double voxel_size = 0.0;
    std::vector<std::uint64_t> solid_bits;

    std::size_t voxel_count() const { return std::size_t(dims.x) * std::size_t(dims.y) * std::size_t(dims.z); }
    std::size_t index(int x, int y, int z) const {
        return std::size_t(x) + std::size_t(dims.x) * (std::size_t(y) + std::size_t(dims.y) * std::size_t(z));
    }
    bool inside(glm::ivec3 v) const {
        return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims.x && v.y < dims.y && v.z < dims.z;
    }
    bool solid(std::size_t i) const { return (solid_bits[i >> 6] >> (i & 63)) & 1u; }
    bool solid(int x, int y, int z) const { return solid(index(x, y, z)); }
    void set_solid(std::size_t i) { solid_bits[i >> 6] |= std::uint64_t(1) << (i & 63); }
    // Voxels first .. last (linear indices, inclusive) solid, a word at a time in the middle.
    void set_solid_run(std::size_t first, std::size_t last) {
        const std::size_t end = last + 1;
        for (; first < end && (first & 63) != 0; ++first) set_solid(first);
        for (; first + 64 <= end; first += 64) solid_bits[first >> 6] = ~std::uint64_t(0);
        for (; first < end; ++first) set_solid(first);
    }
    glm::dvec3 voxel_center(glm::ivec3 v) const { return origin + voxel_size * (glm::dvec3(v) + 0.5); }
    // The voxel containing a world point (may be outside the grid; check with inside()). Coordinates are
    // clamped to +-2^30 voxels before the conversion to int, and NaN goes to -2^30: converting a NaN or
    // out-of-range double to int is undefined behaviour, and callers add small offsets to the result.
    glm::ivec3 voxel_of(glm::dvec3 p) const {
        constexpr double kFar = 1073741824.0;  // 2^30
        const glm::dvec3 q = glm::floor((p - origin) / voxel_size);
        auto safe = [](double c) { return c > -kFar ? (c < kFar ? c : kFar) : -kFar; };  // NaN fails c > -kFar
        return glm::ivec3(int(safe(q.x)), int(safe(q.y)), int(safe(q.z)));
    }
};

}  // namespace skelgi
