#include "tools/skelgi/pixel_frame.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include "icache/icache.h"
#include "reference/accuracy.h"
#include "reference/irradiance_view.h"

namespace skelgi::cli {
namespace {

// Relative standard error a comparison unit may have: the reference is then good to 5 %, far below the
// factors the methods are judged by.
constexpr double kMaxUnitNoise = 0.05;
constexpr int kMaxBlock = 32;

double lum(glm::dvec3 c) { return reference::luminance(c); }
double lum(glm::vec3 c) { return reference::luminance(glm::dvec3(c)); }

// Median relative standard error of the mean of two independent halves: |a - b| / (a + b) per unit.
double median_rel_stderr(const std::vector<double>& a, const std::vector<double>& b) {
    std::vector<double> rel;
    for (std::size_t k = 0; k < a.size(); ++k)
        if (a[k] + b[k] > 0.0) rel.push_back(std::abs(a[k] - b[k]) / (a[k] + b[k]));
    return rel.empty() ? 0.0 : reference::quantile(rel, 0.5);
}

double factor(double e, double r) {
    if (e <= 0.0) return std::numeric_limits<double>::infinity();
    return std::max(e / r, r / e);
}

PixelMethodStats summarize(const std::string& name, const Comparison& c, const PixelReference& r) {
    PixelMethodStats s;
    s.name = name;
    std::vector<double> f, fi, ratio;
    std::size_t zeros = 0, within = 0;
    for (std::size_t k = 0; k < r.total.size(); ++k) {
        if (r.dark[k]) {
            if (c.total[k] > 0.0) ++s.lit_in_dark;
            continue;
        }
        if (!(r.total[k] > 0.0)) continue;
        const double v = factor(c.total[k], r.total[k]);
        f.push_back(v);
        ratio.push_back(c.total[k] / r.total[k]);
        if (c.total[k] <= 0.0) ++zeros;
        if (v <= 2.0) ++within;
        if (r.indirect[k] > 0.0) fi.push_back(factor(c.indirect[k], r.indirect[k]));
    }
    s.units = f.size();
    if (!f.empty()) {
        s.median_factor = reference::quantile(f, 0.5);
        s.median_ratio = reference::quantile(ratio, 0.5);
        s.p90_factor = reference::quantile(f, 0.9);
        s.within_2x = double(within) / double(f.size());
        s.zero_fraction = double(zeros) / double(f.size());
    }
    if (!fi.empty()) {
        s.indirect_median_factor = reference::quantile(fi, 0.5);
        s.indirect_p90_factor = reference::quantile(fi, 0.9);
    }
    return s;
}

}  // namespace

Units make_units(std::uint32_t w, std::uint32_t h, int block, const std::vector<std::uint8_t>& surface) {
    Units u;
    u.block = block;
    u.unit.assign(std::size_t(w) * h, -1);
    const int bw = int((w + block - 1) / block), bh = int((h + block - 1) / block);
    std::vector<int> members(std::size_t(bw) * bh, 0);
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x)
            if (surface[std::size_t(y) * w + x]) ++members[std::size_t(y / block) * bw + x / block];
    std::vector<int> id(members.size(), -1);
    const int need = std::max(1, block * block / 2);
    for (std::size_t b = 0; b < members.size(); ++b)
        if (members[b] >= need) id[b] = u.count++;
    for (std::uint32_t y = 0; y < h; ++y)
        for (std::uint32_t x = 0; x < w; ++x)
            if (surface[std::size_t(y) * w + x]) u.unit[std::size_t(y) * w + x] = id[std::size_t(y / block) * bw + x / block];
    return u;
}

std::vector<double> unit_means(const Units& u, const std::vector<double>& values) {
    std::vector<double> sum(std::size_t(u.count), 0.0), n(std::size_t(u.count), 0.0);
    for (std::size_t i = 0; i < u.unit.size(); ++i)
        if (u.unit[i] >= 0) {
            sum[std::size_t(u.unit[i])] += values[i];
            n[std::size_t(u.unit[i])] += 1.0;
        }
    for (std::size_t k = 0; k < sum.size(); ++k) sum[k] /= std::max(n[k], 1.0);
    return sum;
}

std::vector<double> luminance_of(const vk::RenderedImage& img, std::vector<std::uint8_t>* surface) {
    const std::size_t n = std::size_t(img.width) * img.height;
    std::vector<double> out(n, 0.0);
    if (surface) surface->assign(n, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const glm::vec3 c(img.rgb[3 * i], img.rgb[3 * i + 1], img.rgb[3 * i + 2]);
        if (c.x == float(SKELGI_NOT_SURFACE)) continue;
        if (surface) (*surface)[i] = 1;
        out[i] = std::max(0.0, lum(c));
    }
    return out;
}

