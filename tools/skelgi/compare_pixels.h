// `skelgi compare --pixels`: accuracy as the user sees it. For each camera, the irradiance the renderer
// shows at every surface pixel (exact direct + each method's indirect, as the final view computes it) against
// the path-traced irradiance at the same pixels, and the same for the indirect share alone. Methods: the
// three skeleton heuristics and an equal-time probe grid (its indirect light beside the same direct light).
//
// The reference is traced as two independent halves (seeds s and s + 1, cached by reference_irradiance_view):
// their mean is the reference and their difference its noise. Where the noise per pixel is too high the
// comparison is made on B x B blocks (mean irradiance over the block's surface pixels, estimate and
// reference alike), B the smallest power of two whose median relative standard error is at most 5 %.
#pragma once
#include <cstdint>
#include <filesystem>
#include <span>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "util/result.h"

namespace skelgi::cli {

struct PixelCompareOptions {
    std::uint32_t width = 320, height = 240;
    int spp = 512;          // per half of the reference
    int block = 0;          // 0: automatic (see above)
    int res = 128;          // skeleton resolution
    bool probes = true;     // include the equal-time probe grids (at backward's time and at the transport's)
    std::uint64_t seed = 1;
    int threads = 0;
    std::filesystem::path cache_dir;  // empty: the reference view's default cache
    std::filesystem::path image_dir;  // side-by-side PNGs (method | reference | log2 error); empty: none
    int transport_cell = TransportOptions{}.cell_voxels;  // the region transport's cells (voxels a side)
    int transport_coarse = TransportOptions{}.coarse_cell_voxels;  // its coarse level's cells (0: none)
    std::uint64_t transport_seed = TransportOptions{}.seed;  // its receivers' and rays' random numbers
    int transport_light_rays = TransportOptions{}.light_rays;  // its rays from each light per light change
    // A scene of the same bounds (builtin:two-rooms with the other door): the skeleton is an edit of that
    // scene's (rebuild_skeleton, docs/skeleton.md "Edits") instead of a whole build. Empty: a whole build.
    std::string edit_from;
};

// Per method, over the comparison units (pixels or blocks) where the reference is lit.
struct PixelMethodStats {
    std::string name;
    double median_factor = 0.0, p90_factor = 0.0;  // max(e/r, r/e) of luminance; e = 0 counts as infinite
    double median_ratio = 0.0;   // median of e/r: above 1 too bright, below 1 too dark (the bias the factors hide)
    double within_2x = 0.0;      // fraction of units within a factor 2
    double zero_fraction = 0.0;  // fraction of units whose estimate is exactly 0
    double indirect_median_factor = 0.0, indirect_p90_factor = 0.0;  // indirect alone, where the reference's is > 0
    std::size_t units = 0;       // lit units compared
    std::size_t lit_in_dark = 0; // units where the reference is exactly 0 and the estimate is not
    // Region borders (see Seams in compare_pixels.cpp): node pairs whose regions meet on one surface in the
    // image, and those of them where the method's irradiance jumps by more than 1.5x across the border while
    // the reference changes by under 1.1x. Skeleton methods only (the probe grid has no regions).
    bool regions = false;
    std::size_t region_borders = 0, seams = 0;
    double ms = 0.0;             // what the method cost: skeleton build + its tables and heuristic, or the probe grid
    std::string image;           // the side-by-side PNG, when written
};

struct PixelCameraReport {
    std::string camera;
    std::uint32_t width = 0, height = 0;
    int block = 1;
    double median_rel_stderr = 0.0;        // of the reference, per unit, at the chosen block size
    double median_rel_stderr_pixel = 0.0;  // per pixel
    std::size_t surface_pixels = 0, dark_units = 0;
    double reference_seconds = 0.0;
    std::vector<PixelMethodStats> methods;
    std::optional<SkeletonRebuild> edit;  // PixelCompareOptions::edit_from: how the skeleton was made
};

// Errors: no camera, a renderer or tracer that cannot be made, a skeleton that cannot be built.
Result<std::vector<PixelCameraReport>> compare_pixels(const Scene& scene, std::span<const Camera> cameras,
                                                      const PixelCompareOptions& options);

// {"scene", "res", "width", "height", "spp", "cameras": [{"camera", "block", "reference": {...}, "pixels":
// {"<method>": {...}}}], "pixels": the first camera's}: so `pixels.<method>.median_factor` reads a
// one-camera run directly.
nlohmann::json pixel_report_json(const Scene& scene, const PixelCompareOptions& options,
                                 std::span<const PixelCameraReport> reports);
// A table per camera, for the terminal and docs/accuracy.md.
std::string pixel_report_text(const Scene& scene, const PixelCompareOptions& options,
                              std::span<const PixelCameraReport> reports);

}  // namespace skelgi::cli
