#include "tools/skelgi/compare_pixels.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include <fmt/core.h>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/vk/context.h"
#include "engine/vk/image_io.h"
#include "engine/vk/renderer.h"
#include "reference/accuracy.h"
#include "reference/irradiance_view.h"
#include "reference/probe_grid.h"
#include "reference/surface_rays.h"
#include "reference/tracer.h"
#include "tools/skelgi/compare_run.h"
#include "tools/skelgi/pixel_frame.h"
#include "util/atomic_file.h"
#include "util/colour.h"
#include "util/timing.h"

namespace skelgi::cli {
namespace {

// --- seams ------------------------------------------------------------------------------------------------
// A region border is where two 4-adjacent surface pixels read different nodes. It is judged on one surface
// only: the pixels kSeamReach beyond it on either side (a, b) read the same nodes as the border pixels, and
// every pixel from a to b has the same normal (within kSameNormal) and a depth within kSameDepth of a's, so
// the border does not run along an edge of the geometry. There the method's jump is max(E_a/E_b, E_b/E_a) of
// the irradiance shown, and the reference's the same ratio of its irradiance averaged over the (2 kSeamReach
// + 1)^2 window around a and b (pixels of the same surface only; a per-pixel reference is too noisy for a
// 1.1x threshold). A node pair with at least kSeamMinSamples such samples is a seam when the medians of the
// method's jumps exceed 1.5 and of the reference's stay under 1.1.
constexpr int kSeamReach = 2;
constexpr float kSameNormal = 0.995f;
constexpr float kSameDepth = 0.05f;
constexpr std::size_t kSeamMinSamples = 3;

struct SeamSample {
    std::size_t a, b;      // pixels either side of the border
    std::size_t pair;      // node pair index
    double reference_jump;
};

struct Seams {
    std::vector<SeamSample> samples;
    std::size_t pairs = 0;  // node pairs with at least kSeamMinSamples samples
    std::vector<std::size_t> pair_samples;
};

Seams find_borders(std::uint32_t w, std::uint32_t h, const std::vector<std::uint8_t>& surface, const vk::RenderedImage& nodes,
                   const vk::RenderedImage& normals, const vk::RenderedImage& depth, const std::vector<double>& reference) {
    const std::size_t n = std::size_t(w) * h;
    // Node ids from the nodes view's colours (a hash of the id: equal colours, equal nodes).
    std::vector<std::int64_t> node(n, -1);
    std::map<std::array<float, 3>, std::int64_t> ids;
    std::vector<glm::vec3> normal(n);
    std::vector<float> dist(n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::array<float, 3> c{nodes.rgb[3 * i], nodes.rgb[3 * i + 1], nodes.rgb[3 * i + 2]};
        normal[i] = glm::vec3(normals.rgb[3 * i], normals.rgb[3 * i + 1], normals.rgb[3 * i + 2]) * 2.0f - 1.0f;
        dist[i] = depth.rgb[3 * i];
        if (!surface[i] || (c[0] == 0.0f && c[1] == 0.0f && c[2] == 0.0f)) continue;
        node[i] = ids.emplace(c, std::int64_t(ids.size())).first->second;
    }
    auto same_surface = [&](std::size_t i, std::size_t j) {
        return surface[i] && surface[j] && glm::dot(normal[i], normal[j]) >= kSameNormal &&
               std::abs(dist[i] - dist[j]) <= kSameDepth * std::max(dist[i], 1e-6f);
    };
    auto smoothed = [&](int x, int y) {
        const std::size_t c = std::size_t(y) * w + std::size_t(x);
        double sum = 0.0;
        int count = 0;
        for (int dy = -kSeamReach; dy <= kSeamReach; ++dy)
            for (int dx = -kSeamReach; dx <= kSeamReach; ++dx) {
                const int u = x + dx, v = y + dy;
                if (u < 0 || v < 0 || u >= int(w) || v >= int(h)) continue;
                const std::size_t i = std::size_t(v) * w + std::size_t(u);
                if (!same_surface(c, i)) continue;
                sum += reference[i];
                ++count;
            }
        return count > 0 ? sum / count : 0.0;
    };
    Seams out;
    std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> pair_index;
    for (int y = 0; y < int(h); ++y)
        for (int x = 0; x < int(w); ++x)
            for (int axis = 0; axis < 2; ++axis) {
                const int dx = axis == 0 ? 1 : 0, dy = axis == 1 ? 1 : 0;
                const int ax = x - kSeamReach * dx, ay = y - kSeamReach * dy;
                const int bx = x + (kSeamReach + 1) * dx, by = y + (kSeamReach + 1) * dy;
                if (ax < 0 || ay < 0 || bx >= int(w) || by >= int(h)) continue;
                const std::size_t p = std::size_t(y) * w + std::size_t(x), q = p + std::size_t(dx) + std::size_t(dy) * w;
                if (node[p] < 0 || node[q] < 0 || node[p] == node[q]) continue;
                const std::size_t a = std::size_t(ay) * w + std::size_t(ax), b = std::size_t(by) * w + std::size_t(bx);
                if (node[a] != node[p] || node[b] != node[q]) continue;
                bool one_surface = true;
                for (int t = 1; t <= 2 * kSeamReach + 1 && one_surface; ++t)
                    one_surface = same_surface(a, a + std::size_t(t) * (std::size_t(dx) + std::size_t(dy) * w));
                if (!one_surface) continue;
                const double ra = smoothed(ax, ay), rb = smoothed(bx, by);
                if (!(ra > 0.0) || !(rb > 0.0)) continue;
                const auto key = std::minmax(node[p], node[q]);
                const std::size_t pair = pair_index.emplace(key, pair_index.size()).first->second;
                out.samples.push_back({a, b, pair, std::max(ra / rb, rb / ra)});
            }
    out.pair_samples.assign(pair_index.size(), 0);
    for (const SeamSample& s : out.samples) ++out.pair_samples[s.pair];
    for (std::size_t c : out.pair_samples) out.pairs += c >= kSeamMinSamples ? 1 : 0;
    return out;
}

// The seams of one method's per-pixel irradiance; marks[pixel] = 1 on the samples of its seams.
std::size_t count_seams(const Seams& seams, const std::vector<double>& estimate, std::vector<std::uint8_t>* marks) {
    std::vector<std::vector<double>> method(seams.pair_samples.size()), reference(seams.pair_samples.size());
    for (const SeamSample& s : seams.samples) {
        const double ea = estimate[s.a], eb = estimate[s.b];
        const double jump = ea > 0.0 && eb > 0.0 ? std::max(ea / eb, eb / ea) : (ea == eb ? 1.0 : std::numeric_limits<double>::infinity());
        method[s.pair].push_back(jump);
        reference[s.pair].push_back(s.reference_jump);
    }
    std::vector<std::uint8_t> seam(method.size(), 0);
    std::size_t count = 0;
    for (std::size_t k = 0; k < method.size(); ++k) {
        if (method[k].size() < kSeamMinSamples) continue;
        seam[k] = reference::quantile(method[k], 0.5) > 1.5 && reference::quantile(reference[k], 0.5) < 1.1;
        count += seam[k];
    }
    if (marks)
        for (const SeamSample& s : seams.samples)
            if (seam[s.pair]) (*marks)[s.a] = (*marks)[s.b] = 1;
    return count;
}

// --- side-by-side image ---------------------------------------------------------------------------------

struct Panels {
    std::uint32_t w, h;
    std::vector<std::uint8_t> rgba;
    void put(std::uint32_t panel, std::size_t i, glm::vec3 c) {
        const std::size_t x = i % w, y = i / w, o = 4 * (y * (3 * w) + panel * w + x);
        for (int k = 0; k < 3; ++k) rgba[o + std::size_t(k)] = to_unorm8(srgb_encode(c[k]));
        rgba[o + 3] = 255;
    }
};

// method | reference (false colour of log10 E over the reference's 2nd..98th percentile) | log2(e / r)
// per unit, +-3 stops from blue (too dark) through white to red (too bright); magenta: estimate 0 where the
// reference is lit; green: lit where the reference is exactly 0; grey: both 0; black: not a surface; yellow:
// the pixels either side of a seam.
Status write_side_by_side(const std::filesystem::path& file, std::uint32_t w, std::uint32_t h, const Units& u,
                          const std::vector<double>& estimate, const Comparison& c, const PixelReference& r,
                          const std::vector<std::uint8_t>& seam_marks) {
    std::vector<double> logs;
    for (std::size_t i = 0; i < r.pixel_total.size(); ++i)
        if (u.unit[i] >= 0 && r.pixel_total[i] > 0.0) logs.push_back(std::log10(r.pixel_total[i]));
    double lo = logs.empty() ? -2.0 : reference::quantile(logs, 0.02), hi = logs.empty() ? 2.0 : reference::quantile(logs, 0.98);
    if (!(hi - lo > 0.1)) hi = lo + 0.1;
    auto colour = [&](double e) {
        return e > 0.0 ? reference::false_colour(float((std::log10(e) - lo) / (hi - lo))) : glm::vec3(0.0f);
    };
    Panels p{w, h, std::vector<std::uint8_t>(std::size_t(3) * w * h * 4, 0)};
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i) {
        for (std::uint32_t k = 0; k < 3; ++k) p.put(k, i, glm::vec3(0.0f));
        const int k = u.unit[i];
        if (k < 0) continue;
        p.put(0, i, colour(estimate[i]));
        p.put(1, i, colour(r.pixel_total[i]));
        const double e = c.total[std::size_t(k)], ref = r.total[std::size_t(k)];
        glm::vec3 err;
        if (r.dark[std::size_t(k)]) err = e > 0.0 ? glm::vec3(0.0f, 1.0f, 0.0f) : glm::vec3(0.5f);
        else if (!(ref > 0.0)) err = glm::vec3(0.5f);
        else if (e <= 0.0) err = glm::vec3(1.0f, 0.0f, 1.0f);
        else err = error_colour(std::log2(e / ref));
        if (!seam_marks.empty() && seam_marks[i]) err = glm::vec3(1.0f, 0.9f, 0.0f);
        p.put(2, i, err);
    }
    Result<std::vector<unsigned char>> png = vk::encode_png(3 * w, h, p.rgba);
    if (!png) return png.error();
    return write_file_atomic(file, *png);
}

std::string file_part(std::string s) {
    for (char& ch : s)
        if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '-' && ch != '_') ch = '_';
    return s.empty() ? std::string("camera") : s;
}

}  // namespace

