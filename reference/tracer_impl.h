// The tracer's private parts, shared by tracer.cpp (scene set-up, single rays, images) and
// tracer_stream.cpp (the batched path loop over Embree ray streams). Not for other modules.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include <embree3/rtcore.h>

#include "engine/scene/alpha.h"
#include "reference/rng.h"
#include "reference/tracer.h"
#include "skeleton/directions.h"
#include "util/config.h"

namespace skelgi::reference {

namespace tracer_detail {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 1.0f / kPi;

inline float lum(glm::vec3 c) { return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z; }

inline void basis(glm::vec3 n, glm::vec3& t, glm::vec3& b) { orthonormal_basis(n, t, b); }
inline glm::vec3 cosine_direction(glm::vec3 n, float u1, float u2) { return skelgi::cosine_direction(n, u1, u2); }

inline float srgb_to_linear(float c) {
    return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

struct LinearTexture {
    int width = 0, height = 0;
    std::vector<glm::vec3> texels;
};

struct MeshRecord {
    std::uint32_t scene_mesh = 0;
    std::uint32_t material = 0;
    std::vector<glm::vec3> positions;
    std::vector<glm::vec2> uvs;
    std::vector<std::uint32_t> indices;
    std::vector<glm::vec3> face_normal;  // unit, counter-clockwise front
    int light = -1;                      // index into lights when the mesh is an emitter
};

struct MaterialRecord {
    glm::vec3 albedo{0.0f};
    int texture = -1;
    glm::vec3 emission{0.0f};
};

struct LightRecord {
    LightType type = LightType::Point;
    glm::vec3 position{0.0f};
    glm::vec3 intensity{0.0f};
    glm::vec3 direction{0.0f, -1.0f, 0.0f};
    float spot_scale = 0.0f, spot_offset = 0.0f;
    // Directional (the sun): `direction` is the way it travels, `intensity` its irradiance on a surface
    // facing it, and cos_disc the cosine of its disc's angular radius (1: a point at infinity).
    float cos_disc = 1.0f;
    // Area lights: the emitting geometry, triangles chosen in proportion to their area.
    std::uint32_t geom = 0;
    std::vector<std::uint32_t> triangles;
    std::vector<float> area_cdf;
    float area = 0.0f;
    glm::vec3 radiance{0.0f};
};

// A cut-out (alpha-masked) mesh's surface for Embree's filter callbacks: hits where alpha_test fails are
// rejected, for camera, bounce and shadow rays alike (engine/scene/alpha.h).
struct AlphaSurface {
    Material material;
    bool textured = false;
    Texture texture;
    std::vector<glm::vec2> uvs;
    std::vector<std::uint32_t> indices;
    bool exists(unsigned prim, float u, float v) const;
};

struct Hit {
    float t = 0.0f;
    std::uint32_t geom = RTC_INVALID_GEOMETRY_ID;
    std::uint32_t prim = 0;
    float u = 0.0f, v = 0.0f;
};

// An Embree ray from o along d over (0, tfar); a ray-hit record with no hit yet; the hit it found.
inline RTCRay make_ray(glm::vec3 o, glm::vec3 d, float tfar) {
    RTCRay r;
    r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
    r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
    r.tnear = 0.0f;
    r.tfar = tfar;
    r.mask = 0xFFFFFFFFu;
    r.flags = 0;
    r.time = 0.0f;
    r.id = 0;
    return r;
}

inline RTCRayHit make_ray_hit(glm::vec3 o, glm::vec3 d) {
    RTCRayHit rh;
    rh.ray = make_ray(o, d, std::numeric_limits<float>::infinity());
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return rh;
}

inline Hit hit_of(const RTCRayHit& rh) { return {rh.ray.tfar, rh.hit.geomID, rh.hit.primID, rh.hit.u, rh.hit.v}; }

}  // namespace tracer_detail

using namespace tracer_detail;

struct Tracer::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<MeshRecord> meshes;  // indexed by Embree geometry id
    std::vector<MaterialRecord> materials;
    std::vector<LinearTexture> textures;
    std::vector<std::unique_ptr<AlphaSurface>> alpha_surfaces;  // Embree's filters point at these
    std::vector<LightRecord> lights;
    std::vector<float> light_cdf;  // light choice in proportion to emitted power
    std::vector<float> light_prob;
    float eps = 1e-5f;
    double diagonal = 0.0;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }

