// The alpha test (cut-out surfaces: foliage, grilles) that the rasterizer, both voxelizers and the path
// tracer share, and the opaque part of a scene's triangles that both voxelizers read.
//
// A point of a triangle with material m exists when alpha >= m.cutoff(), where
//     alpha = m.alpha * texel_alpha,
// texel_alpha being the alpha byte / 255 of the albedo texture's nearest texel at the point's uv (repeat
// wrapping: texel (min(w - 1, floor(fract(u) w)), min(h - 1, floor(fract(v) h))), row 0 at v = 0), or 1 when
// the material has no texture or the mesh has no uvs. Opaque materials have cutoff 0: every point exists.
// shaders/alpha.glsl is the same test for the G-buffer and shadow passes.
#pragma once
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"

namespace skelgi {

// alpha above, at uv; `texture` is the material's albedo texture or nullptr (no texture or no uvs).
float surface_alpha(const Material& m, const Texture* texture, glm::vec2 uv);
// The texture alpha_test reads for this mesh, or nullptr.
const Texture* alpha_texture(const Scene& scene, const Mesh& mesh);
bool alpha_test(const Material& m, const Texture* texture, glm::vec2 uv);

// How finely a cut-out triangle is sampled for voxelization: n steps along each edge, n^2 sub-triangles.
//     n = clamp(ceil(max(2 V, min(T, 4 V))), 1, config::kAlphaMaxSubdivision),  V = L / voxel_size
// T: the longest edge in texels (max(|du| w, |dv| h) over the three edges), L: the longest edge in scene
// units; so a sub-triangle spans at most half a voxel, and about one texel down to a quarter voxel.
// voxel_surfaces scales every n of a mesh by sqrt(budget / sum of n^2) (floor, at least 1) when the sum
// exceeds config::kAlphaMaxSubtriangles.
int alpha_subdivision(std::span<const glm::vec3, 3> p, std::span<const glm::vec2, 3> uv, const Texture* texture,
                      double voxel_size);

// The voxelizers' input: per mesh the triangles whose surface exists. An opaque mesh is passed as it is;
// a cut-out mesh whose alpha does not vary (no texture or no uvs) is whole or empty; a textured cut-out
// mesh becomes, per triangle, the sub-triangles of its n-subdivision (alpha_subdivision) whose centroid
// passes alpha_test. Sub-triangle corners are the lattice points a + (i/n)(b - a) + (j/n)(c - a), computed
// in double and rounded to float once, so neighbours share their corners exactly (no cracks). The CPU and
// GPU voxelizers both voxelize this same list, so the test gives one answer for both: a voxel is solid
// when its closed box meets a kept (sub-)triangle. Triangles with an index out of range are dropped.
// Holds spans into `scene` (which must outlive it) and into its own storage (not copyable).
struct VoxelSurfaces {
    struct Soup {
        std::span<const glm::vec3> positions;
        std::span<const std::uint32_t> indices;
    };
    std::vector<Soup> soups;  // one per mesh, in mesh order
    std::size_t cut_triangles = 0;      // triangles of cut-out meshes in the scene
    std::size_t kept_subtriangles = 0;  // what they became (sub-triangles and whole triangles kept)

    VoxelSurfaces() = default;
    VoxelSurfaces(VoxelSurfaces&&) = default;
    VoxelSurfaces& operator=(VoxelSurfaces&&) = default;
    VoxelSurfaces(const VoxelSurfaces&) = delete;
    VoxelSurfaces& operator=(const VoxelSurfaces&) = delete;

private:
    friend VoxelSurfaces voxel_surfaces(const Scene& scene, double voxel_size);
    std::vector<std::vector<glm::vec3>> positions_;
    std::vector<std::vector<std::uint32_t>> indices_;
};
VoxelSurfaces voxel_surfaces(const Scene& scene, double voxel_size);

}  // namespace skelgi