Result<std::vector<PixelCameraReport>> compare_pixels(const Scene& scene, std::span<const Camera> cameras,
                                                      const PixelCompareOptions& o) {
    if (cameras.empty()) return make_error(scene.source + ": no camera to compare from");
    Result<reference::Tracer> tracer = reference::Tracer::create(scene);
    if (!tracer) return tracer.error();
    Result<std::unique_ptr<vk::Context>> ctx = vk::Context::create();
    if (!ctx) return ctx.error();
    Result<std::unique_ptr<vk::Renderer>> renderer = vk::Renderer::create(**ctx, scene);
    if (!renderer) return make_error(scene.source + ": " + renderer.error().message);
    vk::RenderSettings settings{o.width, o.height, vk::View::Direct};
    settings.irradiance_output = true;

    // Per camera: the reference (two halves), the direct light every method shares, the units.
    std::vector<PixelCameraReport> reports;
    std::vector<PixelFrame> frames;
    for (const Camera& cam : cameras) {
        Result<PixelFrame> f = prepare_pixel_frame(scene, *tracer, **renderer, cam, o);
        if (!f) return f.error();
        reports.push_back(f->report);
        frames.push_back(std::move(*f));
    }

    // Per camera its region borders, found once the skeleton is set (the nodes view reads it).
    std::vector<Seams> borders(cameras.size());
    auto add_method = [&](std::size_t c, const std::string& name, const std::vector<double>& indirect, double ms,
                          bool regions) -> Status {
        Comparison cmp;
        std::vector<double> total;
        PixelMethodStats s = judge_indirect(frames[c], name, indirect, &cmp, &total);
        s.ms = ms;
        std::vector<std::uint8_t> marks;
        s.regions = regions;
        if (regions) {
            marks.assign(total.size(), 0);
            s.region_borders = borders[c].pairs;
            s.seams = count_seams(borders[c], total, &marks);
        }
        if (!o.image_dir.empty()) {
            const std::filesystem::path file = o.image_dir / (file_part(reports[c].camera) + "-" + name + ".png");
            if (Status w = write_side_by_side(file, o.width, o.height, frames[c].units, total, cmp, frames[c].reference, marks); !w) return w;
            s.image = file.string();
        }
        reports[c].methods.push_back(std::move(s));
        return Ok{};
    };

    // The skeleton methods: one geometry, then per heuristic its node values, rendered as the final view does.
    GeometryOptions geometry;
    geometry.res = o.res;
    std::optional<SceneGeometry> before;  // edit_from's geometry
    if (!o.edit_from.empty()) {
        Result<Scene> from = load_scene(o.edit_from);
        if (!from) return from.error();
        GeometryOptions first = geometry;
        first.skeleton.keep_history = true;
        Result<SceneGeometry> b = build_geometry(*from, first);
        if (!b) return b.error();
        before = std::move(*b);
        geometry.edit_of_grid = &before->grid;
        geometry.edit_of_skeleton = &before->skeleton;
    }
    Result<SceneGeometry> g = build_geometry(scene, geometry);
    if (!g) return g.error();
    if (before) {
        if (g->grid.dims != before->grid.dims)
            return make_error(fmt::format("--edit-from {}: its grid ({} x {} x {}) is not {}'s ({} x {} x {})", o.edit_from,
                                          before->grid.dims.x, before->grid.dims.y, before->grid.dims.z, scene.source,
                                          g->grid.dims.x, g->grid.dims.y, g->grid.dims.z));
        for (PixelCameraReport& r : reports) r.edit = g->skeleton.stats.rebuild;
    }
    // The per-geometry surface data (reflectivity, enclosures) once, shared by the three heuristics and
    // counted in each one's time like the geometry.
    const auto t_surfaces = std::chrono::steady_clock::now();
    const NodeReflectivity reflectivity = scene_reflectivity(scene, g->grid, g->skeleton.map, g->skeleton.graph.node_count());
    const BounceGather bounce = bounce_gather(g->skeleton.graph, g->grid, reflectivity);
    const double geometry_ms = g->voxelize_ms + g->skeleton_ms + ms_since(t_surfaces);
    double backward_ms = 0.0, transport_total_ms = 0.0;
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport}) {
        HeuristicSettings hs;
        hs.heuristic = h;
        hs.reflectivity = &reflectivity;
        hs.bounce = &bounce;
        double transport_ms = 0.0;
        std::shared_ptr<const RegionPartition> regions;  // the transport's: its terms are per region
        if (h == Heuristic::Transport) {  // its transfers, built on the same geometry and counted in its time
            TransportSetup setup;
            setup.rays = reference::make_surface_rays;
            setup.options.threads = o.threads;
            setup.options.cell_voxels = o.transport_cell;
            setup.options.coarse_cell_voxels = o.transport_coarse;
            setup.options.seed = o.transport_seed;
            setup.options.light_rays = o.transport_light_rays;
            Result<SceneTransport> t = build_scene_transport(scene, g->grid, g->skeleton, setup);
            if (!t) return t.error();
            transport_ms = t->rays_ms + t->transport->build_ms;
            hs.transport = t->step();
            regions = t->transport->partition;
            const RegionTransport& tr = *t->transport;
            fmt::print(stderr, "transport: {} regions ({} with receivers), {} receivers, {} transfer entries, {:.1f} MiB, "
                               "built in {:.0f} ms (+{:.0f} ms rays), {:.1f} % of gather rays lost\n",
                       tr.region_count, tr.regions, tr.receivers, tr.transfer_entries(), double(tr.bytes()) / 1048576.0,
                       tr.build_ms, t->rays_ms, 100.0 * tr.lost_gather_fraction);
        }
        Result<SceneLighting> lighting = light_scene(scene, g->grid, g->skeleton, hs);
        if (!lighting) return lighting.error();
        const double ms = geometry_ms + transport_ms + lighting->tables_ms + lighting->heuristic_ms;
        if (h == Heuristic::Backward) backward_ms = ms;
        if (h == Heuristic::Transport) transport_total_ms = ms;
        const Status set = regions ? (*renderer)->set_skeleton(g->grid, regions->map, regions->graph, lighting->indirect())
                                   : (*renderer)->set_skeleton(g->grid, g->skeleton.map, g->skeleton.graph, lighting->indirect());
        if (!set) return set.error();
        for (std::size_t c = 0; c < cameras.size(); ++c) {
            // The regions are the same for the three heuristics (the nodes'); the transport has its own.
            if (h == Heuristic::Backward || h == Heuristic::Transport) {
                vk::RenderedImage views[3];
                const vk::View kinds[3] = {vk::View::Nodes, vk::View::Normal, vk::View::Depth};
                for (int v = 0; v < 3; ++v) {
                    settings.view = kinds[v];
                    Result<vk::RenderedImage> img = (*renderer)->render(cameras[c], settings);
                    if (!img) return img.error();
                    views[v] = std::move(*img);
                }
                borders[c] = find_borders(o.width, o.height, frames[c].surface, views[0], views[1], views[2], frames[c].reference.pixel_total);
            }
            settings.view = vk::View::Indirect;
            Result<vk::RenderedImage> img = (*renderer)->render(cameras[c], settings);
            if (!img) return img.error();
            if (Status s = add_method(c, std::string(heuristic_name(h)), luminance_of(*img, nullptr), ms, true); !s)
                return s.error();
        }
    }

    // The equal-time probe grids: as many probes as the skeleton has nodes, rays to fill backward's time
    // ("probes") and the transport's ("probes_transport_time"); their indirect light beside the same exact
    // direct light.
    const std::pair<const char*, double> probe_budgets[] = {{"probes", backward_ms},
                                                            {"probes_transport_time", transport_total_ms}};
    for (const auto& [probe_name, budget_ms] : probe_budgets) {
        if (!o.probes) break;
        const reference::ProbeGrid grid =
            equal_time_probe_grid(*tracer, scene, g->skeleton.graph.node_count(), 0, budget_ms, o.seed);
        for (std::size_t c = 0; c < cameras.size(); ++c) {
            Result<std::vector<double>> indirect = probe_indirect_pixels(grid, *tracer, cameras[c], o);
            if (!indirect) return indirect.error();
            if (Status s = add_method(c, probe_name, *indirect, grid.ms, false); !s) return s.error();
        }
    }
    if ((*ctx)->validation_counts().errors > 0)
        return make_error(fmt::format("{} Vulkan validation errors", (*ctx)->validation_counts().errors));
    return reports;
}

