// Ray queries against a scene's triangles, for the code below the reference layer that needs them (the
// region transport, engine/pipeline/transport.h). The reference layer implements it on Embree
// (reference/surface_rays.h); the interface keeps the pipeline free of Embree.
#pragma once
#include <cstdint>
#include <span>

#include <glm/glm.hpp>

namespace skelgi {

class SurfaceRays {
public:
    virtual ~SurfaceRays() = default;

    struct Hit {
        bool hit = false;
        double distance = -1.0;
        glm::dvec3 position{0.0};
        glm::dvec3 normal{0.0};  // geometric, unit, turned toward the ray's origin
        glm::dvec3 albedo{0.0};  // the material's, times its texture at the hit
    };
    // The first opaque surface along the ray from origin in unit direction dir (cut-out texels are passed).
    // Thread-safe.
    virtual Hit closest(glm::dvec3 origin, glm::dvec3 dir) const = 0;
    // Whether the segment p -> q crosses no opaque surface (both ends excluded by a small epsilon).
    // Thread-safe.
    virtual bool visible(glm::dvec3 p, glm::dvec3 q) const = 0;

    // The same queries for many rays at once, so an implementation can trace them together (Embree's
    // streams: rays that share an origin, as a light's, then go through the scene as packets). Each
    // result is the one-ray query's for that ray (a hit's position up to float rounding). Defaults: one ray
    // at a time. Thread-safe.
    struct Ray {
        glm::dvec3 origin{0.0}, dir{0.0};
    };
    struct Segment {
        glm::dvec3 p{0.0}, q{0.0};
    };
    virtual void closest(std::span<const Ray> rays, std::span<Hit> hits) const {
        for (std::size_t i = 0; i < rays.size(); ++i) hits[i] = closest(rays[i].origin, rays[i].dir);
    }
    virtual void visible(std::span<const Segment> segments, std::span<std::uint8_t> clear) const {
        for (std::size_t i = 0; i < segments.size(); ++i) clear[i] = visible(segments[i].p, segments[i].q);
    }
};

}  // namespace skelgi
