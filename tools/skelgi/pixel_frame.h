// What the per-pixel report (compare_pixels.h) judges every method against, for one camera and one set of
// lights: the path-traced reference in two halves (cached), the comparison units chosen by its noise, and the
// renderer's exact direct light that each method's indirect share is added to. `compare --pixels` makes one
// per camera; `sweep --light-move` one per light position.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "engine/scene/scene.h"
#include "engine/vk/renderer.h"
#include "reference/probe_grid.h"
#include "reference/tracer.h"
#include "tools/skelgi/compare_pixels.h"
#include "util/result.h"

namespace skelgi::cli {

// Comparison units: B x B pixel blocks holding at least half a block of surface pixels (B = 1: every
// surface pixel). unit[i] is pixel i's unit, -1 for none.
struct Units {
    int block = 1;
    std::vector<int> unit;
    int count = 0;
};

Units make_units(std::uint32_t w, std::uint32_t h, int block, const std::vector<std::uint8_t>& surface);
// Mean of per-pixel values over each unit.
std::vector<double> unit_means(const Units& u, const std::vector<double>& values);

struct Comparison {
    std::vector<double> total, indirect;  // per unit: estimate
};

struct PixelReference {
    std::vector<double> a, b;             // per pixel luminance, the two halves
    std::vector<double> total, indirect;  // per unit
    std::vector<std::uint8_t> dark;       // per unit: both halves exactly 0
    std::vector<double> pixel_total;      // per pixel (mean of the halves)
};

struct PixelFrame {
    PixelCameraReport report;  // its header: camera, size, block, noise, pixel counts, reference time (no methods)
    PixelReference reference;
    Units units;
    std::vector<double> direct;          // the renderer's exact direct light per pixel (luminance)
    std::vector<std::uint8_t> surface;   // per pixel: a surface (not background, not an emitter)
};

// The lighting pass's irradiance output: per pixel luminance, and whether the pixel is a surface.
std::vector<double> luminance_of(const vk::RenderedImage& img, std::vector<std::uint8_t>* surface);

// The reference of `scene` (its lights as they are now) seen from `camera`, and the direct light `renderer`
// draws with its current lights (the caller gives it the same ones). Errors: the renderer's and the
// reference view's.
Result<PixelFrame> prepare_pixel_frame(const Scene& scene, const reference::Tracer& tracer, vk::Renderer& renderer,
                                       const Camera& camera, const PixelCompareOptions& options);

// Factor errors of an estimate of the whole irradiance per pixel (`total`; `indirect`: its indirect part)
// over the frame's lit units; *comparison (may be null) receives the per-unit means.
PixelMethodStats judge_pixels(const PixelFrame& frame, const std::string& name, const std::vector<double>& total,
                              const std::vector<double>& indirect, Comparison* comparison = nullptr);
// The same for a method that gives indirect light only, shown beside the frame's exact direct light.
PixelMethodStats judge_indirect(const PixelFrame& frame, const std::string& name, const std::vector<double>& indirect,
                                Comparison* comparison = nullptr, std::vector<double>* total = nullptr);

// A probe grid's indirect light at each pixel's first surface (0 on background), as the per-pixel report
// puts it beside the exact direct light. `tracer` supplies the pixels and the probes' visibility rays.
Result<std::vector<double>> probe_indirect_pixels(const reference::ProbeGrid& grid, const reference::Tracer& tracer,
                                                  const Camera& camera, const PixelCompareOptions& options);

}  // namespace skelgi::cli