    // --- rays -----------------------------------------------------------------------------------------
    bool intersect(glm::vec3 o, glm::vec3 d, Hit& hit) const {
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRayHit rh = make_ray_hit(o, d);
        rtcIntersect1(scene, &ctx, &rh);
        if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
        hit = hit_of(rh);
        return true;
    }

    bool occluded(glm::vec3 o, glm::vec3 d, float tfar) const {
        if (tfar <= 0.0f) return false;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        RTCRay ray = make_ray(o, d, tfar);
        rtcOccluded1(scene, &ctx, &ray);
        return ray.tfar < 0.0f;
    }

    // Whether nothing lies strictly between a and b (the ends shortened by eps against self-hits).
    bool segment_clear(glm::vec3 a, glm::vec3 b) const {
        RTCRay ray;
        if (!segment_ray(a, b, ray)) return true;
        RTCIntersectContext ctx;
        rtcInitIntersectContext(&ctx);
        rtcOccluded1(scene, &ctx, &ray);
        return ray.tfar >= 0.0f;
    }
    // Where Tracer::visible(a, b) starts its segment: a moved by eps toward b.
    glm::vec3 visible_from(glm::vec3 a, glm::vec3 b) const { return a + glm::normalize(b - a) * eps; }
    // segment_clear's occlusion ray (b's end shortened by eps); false when the segment is too short to hold
    // anything.
    bool segment_ray(glm::vec3 a, glm::vec3 b, RTCRay& ray) const {
        glm::vec3 d = b - a;
        const float len = glm::length(d);
        if (len <= 2.0f * eps) return false;
        ray = make_ray(a, d / len, len - eps);
        return true;
    }

    // --- surfaces ---------------------------------------------------------------------------------------
    // What Tracer::surface_hit reports for hit h of a ray along unit direction d.
    SurfaceRays::Hit surface_of(const Hit& h, glm::vec3 d) const {
        const glm::vec3 ng = meshes[h.geom].face_normal[h.prim];
        SurfaceRays::Hit s;
        s.hit = true;
        s.distance = double(h.t);
        s.position = glm::dvec3(hit_position(h));
        s.normal = glm::dvec3(glm::dot(ng, d) < 0.0f ? ng : -ng);
        s.albedo = glm::dvec3(albedo(h));
        return s;
    }
    glm::vec3 hit_position(const Hit& h) const {
        const MeshRecord& m = meshes[h.geom];
        const std::uint32_t* tri = &m.indices[3 * std::size_t(h.prim)];
        return (1.0f - h.u - h.v) * m.positions[tri[0]] + h.u * m.positions[tri[1]] + h.v * m.positions[tri[2]];
    }

    glm::vec3 albedo(const Hit& h) const {
        const MeshRecord& m = meshes[h.geom];
        const MaterialRecord& mat = materials[m.material];
        if (mat.texture < 0 || m.uvs.empty()) return mat.albedo;
        const LinearTexture& tex = textures[std::size_t(mat.texture)];
        const std::uint32_t* tri = &m.indices[3 * std::size_t(h.prim)];
        const glm::vec2 uv = (1.0f - h.u - h.v) * m.uvs[tri[0]] + h.u * m.uvs[tri[1]] + h.v * m.uvs[tri[2]];
        // Nearest texel with repeat wrapping: irradiance averages over many texels anyway.
        const float fu = uv.x - std::floor(uv.x), fv = uv.y - std::floor(uv.y);
        const int x = std::min(tex.width - 1, int(fu * float(tex.width)));
        const int y = std::min(tex.height - 1, int(fv * float(tex.height)));
        return mat.albedo * tex.texels[std::size_t(y) * std::size_t(tex.width) + std::size_t(x)];
    }

