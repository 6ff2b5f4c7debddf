#include "reference/tracer_impl.h"

#include <atomic>
#include <chrono>
#include <cctype>
#include <cstring>
#include <mutex>
#include <numbers>
#include <string>

#include <fmt/core.h>

#include "util/config.h"
#include "util/parallel.h"

namespace skelgi::reference {

namespace {

std::mutex g_embree_error_mutex;

void embree_error(void* user, RTCError code, const char* message) {
    auto* out = static_cast<std::string*>(user);
    const std::lock_guard lock(g_embree_error_mutex);
    if (out->empty()) *out = fmt::format("embree error {}: {}", int(code), message ? message : "");
}

// Embree calls this for every candidate hit on a cut-out mesh (intersect and occluded rays): a hit where
// the surface is cut out is rejected, so the ray goes on.
void alpha_filter(const RTCFilterFunctionNArguments* args) {
    const auto* surface = static_cast<const tracer_detail::AlphaSurface*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] != -1) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        if (!surface->exists(prim, RTCHitN_u(args->hit, args->N, i), RTCHitN_v(args->hit, args->N, i))) args->valid[i] = 0;
    }
}

}  // namespace

bool tracer_detail::AlphaSurface::exists(unsigned prim, float u, float v) const {
    if (!textured) return alpha_test(material, nullptr, {});
    const std::uint32_t* tri = &indices[3 * std::size_t(prim)];
    const glm::vec2 uv = (1.0f - u - v) * uvs[tri[0]] + u * uvs[tri[1]] + v * uvs[tri[2]];
    return alpha_test(material, &texture, uv);
}

Tracer::Tracer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Tracer::Tracer(Tracer&&) noexcept = default;
Tracer& Tracer::operator=(Tracer&&) noexcept = default;
Tracer::~Tracer() = default;

double Tracer::scene_diagonal() const { return impl_->diagonal; }

