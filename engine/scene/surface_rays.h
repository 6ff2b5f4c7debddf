// Ray queries against a scene's triangles, for the code below the reference layer that needs them (the
// region transport, engine/pipeline/transport.h). The reference layer implements it on Embree
// (reference/surface_rays.h); the interface keeps the pipeline free of Embree.
#pragma once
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
};

}  // namespace skelgi
