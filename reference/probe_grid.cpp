#include "reference/probe_grid.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>

#include "reference/rng.h"
#include "util/parallel.h"

namespace skelgi::reference {

std::array<double, 9> sh_basis(glm::dvec3 d) {
    // Real SH constants: sqrt(1/(4 pi)), sqrt(3/(4 pi)), sqrt(15/(4 pi)), sqrt(5/(16 pi)), sqrt(15/(16 pi)).
    return {0.282095,
            0.488603 * d.y,
            0.488603 * d.z,
            0.488603 * d.x,
            1.092548 * d.x * d.y,
            1.092548 * d.y * d.z,
            0.315392 * (3.0 * d.z * d.z - 1.0),
            1.092548 * d.x * d.z,
            0.546274 * (d.x * d.x - d.y * d.y)};
}

glm::dvec3 sh_irradiance(const std::array<glm::vec3, 9>& sh, glm::dvec3 n) {
    constexpr double pi = std::numbers::pi;
    constexpr double band[9] = {pi, 2 * pi / 3, 2 * pi / 3, 2 * pi / 3, pi / 4, pi / 4, pi / 4, pi / 4, pi / 4};
    const std::array<double, 9> y = sh_basis(n);
    glm::dvec3 e(0.0);
    for (int i = 0; i < 9; ++i) e += band[i] * y[std::size_t(i)] * glm::dvec3(sh[std::size_t(i)]);
    return glm::max(e, glm::dvec3(0.0));
}

ProbeGrid build_probe_grid(const Tracer& tracer, const Aabb& box, const ProbeOptions& options) {
    const auto start = std::chrono::steady_clock::now();
    ProbeGrid g;
    const glm::dvec3 extent = glm::max(box.max - box.min, glm::dvec3(1e-9));
    const double cell = std::cbrt(extent.x * extent.y * extent.z / double(std::max<std::size_t>(1, options.target_probes)));
    for (int a = 0; a < 3; ++a) g.dims[a] = std::max(1, int(std::lround(extent[a] / cell)));
    g.spacing = extent / glm::dvec3(g.dims);
    g.origin = box.min + 0.5 * g.spacing;
    const std::size_t count = std::size_t(g.dims.x) * std::size_t(g.dims.y) * std::size_t(g.dims.z);
    g.total.assign(count, {});
    g.indirect.assign(count, {});
    g.rays_per_probe = std::max(1, options.rays_per_probe);
    const int n = g.rays_per_probe;
    std::atomic<std::uint64_t> rays{0};
    parallel_for(count, options.threads, nullptr, [&](std::size_t i) {
        const glm::ivec3 c(int(i % std::size_t(g.dims.x)), int((i / std::size_t(g.dims.x)) % std::size_t(g.dims.y)),
                           int(i / (std::size_t(g.dims.x) * std::size_t(g.dims.y))));
        const glm::dvec3 p = g.origin + glm::dvec3(c) * g.spacing;
        Rng rng(mix_seed(options.seed, i), i);
        const double offset = rng.uniform();
        std::array<glm::dvec3, 9> total{}, indirect{};
        std::uint64_t r = 0;
        // Spherical Fibonacci directions (even coverage for few rays), rotated per probe.
        constexpr double golden = 0.6180339887498949;
        for (int k = 0; k < n; ++k) {
            const double z = 1.0 - (2.0 * k + 1.0) / n;
            const double rad = std::sqrt(std::max(0.0, 1.0 - z * z));
            const double phi = 2.0 * std::numbers::pi * std::fmod(k * golden + offset, 1.0);
            const glm::dvec3 d(rad * std::cos(phi), rad * std::sin(phi), z);
            glm::dvec3 emitted;
            const glm::dvec3 L = tracer.incoming_radiance(p, d, mix_seed(options.seed + 1, i), std::uint64_t(k),
                                                          options.max_bounces, &r, &emitted);
            const std::array<double, 9> y = sh_basis(d);
            for (std::size_t j = 0; j < 9; ++j) {
                total[j] += y[j] * L;
                indirect[j] += y[j] * (L - emitted);
            }
        }
        const double w = 4.0 * std::numbers::pi / n;
        for (std::size_t j = 0; j < 9; ++j) {
            total[j] *= w;
            indirect[j] *= w;
        }
        // A delta light's radiance is a Dirac of weight E_perp in its direction: its SH coefficients are
        // E_perp Y_lm(direction).
        for (const Tracer::DeltaArrival& a : tracer.delta_lights_at(p)) {
            const std::array<double, 9> y = sh_basis(a.direction);
            for (std::size_t j = 0; j < 9; ++j) total[j] += y[j] * a.irradiance;
        }
        for (std::size_t j = 0; j < 9; ++j) {
            g.total[i][j] = glm::vec3(total[j]);
            g.indirect[i][j] = glm::vec3(indirect[j]);
        }
        rays.fetch_add(r, std::memory_order_relaxed);
    });
    g.rays = rays.load();
    g.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return g;
}

glm::dvec3 probe_irradiance(const ProbeGrid& g, const Tracer& tracer, glm::dvec3 p, glm::dvec3 n, bool indirect_only) {
    if (g.count() == 0) return glm::dvec3(0.0);
    const auto& coeffs = indirect_only ? g.indirect : g.total;
    const glm::dvec3 start = p + n * (1e-4 * tracer.scene_diagonal());
    const glm::dvec3 f = (p - g.origin) / g.spacing;
    glm::ivec3 base;
    glm::dvec3 t;
    for (int a = 0; a < 3; ++a) {
        base[a] = std::clamp(int(std::floor(f[a])), 0, std::max(0, g.dims[a] - 2));
        t[a] = std::clamp(f[a] - base[a], 0.0, 1.0);
    }
    auto probe_at = [&](glm::ivec3 c) {
        return std::size_t(c.x) + std::size_t(g.dims.x) * (std::size_t(c.y) + std::size_t(g.dims.y) * std::size_t(c.z));
    };
    // Weight of a probe from the point's side: 0 when hidden, DDGI's smooth back-face term otherwise.
    auto side_weight = [&](glm::ivec3 c, glm::dvec3& to) {
        const glm::dvec3 q = g.origin + glm::dvec3(c) * g.spacing;
        to = q - p;
        const double len = glm::length(to);
        const double cosine = len > 0.0 ? glm::dot(to / len, n) : 1.0;
        const double w = 0.25 * (1.0 + cosine) * (1.0 + cosine);
        if (w <= 0.0 || !tracer.visible(start, q)) return 0.0;
        return w;
    };
    glm::dvec3 sum(0.0);
    double wsum = 0.0;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::ivec3 o(corner & 1, (corner >> 1) & 1, (corner >> 2) & 1);
        const glm::ivec3 c = glm::min(base + o, g.dims - 1);
        double w = 1.0;
        for (int a = 0; a < 3; ++a) w *= o[a] ? t[a] : 1.0 - t[a];
        if (w <= 0.0) continue;
        glm::dvec3 to;
        w *= side_weight(c, to);
        if (w <= 0.0) continue;
        sum += w * sh_irradiance(coeffs[probe_at(c)], n);
        wsum += w;
    }
    if (wsum > 0.0) return sum / wsum;
    for (int z = -1; z <= 2; ++z)
        for (int y = -1; y <= 2; ++y)
            for (int x = -1; x <= 2; ++x) {
                const glm::ivec3 c = base + glm::ivec3(x, y, z);
                if (!glm::all(glm::greaterThanEqual(c, glm::ivec3(0))) || !glm::all(glm::lessThan(c, g.dims))) continue;
                glm::dvec3 to;
                double w = side_weight(c, to);
                if (w <= 0.0) continue;
                w /= std::max(glm::dot(to, to), 1e-12);
                sum += w * sh_irradiance(coeffs[probe_at(c)], n);
                wsum += w;
            }
    return wsum > 0.0 ? sum / wsum : glm::dvec3(0.0);
}

}  // namespace skelgi::reference