Result<Tracer> Tracer::create(const Scene& scene) {
    auto impl = std::make_unique<Impl>();
    static std::string error;  // Embree reports through a callback; the device outlives this call
    error.clear();
    impl->device = rtcNewDevice(nullptr);
    if (!impl->device) return make_error("embree: cannot create a device");
    rtcSetDeviceErrorFunction(impl->device, embree_error, &error);
    impl->scene = rtcNewScene(impl->device);
    rtcSetSceneBuildQuality(impl->scene, RTC_BUILD_QUALITY_HIGH);
    // Robust mode: rays through shared edges and vertices never slip between two triangles, which would
    // leak light through closed rooms.
    rtcSetSceneFlags(impl->scene, RTC_SCENE_FLAG_ROBUST);

    for (const Material& m : scene.materials) {
        if (m.albedo_texture >= int(scene.textures.size()))
            return make_error(fmt::format("material '{}': texture {} does not exist", m.name, m.albedo_texture));
        MaterialRecord r;
        r.albedo = glm::clamp(m.albedo, glm::vec3(0.0f), glm::vec3(1.0f));
        r.texture = m.albedo_texture;
        r.emission = glm::max(m.emission, glm::vec3(0.0f));
        impl->materials.push_back(r);
    }
    if (impl->materials.empty()) impl->materials.push_back(MaterialRecord{glm::vec3(config::kDefaultAlbedo), -1, {}});
    for (const Texture& t : scene.textures) {
        LinearTexture lt;
        lt.width = t.width;
        lt.height = t.height;
        if (t.width <= 0 || t.height <= 0 || t.rgba8.size() < std::size_t(t.width) * std::size_t(t.height) * 4)
            return make_error(fmt::format("texture '{}': size does not match its pixels", t.name));
        float table[256];
        for (int i = 0; i < 256; ++i) table[i] = srgb_to_linear(float(i) / 255.0f);
        lt.texels.resize(std::size_t(t.width) * std::size_t(t.height));
        for (std::size_t i = 0; i < lt.texels.size(); ++i)
            lt.texels[i] = glm::vec3(table[t.rgba8[4 * i]], table[t.rgba8[4 * i + 1]], table[t.rgba8[4 * i + 2]]);
        impl->textures.push_back(std::move(lt));
    }

    glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
    std::vector<int> geom_of_mesh(scene.meshes.size(), -1);
    for (std::size_t mi = 0; mi < scene.meshes.size(); ++mi) {
        const Mesh& mesh = scene.meshes[mi];
        if (mesh.indices.size() % 3 != 0)
            return make_error(fmt::format("mesh '{}': index count is not a multiple of 3", mesh.name));
        if (mesh.material >= impl->materials.size() && !scene.materials.empty())
            return make_error(fmt::format("mesh '{}': material {} does not exist", mesh.name, mesh.material));
        for (std::uint32_t i : mesh.indices)
            if (i >= mesh.positions.size())
                return make_error(fmt::format("mesh '{}': index {} out of range", mesh.name, i));
        if (mesh.triangle_count() == 0) continue;
        MeshRecord rec;
        rec.scene_mesh = std::uint32_t(mi);
        rec.material = scene.materials.empty() ? 0 : mesh.material;
        rec.positions = mesh.positions;
        if (mesh.uvs.size() == mesh.positions.size()) rec.uvs = mesh.uvs;
        rec.indices = mesh.indices;
        rec.face_normal.resize(mesh.triangle_count());
        for (std::size_t t = 0; t < mesh.triangle_count(); ++t) {
            const glm::vec3 a = mesh.positions[mesh.indices[3 * t]], b = mesh.positions[mesh.indices[3 * t + 1]],
                            c = mesh.positions[mesh.indices[3 * t + 2]];
            const glm::vec3 cr = glm::cross(b - a, c - a);
            const float len = glm::length(cr);
            rec.face_normal[t] = len > 0.0f ? cr / len : glm::vec3(0.0f, 0.0f, 1.0f);
        }
        for (const glm::vec3& p : mesh.positions) {
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                return make_error(fmt::format("mesh '{}': non-finite vertex", mesh.name));
            lo = glm::min(lo, glm::dvec3(p));
            hi = glm::max(hi, glm::dvec3(p));
        }

        RTCGeometry g = rtcNewGeometry(impl->device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                               3 * sizeof(float), mesh.positions.size()));
        auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                  3 * sizeof(unsigned), mesh.triangle_count()));
        if (!vb || !ib) {
            rtcReleaseGeometry(g);
            return make_error("embree: out of memory for mesh '" + mesh.name + "'");
        }
        for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
            vb[3 * v] = mesh.positions[v].x;
            vb[3 * v + 1] = mesh.positions[v].y;
            vb[3 * v + 2] = mesh.positions[v].z;
        }
        std::memcpy(ib, mesh.indices.data(), mesh.indices.size() * sizeof(unsigned));
        if (mesh.material < scene.materials.size() && scene.materials[mesh.material].cut_out()) {
            auto surface = std::make_unique<AlphaSurface>();
            surface->material = scene.materials[mesh.material];
            if (const Texture* t = alpha_texture(scene, mesh)) {
                surface->textured = true;
                surface->texture = *t;
                surface->uvs = mesh.uvs;
                surface->indices = mesh.indices;
            }
            rtcSetGeometryUserData(g, surface.get());
            rtcSetGeometryIntersectFilterFunction(g, &alpha_filter);
            rtcSetGeometryOccludedFilterFunction(g, &alpha_filter);
            impl->alpha_surfaces.push_back(std::move(surface));
        }
        rtcCommitGeometry(g);
        const unsigned id = rtcAttachGeometry(impl->scene, g);
        rtcReleaseGeometry(g);
        if (id != impl->meshes.size()) return make_error("embree: unexpected geometry id");
        geom_of_mesh[mi] = int(id);
        impl->meshes.push_back(std::move(rec));
    }
    rtcCommitScene(impl->scene);
    if (!error.empty()) return make_error(error);

    // Lights. Every emissive mesh is an area light, listed in Scene::lights or not, so that an emitter
    // hit by a cosine sample always has a light-sampling density to weigh against.
    for (const Light& l : scene.lights) {
        if (l.type == LightType::Area) continue;
        LightRecord r;
        r.type = l.type;
        r.position = l.position;
        r.intensity = glm::max(l.intensity, glm::vec3(0.0f));
        if (l.type == LightType::Directional) {
            const float len = glm::length(l.direction);
            if (!(len > 0.0f)) return make_error("light '" + l.name + "': sun direction is zero");
            r.direction = l.direction / len;
            r.cos_disc = std::cos(std::clamp(l.angular_radius, 0.0f, config::kMaxSunAngularRadius));
            impl->lights.push_back(std::move(r));
            continue;
        }
        lo = glm::min(lo, glm::dvec3(l.position));
        hi = glm::max(hi, glm::dvec3(l.position));
        if (l.type == LightType::Spot) {
            const float len = glm::length(l.direction);
            if (!(len > 0.0f)) return make_error("light '" + l.name + "': spot direction is zero");
            r.direction = l.direction / len;
            const float ci = std::cos(l.inner_cone), co = std::cos(l.outer_cone);
            r.spot_scale = 1.0f / std::max(1e-3f, ci - co);
            r.spot_offset = -co * r.spot_scale;
        }
        impl->lights.push_back(std::move(r));
    }
    for (const Light& l : scene.lights)
        if (l.type == LightType::Area && l.mesh >= scene.meshes.size())
            return make_error(fmt::format("light '{}': mesh {} does not exist", l.name, l.mesh));
    for (std::size_t gi = 0; gi < impl->meshes.size(); ++gi) {
        MeshRecord& m = impl->meshes[gi];
        const glm::vec3 le = impl->materials[m.material].emission;
        if (!(le.x > 0.0f || le.y > 0.0f || le.z > 0.0f)) continue;
        LightRecord r;
        r.type = LightType::Area;
        r.geom = std::uint32_t(gi);
        r.radiance = le;
        double acc = 0.0;
        std::vector<double> cum;
        for (std::size_t t = 0; t < m.face_normal.size(); ++t) {
            const glm::dvec3 a = m.positions[m.indices[3 * t]], b = m.positions[m.indices[3 * t + 1]],
                             c = m.positions[m.indices[3 * t + 2]];
            const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
            if (area <= 0.0) continue;
            acc += area;
            r.triangles.push_back(std::uint32_t(t));
            cum.push_back(acc);
        }
        if (acc <= 0.0) continue;
        for (double c : cum) r.area_cdf.push_back(float(c / acc));
        r.area_cdf.back() = 1.0f;
        r.area = float(acc);
        m.light = int(impl->lights.size());
        impl->lights.push_back(std::move(r));
    }
    // Light choice by emitted power (luminance): 4 pi I for a point, the cone's solid angle for a spot,
    // pi Le A for an area light.
    std::vector<double> power;
    double total = 0.0;
    for (const LightRecord& l : impl->lights) {
        double p = 0.0;
        if (l.type == LightType::Point) p = 4.0 * std::numbers::pi * lum(l.intensity);
        if (l.type == LightType::Spot) {
            const double co = -l.spot_offset / l.spot_scale;
            p = 2.0 * std::numbers::pi * (1.0 - co) * lum(l.intensity);
        }
        if (l.type == LightType::Area) p = std::numbers::pi * lum(l.radiance) * l.area;
        // A sun: its irradiance times the cross-section of the scene's bounding ball, the most it can deliver.
        if (l.type == LightType::Directional) p = std::numbers::pi * lum(l.intensity) * 0.25 * glm::dot(hi - lo, hi - lo);
        power.push_back(p);
        total += p;
    }
    if (total > 0.0) {
        double acc = 0.0;
        for (double p : power) {
            acc += p;
            impl->light_cdf.push_back(float(acc / total));
            impl->light_prob.push_back(float(p / total));
        }
        impl->light_cdf.back() = 1.0f;
    } else {
        impl->lights.clear();  // nothing emits: every estimate is exactly zero
        for (MeshRecord& m : impl->meshes) m.light = -1;
    }

    if (lo.x > hi.x) lo = hi = glm::dvec3(0.0);
    impl->diagonal = glm::length(hi - lo);
    // Ray offsets scale with the scene and stay ~16 float ulps above its coordinates. They are kept that
    // small because the cosine ray leaves x + eps n, so the sample sees the scene from a point eps off the
    // surface: with 1e-5 of the diagonal the 400 m plane of the one-bounce test read 0.24 % high.
    const double coord = std::max({std::abs(lo.x), std::abs(lo.y), std::abs(lo.z), std::abs(hi.x), std::abs(hi.y),
                                   std::abs(hi.z)});
    impl->eps = float(std::max({1e-6 * impl->diagonal, 1e-6 * coord, 1e-9}));
    return Tracer(std::move(impl));
}

