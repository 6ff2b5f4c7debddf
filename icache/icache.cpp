#include "icache/icache.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <fmt/core.h>

#include "reference/rng.h"
#include "skeleton/graph.h"
#include "util/colour.h"
#include "util/parallel.h"
#include "util/timing.h"

namespace skelgi::icache {

namespace {

using Clock = std::chrono::steady_clock;
constexpr double kInf = std::numeric_limits<double>::infinity();


// Orthonormal basis around a unit normal (Duff et al., "Building an Orthonormal Basis, Revisited", JCGT 2017).
void basis(glm::dvec3 n, glm::dvec3& t, glm::dvec3& b) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    t = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::dvec3(c, sign + n.y * n.y * a, -n.y);
}

double lum(glm::dvec3 c) { return reference::luminance(c); }

// The (x, y) cell of distance d along a Hilbert curve over a side x side square (side a power of two);
// the iterative form of the curve's recursive definition (Wikipedia, "Hilbert curve", d2xy).
glm::ivec2 hilbert_cell(std::uint64_t side, std::uint64_t d) {
    std::uint64_t x = 0, y = 0, t = d;
    for (std::uint64_t s = 1; s < side; s *= 2) {
        const std::uint64_t rx = 1 & (t / 2);
        const std::uint64_t ry = 1 & (t ^ rx);
        if (ry == 0) {
            if (rx == 1) {
                x = s - 1 - x;
                y = s - 1 - y;
            }
            std::swap(x, y);
        }
        x += s * rx;
        y += s * ry;
        t /= 4;
    }
    return {int(x), int(y)};
}

}  // namespace

std::string_view placement_name(Placement p) {
    switch (p) {
        case Placement::Ward: return "ward";
        case Placement::Uniform: return "uniform";
        case Placement::Skeleton: return "skeleton";
    }
    return "?";
}

std::optional<Placement> parse_placement(std::string_view name) {
    for (Placement p : {Placement::Ward, Placement::Uniform, Placement::Skeleton})
        if (placement_name(p) == name) return p;
    return std::nullopt;
}

Result<ViewSurfaces> view_surfaces(const reference::Tracer& tracer, const Camera& camera, const ViewOptions& options) {
    if (options.width < 1 || options.height < 1 || options.width > 4096 || options.height > 4096)
        return make_error(fmt::format("image size {}x{} out of range (1..4096)", options.width, options.height));
    const glm::dvec3 eye(camera.eye);
    const glm::dvec3 fwd = glm::normalize(glm::dvec3(camera.target) - eye);
    if (!std::isfinite(fwd.x) || glm::length(glm::cross(fwd, glm::dvec3(camera.up))) <= 0.0)
        return make_error("camera '" + camera.name + "': eye, target and up do not define a view");
    const auto t0 = Clock::now();
    // The same pinhole as Tracer::render, through pixel centres.
    const glm::dvec3 right = glm::normalize(glm::cross(fwd, glm::dvec3(camera.up)));
    const glm::dvec3 up = glm::cross(right, fwd);
    const double tan_half = std::tan(glm::radians(double(camera.fov_y_deg)) * 0.5);
    const double aspect = double(options.width) / double(options.height);
    const double pixel_angle = 2.0 * tan_half / double(options.height);
    // Distance rays start this far off the surface so they cannot hit it again.
    const double offset = 1e-5 * std::max(tracer.scene_diagonal(), 1e-9);
    const int rays = std::max(1, options.distance_rays);

    ViewSurfaces view;
    view.width = options.width;
    view.height = options.height;
    view.pixels.resize(std::size_t(options.width) * std::size_t(options.height));
    parallel_for(std::size_t(options.height), options.threads, nullptr, [&](std::size_t row) {
        for (int col = 0; col < options.width; ++col) {
            const std::size_t i = row * std::size_t(options.width) + std::size_t(col);
            const double px = (double(col) + 0.5) / double(options.width);
            const double py = (double(row) + 0.5) / double(options.height);
            const glm::dvec3 d = glm::normalize(fwd + right * ((2.0 * px - 1.0) * tan_half * aspect) +
                                                up * ((1.0 - 2.0 * py) * tan_half));
            const reference::Tracer::SurfaceHit h = tracer.surface_hit(eye, d);
            PixelSurface& s = view.pixels[i];
            if (!h.hit) continue;
            s.hit = true;
            s.p = h.position;
            s.n = h.normal;
            s.albedo = h.albedo;
            s.footprint = h.distance * pixel_angle;
            glm::dvec3 t, b;
            basis(s.n, t, b);
            reference::Rng rng(reference::mix_seed(options.seed, i), i);
            double inverse_sum = 0.0;
            for (int k = 0; k < rays; ++k) {
                const double u1 = rng.uniform(), u2 = rng.uniform();
                const double r = std::sqrt(u1), phi = 2.0 * std::numbers::pi * u2;
                const glm::dvec3 w = t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + s.n * std::sqrt(1.0 - u1);
                const reference::Tracer::RayHit e = tracer.first_hit(s.p + s.n * offset, w);
                if (e.distance > 0.0) inverse_sum += 1.0 / e.distance;  // an escaping ray adds 1/inf = 0
            }
            s.harmonic = inverse_sum > 0.0 ? double(rays) / inverse_sum : kInf;
        }
    });
    view.ms = ms_since(t0);
    return view;
}

