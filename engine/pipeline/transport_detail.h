// The region transport's private helpers, shared by its build (transport_build.cpp) and its per-light step
// (transport.cpp). Not for other modules.
#pragma once
#include <cmath>
#include <cstdint>

#include <glm/glm.hpp>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/transport.h"
#include "engine/scene/surface_rays.h"
#include "skeleton/directions.h"

namespace skelgi::transport_detail {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGoldenFraction = 0.6180339887498949;  // the Fibonacci lattice's second coordinate step

// The region a ray's hit (p, n; toward_viewer: back to the ray's origin) reads: the renderer's lookup, and
// where its answer was found past solid voxels (a walk along inside a wall, the fallback: indirect_lookup.h,
// "Thin walls") only when the voxel it reads is in sight of the hit (eps off the surface); else the region
// on the ray's side by the lookup's thin-wall check, or none when that is the same one. Exact where the
// renderer's check, with no geometry, must work along straight voxel lines: a region there taken from far
// back along a grazing ray was a wrong one often enough to bias the bounces.
inline std::uint32_t hit_region(const RegionTransport& tr, const SurfaceRays& rays, glm::dvec3 p, glm::dvec3 n,
                                glm::dvec3 toward_viewer, double eps) {
    const LookupHit h = lookup_node(tr.dims, tr.origin, tr.voxel, tr.field, glm::vec3(p), glm::vec3(n));
    if (h.node == SKELGI_NO_NODE || !h.through_solid) return h.node;
    const glm::dvec3 c = (glm::floor((glm::dvec3(h.q) - glm::dvec3(tr.origin)) / double(tr.voxel)) + 0.5) * double(tr.voxel) +
                         glm::dvec3(tr.origin);
    if (rays.visible(p + n * eps, c)) return h.node;
    const LookupHit side = lookup_node(tr.dims, tr.origin, tr.voxel, tr.field, glm::vec3(p), glm::vec3(n), glm::vec3(toward_viewer));
    return side.node != h.node ? side.node : SKELGI_NO_NODE;
}

// Deterministic per-index random numbers (splitmix64), so that results do not depend on the thread count.
inline double hash01(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + index * 0xD1B54A32D192ED03ULL + k * 0x8CB92BA72F3D8DD7ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return double(z >> 11) * 0x1p-53;
}

inline void basis(glm::dvec3 n, glm::dvec3& t, glm::dvec3& b) { orthonormal_basis(n, t, b); }
inline glm::dvec3 cosine_direction(glm::dvec3 n, double u, double v) { return skelgi::cosine_direction(n, u, v); }

// The axis direction a unit normal is closest to: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
inline std::uint32_t normal_class(glm::dvec3 n) {
    const glm::dvec3 a = glm::abs(n);
    const int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    return std::uint32_t(2 * axis + (n[axis] < 0.0 ? 1 : 0));
}
inline glm::dvec3 class_axis(std::uint32_t c) {
    glm::dvec3 d(0.0);
    d[int(c / 2)] = c % 2 == 0 ? 1.0 : -1.0;
    return d;
}

}  // namespace skelgi::transport_detail