std::vector<PointIrradiance> Tracer::irradiance(std::span<const QueryPoint> points, const PointOptions& options,
                                                TraceStats* stats) const {
    const auto start = std::chrono::steady_clock::now();
    std::vector<PointIrradiance> out(points.size());
    std::atomic<std::uint64_t> total_samples{0}, total_rays{0};
    const std::uint64_t cap = std::max<std::uint64_t>(1, options.spp);
    const bool adaptive = options.rel_error > 0.0;
    const std::uint64_t min_spp = adaptive ? std::min(cap, std::max<std::uint64_t>(16, options.min_spp)) : cap;
    // A point no light reached after this many samples is taken as dark (sealed interiors): running it
    // to the cap would cost the whole budget for a known answer.
    const std::uint64_t zero_stop = std::max<std::uint64_t>(min_spp * 16, 65536);
    ProgressBar bar("reference", points.size(), options.trace.progress);
    parallel_for(points.size(), options.trace.threads, &bar, [&](std::size_t i) {
        const QueryPoint& q = points[i];
        // Every sample has its own random stream, so the one-ray loop and the batched loop draw the same
        // numbers for it and a point's result does not depend on the batch size.
        const std::uint64_t point_seed = mix_seed(options.trace.seed, i);
        const glm::vec3 n = glm::normalize(glm::vec3(q.n));
        const glm::vec3 x(q.p);
        glm::dvec3 sum(0.0), sum2(0.0), sum_direct(0.0);
        double lsum = 0.0, lsum2 = 0.0;
        std::uint64_t rays = 0, count = 0;
        constexpr std::uint64_t kBatch = 64;
        std::vector<Impl::StreamPath> paths;
        Impl::StreamScratch scratch;
        auto add_sample = [&](glm::vec3 total, glm::vec3 direct) {
            const glm::dvec3 e(total);
            sum += e;
            sum2 += e * e;
            sum_direct += glm::dvec3(direct);
            const double l = luminance(e);
            lsum += l;
            lsum2 += l * l;
        };
        while (count < cap) {
            const std::uint64_t batch = std::min(kBatch, cap - count);
            if (options.trace.streams) {
                paths.clear();
                for (std::uint64_t s = 0; s < batch; ++s) {
                    Impl::StreamPath& sp = paths.emplace_back(Impl::StreamPath{{}, Rng(mix_seed(point_seed, count + s), i)});
                    sp.state.x = x;
                    sp.state.n = n;
                }
                impl_->irradiance_paths(paths, options.trace.max_bounces, scratch, rays);
                for (const Impl::StreamPath& sp : paths) add_sample(sp.state.total, sp.state.direct);
            } else {
                for (std::uint64_t s = 0; s < batch; ++s) {
                    Rng rng(mix_seed(point_seed, count + s), i);
                    glm::vec3 direct;
                    const glm::vec3 e = impl_->irradiance_path(x, n, rng, options.trace.max_bounces, direct, rays);
                    add_sample(e, direct);
                }
            }
            count += batch;
            if (!adaptive || count < min_spp) continue;
            if (lsum <= 0.0) {
                if (count >= zero_stop) break;
                continue;
            }
            const double mean = lsum / double(count);
            const double var = std::max(0.0, (lsum2 / double(count) - mean * mean)) * double(count) / double(count - 1);
            if (std::sqrt(var / double(count)) < options.rel_error * mean) break;
        }
        PointIrradiance& r = out[i];
        const double nd = double(count);
        r.samples = count;
        r.E = sum / nd;
        r.E_direct = sum_direct / nd;
        if (count > 1) {
            const glm::dvec3 var = glm::max(glm::dvec3(0.0), sum2 / nd - r.E * r.E) * (nd / (nd - 1.0));
            r.stderr_E = glm::sqrt(var / nd);
            const double lmean = lsum / nd;
            r.stderr_luminance = std::sqrt(std::max(0.0, lsum2 / nd - lmean * lmean) / (nd - 1.0));
        }
        total_samples.fetch_add(count, std::memory_order_relaxed);
        total_rays.fetch_add(rays, std::memory_order_relaxed);
    });
    if (stats) {
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stats->samples = total_samples.load();
        stats->rays = total_rays.load();
    }
    return out;
}