std::vector<std::uint32_t> hilbert_order(const ViewSurfaces& view) {
    std::uint64_t side = 1;
    while (side < std::uint64_t(std::max(view.width, view.height))) side *= 2;
    std::vector<std::uint32_t> order;
    for (std::uint64_t d = 0; d < side * side; ++d) {
        const glm::ivec2 c = hilbert_cell(side, d);
        if (c.x >= view.width || c.y >= view.height) continue;
        const std::size_t i = std::size_t(c.y) * std::size_t(view.width) + std::size_t(c.x);
        if (view.pixels[i].hit) order.push_back(std::uint32_t(i));
    }
    return order;
}

std::vector<std::uint32_t> place_by_density(const ViewSurfaces& view, std::span<const double> density, std::size_t n,
                                            std::uint64_t seed) {
    const std::vector<std::uint32_t> order = hilbert_order(view);
    const std::size_t count = std::min(n, order.size());
    std::vector<std::uint32_t> out;
    if (count == 0) return out;
    std::vector<double> cumulative(order.size());
    double total = 0.0;
    for (std::size_t j = 0; j < order.size(); ++j) {
        const double d = order[j] < density.size() ? density[order[j]] : 0.0;
        total += std::isfinite(d) && d > 0.0 ? d : 0.0;
        cumulative[j] = total;
    }
    // A density that is zero everywhere says nothing: fall back to uniform.
    if (!(total > 0.0)) {
        for (std::size_t j = 0; j < order.size(); ++j) cumulative[j] = double(j + 1);
        total = double(order.size());
    }
    std::vector<std::uint8_t> used(order.size(), 0);
    reference::Rng rng(reference::mix_seed(seed, 0x1cace), 17);
    out.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const double target = (double(i) + rng.uniform()) / double(count) * total;
        std::size_t j = std::size_t(std::upper_bound(cumulative.begin(), cumulative.end(), target) - cumulative.begin());
        j = std::min(j, order.size() - 1);
        while (used[j]) j = (j + 1) % order.size();  // count <= order.size(): an unused pixel exists
        used[j] = 1;
        out.push_back(order[j]);
    }
    return out;
}

double clamped_radius(const PixelSurface& s, const RadiusClamp& clamp) {
    const double lo = clamp.min_pixels * s.footprint, hi = clamp.max_pixels * s.footprint;
    return std::clamp(s.harmonic, lo, std::max(lo, hi));
}

double ward_error(glm::dvec3 x, glm::dvec3 n, glm::dvec3 xi, glm::dvec3 ni, double Ri) {
    const double c = glm::dot(n, ni);
    if (c <= 0.0 || !(Ri > 0.0)) return kInf;
    // Ward's "in front" test: x behind the record's tangent plane (seen along the mean normal) lies
    // where the record's hemisphere did not look; a small tolerance keeps flat neighbours usable.
    if (glm::dot(x - xi, 0.5 * (n + ni)) < -0.05 * Ri) return kInf;
    return glm::length(x - xi) / Ri + std::sqrt(std::max(0.0, 1.0 - c));
}

