#include "engine/scene/alpha.h"

#include <algorithm>
#include <cmath>

#include "util/config.h"

namespace skelgi {

float surface_alpha(const Material& m, const Texture* texture, glm::vec2 uv) {
    if (!texture || texture->width <= 0 || texture->height <= 0) return m.alpha;
    const float fu = uv.x - std::floor(uv.x), fv = uv.y - std::floor(uv.y);
    const int x = std::clamp(int(fu * float(texture->width)), 0, texture->width - 1);
    const int y = std::clamp(int(fv * float(texture->height)), 0, texture->height - 1);
    const std::size_t at = 4 * (std::size_t(y) * std::size_t(texture->width) + std::size_t(x)) + 3;
    if (at >= texture->rgba8.size()) return m.alpha;
    return m.alpha * (float(texture->rgba8[at]) / 255.0f);
}

const Texture* alpha_texture(const Scene& scene, const Mesh& mesh) {
    if (mesh.material >= scene.materials.size()) return nullptr;
    const Material& m = scene.materials[mesh.material];
    if (m.albedo_texture < 0 || std::size_t(m.albedo_texture) >= scene.textures.size()) return nullptr;
    if (mesh.uvs.size() != mesh.positions.size() || mesh.uvs.empty()) return nullptr;
    return &scene.textures[std::size_t(m.albedo_texture)];
}

bool alpha_test(const Material& m, const Texture* texture, glm::vec2 uv) {
    return surface_alpha(m, texture, uv) >= m.cutoff();
}

int alpha_subdivision(std::span<const glm::vec3, 3> p, std::span<const glm::vec2, 3> uv, const Texture* texture,
                      double voxel_size) {
    double texels = 0.0, length = 0.0;
    for (int e = 0; e < 3; ++e) {
        const int f = (e + 1) % 3;
        length = std::max(length, glm::length(glm::dvec3(p[f]) - glm::dvec3(p[e])));
        if (texture) {
            const glm::dvec2 d = glm::abs(glm::dvec2(uv[f]) - glm::dvec2(uv[e]));
            texels = std::max({texels, d.x * texture->width, d.y * texture->height});
        }
    }
    // At least 2 steps per voxel along the longest edge; more where the texels are finer, up to 4 per voxel
    // (finer than a quarter voxel the cut would not change which voxels it meets by much, at n^2 cost).
    const double per_voxel = voxel_size > 0.0 ? length / voxel_size : 1.0;
    const double want = std::max(2.0 * per_voxel, std::min(texels, 4.0 * per_voxel));
    if (!(want < double(config::kAlphaMaxSubdivision))) return config::kAlphaMaxSubdivision;  // also NaN
    return std::max(1, int(std::ceil(want)));
}

VoxelSurfaces voxel_surfaces(const Scene& scene, double voxel_size) {
    VoxelSurfaces out;
    out.soups.reserve(scene.meshes.size());
    for (const Mesh& mesh : scene.meshes) {
        const Material* m = mesh.material < scene.materials.size() ? &scene.materials[mesh.material] : nullptr;
        if (!m || !m->cut_out()) {
            out.soups.push_back({mesh.positions, mesh.indices});
            continue;
        }
        out.cut_triangles += mesh.triangle_count();
        const Texture* tex = alpha_texture(scene, mesh);
        if (!tex) {  // constant alpha: the whole mesh or nothing
            const bool keep = alpha_test(*m, nullptr, {});
            if (keep) out.kept_subtriangles += mesh.triangle_count();
            out.soups.push_back(keep ? VoxelSurfaces::Soup{mesh.positions, mesh.indices} : VoxelSurfaces::Soup{});
            continue;
        }
        std::vector<glm::vec3> pos;
        std::vector<std::uint32_t> idx;
        std::vector<std::uint32_t> lattice;  // index of lattice point (i, j) in pos, or ~0 when not made yet
        const auto valid = [&](std::size_t t) {
            return mesh.indices[3 * t] < mesh.positions.size() && mesh.indices[3 * t + 1] < mesh.positions.size() &&
                   mesh.indices[3 * t + 2] < mesh.positions.size();
        };
        const auto steps = [&](std::size_t t) {
            const std::uint32_t ia = mesh.indices[3 * t], ib = mesh.indices[3 * t + 1], ic = mesh.indices[3 * t + 2];
            const glm::vec3 p[3] = {mesh.positions[ia], mesh.positions[ib], mesh.positions[ic]};
            const glm::vec2 uv[3] = {mesh.uvs[ia], mesh.uvs[ib], mesh.uvs[ic]};
            return alpha_subdivision(p, uv, tex, voxel_size);
        };
        // The mesh's budget: over config::kAlphaMaxSubtriangles sub-triangles, every n is scaled down alike.
        double total = 0.0;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t)
            if (valid(t)) total += double(steps(t)) * double(steps(t));
        const double shrink = total > double(config::kAlphaMaxSubtriangles)
                                  ? std::sqrt(double(config::kAlphaMaxSubtriangles) / total) : 1.0;
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            if (!valid(t)) continue;
            const std::uint32_t ia = mesh.indices[3 * t], ib = mesh.indices[3 * t + 1], ic = mesh.indices[3 * t + 2];
            const glm::vec3 p[3] = {mesh.positions[ia], mesh.positions[ib], mesh.positions[ic]};
            const glm::vec2 uv[3] = {mesh.uvs[ia], mesh.uvs[ib], mesh.uvs[ic]};
            const int n = std::max(1, int(double(steps(t)) * shrink));
            const glm::dvec3 a(p[0]), ab = glm::dvec3(p[1]) - a, ac = glm::dvec3(p[2]) - a;
            const glm::dvec2 ua(uv[0]), uab = glm::dvec2(uv[1]) - ua, uac = glm::dvec2(uv[2]) - ua;
            const auto uv_at = [&](double s, double r) { return glm::vec2(ua + uab * (s / n) + uac * (r / n)); };
            // Lattice point (i, j), i + j <= n, row-major over j.
            const std::size_t row = std::size_t(n) + 2;
            lattice.assign(row * row, ~std::uint32_t(0));
            const auto corner = [&](int i, int j) {
                std::uint32_t& slot = lattice[std::size_t(j) * row + std::size_t(i)];
                if (slot == ~std::uint32_t(0)) {
                    slot = std::uint32_t(pos.size());
                    pos.push_back(glm::vec3(a + ab * (double(i) / n) + ac * (double(j) / n)));
                }
                return slot;
            };
            const auto keep = [&](int i0, int j0, int i1, int j1, int i2, int j2, double ci, double cj) {
                if (!alpha_test(*m, tex, uv_at(ci, cj))) return;
                idx.push_back(corner(i0, j0));
                idx.push_back(corner(i1, j1));
                idx.push_back(corner(i2, j2));
                ++out.kept_subtriangles;
            };
            for (int j = 0; j < n; ++j)
                for (int i = 0; i + j < n; ++i) {
                    // Upward sub-triangle (i, j), (i+1, j), (i, j+1): centroid (i + 1/3, j + 1/3).
                    keep(i, j, i + 1, j, i, j + 1, i + 1.0 / 3.0, j + 1.0 / 3.0);
                    // Downward one (i+1, j), (i+1, j+1), (i, j+1) where it fits: centroid (i + 2/3, j + 2/3).
                    if (i + j + 1 < n) keep(i + 1, j, i + 1, j + 1, i, j + 1, i + 2.0 / 3.0, j + 2.0 / 3.0);
                }
        }
        out.positions_.push_back(std::move(pos));
        out.indices_.push_back(std::move(idx));
        out.soups.push_back({out.positions_.back(), out.indices_.back()});
    }
    return out;
}

}  // namespace skelgi