glm::dvec3 Tracer::incoming_radiance(glm::dvec3 p, glm::dvec3 dir, std::uint64_t seed, std::uint64_t stream,
                                     int max_bounces, std::uint64_t* rays, glm::dvec3* emitted) const {
    Rng rng(seed, stream);
    std::uint64_t count = 0;
    glm::vec3 e, le;
    const glm::vec3 L = impl_->radiance_path(glm::vec3(p), glm::normalize(glm::vec3(dir)), rng, max_bounces - 1, e,
                                             count, &le);
    if (rays) *rays += count;
    if (emitted) *emitted = glm::dvec3(le);
    return glm::dvec3(L);
}

bool Tracer::has_lights() const { return !impl_->lights.empty(); }

bool Tracer::reaches_light(glm::dvec3 p, glm::dvec3 n, std::uint64_t max_samples, std::uint64_t seed) const {
    if (impl_->lights.empty()) return false;
    const glm::vec3 x(p), nn = glm::normalize(glm::vec3(n));
    std::vector<Impl::StreamPath> paths;
    Impl::StreamScratch scratch;
    std::uint64_t rays = 0;
    for (std::uint64_t done = 0; done < max_samples; done += 64) {
        paths.clear();
        for (std::uint64_t s = 0; s < std::min<std::uint64_t>(64, max_samples - done); ++s) {
            Impl::StreamPath& sp = paths.emplace_back(Impl::StreamPath{{}, Rng(mix_seed(seed, done + s), 0)});
            sp.state.x = x;
            sp.state.n = nn;
        }
        impl_->irradiance_paths(paths, kUnlimitedBounces, scratch, rays);
        for (const Impl::StreamPath& sp : paths)
            if (lum(sp.state.total) > 0.0f) return true;
    }
    return false;
}