std::vector<std::uint32_t> place_ward(const ViewSurfaces& view, std::size_t n, const RadiusClamp& clamp) {
    std::vector<std::uint32_t> hit;
    for (std::size_t i = 0; i < view.pixels.size(); ++i)
        if (view.pixels[i].hit) hit.push_back(std::uint32_t(i));
    const std::size_t count = std::min(n, hit.size());
    std::vector<std::uint32_t> out;
    if (count == 0) return out;
    std::vector<double> best_eps(hit.size(), kInf), best_screen(hit.size(), kInf);
    std::vector<std::uint8_t> chosen(hit.size(), 0);
    auto screen = [&](std::uint32_t i) {
        return glm::dvec2(double(i % std::uint32_t(view.width)), double(i / std::uint32_t(view.width)));
    };
    // The first record at the hit pixel nearest the image centre; then always where the error is largest.
    const glm::dvec2 centre(0.5 * (view.width - 1), 0.5 * (view.height - 1));
    std::size_t pick = 0;
    for (std::size_t j = 1; j < hit.size(); ++j)
        if (glm::length(screen(hit[j]) - centre) < glm::length(screen(hit[pick]) - centre)) pick = j;
    for (std::size_t k = 0; k < count; ++k) {
        if (k > 0) {
            // Pixels no record may serve first (farthest on screen from any record), then the largest eps.
            double best = -1.0;
            for (std::size_t j = 0; j < hit.size(); ++j) {
                if (chosen[j]) continue;
                const double priority = std::isfinite(best_eps[j]) ? best_eps[j] : 1e30 + best_screen[j];
                if (priority > best) {
                    best = priority;
                    pick = j;
                }
            }
        }
        chosen[pick] = 1;
        out.push_back(hit[pick]);
        const PixelSurface& r = view.pixels[hit[pick]];
        const double R = clamped_radius(r, clamp);
        const glm::dvec2 rs = screen(hit[pick]);
        for (std::size_t j = 0; j < hit.size(); ++j) {
            const PixelSurface& s = view.pixels[hit[j]];
            best_eps[j] = std::min(best_eps[j], ward_error(s.p, s.n, r.p, r.n, R));
            best_screen[j] = std::min(best_screen[j], glm::length(screen(hit[j]) - rs));
        }
    }
    return out;
}

std::vector<double> skeleton_density(const ViewSurfaces& view, std::span<const std::uint32_t> pixel_node,
                                     const SkeletonNodes& nodes, const SkeletonDensityOptions& options) {
    const std::size_t count = view.pixels.size();
    const std::size_t node_count = nodes.irradiance.size();
    auto node_of = [&](std::size_t i) -> std::uint32_t {
        if (i >= pixel_node.size() || !view.pixels[i].hit) return kNoNode;
        const std::uint32_t nd = pixel_node[i];
        return nd < node_count ? nd : kNoNode;
    };
    auto value = [&](std::uint32_t nd) { return std::isfinite(nodes.irradiance[nd]) ? nodes.irradiance[nd] : 0.0; };
    // Per node: the steepest change of the estimate toward a graph neighbour, per unit length.
    std::vector<double> slope(node_count, 0.0);
    for (const auto& [a, b] : nodes.edges) {
        if (a >= node_count || b >= node_count || a >= nodes.position.size() || b >= nodes.position.size()) continue;
        const double len = glm::length(nodes.position[a] - nodes.position[b]);
        if (!(len > 0.0)) continue;
        const double g = std::abs(value(a) - value(b)) / len;
        slope[a] = std::max(slope[a], g);
        slope[b] = std::max(slope[b], g);
    }
    // Per pixel: the jump of the estimate across a node-region border (4-neighbours of another node).
    const int w = view.width, h = view.height;
    std::vector<double> jump(count, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            const std::uint32_t a = node_of(i);
            if (a == kNoNode) continue;
            const int nx[4] = {x - 1, x + 1, x, x};
            const int ny[4] = {y, y, y - 1, y + 1};
            for (int k = 0; k < 4; ++k) {
                if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
                const std::uint32_t b = node_of(std::size_t(ny[k]) * std::size_t(w) + std::size_t(nx[k]));
                if (b != kNoNode && b != a) jump[i] = std::max(jump[i], std::abs(value(a) - value(b)));
            }
        }
    // Spread each jump over a band as wide as the record spacing (a box filter, separable): a jump J
    // spread over s pixels is the same density as a gradient of J / s per pixel.
    std::size_t hit_count = 0;
    for (const PixelSurface& s : view.pixels) hit_count += s.hit ? 1 : 0;
    const double spacing = std::sqrt(double(std::max<std::size_t>(hit_count, 1)) / double(std::max<std::size_t>(options.records, 1)));
    const int r = std::max(1, int(std::lround(0.5 * spacing)));
    const double norm = 1.0 / double(2 * r + 1);
    std::vector<double> tmp(count, 0.0), border(count, 0.0);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double sum = 0.0;
            for (int dx = -r; dx <= r; ++dx)
                if (x + dx >= 0 && x + dx < w) sum += jump[std::size_t(y) * std::size_t(w) + std::size_t(x + dx)];
            tmp[std::size_t(y) * std::size_t(w) + std::size_t(x)] = sum * norm;
        }
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            double sum = 0.0;
            for (int dy = -r; dy <= r; ++dy)
                if (y + dy >= 0 && y + dy < h) sum += tmp[std::size_t(y + dy) * std::size_t(w) + std::size_t(x)];
            border[std::size_t(y) * std::size_t(w) + std::size_t(x)] = sum * norm;
        }
    std::vector<double> density(count, 0.0);
    double mean = 0.0;
    for (std::size_t i = 0; i < count; ++i) {
        if (!view.pixels[i].hit) continue;
        const std::uint32_t nd = node_of(i);
        density[i] = (nd != kNoNode ? slope[nd] * view.pixels[i].footprint : 0.0) + border[i];
        mean += density[i];
    }
    mean /= double(std::max<std::size_t>(hit_count, 1));
    // Where the skeleton sees no change at all the placement is uniform.
    const double floor = mean > 0.0 && std::isfinite(mean) ? options.floor_fraction * mean : 1.0;
    for (std::size_t i = 0; i < count; ++i)
        if (view.pixels[i].hit) density[i] = std::isfinite(density[i]) ? density[i] + floor : floor;
    return density;
}