Result<PixelFrame> prepare_pixel_frame(const Scene& scene, const reference::Tracer& tracer, vk::Renderer& renderer,
                                       const Camera& cam, const PixelCompareOptions& o) {
    PixelFrame f;
    PixelCameraReport& rep = f.report;
    rep.camera = cam.name;
    rep.width = o.width;
    rep.height = o.height;
    vk::RenderSettings settings{o.width, o.height, vk::View::Direct};
    settings.irradiance_output = true;
    Result<vk::RenderedImage> d = renderer.render(cam, settings);
    if (!d) return d.error();
    std::vector<std::uint8_t>& surface = f.surface;
    f.direct = luminance_of(*d, &surface);
    PixelReference& r = f.reference;
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<double> halves[2];
    for (int half = 0; half < 2; ++half) {
        reference::ReferenceViewOptions ro;
        ro.cache_dir = o.cache_dir;
        ro.threads = o.threads;
        ro.seed = o.seed + std::uint64_t(half);
        Result<reference::ReferenceView> v = reference::reference_irradiance_view(scene, cam, o.width, o.height, o.spp, ro);
        if (!v) return v.error();
        halves[half].resize(v->irradiance.pixels.size());
        for (std::size_t i = 0; i < halves[half].size(); ++i) halves[half][i] = lum(v->irradiance.pixels[i]);
    }
    // The reference's direct share (no reflection), for the indirect comparison: smooth, so a quarter
    // of the samples does.
    reference::ImageOptions io;
    io.width = int(o.width);
    io.height = int(o.height);
    io.spp = std::max(1, o.spp / 4);
    io.trace.max_bounces = 0;
    io.trace.seed = o.seed + 2;
    io.trace.threads = o.threads;
    io.trace.progress = false;
    Result<reference::RenderedImages> rd = tracer.render(cam, io);
    if (!rd) return rd.error();
    rep.reference_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    r.a = std::move(halves[0]);
    r.b = std::move(halves[1]);
    r.pixel_total.resize(r.a.size());
    std::vector<double> pixel_indirect(r.a.size());
    for (std::size_t i = 0; i < r.a.size(); ++i) {
        r.pixel_total[i] = 0.5 * (r.a[i] + r.b[i]);
        pixel_indirect[i] = std::max(0.0, r.pixel_total[i] - lum(rd->irradiance.pixels[i]));
    }
    for (std::uint8_t s : surface) rep.surface_pixels += s;
    // The noise of the mean of the halves per unit of b x b pixels.
    auto noise = [&](int b) {
        const Units u = make_units(o.width, o.height, b, surface);
        return median_rel_stderr(unit_means(u, r.a), unit_means(u, r.b));
    };
    rep.median_rel_stderr_pixel = noise(1);
    // Block size: the smallest power of two whose units the reference resolves to kMaxUnitNoise.
    int block = o.block;
    for (int b = 1; block == 0; b *= 2)
        if (b >= kMaxBlock || (b == 1 ? rep.median_rel_stderr_pixel : noise(b)) <= kMaxUnitNoise) block = b;
    f.units = make_units(o.width, o.height, block, surface);
    const Units& u = f.units;
    rep.block = block;
    const std::vector<double> ua = unit_means(u, r.a), ub = unit_means(u, r.b);
    rep.median_rel_stderr = median_rel_stderr(ua, ub);
    r.total = unit_means(u, r.pixel_total);
    r.indirect = unit_means(u, pixel_indirect);
    r.dark.assign(std::size_t(u.count), 0);
    for (std::size_t k = 0; k < r.dark.size(); ++k) r.dark[k] = ua[k] == 0.0 && ub[k] == 0.0;
    for (std::uint8_t dk : r.dark) rep.dark_units += dk;
    return f;
}

PixelMethodStats judge_pixels(const PixelFrame& frame, const std::string& name, const std::vector<double>& total,
                              const std::vector<double>& indirect, Comparison* comparison) {
    Comparison cmp{unit_means(frame.units, total), unit_means(frame.units, indirect)};
    PixelMethodStats s = summarize(name, cmp, frame.reference);
    if (comparison) *comparison = std::move(cmp);
    return s;
}

PixelMethodStats judge_indirect(const PixelFrame& frame, const std::string& name, const std::vector<double>& indirect,
                                Comparison* comparison, std::vector<double>* total_out) {
    std::vector<double> total(indirect.size());
    for (std::size_t i = 0; i < total.size(); ++i) total[i] = frame.direct[i] + indirect[i];
    PixelMethodStats s = judge_pixels(frame, name, total, indirect, comparison);
    if (total_out) *total_out = std::move(total);
    return s;
}

Result<std::vector<double>> probe_indirect_pixels(const reference::ProbeGrid& grid, const reference::Tracer& tracer,
                                                  const Camera& camera, const PixelCompareOptions& o) {
    icache::ViewOptions vo;
    vo.width = int(o.width);
    vo.height = int(o.height);
    vo.distance_rays = 1;
    vo.threads = o.threads;
    Result<icache::ViewSurfaces> view = icache::view_surfaces(tracer, camera, vo);
    if (!view) return view.error();
    std::vector<double> indirect(view->pixels.size(), 0.0);
    for (std::size_t i = 0; i < indirect.size(); ++i)
        if (view->pixels[i].hit)
            indirect[i] = lum(reference::probe_irradiance(grid, tracer, view->pixels[i].p, view->pixels[i].n, true));
    return indirect;
}

}  // namespace skelgi::cli
