// The reference tracer's Embree scene as engine/scene/surface_rays.h's ray queries: what the region
// transport (engine/pipeline/transport.h) traces its form-factor and shadow rays with.
#pragma once
#include <memory>

#include "engine/scene/scene.h"
#include "engine/scene/surface_rays.h"
#include "util/result.h"

namespace skelgi::reference {

// Builds an Embree scene of its own (a reference Tracer). Errors: those of Tracer::create.
Result<std::shared_ptr<const SurfaceRays>> make_surface_rays(const Scene& scene);

}  // namespace skelgi::reference