    // --- lights -----------------------------------------------------------------------------------------
    std::size_t pick_light(float u) const {
        const auto it = std::upper_bound(light_cdf.begin(), light_cdf.end(), u);
        return std::min(std::size_t(it - light_cdf.begin()), light_cdf.size() - 1);
    }

    float spot_falloff(const LightRecord& l, glm::vec3 to_point) const {
        // glTF KHR_lights_punctual's recommended smooth cone: squared linear ramp in cos(angle).
        const float cd = glm::dot(l.direction, to_point);
        const float a = std::clamp(cd * l.spot_scale + l.spot_offset, 0.0f, 1.0f);
        return a * a;
    }

    // Solid-angle density with which light sampling would have produced the direction that hit the
    // emitter triangle (geom, prim) at distance `dist` with cosine `cos_light` at the emitter.
    float light_pdf(const MeshRecord& m, float dist, float cos_light) const {
        const LightRecord& l = lights[std::size_t(m.light)];
        return light_prob[std::size_t(m.light)] / l.area * dist * dist / cos_light;
    }

    // A light sample whose shadow ray is not traced yet: `contribution` counts when nothing lies on the
    // segment org + t dir, t in (0, tfar) (always when !needs_ray: the ends are closer than the offsets).
    // `valid` is false when the sample gives nothing whatever the ray (no light, facing away).
    struct LightSample {
        bool valid = false;
        bool needs_ray = false;
        glm::vec3 contribution{0.0f};
        glm::vec3 org{0.0f}, dir{0.0f};
        float tfar = 0.0f;
    };

    // The shadow segment a -> b of a light sample (the ends shortened by eps against self-hits).
    LightSample shadow_segment(glm::vec3 a, glm::vec3 b, glm::vec3 contribution) const {
        LightSample s;
        s.valid = true;
        s.contribution = contribution;
        glm::vec3 d = b - a;
        const float len = glm::length(d);
        if (len <= 2.0f * eps) return s;
        s.needs_ray = true;
        s.org = a;
        s.dir = d / len;
        s.tfar = len - eps;
        return s;
    }

    // One light sample at surface point x with normal n: emitted light times cos at x over the sampling
    // density, MIS-weighted against the vertex's cosine sample.
    LightSample prepare_light_sample(glm::vec3 x, glm::vec3 n, Rng& rng) const {
        if (lights.empty()) return {};
        const std::size_t li = pick_light(rng.uniform());
        const LightRecord& l = lights[li];
        const float pl = light_prob[li];
        // Geometry from the true point x; only the shadow ray starts off the surface, so the offset never
        // biases the 1/d^2 and cosine terms.
        if (l.type == LightType::Directional) {
            // A direction uniform over the sun's disc (pdf 1 / Omega, Omega = 2 pi (1 - c)) with radiance
            // L = E / (pi sin^2 a) (then the disc gives E on a surface facing it): L Omega cos_x = E cos_x
            // 2 / (1 + c). The sun is reached by light samples only: an escaping cosine ray never sees it.
            glm::vec3 d = -l.direction;
            float scale = 1.0f;
            if (l.cos_disc < 1.0f) {
                const float u = rng.uniform(), v = rng.uniform();
                const float z = 1.0f - u * (1.0f - l.cos_disc), r = std::sqrt(std::max(0.0f, 1.0f - z * z));
                glm::vec3 t, b;
                basis(d, t, b);
                d = glm::normalize(t * (r * std::cos(2.0f * kPi * v)) + b * (r * std::sin(2.0f * kPi * v)) + d * z);
                scale = 2.0f / (1.0f + l.cos_disc);
            }
            const float cos_x = glm::dot(n, d);
            if (cos_x <= 0.0f) return {};
            LightSample s;
            s.valid = s.needs_ray = true;
            s.contribution = l.intensity * (scale * cos_x / pl);
            s.org = x + n * eps;
            s.dir = d;
            s.tfar = std::numeric_limits<float>::infinity();
            return s;
        }
        if (l.type == LightType::Point || l.type == LightType::Spot) {
            glm::vec3 d = l.position - x;
            const float dist2 = glm::dot(d, d);
            if (dist2 <= 0.0f) return {};
            d /= std::sqrt(dist2);
            const float cos_x = glm::dot(n, d);
            if (cos_x <= 0.0f) return {};
            float falloff = 1.0f;
            if (l.type == LightType::Spot) {
                falloff = spot_falloff(l, -d);
                if (falloff <= 0.0f) return {};
            }
            return shadow_segment(x + n * eps, l.position, l.intensity * (falloff * cos_x / (dist2 * pl)));
        }
        // Area light: a triangle by area, then a uniform point on it.
        const float ut = rng.uniform();
        const auto it = std::upper_bound(l.area_cdf.begin(), l.area_cdf.end(), ut);
        const std::size_t k = std::min(std::size_t(it - l.area_cdf.begin()), l.area_cdf.size() - 1);
        const MeshRecord& m = meshes[l.geom];
        const std::uint32_t tri = l.triangles[k];
        const std::uint32_t* idx = &m.indices[3 * std::size_t(tri)];
        const float su = std::sqrt(rng.uniform());
        const float v = rng.uniform();
        const glm::vec3 y = (1.0f - su) * m.positions[idx[0]] + su * (1.0f - v) * m.positions[idx[1]] +
                            su * v * m.positions[idx[2]];
        glm::vec3 d = y - x;
        const float dist2 = glm::dot(d, d);
        if (dist2 <= 0.0f) return {};
        d /= std::sqrt(dist2);
        const float cos_x = glm::dot(n, d);
        const float cos_y = -glm::dot(m.face_normal[tri], d);
        if (cos_x <= 0.0f || cos_y <= 0.0f) return {};
        const float pdf = pl / l.area * dist2 / cos_y;
        const float pb = cos_x * kInvPi;
        const float w = pdf * pdf / (pdf * pdf + pb * pb);
        return shadow_segment(x + n * eps, y + m.face_normal[tri] * eps, l.radiance * (cos_x * w / pdf));
    }

