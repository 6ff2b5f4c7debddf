#include "reference/surface_rays.h"

#include "reference/tracer.h"

namespace skelgi::reference {
namespace {

class TracerRays final : public SurfaceRays {
public:
    explicit TracerRays(std::shared_ptr<const Tracer> tracer) : tracer_(std::move(tracer)) {}
    Hit closest(glm::dvec3 origin, glm::dvec3 dir) const override { return tracer_->surface_hit(origin, dir); }
    bool visible(glm::dvec3 p, glm::dvec3 q) const override { return tracer_->visible(p, q); }
    void closest(std::span<const Ray> rays, std::span<Hit> hits) const override { tracer_->surface_hits(rays, hits); }
    void visible(std::span<const Segment> segments, std::span<std::uint8_t> clear) const override {
        tracer_->visible(segments, clear);
    }

private:
    std::shared_ptr<const Tracer> tracer_;
};

}  // namespace

Result<std::shared_ptr<const SurfaceRays>> make_surface_rays(const Scene& scene) {
    Result<Tracer> tracer = Tracer::create(scene);
    if (!tracer) return tracer.error();
    return std::shared_ptr<const SurfaceRays>(std::make_shared<TracerRays>(std::make_shared<const Tracer>(std::move(*tracer))));
}

}  // namespace skelgi::reference
