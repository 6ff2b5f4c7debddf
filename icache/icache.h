// An irradiance cache in the style of Ward, Rubinstein and Clear, "A Ray Tracing Solution for Diffuse
// Interreflection" (SIGGRAPH 1988), rendering one view, with three ways to place a fixed budget of N
// records: Ward's error criterion, uniform (stratified in screen space) and a density from the skeleton.
//
// Everything happens at the pixels of the view: each pixel's first surface (through the pixel centre) is
// a candidate record position and a query point. A record stores the irradiance the reference path
// tracer measures at its point and the harmonic mean distance R to the surfaces its hemisphere sees.
//
// Ward's error of using record i at point x (normal n):
//     eps_i(x) = |x - x_i| / R_i + sqrt(1 - n . n_i)
// (the 1988 paper's bound on the irradiance change, divided by E_i). A record is never used at a point
// whose normal faces away (n . n_i <= 0) or that lies in front of it (Ward's d_i test).
// Interpolation: at a fixed budget some points lie outside every record's classic validity radius, so
// the acceptance threshold a of Ward's weights w_i = 1/eps_i - 1/a is chosen per point as the error of
// its (K+1)-th best record: the K best records contribute, and the weights stay continuous as the
// ranking changes (the (K+1)-th has weight 0).
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"
#include "reference/tracer.h"
#include "util/result.h"

