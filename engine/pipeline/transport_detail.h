// The region transport's private helpers, shared by its build (transport_build.cpp) and its per-light step
// (transport.cpp). Not for other modules.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/transport.h"
#include "engine/scene/surface_rays.h"
#include "skeleton/directions.h"

namespace skelgi::transport_detail {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kGoldenFraction = 0.6180339887498949;  // the Fibonacci lattice's second coordinate step

// The region a ray's hit (p, n; toward_viewer: back to the ray's origin) reads: the renderer's lookup
// (lookup_nodes, batched), and where its answer h was found past solid voxels (h.through_solid: a walk
// along inside a wall, the fallback: indirect_lookup.h, "Thin walls") only when the voxel it reads is in
// sight of the hit (the segment hit_check gives, eps off the surface); else the region on the ray's side by
// the lookup's thin-wall check, or none when that is the same one (hit_resolve, `clear`: that segment's
// visibility, true when none was needed). Exact where the renderer's check, with no geometry, must work
// along straight voxel lines: a region there taken from far back along a grazing ray was a wrong one often
// enough to bias the bounces. The checks of many hits go as one batch of visibility queries.
inline SurfaceRays::Segment hit_check(const RegionTransport& tr, const LookupHit& h, glm::dvec3 p, glm::dvec3 n, double eps) {
    const glm::dvec3 c = (glm::floor((glm::dvec3(h.q) - glm::dvec3(tr.origin)) / double(tr.voxel)) + 0.5) * double(tr.voxel) +
                         glm::dvec3(tr.origin);
    return {p + n * eps, c};
}
inline std::uint32_t hit_resolve(const RegionTransport& tr, const LookupHit& h, bool clear, glm::dvec3 p, glm::dvec3 n,
                                 glm::dvec3 toward_viewer) {
    if (clear) return h.node;
    const LookupHit side = lookup_node(tr.dims, tr.origin, tr.voxel, tr.field, glm::vec3(p), glm::vec3(n), glm::vec3(toward_viewer));
    return side.node != h.node ? side.node : SKELGI_NO_NODE;
}
// The region each of many hits reads (SKELGI_NO_NODE where a ray hit nothing), hit i that of ray cast[i]:
// the lookups batched (lookup_nodes, prefetched; hits in an order where neighbours are near each other
// read neighbouring voxels), the checks as one batch of visibility queries.
inline std::vector<std::uint32_t> hit_regions(const RegionTransport& tr, const SurfaceRays& rays,
                                              std::span<const SurfaceRays::Hit> hits, std::span<const SurfaceRays::Ray> cast,
                                              double eps) {
    std::vector<std::uint32_t> landed;
    std::vector<glm::vec3> at, facing;
    for (std::size_t i = 0; i < hits.size(); ++i)
        if (hits[i].hit) {
            landed.push_back(std::uint32_t(i));
            at.push_back(glm::vec3(hits[i].position));
            facing.push_back(glm::vec3(hits[i].normal));
        }
    std::vector<LookupHit> looked(landed.size());
    lookup_nodes(tr.dims, tr.origin, tr.voxel, tr.field, at, facing, looked);
    std::vector<SurfaceRays::Segment> checks;
    std::vector<std::uint32_t> checked;
    for (std::size_t j = 0; j < landed.size(); ++j) {
        if (looked[j].node == SKELGI_NO_NODE || !looked[j].through_solid) continue;
        const SurfaceRays::Hit& h = hits[landed[j]];
        checks.push_back(hit_check(tr, looked[j], h.position, h.normal, eps));
        checked.push_back(std::uint32_t(j));
    }
    std::vector<std::uint8_t> clear(checks.size(), 1), is_clear(landed.size(), 1);
    rays.visible(checks, clear);
    for (std::size_t j = 0; j < checked.size(); ++j) is_clear[checked[j]] = clear[j];
    std::vector<std::uint32_t> region(hits.size(), SKELGI_NO_NODE);
    for (std::size_t j = 0; j < landed.size(); ++j) {
        const std::size_t i = landed[j];
        region[i] = hit_resolve(tr, looked[j], is_clear[j], hits[i].position, hits[i].normal, -glm::normalize(cast[i].dir));
    }
    return region;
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

// A light step's k-th of N ray parameters: a Fibonacci lattice on the unit square, shifted by the seed's
// `shift` along v. Well spread and deterministic.
inline void light_lattice(int k, int N, double shift, double& u, double& v) {
    u = (double(k) + 0.5) / double(N);
    v = std::fmod(double(k) * kGoldenFraction + shift, 1.0);
}
inline double light_lattice_shift(std::uint64_t seed) { return 0.5 * hash01(seed, 3, 0); }
// The lattice point (u, v) as a direction uniform over the cap of directions within cos_max of `axis`
// (t, b: its basis; cos_max -1: the sphere).
inline glm::dvec3 cap_direction(double u, double v, double cos_max, glm::dvec3 axis, glm::dvec3 t, glm::dvec3 b) {
    const double z = 1.0 - u * (1.0 - cos_max), r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = 2.0 * kPi * v;
    return glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + axis * z);
}
// A point light's N directions (the sphere about +z), made once per build: every step of every point
// light reads them.
inline std::vector<glm::dvec3> point_light_directions(int N, std::uint64_t seed) {
    const glm::dvec3 axis(0.0, 0.0, 1.0);
    glm::dvec3 t, b;
    basis(axis, t, b);
    const double shift = light_lattice_shift(seed);
    std::vector<glm::dvec3> d(std::size_t(std::max(N, 0)));
    for (int k = 0; k < N; ++k) {
        double u, v;
        light_lattice(k, N, shift, u, v);
        d[std::size_t(k)] = cap_direction(u, v, -1.0, axis, t, b);
    }
    return d;
}
// The N lattice points in an order in which neighbours are near each other on the unit square: by 16 bands
// of u, each band's points by v, alternate bands backward (a snake, so that the next band starts where the
// last ended). Every branch maps (u, v) to directions (or points) continuously, so rays from one light
// traced in this order go through the scene as coherent packets, where the lattice's own order turns by
// the golden angle from one ray to the next.
inline std::vector<std::uint32_t> light_lattice_order(int N, std::uint64_t seed) {
    constexpr int kBands = 16;
    const double shift = light_lattice_shift(seed);
    std::vector<double> key(std::size_t(std::max(N, 0)));
    std::vector<std::uint32_t> order(key.size());
    for (int k = 0; k < N; ++k) {
        double u, v;
        light_lattice(k, N, shift, u, v);
        const int band = std::min(kBands - 1, int(u * kBands));
        key[std::size_t(k)] = double(band) + (band % 2 == 0 ? v : 1.0 - v) * 0.999;
        order[std::size_t(k)] = std::uint32_t(k);
    }
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t p, std::uint32_t q) { return key[p] < key[q]; });
    return order;
}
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