    glm::vec3 sample_light(glm::vec3 x, glm::vec3 n, Rng& rng, std::uint64_t& rays) const {
        const LightSample s = prepare_light_sample(x, n, rng);
        if (!s.valid) return glm::vec3(0.0f);
        ++rays;
        if (s.needs_ray && occluded(s.org, s.dir, s.tfar)) return glm::vec3(0.0f);
        return s.contribution;
    }

    // --- the estimator ------------------------------------------------------------------------------------
    // One sample of the irradiance at x (normal n): the integral of incoming radiance times cos over the
    // hemisphere. The sensor acts as a vertex whose "BRDF" is 1; surface vertices have albedo / pi.
    // `direct` receives the part carried by zero reflections. The steps below are shared by this one-ray-
    // at-a-time loop and the batched loop of tracer_stream.cpp, which draw the same random numbers in the
    // same order per path.
    struct PathState {
        glm::vec3 x{0.0f}, n{0.0f};
        glm::vec3 throughput{1.0f}, brdf{1.0f};
        glm::vec3 total{0.0f}, direct{0.0f};
        glm::vec3 wi{0.0f};  // the cosine sample leaving x
        float pdf_dir = 0.0f;
        int depth = 0;
    };

    // Light that reached the current vertex (a light sample's contribution, weighted by the path).
    static void add_light_sample(PathState& p, glm::vec3 weighted) {
        p.total += weighted;
        if (p.depth == 0) p.direct += weighted;
    }

    // Draws the vertex's cosine-weighted direction; false when the path ends (below the horizon). The
    // cosine ray is traced even at the last allowed vertex, for the emitters it finds: without it the
    // light sample alone would carry the 1/d^2 peak near an emitter.
    static bool start_bounce(PathState& p, Rng& rng) {
        p.wi = cosine_direction(p.n, rng.uniform(), rng.uniform());
        const float cos_x = glm::dot(p.wi, p.n);
        if (cos_x <= 0.0f) return false;
        p.pdf_dir = cos_x * kInvPi;
        p.throughput *= p.brdf * kPi;  // brdf * cos / pdf
        return true;
    }