std::vector<Record> compute_records(const reference::Tracer& tracer, const ViewSurfaces& view,
                                    std::span<const std::uint32_t> pixels, const RecordOptions& options,
                                    reference::TraceStats* stats) {
    std::vector<QueryPoint> points;
    points.reserve(pixels.size());
    for (std::uint32_t i : pixels) points.push_back({std::to_string(i), view.pixels[i].p, view.pixels[i].n});
    reference::PointOptions o;
    o.trace.seed = options.seed;
    o.trace.threads = options.threads;
    o.trace.progress = false;
    o.spp = std::max<std::uint64_t>(1, options.spp);
    const std::vector<reference::PointIrradiance> E = tracer.irradiance(points, o, stats);
    std::vector<Record> out;
    out.reserve(pixels.size());
    for (std::size_t k = 0; k < pixels.size(); ++k) {
        const PixelSurface& s = view.pixels[pixels[k]];
        out.push_back({pixels[k], s.p, s.n, E[k].E, clamped_radius(s, options.clamp)});
    }
    return out;
}

reference::Image interpolate(const ViewSurfaces& view, std::span<const Record> records,
                             const InterpolateOptions& options) {
    reference::Image img;
    img.width = view.width;
    img.height = view.height;
    img.pixels.assign(view.pixels.size(), glm::vec3(0.0f));
    const int K = std::clamp(options.neighbours, 1, 64);
    parallel_for(std::size_t(view.height), options.threads, nullptr, [&](std::size_t row) {
        std::vector<std::pair<double, std::uint32_t>> best;  // the K+1 smallest errors, ascending
        best.reserve(std::size_t(K) + 2);
        for (int col = 0; col < view.width; ++col) {
            const std::size_t i = row * std::size_t(view.width) + std::size_t(col);
            const PixelSurface& s = view.pixels[i];
            if (!s.hit || records.empty()) continue;
            best.clear();
            for (std::size_t r = 0; r < records.size(); ++r) {
                const double e = ward_error(s.p, s.n, records[r].p, records[r].n, records[r].R);
                if (!std::isfinite(e)) continue;
                if (best.size() == std::size_t(K) + 1 && e >= best.back().first) continue;
                auto at = std::upper_bound(best.begin(), best.end(), std::make_pair(e, std::uint32_t(r)));
                best.insert(at, {e, std::uint32_t(r)});
                if (best.size() > std::size_t(K) + 1) best.pop_back();
            }
            glm::dvec3 E(0.0);
            if (best.empty()) {
                // No record may serve this point by Ward's tests (a lone surface orientation): the nearest
                // record in space is a better guess than black.
                double nearest = kInf;
                for (const Record& rec : records) {
                    const double d = glm::length(rec.p - s.p);
                    if (d < nearest) {
                        nearest = d;
                        E = rec.E;
                    }
                }
            } else if (best.front().first <= 1e-12) {
                E = records[best.front().second].E;  // the point is a record
            } else {
                // Threshold a: the (K+1)-th error, or twice the largest when fewer records are usable.
                const bool full = best.size() == std::size_t(K) + 1;
                const double a = full ? best.back().first : 2.0 * best.back().first;
                const std::size_t used = full ? std::size_t(K) : best.size();
                double wsum = 0.0;
                for (std::size_t k = 0; k < used; ++k) {
                    const double wk = 1.0 / best[k].first - 1.0 / a;
                    if (wk <= 0.0) continue;
                    E += wk * records[best[k].second].E;
                    wsum += wk;
                }
                E = wsum > 0.0 ? E / wsum : records[best.front().second].E;
            }
            img.pixels[i] = glm::vec3(E);
        }
    });
    return img;
}