namespace {

nlohmann::json finite_or_inf(double v) {
    if (std::isinf(v)) return "inf";
    return v;
}

}  // namespace

nlohmann::json pixel_report_json(const Scene& scene, const PixelCompareOptions& o,
                                 std::span<const PixelCameraReport> reports) {
    nlohmann::json doc;
    doc["scene"] = scene.source;
    doc["res"] = o.res;
    doc["width"] = o.width;
    doc["height"] = o.height;
    doc["spp"] = {{"per_half", o.spp}, {"halves", 2}};
    nlohmann::json cams = nlohmann::json::array();
    for (const PixelCameraReport& r : reports) {
        nlohmann::json px = nlohmann::json::object();
        px["reference"] = {{"median_rel_stderr", r.median_rel_stderr},
                           {"median_rel_stderr_pixel", r.median_rel_stderr_pixel},
                           {"surface_pixels", r.surface_pixels},
                           {"dark_units", r.dark_units},
                           {"seconds", r.reference_seconds}};
        for (const PixelMethodStats& m : r.methods)
            px[m.name] = {{"median_factor", finite_or_inf(m.median_factor)},
                          {"median_ratio", m.median_ratio},
                          {"p90_factor", finite_or_inf(m.p90_factor)},
                          {"within_2x", m.within_2x},
                          {"zero_fraction", m.zero_fraction},
                          {"indirect_median_factor", finite_or_inf(m.indirect_median_factor)},
                          {"indirect_p90_factor", finite_or_inf(m.indirect_p90_factor)},
                          {"units", m.units},
                          {"lit_in_dark", m.lit_in_dark},
                          {"region_borders", m.region_borders},
                          {"seams", m.seams},
                          {"ms", m.ms},
                          {"image", m.image}};
        cams.push_back({{"camera", r.camera}, {"block", r.block}, {"pixels", std::move(px)}});
    }
    if (!cams.empty()) {
        doc["pixels"] = cams.front()["pixels"];
        doc["block"] = cams.front()["block"];
    }
    if (!reports.empty() && reports.front().edit) {
        const SkeletonRebuild& e = *reports.front().edit;
        doc["skeleton_edit"] = {{"from", o.edit_from},
                                {"incremental", e.incremental},
                                {"changed_voxels", e.changed.voxels()},
                                {"faces_collapsed_anew", e.live_faces},
                                {"steps_replayed", e.replayed},
                                {"fallback", e.fallback}};
    }
    doc["cameras"] = std::move(cams);
    return doc;
}

