// The bookkeeping of accuracy reports: sample points over a scene's surfaces, classify them by the
// reference's own direct share, and summarise factor errors max(E/R, R/E).
#pragma once
#include <cstdint>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/query_points.h"
#include "engine/scene/scene.h"
#include "reference/tracer.h"

namespace skelgi::reference {

// n points stratified over the area of every non-emissive triangle: the i-th point takes the area CDF at
// (i + u_i) / n, then a uniform point of that triangle. Its side (normal) is the one whose 16 probe rays
// meet more front faces: walls face the void they bound, so this picks the room over the exterior or the
// inside of a solid. A point whose better side meets front faces with under half its rays (the outside
// of a closed building, the inside of a wall) is redrawn within its stratum, up to 16 times, else
// dropped, and so is a point no light reaches (Tracer::reaches_light over `unlit_after` samples: 65 536 is
// the reference's rule for an exact 0; only when the scene emits: inside two overlapping solids, a sealed
// room; such a point's stratum is not redrawn, its neighbours are as dark). The
// strata are then refined (up to 7 times, the later rounds with a growing margin) until at least n points
// are kept, and every (kept / n)-th is returned. When under half of n are kept (a file wound
// inconsistently), the sides are chosen instead by rays that hit anything at all. Exactly n points come
// back; fewer only when the scene keeps almost no surface (then the caller says so).
std::vector<QueryPoint> sample_surface_points(const Scene& scene, const Tracer& tracer, std::size_t n,
                                              std::uint64_t seed, std::uint64_t unlit_after = 65536);

enum class PointClass { Direct, Indirect, Dark };
inline constexpr std::string_view kClassNames[3] = {"direct", "indirect", "dark"};

// Direct: at least a fifth of the reference's irradiance arrives straight from a light (the light is in
// view and matters). Dark: not direct and over 100x below the brightest decile of the scene's points
// (`bright`, the p90 luminance). Indirect: the rest.
PointClass classify(const PointIrradiance& reference, double bright);

// max(E/R, R/E) on luminance; infinity when exactly one of the two is zero, 1 when both are.
double factor_error(double estimate, double reference);

struct FactorSummary {
    std::size_t points = 0;
    double median = std::numeric_limits<double>::quiet_NaN();
    double p90 = std::numeric_limits<double>::quiet_NaN();
    double max = std::numeric_limits<double>::quiet_NaN();
    double within_2x = std::numeric_limits<double>::quiet_NaN();  // fraction of points with factor <= 2
    double upper_bound = std::numeric_limits<double>::quiet_NaN();  // fraction with E >= R
};

// factors and over (E >= R per point) in the same order.
FactorSummary summarize(std::span<const double> factors, std::span<const std::uint8_t> over);

// Linear-interpolated quantile of unsorted values, q in [0, 1]; NaN for none.
double quantile(std::vector<double> values, double q);

}  // namespace skelgi::reference
