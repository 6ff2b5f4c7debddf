#include "skeleton/node_surfaces.h"

#include <algorithm>

namespace skelgi {

NodeSurfaces node_surfaces(const SkeletonGraph& graph, const VoxelGrid& grid, const VoxelNodeMap& map) {
    const std::uint32_t n = graph.node_count();
    NodeSurfaces s;
    s.count.assign(n, 0);
    s.centroid.assign(n, glm::dvec3(0.0));
    s.spread2.assign(n, 0.0);
    if (map.dims != grid.dims || map.palette_index.size() != grid.voxel_count()) return s;
    // Sums relative to the grid origin in voxel units (small numbers), then the centroid and the
    // spread from them: spread2 = mean |p|^2 - |mean p|^2.
    std::vector<glm::dvec3> sum(n, glm::dvec3(0.0));
    std::vector<double> sum2(n, 0.0);
    const glm::ivec3 D = grid.dims;
    for (int z = 0; z < D.z; ++z)
        for (int y = 0; y < D.y; ++y)
            for (int x = 0; x < D.x; ++x) {
                const std::size_t i = grid.index(x, y, z);
                if (grid.solid(i)) continue;
                const bool surface = (x > 0 && grid.solid(i - 1)) || (x + 1 < D.x && grid.solid(i + 1)) ||
                                     (y > 0 && grid.solid(x, y - 1, z)) || (y + 1 < D.y && grid.solid(x, y + 1, z)) ||
                                     (z > 0 && grid.solid(x, y, z - 1)) || (z + 1 < D.z && grid.solid(x, y, z + 1));
                if (!surface) continue;
                const std::uint32_t node = map.node_at(x, y, z);
                if (node >= n) continue;
                const glm::dvec3 p = glm::dvec3(x, y, z) + 0.5;
                ++s.count[node];
                sum[node] += p;
                sum2[node] += glm::dot(p, p);
            }
    for (std::uint32_t k = 0; k < n; ++k) {
        if (s.count[k] == 0) continue;
        const double m = double(s.count[k]);
        const glm::dvec3 c = sum[k] / m;
        s.centroid[k] = grid.origin + grid.voxel_size * c;
        s.spread2[k] = std::max(0.0, sum2[k] / m - glm::dot(c, c)) * grid.voxel_size * grid.voxel_size;
    }
    return s;
}

}  // namespace skelgi