std::string pixel_report_text(const Scene& scene, const PixelCompareOptions& o,
                              std::span<const PixelCameraReport> reports) {
    auto num = [](double v) { return std::isinf(v) ? std::string("inf") : fmt::format("{:.2f}", v); };
    std::string out;
    for (const PixelCameraReport& r : reports) {
        out += fmt::format("{} camera '{}': {}x{}, skeleton res {}, reference 2 x {} spp ({:.0f} s), noise {:.1f} % per "
                           "pixel, block {} ({:.1f} %), {} surface pixels, {} dark units\n",
                           scene.source, r.camera, r.width, r.height, o.res, o.spp, r.reference_seconds,
                           100.0 * r.median_rel_stderr_pixel, r.block, 100.0 * r.median_rel_stderr, r.surface_pixels,
                           r.dark_units);
        out += "| method | median | p90 | within 2x | zeros | indirect median / p90 | lit in dark | seams / borders | ms |\n";
        out += "|---|---|---|---|---|---|---|---|---|\n";
        for (const PixelMethodStats& m : r.methods)
            out += fmt::format("| {} | {} | {} | {:.0f} % | {:.1f} % | {} / {} | {} | {} | {:.0f} |\n", m.name,
                               num(m.median_factor), num(m.p90_factor), 100.0 * m.within_2x, 100.0 * m.zero_fraction,
                               num(m.indirect_median_factor), num(m.indirect_p90_factor), m.lit_in_dark,
                               m.regions ? fmt::format("{} / {}", m.seams, m.region_borders) : std::string("-"),
                               m.ms);
        for (const PixelMethodStats& m : r.methods)
            if (!m.image.empty()) out += fmt::format("wrote {}\n", m.image);
    }
    return out;
}

}  // namespace skelgi::cli
