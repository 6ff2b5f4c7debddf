// The path tracer's irradiance as the renderer's `irradiance` view shows the skeleton's: false colour of
// log10 of the mean RGB irradiance (blue, cyan, green, yellow, red over [log10_min, log10_max], black where
// nothing is hit or E = 0), the legend strip in the bottom 1/16 of the image (at least 8 px) with a black
// tick at every whole decade, then sRGB-encoded to 8 bits. A CPU twin of shaders/lighting.frag and
// tonemap.frag, so a skeleton image and its reference can be put side by side.
//
// Traced images are cached on disk: the key hashes the scene's content (every mesh, material, texture and
// light, so a JSON scene's referenced meshes count), the camera, the size, the samples per pixel and the
// tracer's version. A second call with the same arguments reads the cached irradiance instead of tracing.
#pragma once
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "reference/tracer.h"
#include "util/result.h"

namespace skelgi::reference {

// Bump when the tracer's estimates change (cached images of the old tracer are then never read).
inline constexpr std::uint32_t kTracerVersion = 2;  // 2: per-sample RNG streams, 1e-6 ray offsets

struct FalseColourRange {
    float log10_min = -2.0f, log10_max = 2.0f;  // the renderer's RenderSettings defaults, W/m^2
};

struct ReferenceViewOptions {
    FalseColourRange range;
    std::filesystem::path cache_dir;  // empty: default_reference_cache_dir()
    bool use_cache = true;
    int threads = 0;
    std::uint64_t seed = 1;
    bool progress = true;
};

struct ReferenceView {
    std::uint32_t width = 0, height = 0;
    std::vector<std::uint8_t> rgba8;  // row 0 at the top, what the renderer's offscreen readback returns
    Image irradiance;                 // W/m^2 per pixel (linear, RGB), before the colour map
    bool from_cache = false;
    std::filesystem::path cache_file;  // where the irradiance is (or would be) cached
    double seconds = 0.0;              // tracing (or reading the cache)
};

// $XDG_CACHE_HOME/skelgi/reference, else $HOME/.cache/skelgi/reference, else ./skelgi-cache/reference.
std::filesystem::path default_reference_cache_dir();

// The hex key of a traced irradiance image (scene content, camera, size, spp, tracer version).
std::string reference_view_key(const Scene& scene, const Camera& camera, std::uint32_t width, std::uint32_t height,
                               int spp, std::uint64_t seed);

// The renderer's false colour of one value t in [0, 1] (linear RGB, before sRGB encoding).
glm::vec3 false_colour(float t);
// The whole view from an irradiance image: colour map, legend strip, sRGB encoding.
std::vector<std::uint8_t> irradiance_view_rgba8(const Image& irradiance, FalseColourRange range);

// Traces (or reads from the cache) the irradiance at the first surface of every pixel and colours it.
// Errors: size outside 1..16384, spp outside 1..65536, a camera that defines no view, an empty or bad
// range, a scene the tracer refuses. A cache that cannot be written is not an error (the image is
// returned; `cache_file` stays empty).
Result<ReferenceView> reference_irradiance_view(const Scene& scene, const Camera& camera, std::uint32_t width,
                                                std::uint32_t height, int spp,
                                                const ReferenceViewOptions& options = {});

}  // namespace skelgi::reference