    // The cosine ray hit h: the emitter's MIS-weighted light, the bounce limit, Russian roulette and the
    // next vertex. False when the path ends.
    bool continue_at_hit(PathState& p, const Hit& h, Rng& rng, int max_bounces) const {
        const MeshRecord& m = meshes[h.geom];
        const glm::vec3 ng = m.face_normal[h.prim];
        const float facing = glm::dot(ng, p.wi);
        if (m.light >= 0 && facing < 0.0f) {
            const float pdf_light = light_pdf(m, h.t, -facing);
            const float w = p.pdf_dir * p.pdf_dir / (p.pdf_dir * p.pdf_dir + pdf_light * pdf_light);
            add_light_sample(p, p.throughput * lights[std::size_t(m.light)].radiance * w);
        }
        if (p.depth >= max_bounces) return false;
        const glm::vec3 a = albedo(h);
        if (p.depth + 1 > config::kRouletteAfter) {
            const float survive = std::min(config::kMaxSurvival, std::max({a.x, a.y, a.z}));
            if (survive <= 0.0f || rng.uniform() >= survive) return false;
            p.throughput /= survive;
        } else if (a.x <= 0.0f && a.y <= 0.0f && a.z <= 0.0f) {
            return false;
        }
        p.brdf = a * kInvPi;
        p.x = hit_position(h);
        p.n = facing < 0.0f ? ng : -ng;
        ++p.depth;
        return true;
    }

    glm::vec3 irradiance_path(glm::vec3 x, glm::vec3 n, Rng& rng, int max_bounces, glm::vec3& direct,
                              std::uint64_t& rays) const {
        PathState p;
        p.x = x;
        p.n = n;
        for (;;) {
            add_light_sample(p, p.throughput * p.brdf * sample_light(p.x, p.n, rng, rays));
            if (!start_bounce(p, rng)) break;
            Hit h;
            ++rays;
            if (!intersect(p.x + p.n * eps, p.wi, h)) break;
            if (!continue_at_hit(p, h, rng, max_bounces)) break;
        }
        direct = p.direct;
        return p.total;
    }

    // The batched form (tracer_stream.cpp): every path of `paths` advanced one vertex at a time, the
    // shadow rays and the cosine rays of all live paths traced as two Embree streams.
    struct StreamPath {
        PathState state;
        Rng rng;
        bool alive = true;
    };
    struct StreamScratch {
        std::vector<RTCRay> shadow;
        std::vector<std::uint32_t> shadow_path;
        std::vector<glm::vec3> shadow_light;  // the light sample's contribution, already path-weighted
        std::vector<RTCRayHit> bounce;
        std::vector<std::uint32_t> bounce_path;
    };
    void irradiance_paths(std::vector<StreamPath>& paths, int max_bounces, StreamScratch& scratch,
                          std::uint64_t& rays) const;

    // Radiance seen along a ray: emission of the surface hit (front side) plus its reflection of the
    // irradiance there. `irradiance_out` gets that irradiance (zero on a miss).
    glm::vec3 radiance_path(glm::vec3 o, glm::vec3 d, Rng& rng, int irradiance_bounces,
                            glm::vec3& irradiance_out, std::uint64_t& rays, glm::vec3* emitted = nullptr) const {
        irradiance_out = glm::vec3(0.0f);
        if (emitted) *emitted = glm::vec3(0.0f);
        Hit h;
        ++rays;
        if (!intersect(o, d, h)) return glm::vec3(0.0f);
        const MeshRecord& m = meshes[h.geom];
        const glm::vec3 ng = m.face_normal[h.prim];
        const float facing = glm::dot(ng, d);
        glm::vec3 L(0.0f);
        if (m.light >= 0 && facing < 0.0f) L += lights[std::size_t(m.light)].radiance;
        if (emitted) *emitted = L;
        if (irradiance_bounces < 0) return L;
        const glm::vec3 x = hit_position(h);
        const glm::vec3 n = facing < 0.0f ? ng : -ng;
        glm::vec3 direct;
        irradiance_out = irradiance_path(x, n, rng, irradiance_bounces, direct, rays);
        return L + albedo(h) * kInvPi * irradiance_out;
    }
};

}  // namespace skelgi::reference