std::vector<Tracer::DeltaArrival> Tracer::delta_lights_at(glm::dvec3 p) const {
    std::vector<DeltaArrival> out;
    const glm::vec3 x(p);
    for (const LightRecord& l : impl_->lights) {
        if (l.type == LightType::Area) continue;
        if (l.type == LightType::Directional) {  // the disc's centre: as the renderer shows a sun
            if (!impl_->occluded(x + glm::vec3(-l.direction) * impl_->eps, -l.direction, std::numeric_limits<float>::infinity()))
                out.push_back({glm::dvec3(-l.direction), glm::dvec3(l.intensity)});
            continue;
        }
        glm::vec3 d = l.position - x;
        const float dist2 = glm::dot(d, d);
        if (dist2 <= 0.0f) continue;
        d /= std::sqrt(dist2);
        const float falloff = l.type == LightType::Spot ? impl_->spot_falloff(l, -d) : 1.0f;
        if (falloff <= 0.0f || !impl_->segment_clear(x, l.position)) continue;
        out.push_back({glm::dvec3(d), glm::dvec3(l.intensity) * double(falloff / dist2)});
    }
    return out;
}

bool Tracer::visible(glm::dvec3 p, glm::dvec3 q) const {
    const glm::vec3 a(p), b(q);
    return impl_->segment_clear(impl_->visible_from(a, b), b);
}