reference::Image reference_image(const reference::Tracer& tracer, const ViewSurfaces& view, std::uint64_t spp,
                                 std::uint64_t seed, int threads, double* noise) {
    std::vector<std::uint32_t> hit;
    std::vector<QueryPoint> points;
    for (std::size_t i = 0; i < view.pixels.size(); ++i)
        if (view.pixels[i].hit) {
            hit.push_back(std::uint32_t(i));
            points.push_back({std::to_string(i), view.pixels[i].p, view.pixels[i].n});
        }
    reference::PointOptions o;
    o.trace.seed = seed;
    o.trace.threads = threads;
    o.trace.progress = false;
    o.spp = std::max<std::uint64_t>(1, spp);
    const std::vector<reference::PointIrradiance> E = tracer.irradiance(points, o);
    reference::Image img;
    img.width = view.width;
    img.height = view.height;
    img.pixels.assign(view.pixels.size(), glm::vec3(0.0f));
    double err2 = 0.0, sum2 = 0.0;
    for (std::size_t k = 0; k < hit.size(); ++k) {
        img.pixels[hit[k]] = glm::vec3(E[k].E);
        err2 += glm::dot(E[k].stderr_E, E[k].stderr_E);
        sum2 += glm::dot(E[k].E, E[k].E);
    }
    if (noise) *noise = sum2 > 0.0 ? std::sqrt(err2 / sum2) : 0.0;
    return img;
}

Result<ImageError> image_error(const ViewSurfaces& view, const reference::Image& image, const reference::Image& ref) {
    const std::size_t count = view.pixels.size();
    if (image.width != view.width || image.height != view.height || ref.width != view.width ||
        ref.height != view.height || image.pixels.size() != count || ref.pixels.size() != count)
        return make_error(fmt::format("image error: sizes differ ({}x{}, {}x{}, view {}x{})", image.width, image.height,
                                      ref.width, ref.height, view.width, view.height));
    ImageError e;
    double diff2 = 0.0, ref2 = 0.0, rel = 0.0;
    std::size_t rel_count = 0;
    for (std::size_t i = 0; i < count; ++i) {
        if (!view.pixels[i].hit) continue;
        const glm::dvec3 a(image.pixels[i]), b(ref.pixels[i]);
        diff2 += glm::dot(a - b, a - b);
        ref2 += glm::dot(b, b);
        const double lb = lum(b);
        if (lb > 0.0) {
            rel += std::abs(lum(a) - lb) / lb;
            ++rel_count;
        }
    }
    e.relative_l2 = ref2 > 0.0 ? std::sqrt(diff2 / ref2) : (diff2 > 0.0 ? kInf : 0.0);
    e.mean_relative = rel_count > 0 ? rel / double(rel_count) : 0.0;
    // SSIM (Wang, Bovik, Sheikh and Simoncelli 2004) on what a viewer sees: both images tone-mapped with
    // the reference's exposure, luminance in [0, 1], 7x7 windows, C1 = (0.01)^2, C2 = (0.03)^2.
    const double exposure = auto_exposure(view, ref);
    auto display = [&](const reference::Image& im) {
        std::vector<double> out(count, 0.0);
        for (std::size_t i = 0; i < count; ++i) {
            const double l = lum(glm::dvec3(im.pixels[i])) * exposure;
            out[i] = srgb_encode(l / (1.0 + l));
        }
        return out;
    };
    const std::vector<double> x = display(image), y = display(ref);
    constexpr int kWin = 7;
    constexpr double C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
    double ssim_sum = 0.0;
    std::size_t windows = 0;
    for (int wy = 0; wy + kWin <= view.height; ++wy)
        for (int wx = 0; wx + kWin <= view.width; ++wx) {
            double mx = 0, my = 0, sxx = 0, syy = 0, sxy = 0;
            for (int dy = 0; dy < kWin; ++dy)
                for (int dx = 0; dx < kWin; ++dx) {
                    const std::size_t i = std::size_t(wy + dy) * std::size_t(view.width) + std::size_t(wx + dx);
                    mx += x[i];
                    my += y[i];
                    sxx += x[i] * x[i];
                    syy += y[i] * y[i];
                    sxy += x[i] * y[i];
                }
            const double n = double(kWin * kWin);
            mx /= n;
            my /= n;
            const double vx = sxx / n - mx * mx, vy = syy / n - my * my, cxy = sxy / n - mx * my;
            ssim_sum += ((2 * mx * my + C1) * (2 * cxy + C2)) / ((mx * mx + my * my + C1) * (vx + vy + C2));
            ++windows;
        }
    e.ssim = windows > 0 ? ssim_sum / double(windows) : 1.0;
    return e;
}

