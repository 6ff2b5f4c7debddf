// The reference: an unbiased diffuse path tracer on Embree 3 that measures irradiance at points and renders
// radiance and irradiance images. Every skeleton estimate is judged against it.
//
// Light transport: Lambertian surfaces with the scene's albedos (times their texture), two-sided for
// reflection; point lights (W/sr), spot lights (W/sr with the glTF cone falloff), area lights (emissive
// meshes, one-sided radiance from the counter-clockwise front). At every vertex: one light sample (a light
// chosen by power) and one cosine-weighted direction, combined by multiple importance sampling with the
// power heuristic (Veach 1997, ch. 9), so an emitter reached by the cosine sample is never counted twice.
// Russian roulette by albedo after two reflections; an optional hard bounce limit.
#pragma once
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "engine/scene/surface_rays.h"
#include "util/result.h"

namespace skelgi::reference {

inline constexpr int kUnlimitedBounces = 1 << 20;

struct TraceOptions {
    // Reflections a light path may make before it reaches the point: 0 = direct light only.
    int max_bounces = kUnlimitedBounces;
    std::uint64_t seed = 1;
    int threads = 0;        // 0 = every hardware thread
    bool progress = true;   // progress bar on stderr (only drawn on a terminal, for runs over a second)
    // Trace the rays of a batch of paths as Embree streams (rtcIntersect1M/rtcOccluded1M); false: one
    // rtcIntersect1/rtcOccluded1 call per ray. Both draw the same random numbers per sample.
    bool streams = true;
};

struct PointOptions {
    TraceOptions trace;
    // Fixed samples per point when rel_error == 0; otherwise the cap of the adaptive run.
    std::uint64_t spp = 4096;
    // Adaptive: stop a point once stderr/E of its luminance is below this (after min_spp samples).
    double rel_error = 0.0;
    std::uint64_t min_spp = 1024;
};

struct PointIrradiance {
    glm::dvec3 E{0.0};         // W/m^2, direct + indirect
    glm::dvec3 stderr_E{0.0};  // standard error of E (per channel)
    glm::dvec3 E_direct{0.0};  // the part that arrives straight from a light (0 reflections)
    double stderr_luminance = 0.0;  // standard error of luminance(E): what --rel-error compares
    std::uint64_t samples = 0;
};

struct Image {
    int width = 0, height = 0;
    std::vector<glm::vec3> pixels;  // row-major, row 0 at the top
};

struct ImageOptions {
    TraceOptions trace;
    int width = 640, height = 480;
    int spp = 64;
};

struct RenderedImages {
    Image radiance;    // W/(sr m^2) leaving the first surface toward the camera
    Image irradiance;  // W/m^2 arriving at the first surface, on the side facing the camera
};

// Statistics of one run, for timings and throughput reports.
struct TraceStats {
    double seconds = 0.0;
    std::uint64_t samples = 0;
    std::uint64_t rays = 0;
};

class Tracer {
public:
    // Builds the Embree scene and the light sampling tables. The tracer copies what it needs from `scene`.
    static Result<Tracer> create(const Scene& scene);
    Tracer(Tracer&&) noexcept;
    Tracer& operator=(Tracer&&) noexcept;
    ~Tracer();

    // Irradiance at each point on the side its normal faces. Deterministic for options.trace.seed.
    std::vector<PointIrradiance> irradiance(std::span<const QueryPoint> points, const PointOptions& options,
                                            TraceStats* stats = nullptr) const;
    // Radiance arriving at p from direction dir (looking along dir), one path sample from the caller's
    // stream: the building block of the probe grid. Thread-safe.
    // *emitted receives the part that is the first surface's own emission (the rest was reflected).
    glm::dvec3 incoming_radiance(glm::dvec3 p, glm::dvec3 dir, std::uint64_t seed, std::uint64_t stream,
                                 int max_bounces, std::uint64_t* rays, glm::dvec3* emitted = nullptr) const;
    // Point and spot lights seen from p: the unit direction toward each and its irradiance on a surface
    // facing it (I / d^2 times the cone falloff). Rays never hit these delta lights, so the probe grid
    // adds them to its spherical harmonics explicitly.
    struct DeltaArrival {
        glm::dvec3 direction{0.0};
        glm::dvec3 irradiance{0.0};
    };
    std::vector<DeltaArrival> delta_lights_at(glm::dvec3 p) const;
    // Whether the segment p -> q is free of geometry (both ends excluded by a small epsilon).
    bool visible(glm::dvec3 p, glm::dvec3 q) const;
    // Distance to the first surface along the ray and whether its front (counter-clockwise) side was hit;
    // distance < 0 when nothing is hit.
    struct RayHit {
        double distance = -1.0;
        bool front = false;
    };
    RayHit first_hit(glm::dvec3 origin, glm::dvec3 dir) const;
    // The first surface along a ray: where, its geometric normal turned toward the ray's origin (the side
    // the ray sees) and its albedo (texture included). What an irradiance cache needs at a pixel, and the
    // region transport's ray queries (reference/surface_rays.h).
    using SurfaceHit = SurfaceRays::Hit;
    SurfaceHit surface_hit(glm::dvec3 origin, glm::dvec3 dir) const;
    // surface_hit and visible for many rays, traced as one Embree stream each (rtcIntersect1M,
    // rtcOccluded1M), marked coherent: rays that share an origin go through the scene as packets.
    // out[i] is what the one-ray call gives for ray i: the same hit, triangle and visibility, the position
    // within float rounding (Embree's packet kernels round a few barycentrics differently; tests/reference).
    void surface_hits(std::span<const SurfaceRays::Ray> rays, std::span<SurfaceHit> out) const;
    void visible(std::span<const SurfaceRays::Segment> segments, std::span<std::uint8_t> clear) const;

    // Whether any of up to max_samples irradiance samples at (p, n) carries light (searched in batches
    // of 64, stopping at the first): the reference's own test of a usable point, since it stops a point
    // with nothing after 65 536 samples as exactly 0. False when the scene has no emitter.
    bool reaches_light(glm::dvec3 p, glm::dvec3 n, std::uint64_t max_samples, std::uint64_t seed) const;
    bool has_lights() const;

    Result<RenderedImages> render(const Camera& camera, const ImageOptions& options,
                                  TraceStats* stats = nullptr) const;

    double scene_diagonal() const;

    struct Impl;

private:
    explicit Tracer(std::unique_ptr<Impl> impl);
    std::unique_ptr<Impl> impl_;
};

// Luminance weights (Rec. 709), the scalar used for adaptive stopping and relative errors.
inline double luminance(glm::dvec3 c) { return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z; }

// Portable float map (little-endian, bottom-to-top rows, as the format defines).
std::vector<unsigned char> encode_pfm(const Image& image);
Result<Image> decode_pfm(std::span<const unsigned char> bytes);

}  // namespace skelgi::reference