Tracer::RayHit Tracer::first_hit(glm::dvec3 origin, glm::dvec3 dir) const {
    Hit h;
    const glm::vec3 d = glm::normalize(glm::vec3(dir));
    if (!impl_->intersect(glm::vec3(origin), d, h)) return {};
    return {double(h.t), glm::dot(impl_->meshes[h.geom].face_normal[h.prim], d) < 0.0f};
}

Tracer::SurfaceHit Tracer::surface_hit(glm::dvec3 origin, glm::dvec3 dir) const {
    Hit h;
    const glm::vec3 d = glm::normalize(glm::vec3(dir));
    if (!impl_->intersect(glm::vec3(origin), d, h)) return {};
    return impl_->surface_of(h, d);
}

namespace {
// Embree streams are traced in chunks of this many rays: the records stay in cache, the packets full.
constexpr std::size_t kStreamChunk = 1024;
}  // namespace

void Tracer::surface_hits(std::span<const SurfaceRays::Ray> rays, std::span<SurfaceHit> out) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    std::vector<RTCRayHit> rh;
    for (std::size_t at = 0; at < rays.size(); at += kStreamChunk) {
        const std::size_t n = std::min(kStreamChunk, rays.size() - at);
        rh.resize(n);
        for (std::size_t i = 0; i < n; ++i)
            rh[i] = make_ray_hit(glm::vec3(rays[at + i].origin), glm::normalize(glm::vec3(rays[at + i].dir)));
        rtcIntersect1M(impl_->scene, &ctx, rh.data(), unsigned(n), sizeof(RTCRayHit));
        for (std::size_t i = 0; i < n; ++i) {
            const RTCRay& r = rh[i].ray;
            out[at + i] = rh[i].hit.geomID == RTC_INVALID_GEOMETRY_ID
                              ? SurfaceHit{}
                              : impl_->surface_of(hit_of(rh[i]), glm::vec3(r.dir_x, r.dir_y, r.dir_z));
        }
    }
}

void Tracer::visible(std::span<const SurfaceRays::Segment> segments, std::span<std::uint8_t> clear) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    std::vector<RTCRay> rays;
    std::vector<std::uint8_t> traced;  // false: the segment is too short to hold anything (segment_ray)
    for (std::size_t at = 0; at < segments.size(); at += kStreamChunk) {
        const std::size_t n = std::min(kStreamChunk, segments.size() - at);
        rays.resize(n);
        traced.assign(n, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const glm::vec3 a(segments[at + i].p), b(segments[at + i].q);
            const glm::vec3 from = impl_->visible_from(a, b);
            traced[i] = impl_->segment_ray(from, b, rays[i]);
            if (!traced[i]) rays[i] = make_ray(from, glm::vec3(0.0f, 0.0f, 1.0f), -1.0f);  // tnear > tfar: inactive
        }
        rtcOccluded1M(impl_->scene, &ctx, rays.data(), unsigned(n), sizeof(RTCRay));
        for (std::size_t i = 0; i < n; ++i) clear[at + i] = !traced[i] || rays[i].tfar >= 0.0f;
    }
}