double auto_exposure(const ViewSurfaces& view, const reference::Image& image) {
    std::vector<double> l;
    for (std::size_t i = 0; i < view.pixels.size() && i < image.pixels.size(); ++i)
        if (view.pixels[i].hit) l.push_back(lum(glm::dvec3(image.pixels[i])));
    if (l.empty()) return 1.0;
    const std::size_t k = std::min(l.size() - 1, std::size_t(0.95 * double(l.size())));
    std::nth_element(l.begin(), l.begin() + std::ptrdiff_t(k), l.end());
    return l[k] > 0.0 && std::isfinite(l[k]) ? 1.0 / l[k] : 1.0;
}

std::vector<std::uint8_t> tone_map(const reference::Image& image, double exposure) {
    std::vector<std::uint8_t> rgba(image.pixels.size() * 4, 255);
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            const double v = std::max(0.0, double(image.pixels[i][c]) * exposure);
            rgba[4 * i + std::size_t(c)] = to_unorm8(srgb_encode(v / (1.0 + v)));
        }
    return rgba;
}

std::vector<std::uint8_t> record_overlay(const reference::Image& image, double exposure, std::span<const Record> records) {
    std::vector<std::uint8_t> rgba = tone_map(image, exposure);
    for (std::size_t i = 0; i < rgba.size(); i += 4)
        for (std::size_t c = 0; c < 3; ++c) rgba[i + c] = std::uint8_t(rgba[i + c] / 2);
    for (const Record& r : records) {
        const std::size_t i = 4 * std::size_t(r.pixel);
        if (i + 3 >= rgba.size()) continue;
        rgba[i] = 255;
        rgba[i + 1] = 40;
        rgba[i + 2] = 40;
    }
    return rgba;
}

std::vector<std::uint8_t> error_map(const ViewSurfaces& view, const reference::Image& image, const reference::Image& ref,
                                    std::span<const Record> records) {
    const std::size_t n = view.pixels.size();
    std::vector<std::uint8_t> rgba(4 * n, 0);
    for (std::size_t i = 0; i < n; ++i) rgba[4 * i + 3] = 255;
    if (image.pixels.size() != n || ref.pixels.size() != n) return rgba;
    auto put = [&](std::size_t i, glm::vec3 c) {
        for (int k = 0; k < 3; ++k) rgba[4 * i + std::size_t(k)] = to_unorm8(srgb_encode(c[k]));
    };
    for (std::size_t i = 0; i < n; ++i) {
        if (!view.pixels[i].hit) continue;
        const double e = reference::luminance(glm::dvec3(image.pixels[i])), r = reference::luminance(glm::dvec3(ref.pixels[i]));
        if (!(r > 0.0)) put(i, glm::vec3(0.5f));
        else if (!(e > 0.0)) put(i, glm::vec3(1.0f, 0.0f, 1.0f));
        else put(i, error_colour(std::log2(e / r)));
    }
    for (const Record& rec : records)
        if (rec.pixel < n) put(rec.pixel, glm::vec3(0.0f));
    return rgba;
}

}  // namespace skelgi::icache
