// The walkthrough's `reference` view: the Embree path tracer's irradiance image (tools/reference) for the
// current camera, lights and door, traced on demand on a background thread at low spp and reduced size,
// cached per camera and state (in memory; the on-disk cache of `skelgi render --view reference` is not
// used), and shown in the irradiance view's false colour and legend.
#pragma once
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "engine/scene/scene.h"
#include "reference/irradiance_view.h"

namespace skelgi::walkthrough {

// What the image depends on: the camera, the window size and a scene holding the current lights.
struct ReferenceKey {
    std::string id;  // camera, size, geometry and lights as text: equal ids, equal images
    Camera camera;
    std::uint32_t width = 0, height = 0;
    std::shared_ptr<const Scene> scene;
    reference::FalseColourRange range;  // how the traced image is coloured (not part of the id: no new trace)
};
std::string reference_id(const Camera& camera, std::uint32_t width, std::uint32_t height, const void* geometry,
                         const std::vector<Light>& lights);

// The irradiance image (any size) nearest-upscaled to width x height and shown as the irradiance view
// (reference::irradiance_view_rgba8: false colour, legend at the full size, sRGB).
std::vector<std::uint8_t> upscaled_irradiance_view(const reference::Image& irradiance, std::uint32_t width,
                                                   std::uint32_t height, reference::FalseColourRange range = {});

class BackgroundReference {
public:
    BackgroundReference(int spp, int downscale);
    ~BackgroundReference();  // waits for the image being traced
    BackgroundReference(const BackgroundReference&) = delete;
    BackgroundReference& operator=(const BackgroundReference&) = delete;

    // The cached image for key, coloured with key.range (the same pointer while the range is the same), or
    // null; when null and `start`, the key becomes the one traced next.
    std::shared_ptr<const std::vector<std::uint8_t>> get(const ReferenceKey& key, bool start);
    // Blocks until the image for key is cached or failed (true when cached).
    bool wait(const ReferenceKey& key);
    std::string status() const;  // "tracing 160x120 at 16 spp", "done in 1.2 s", an error
    int spp() const { return spp_; }
    int downscale() const { return downscale_; }

private:
    void run();
    const int spp_, downscale_;
    mutable std::mutex mutex_;
    std::condition_variable cv_;
    std::unique_ptr<ReferenceKey> wanted_;  // next to trace
    std::string tracing_;                   // id being traced
    struct Traced {
        std::string id;
        reference::Image irradiance;  // as traced (reduced size)
        reference::FalseColourRange range;
        std::shared_ptr<const std::vector<std::uint8_t>> image;  // upscaled and coloured with `range`
    };
    std::list<Traced> cache_;  // newest first
    std::string failed_id_, status_;
    bool stop_ = false;
    std::thread worker_;
};

}  // namespace skelgi::walkthrough