Result<RenderedImages> Tracer::render(const Camera& camera, const ImageOptions& options, TraceStats* stats) const {
    if (options.width <= 0 || options.height <= 0 || options.width > 16384 || options.height > 16384)
        return make_error(fmt::format("image size {}x{} out of range (1..16384)", options.width, options.height));
    if (options.spp <= 0) return make_error("image samples per pixel must be positive");
    const glm::vec3 eye = camera.eye;
    const glm::vec3 fwd = glm::normalize(camera.target - camera.eye);
    if (!std::isfinite(fwd.x) || glm::length(glm::cross(fwd, camera.up)) <= 0.0f)
        return make_error("camera '" + camera.name + "': eye, target and up do not define a view");
    const glm::vec3 right = glm::normalize(glm::cross(fwd, camera.up));
    const glm::vec3 up = glm::cross(right, fwd);
    const float tan_half = std::tan(glm::radians(camera.fov_y_deg) * 0.5f);
    const float aspect = float(options.width) / float(options.height);

    const auto start = std::chrono::steady_clock::now();
    RenderedImages out;
    for (Image* img : {&out.radiance, &out.irradiance}) {
        img->width = options.width;
        img->height = options.height;
        img->pixels.assign(std::size_t(options.width) * std::size_t(options.height), glm::vec3(0.0f));
    }
    std::atomic<std::uint64_t> total_rays{0};
    ProgressBar bar("render", std::size_t(options.height), options.trace.progress);
    parallel_for(std::size_t(options.height), options.trace.threads, &bar, [&](std::size_t row) {
        std::uint64_t rays = 0;
        const int w = options.width;
        std::vector<glm::dvec3> L(std::size_t(w), glm::dvec3(0.0)), E(std::size_t(w), glm::dvec3(0.0));
        std::vector<Impl::StreamPath> paths;
        std::vector<int> path_col;
        std::vector<glm::vec3> path_albedo;
        Impl::StreamScratch scratch;
        std::vector<RTCRayHit> primary(static_cast<std::size_t>(w));
        std::vector<Rng> rngs;
        rngs.reserve(std::size_t(w));
        // Every (pixel, sample) has its own random stream: the first two numbers jitter the camera ray.
        auto sample_rng = [&](int col, int s) {
            const std::size_t pixel = row * std::size_t(w) + std::size_t(col);
            return Rng(mix_seed(mix_seed(options.trace.seed, pixel), std::uint64_t(s)), pixel);
        };
        auto camera_ray = [&](int col, Rng& rng) {
            const float px = (float(col) + rng.uniform()) / float(w);
            const float py = (float(row) + rng.uniform()) / float(options.height);
            return glm::normalize(fwd + right * ((2.0f * px - 1.0f) * tan_half * aspect) +
                                  up * ((1.0f - 2.0f * py) * tan_half));
        };
        for (int s = 0; s < options.spp; ++s) {
            if (!options.trace.streams) {
                for (int col = 0; col < w; ++col) {
                    Rng rng = sample_rng(col, s);
                    const glm::vec3 d = camera_ray(col, rng);
                    glm::vec3 e;
                    L[std::size_t(col)] += glm::dvec3(impl_->radiance_path(eye, d, rng, options.trace.max_bounces, e, rays));
                    E[std::size_t(col)] += glm::dvec3(e);
                }
                continue;
            }
            // The row's camera rays as one coherent stream, then the irradiance paths of every hit batched.
            paths.clear();
            path_col.clear();
            path_albedo.clear();
            rngs.clear();
            for (int col = 0; col < w; ++col) {
                Rng& rng = rngs.emplace_back(sample_rng(col, s));
                const glm::vec3 d = camera_ray(col, rng);
                primary[std::size_t(col)] = make_ray_hit(eye, d);
            }
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
            rtcIntersect1M(impl_->scene, &ctx, primary.data(), unsigned(w), sizeof(RTCRayHit));
            rays += std::uint64_t(w);
            for (int col = 0; col < w; ++col) {
                const RTCRayHit& rh = primary[std::size_t(col)];
                if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
                const Hit h = hit_of(rh);
                const glm::vec3 d(rh.ray.dir_x, rh.ray.dir_y, rh.ray.dir_z);
                const MeshRecord& m = impl_->meshes[h.geom];
                const glm::vec3 ng = m.face_normal[h.prim];
                const float facing = glm::dot(ng, d);
                if (m.light >= 0 && facing < 0.0f)
                    L[std::size_t(col)] += glm::dvec3(impl_->lights[std::size_t(m.light)].radiance);
                if (options.trace.max_bounces < 0) continue;
                Impl::StreamPath& sp = paths.emplace_back(Impl::StreamPath{{}, rngs[std::size_t(col)]});
                sp.state.x = impl_->hit_position(h);
                sp.state.n = facing < 0.0f ? ng : -ng;
                path_col.push_back(col);
                path_albedo.push_back(impl_->albedo(h));
            }
            impl_->irradiance_paths(paths, options.trace.max_bounces, scratch, rays);
            for (std::size_t k = 0; k < paths.size(); ++k) {
                const glm::vec3 e = paths[k].state.total;
                L[std::size_t(path_col[k])] += glm::dvec3(path_albedo[k] * kInvPi * e);
                E[std::size_t(path_col[k])] += glm::dvec3(e);
            }
        }
        for (int col = 0; col < w; ++col) {
            const std::size_t pixel = row * std::size_t(w) + std::size_t(col);
            out.radiance.pixels[pixel] = glm::vec3(L[std::size_t(col)] / double(options.spp));
            out.irradiance.pixels[pixel] = glm::vec3(E[std::size_t(col)] / double(options.spp));
        }
        total_rays.fetch_add(rays, std::memory_order_relaxed);
    });
    if (stats) {
        stats->seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        stats->samples = std::uint64_t(options.width) * std::uint64_t(options.height) * std::uint64_t(options.spp);
        stats->rays = total_rays.load();
    }
    return out;
}

