#include "reference/accuracy.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "reference/rng.h"

namespace skelgi::reference {

namespace {

// What cosine-distributed rays from p on the side of n meet: the outside (no hit), a front face (the
// void of the scene: walls face the rooms they bound) or a back face (the inside of a closed solid).
struct SideView {
    int escaped = 0, front = 0, back = 0;
};

SideView look_around(const Tracer& tracer, glm::dvec3 p, glm::dvec3 n, Rng& rng, int rays) {
    glm::dvec3 t = std::abs(n.x) > 0.5 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
    t = glm::normalize(glm::cross(n, t));
    const glm::dvec3 b = glm::cross(n, t);
    const glm::dvec3 origin = p + n * (1e-5 * tracer.scene_diagonal());
    SideView v;
    for (int i = 0; i < rays; ++i) {
        const double u1 = rng.uniform(), u2 = rng.uniform();
        const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
        const glm::dvec3 d = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + n * std::sqrt(1.0 - u1);
        const Tracer::RayHit h = tracer.first_hit(origin, d);
        if (h.distance < 0.0) ++v.escaped;
        else if (h.front) ++v.front;
        else ++v.back;
    }
    return v;
}

}  // namespace

std::vector<QueryPoint> sample_surface_points(const Scene& scene, const Tracer& tracer, std::size_t n,
                                              std::uint64_t seed, std::uint64_t unlit_after) {
    struct Tri {
        std::uint32_t mesh, tri;
    };
    std::vector<Tri> tris;
    std::vector<double> cdf;
    double total = 0.0;
    for (std::uint32_t m = 0; m < scene.meshes.size(); ++m) {
        const Mesh& mesh = scene.meshes[m];
        if (mesh.material < scene.materials.size() && scene.materials[mesh.material].emissive()) continue;
        for (std::uint32_t t = 0; t < mesh.triangle_count(); ++t) {
            const glm::dvec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                             c = mesh.positions[mesh.indices[3 * t + 2]];
            const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
            if (!(area > 0.0)) continue;
            total += area;
            tris.push_back({m, t});
            cdf.push_back(total);
        }
    }
    std::vector<QueryPoint> points;
    if (tris.empty() || n == 0) return points;
    points.reserve(n);
    constexpr int kProbeRays = 16;
    constexpr int kTries = 16;
    constexpr std::uint64_t kRounds = 8;
    const bool by_light = tracer.has_lights();
    // First by front faces seen (needs consistently wound solids), and if that keeps too few points,
    // once more by rays that stay inside the scene (any winding, but cannot tell solids from rooms).
    // One pass: `strata` strata, each drawn until a point is kept (at most kTries times, so retries stay
    // inside the stratum and the kept points stay stratified).
    auto pass = [&](std::size_t strata, bool by_front, std::uint64_t round) {
        std::vector<QueryPoint> kept;
        Rng rng(seed, 0x5eed + round);
        for (std::size_t i = 0; i < strata; ++i) {
            for (int attempt = 0; attempt < kTries; ++attempt) {
                const double u = (double(i) + rng.uniform()) / double(strata) * total;
                const std::size_t k = std::min(std::size_t(std::lower_bound(cdf.begin(), cdf.end(), u) - cdf.begin()),
                                               tris.size() - 1);
                const Mesh& mesh = scene.meshes[tris[k].mesh];
                const std::uint32_t* idx = &mesh.indices[3 * std::size_t(tris[k].tri)];
                const glm::dvec3 a = mesh.positions[idx[0]], b = mesh.positions[idx[1]], c = mesh.positions[idx[2]];
                const double su = std::sqrt(double(rng.uniform())), v = rng.uniform();
                const glm::dvec3 p = (1.0 - su) * a + su * (1.0 - v) * b + su * v * c;
                glm::dvec3 normal = glm::normalize(glm::cross(b - a, c - a));
                const SideView front = look_around(tracer, p, normal, rng, kProbeRays);
                const SideView back = look_around(tracer, p, -normal, rng, kProbeRays);
                const int score_front = by_front ? front.front : kProbeRays - front.escaped;
                const int score_back = by_front ? back.front : kProbeRays - back.escaped;
                if (score_back > score_front) normal = -normal;
                if (2 * std::max(score_front, score_back) < kProbeRays) continue;  // outside, or inside a solid
                // No light reaches it (inside two overlapping solids, a sealed room): the reference would
                // be exactly 0 and the point useless to every comparison.
                const std::uint64_t light_seed = mix_seed(mix_seed(seed, 0x117 + round), i * kTries + std::size_t(attempt));
                // Dropped at once, not redrawn: its neighbours in the stratum are as dark, and each test
                // costs unlit_after samples.
                if (by_light && !tracer.reaches_light(p, normal, unlit_after, light_seed)) break;
                kept.push_back({mesh.name + "#" + std::to_string(i), p, normal});
                break;
            }
        }
        return kept;
    };
    for (bool by_front : {true, false}) {
        // Strata on dropped surfaces (the exterior) come back empty: refine until n points are kept.
        // The kept fraction of one pass is only an estimate of the next one's, so a pass can still fall a few
        // points short: each round after the fourth adds a wider margin, which makes n certain unless the
        // scene itself keeps almost nothing.
        std::size_t strata = n;
        for (std::uint64_t round = 0; round < kRounds; ++round) {
            points = pass(strata, by_front, round);
            if (points.size() >= n || points.empty()) break;
            const double margin = round < 3 ? 1.05 : 1.05 + 0.05 * double(round - 2);
            strata = std::max(strata + 1, std::size_t(std::ceil(double(strata) * double(n) / double(points.size()) * margin)));
        }
        if (2 * points.size() >= n) break;
    }
    if (points.size() <= n) return points;
    // Exactly n: every (size / n)-th kept point, which keeps the strata evenly represented.
    std::vector<QueryPoint> exact;
    exact.reserve(n);
    for (std::size_t k = 0; k < n; ++k) exact.push_back(points[(2 * k + 1) * points.size() / (2 * n)]);
    return exact;
}

PointClass classify(const PointIrradiance& reference, double bright) {
    const double e = luminance(reference.E);
    if (e > 0.0 && luminance(reference.E_direct) >= 0.2 * e) return PointClass::Direct;
    if (e < 1e-2 * bright) return PointClass::Dark;
    return PointClass::Indirect;
}

double factor_error(double estimate, double reference) {
    if (estimate == reference) return 1.0;
    if (estimate <= 0.0 || reference <= 0.0) return std::numeric_limits<double>::infinity();
    return std::max(estimate / reference, reference / estimate);
}

double quantile(std::vector<double> values, double q) {
    if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
    std::sort(values.begin(), values.end());
    const double pos = std::clamp(q, 0.0, 1.0) * double(values.size() - 1);
    const auto lo = std::size_t(std::floor(pos));
    const std::size_t hi = std::min(lo + 1, values.size() - 1);
    const double f = pos - double(lo);
    if (f == 0.0 || values[lo] == values[hi]) return values[lo];
    if (std::isinf(values[hi])) return values[hi];
    return values[lo] + f * (values[hi] - values[lo]);
}

FactorSummary summarize(std::span<const double> factors, std::span<const std::uint8_t> over) {
    FactorSummary s;
    s.points = factors.size();
    if (factors.empty()) return s;
    std::vector<double> v(factors.begin(), factors.end());
    s.median = quantile(v, 0.5);
    s.p90 = quantile(v, 0.9);
    s.max = *std::max_element(v.begin(), v.end());
    s.within_2x = double(std::count_if(v.begin(), v.end(), [](double f) { return f <= 2.0; })) / double(v.size());
    s.upper_bound = double(std::count_if(over.begin(), over.end(), [](std::uint8_t o) { return o != 0; })) /
                    double(over.size());
    return s;
}

}  // namespace skelgi::reference
