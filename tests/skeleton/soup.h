// Triangle soups and voxel grids built directly in tests (no scene loader needed).
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include <glm/glm.hpp>

#include "skeleton/grid.h"
#include "skeleton/voxelize_cpu.h"

namespace skelgi::test {

struct Soup {
    std::vector<glm::vec3> positions;
    std::vector<std::uint32_t> indices;
    Aabb bounds{glm::dvec3(1e300), glm::dvec3(-1e300)};

    std::uint32_t vertex(glm::vec3 p) {
        positions.push_back(p);
        bounds.min = glm::min(bounds.min, glm::dvec3(p));
        bounds.max = glm::max(bounds.max, glm::dvec3(p));
        return std::uint32_t(positions.size() - 1);
    }
    void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const std::uint32_t i = vertex(a), j = vertex(b), k = vertex(c);
        indices.insert(indices.end(), {i, j, k});
    }
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        triangle(a, b, c);
        triangle(a, c, d);
    }
    // The closed surface of an axis-aligned box (12 triangles), optionally transformed.
    void box(glm::vec3 lo, glm::vec3 hi, const glm::mat3& rot = glm::mat3(1.0f), glm::vec3 centre = glm::vec3(0.0f)) {
        glm::vec3 c[8];
        for (int k = 0; k < 8; ++k) {
            const glm::vec3 p((k & 1) ? hi.x : lo.x, (k & 2) ? hi.y : lo.y, (k & 4) ? hi.z : lo.z);
            c[k] = rot * (p - centre) + centre;
        }
        quad(c[0], c[1], c[3], c[2]);
        quad(c[4], c[6], c[7], c[5]);
        quad(c[0], c[4], c[5], c[1]);
        quad(c[2], c[3], c[7], c[6]);
        quad(c[0], c[2], c[6], c[4]);
        quad(c[1], c[5], c[7], c[3]);
    }
};

inline VoxelGrid voxelize(const Soup& s, int res) {
    Result<VoxelGrid> g = make_grid(s.bounds, res, std::size_t(1) << 34);
    if (!g) return {};
    voxelize_triangles(*g, s.positions, s.indices);
    return std::move(g).value();
}

// A grid of unit voxels at the origin whose solid set is given by a predicate.
inline VoxelGrid grid_from(glm::ivec3 dims, const std::function<bool(int, int, int)>& solid) {
    VoxelGrid g;
    g.dims = dims;
    g.voxel_size = 1.0;
    g.solid_bits.assign((g.voxel_count() + 63) / 64, 0);
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x)
                if (solid(x, y, z)) g.set_solid(g.index(x, y, z));
    return g;
}

}  // namespace skelgi::test