std::vector<unsigned char> encode_pfm(const Image& image) {
    const std::string header = fmt::format("PF\n{} {}\n-1.0\n", image.width, image.height);
    std::vector<unsigned char> bytes(header.begin(), header.end());
    bytes.reserve(bytes.size() + image.pixels.size() * 12);
    for (int y = image.height - 1; y >= 0; --y) {
        for (int x = 0; x < image.width; ++x) {
            const glm::vec3& p = image.pixels[std::size_t(y) * std::size_t(image.width) + std::size_t(x)];
            for (int c = 0; c < 3; ++c) {
                unsigned char b[4];
                std::memcpy(b, &p[c], 4);  // the host is little-endian (x86-64, aarch64), as "-1.0" declares
                bytes.insert(bytes.end(), b, b + 4);
            }
        }
    }
    return bytes;
}

Result<Image> decode_pfm(std::span<const unsigned char> bytes) {
    std::string text(reinterpret_cast<const char*>(bytes.data()), std::min<std::size_t>(bytes.size(), 128));
    std::size_t pos = 0;
    auto token = [&]() {
        while (pos < text.size() && std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
        const std::size_t b = pos;
        while (pos < text.size() && !std::isspace(static_cast<unsigned char>(text[pos]))) ++pos;
        return text.substr(b, pos - b);
    };
    if (token() != "PF") return make_error("pfm: not a colour PFM (magic 'PF')");
    Image img;
    try {
        img.width = std::stoi(token());
        img.height = std::stoi(token());
        if (std::stod(token()) >= 0.0) return make_error("pfm: big-endian files are not supported");
    } catch (const std::exception&) {
        return make_error("pfm: malformed header");
    }
    ++pos;  // the single whitespace after the scale
    if (img.width <= 0 || img.height <= 0) return make_error("pfm: bad size");
    const std::size_t need = std::size_t(img.width) * std::size_t(img.height) * 12;
    if (bytes.size() < pos + need) return make_error("pfm: truncated pixel data");
    img.pixels.resize(std::size_t(img.width) * std::size_t(img.height));
    const unsigned char* src = bytes.data() + pos;
    for (int y = img.height - 1; y >= 0; --y)
        for (int x = 0; x < img.width; ++x, src += 12)
            std::memcpy(&img.pixels[std::size_t(y) * std::size_t(img.width) + std::size_t(x)], src, 12);
    return img;
}

}  // namespace skelgi::reference