namespace skelgi::icache {

enum class Placement { Ward, Uniform, Skeleton };
std::string_view placement_name(Placement p);  // "ward", "uniform", "skeleton"
std::optional<Placement> parse_placement(std::string_view name);

// The first surface through one pixel centre.
struct PixelSurface {
    bool hit = false;
    glm::dvec3 p{0.0}, n{0.0};  // n faces the camera
    glm::dvec3 albedo{0.0};
    double footprint = 0.0;  // world size of one pixel at p (distance * pixel angle)
    double harmonic = 0.0;   // harmonic mean distance to the surfaces the hemisphere at p sees (inf: none)
};

struct ViewSurfaces {
    int width = 0, height = 0;
    std::vector<PixelSurface> pixels;  // row-major, row 0 at the top
    double ms = 0.0;
};

struct ViewOptions {
    int width = 160, height = 120;
    // Cosine-distributed first-hit rays per pixel for the harmonic mean distance: rays only (no paths),
    // so every pixel can afford them and Ward's placement knows R before any record exists.
    int distance_rays = 64;
    std::uint64_t seed = 1;
    int threads = 0;
};

// Errors: a camera that defines no view, a size out of 1..4096.
Result<ViewSurfaces> view_surfaces(const reference::Tracer& tracer, const Camera& camera, const ViewOptions& options);

// Hit pixels in the order of a Hilbert curve over the image: consecutive entries are screen neighbours,
// so equal runs of it are compact screen-space strata.
std::vector<std::uint32_t> hilbert_order(const ViewSurfaces& view);

// Exactly min(n, hit pixels) distinct pixels: the i-th takes the density's cumulative sum along the
// Hilbert curve at (i + u_i) / n (one jittered sample per stratum of equal mass); a pixel chosen twice
// moves to the next unused pixel along the curve. A constant density is the uniform placement.
std::vector<std::uint32_t> place_by_density(const ViewSurfaces& view, std::span<const double> density, std::size_t n,
                                            std::uint64_t seed);

struct RadiusClamp {
    // R is clamped to [min_pixels, max_pixels] pixel footprints at the record: without a floor, Ward's
    // criterion piles records into corners (R -> 0); without a ceiling, one record covers a whole floor.
    double min_pixels = 1.0;
    double max_pixels = 64.0;
};
double clamped_radius(const PixelSurface& s, const RadiusClamp& clamp);

// Ward's error of record (x_i, n_i, R_i) at (x, n); infinity where the record may not be used there.
double ward_error(glm::dvec3 x, glm::dvec3 n, glm::dvec3 xi, glm::dvec3 ni, double Ri);

// Ward's criterion at a fixed budget: records are added one at a time where the current error (the
// smallest eps over the records so far) is largest; pixels no record may serve come first, farthest in
// screen space from the records first. The classic algorithm adds a record wherever eps > a; this is the
// same criterion with the threshold lowered until n records exist.
std::vector<std::uint32_t> place_ward(const ViewSurfaces& view, std::size_t n, const RadiusClamp& clamp);

// The skeleton's density per pixel from per-pixel node ids (kNoNode: none) and the skeleton's per-node
// irradiance (luminance) on its graph. A pixel gets
//     floor + G(node) * footprint + border
// with G the largest change of the estimate toward a graph neighbour per unit length (W/m^2 per m;
// times the footprint: per pixel), `border` the jump of the estimate to a 4-neighbour pixel of another
// node spread over the record spacing around it, and `floor` a fraction of the mean of the other terms
// so that uniform regions still get records. Returns a density for every pixel (0 on misses).
struct SkeletonDensityOptions {
    double floor_fraction = 0.25;
    std::size_t records = 1000;  // sets the spreading radius of the border term: sqrt(pixels / records)
};
struct SkeletonNodes {
    std::span<const glm::dvec3> position;
    std::span<const double> irradiance;  // luminance, W/m^2
    // Undirected edges (a, b).
    std::span<const std::pair<std::uint32_t, std::uint32_t>> edges;
};
std::vector<double> skeleton_density(const ViewSurfaces& view, std::span<const std::uint32_t> pixel_node,
                                     const SkeletonNodes& nodes, const SkeletonDensityOptions& options);

struct Record {
    std::uint32_t pixel = 0;
    glm::dvec3 p{0.0}, n{0.0};
    glm::dvec3 E{0.0};  // W/m^2
    double R = 0.0;     // clamped harmonic mean distance
};

struct RecordOptions {
    std::uint64_t spp = 256;  // reference paths per record (its hemisphere gather)
    std::uint64_t seed = 1;
    int threads = 0;
    RadiusClamp clamp;
};

// Gathers every record's irradiance with the reference tracer.
std::vector<Record> compute_records(const reference::Tracer& tracer, const ViewSurfaces& view,
                                    std::span<const std::uint32_t> pixels, const RecordOptions& options,
                                    reference::TraceStats* stats = nullptr);

struct InterpolateOptions {
    int neighbours = 4;  // K
    int threads = 0;
};

// Irradiance per pixel from the cache (0 on misses; the nearest usable record where fewer than K+1 are).
reference::Image interpolate(const ViewSurfaces& view, std::span<const Record> records,
                             const InterpolateOptions& options);

// The reference at the same points the cache is queried at: the tracer's irradiance at each hit pixel.
// *noise (optional) receives its own relative L2 standard error, sqrt(sum stderr^2 / sum E^2): the floor
// under any error measured against it.
reference::Image reference_image(const reference::Tracer& tracer, const ViewSurfaces& view, std::uint64_t spp,
                                 std::uint64_t seed, int threads, double* noise = nullptr);

struct ImageError {
    double relative_l2 = 0.0;    // ||I - R|| / ||R|| over hit pixels and RGB
    double mean_relative = 0.0;  // mean over hit pixels with R > 0 of |I - R| / R (luminance)
    double ssim = 0.0;           // mean SSIM (7x7 windows) of the tone-mapped luminance, R's exposure
};
// Errors: images of different sizes.
Result<ImageError> image_error(const ViewSurfaces& view, const reference::Image& image, const reference::Image& ref);

// Display: x / (1 + x) of irradiance times `exposure`, sRGB-encoded, RGBA8; misses black.
std::vector<std::uint8_t> tone_map(const reference::Image& image, double exposure);
// An exposure that maps the 95th percentile luminance of the hit pixels to 1.
double auto_exposure(const ViewSurfaces& view, const reference::Image& image);
// The tone-mapped image darkened, with each record's pixel marked (a bright dot).
std::vector<std::uint8_t> record_overlay(const reference::Image& image, double exposure, std::span<const Record> records);
// Where the cache is wrong, RGBA8 sRGB: per hit pixel log2 of the cached over the reference luminance in
// error_colour (util/colour.h: white exact, blue too dark, red too bright, +-3 stops), magenta where the cache
// is 0 under light, grey where the reference is 0, black for misses; each record's pixel a black dot, so the
// placement can be read against the error. Images of other sizes than the view give an all-black map.
std::vector<std::uint8_t> error_map(const ViewSurfaces& view, const reference::Image& image, const reference::Image& ref,
                                    std::span<const Record> records);

}  // namespace skelgi::icache
