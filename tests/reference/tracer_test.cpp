// Closed-form checks of the reference path tracer: if these fail, no accuracy figure of the project holds.
#include <cmath>
#include <filesystem>
#include <numbers>
#include <vector>

#include <unistd.h>

#include <gtest/gtest.h>

#include "reference/tracer.h"
#include "tests/support/cutout_obj.h"

namespace skelgi::reference {
namespace {

constexpr double kPi = std::numbers::pi;

// Appends the quad a, b, c, d (counter-clockwise seen from its front) as two triangles.
void add_quad(Mesh& m, glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
    const auto base = std::uint32_t(m.positions.size());
    for (glm::vec3 p : {a, b, c, d}) m.positions.push_back(p);
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void finish_normals(Mesh& m) {
    m.normals.assign(m.positions.size(), glm::vec3(0.0f));
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const glm::vec3 n = glm::normalize(glm::cross(m.positions[m.indices[3 * t + 1]] - m.positions[m.indices[3 * t]],
                                                      m.positions[m.indices[3 * t + 2]] - m.positions[m.indices[3 * t]]));
        for (int k = 0; k < 3; ++k) m.normals[m.indices[3 * t + std::size_t(k)]] = n;
    }
}

// A square floor y = 0 of half-size `half`, front facing +y.
Mesh floor_mesh(float half, std::uint32_t material) {
    Mesh m;
    m.name = "floor";
    m.material = material;
    add_quad(m, {-half, 0, half}, {half, 0, half}, {half, 0, -half}, {-half, 0, -half});
    finish_normals(m);
    return m;
}

Scene point_over_floor(float albedo, glm::vec3 light_pos, float intensity) {
    Scene s;
    s.materials.push_back(Material{"floor", glm::vec3(albedo), -1, glm::vec3(0.0f)});
    s.meshes.push_back(floor_mesh(200.0f, 0));
    Light l;
    l.name = "bulb";
    l.type = LightType::Point;
    l.position = light_pos;
    l.intensity = glm::vec3(intensity);
    s.lights.push_back(l);
    return s;
}

PointOptions fixed(std::uint64_t spp, int bounces = kUnlimitedBounces, std::uint64_t seed = 7) {
    PointOptions o;
    o.spp = spp;
    o.trace.max_bounces = bounces;
    o.trace.seed = seed;
    o.trace.progress = false;
    return o;
}

Tracer make(const Scene& s) {
    auto t = Tracer::create(s);
    EXPECT_TRUE(t.ok()) << (t.ok() ? "" : t.error().message);
    return std::move(t).value();
}

TEST(Tracer, PointLightOverPlaneIsInverseSquareCosine) {
    const float I = 50.0f, h = 2.0f;
    const Tracer tracer = make(point_over_floor(0.8f, {0, h, 0}, I));
    std::vector<QueryPoint> pts;
    for (double x : {0.0, 0.5, 1.5, 4.0, 9.0}) pts.push_back({"p", {x, 0.0, 0.3 * x}, {0, 1, 0}});
    // A lone plane cannot light itself, so all bounces give the direct term alone.
    const auto r = tracer.irradiance(pts, fixed(64));
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const glm::dvec3 d = glm::dvec3(0, h, 0) - pts[i].p;
        const double dist = glm::length(d);
        const double expected = I * (h / dist) / (dist * dist);
        EXPECT_NEAR(r[i].E.x, expected, 1e-5 * expected) << "point " << i;
        EXPECT_NEAR(r[i].E_direct.y, expected, 1e-5 * expected);
        EXPECT_EQ(r[i].stderr_E.x, 0.0) << "one point light, always visible: no variance";
    }
}

TEST(Tracer, ShadowedAndBackFacingPointsGetNothing) {
    Scene s = point_over_floor(0.5f, {0, 2, 0}, 10.0f);
    Mesh blocker;
    blocker.name = "blocker";
    add_quad(blocker, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1});
    finish_normals(blocker);
    s.meshes.push_back(blocker);
    const Tracer tracer = make(s);
    const std::vector<QueryPoint> pts = {{"under", {0, 0, 0}, {0, 1, 0}}, {"facing away", {5, 0, 0}, {0, -1, 0}}};
    const auto r = tracer.irradiance(pts, fixed(256, 0));
    EXPECT_EQ(r[0].E.x, 0.0);
    EXPECT_EQ(r[1].E.x, 0.0);
}

// E1 at height z facing down, light at height h on the same vertical, floor of albedo rho:
// E1 = int_0^inf 2 pi s ds (rho / pi) I h / (h^2 + s^2)^(3/2) * z^2 / (z^2 + s^2)^2, by Simpson's rule in log s.
double one_bounce_closed_form(double rho, double I, double h, double z) {
    auto f = [&](double s) {
        return 2.0 * kPi * s * (rho / kPi) * I * h / std::pow(h * h + s * s, 1.5) * z * z / std::pow(z * z + s * s, 2.0);
    };
    const double u0 = std::log(1e-7), u1 = std::log(1e5);
    const int n = 200000;
    const double du = (u1 - u0) / n;
    double sum = 0.0;
    for (int i = 0; i <= n; ++i) {
        const double s = std::exp(u0 + du * i);
        const double w = (i == 0 || i == n) ? 1.0 : (i % 2 ? 4.0 : 2.0);
        sum += w * f(s) * s;  // ds = s du
    }
    return sum * du / 3.0;
}

TEST(Tracer, OneBounceOffDiffuseFloorMatchesIntegral) {
    const double rho = 0.6, I = 100.0, h = 3.0, z = 1.0;
    const Tracer tracer = make(point_over_floor(float(rho), {0, float(h), 0}, float(I)));
    const double expected = one_bounce_closed_form(rho, I, h, z);
    const std::vector<QueryPoint> pts = {{"q", {0, z, 0}, {0, -1, 0}}};
    for (int bounces : {1, kUnlimitedBounces}) {
        const auto r = tracer.irradiance(pts, fixed(200000, bounces));
        EXPECT_LT(r[0].stderr_E.x, 0.01 * expected);
        EXPECT_NEAR(r[0].E.x, expected, 4.0 * r[0].stderr_E.x) << "bounces " << bounces << " expected " << expected;
        EXPECT_EQ(r[0].E_direct.x, 0.0) << "the light is behind the point";
    }
    EXPECT_EQ(tracer.irradiance(pts, fixed(1000, 0))[0].E.x, 0.0) << "no reflection allowed";
}

Scene sun_over_floor(float albedo, glm::vec3 direction, float irradiance, float angular_radius) {
    Scene s;
    s.materials.push_back(Material{"floor", glm::vec3(albedo), -1, glm::vec3(0.0f)});
    s.meshes.push_back(floor_mesh(200.0f, 0));
    Light l;
    l.name = "sun";
    l.type = LightType::Directional;
    l.direction = glm::normalize(direction);
    l.intensity = glm::vec3(irradiance);
    l.angular_radius = angular_radius;
    s.lights.push_back(l);
    return s;
}

// A sun gives E_s cos(theta) everywhere it is not shadowed: exactly with no disc, and on average with one
// (the cosine integrates over a disc to E_s times the cosine at its centre, when the disc is above the horizon).
TEST(Tracer, SunOverPlaneIsCosine) {
    const glm::vec3 dir(0.6f, -0.8f, 0.0f);
    for (float radius : {0.0f, 0.2f}) {
        SCOPED_TRACE(radius);
        Scene s = sun_over_floor(0.5f, dir, 3.0f, radius);
        Mesh blocker;
        blocker.name = "blocker";
        // A 6 x 6 roof at height 4 over (-3, 0, 0): the sun (towards -x, 53 degrees up) shadows the origin,
        // its whole disc.
        add_quad(blocker, {-6, 4, 3}, {0, 4, 3}, {0, 4, -3}, {-6, 4, -3});
        finish_normals(blocker);
        s.meshes.push_back(blocker);
        const Tracer tracer = make(s);
        const std::vector<QueryPoint> pts = {{"lit", {-20, 0, 5}, {0, 1, 0}},
                                             {"tilted", {-30, 0, -5}, glm::normalize(glm::dvec3(1, 1, 0))},
                                             {"shadowed", {0, 0, 0}, {0, 1, 0}},
                                             {"facing away", {-40, 0, 0}, {0, -1, 0}}};
        const auto r = tracer.irradiance(pts, fixed(radius > 0.0f ? 4096 : 64, 0));
        const double lit = 3.0 * 0.8;
        if (radius == 0.0f) {
            EXPECT_NEAR(r[0].E.x, lit, 1e-5 * lit);
            EXPECT_EQ(r[0].stderr_E.x, 0.0) << "a point at infinity, always visible: no variance";
        } else {
            EXPECT_NEAR(r[0].E.x, lit, 4.0 * r[0].stderr_E.x + 1e-4 * lit);
        }
        const double cos_tilted = glm::dot(glm::normalize(glm::dvec3(1, 1, 0)), -glm::normalize(glm::dvec3(dir)));
        EXPECT_NEAR(r[1].E.x, 3.0 * cos_tilted, 4.0 * r[1].stderr_E.x + 1e-5);
        EXPECT_EQ(r[2].E.x, 0.0);
        EXPECT_EQ(r[3].E.x, 0.0);
    }
}

// Sunlight straight down on a 400 m floor of albedo rho: a point 1 m above it facing down sees a diffuse
// plane of exitance rho E_s filling (nearly) its whole hemisphere, so E = rho E_s (1 - z^2 / (R^2 + z^2)).
TEST(Tracer, SunBounceOffFloorIsAlbedoTimesIrradiance) {
    const double rho = 0.6, Es = 5.0;
    const Tracer tracer = make(sun_over_floor(float(rho), {0, -1, 0}, float(Es), 0.0f));
    const std::vector<QueryPoint> pts = {{"q", {0, 1, 0}, {0, -1, 0}}};
    const auto r = tracer.irradiance(pts, fixed(100000, 1));
    const double expected = rho * Es;
    EXPECT_LT(r[0].stderr_E.x, 0.01 * expected);
    EXPECT_NEAR(r[0].E.x, expected, 4.0 * r[0].stderr_E.x);
    EXPECT_EQ(r[0].E_direct.x, 0.0);
}

// A square emitter of side 2w at height h, facing down, over a point facing up on its axis: four corner
// rectangles, each with the view factor of Howell's catalogue (C-11):
// F = 1/(2 pi) [A/sqrt(1+A^2) atan(B/sqrt(1+A^2)) + B/sqrt(1+B^2) atan(A/sqrt(1+B^2))], A = B = w/h; E = pi Le 4F.
TEST(Tracer, SquareAreaLightMatchesViewFactor) {
    const float w = 0.5f, h = 1.5f, Le = 20.0f;
    Scene s;
    s.materials.push_back(Material{"lamp", glm::vec3(0.0f), -1, glm::vec3(Le)});
    Mesh lamp;
    lamp.name = "lamp";
    add_quad(lamp, {-w, h, -w}, {w, h, -w}, {w, h, w}, {-w, h, w});  // counter-clockwise seen from below
    finish_normals(lamp);
    ASSERT_LT(lamp.normals[0].y, 0.0f);
    s.meshes.push_back(lamp);
    Light l;
    l.type = LightType::Area;
    l.mesh = 0;
    s.lights.push_back(l);
    const Tracer tracer = make(s);
    const double A = double(w) / h;
    const double F = 1.0 / (2.0 * kPi) * 2.0 * (A / std::sqrt(1 + A * A) * std::atan(A / std::sqrt(1 + A * A)));
    const double expected = kPi * Le * 4.0 * F;
    const std::vector<QueryPoint> pts = {{"below", {0, 0, 0}, {0, 1, 0}}, {"above", {0, 2 * h, 0}, {0, -1, 0}}};
    const auto r = tracer.irradiance(pts, fixed(100000));
    EXPECT_LT(r[0].stderr_E.x, 0.005 * expected);
    EXPECT_NEAR(r[0].E.x, expected, 4.0 * r[0].stderr_E.x + 1e-4 * expected);
    EXPECT_NEAR(r[0].E_direct.x, r[0].E.x, 1e-9) << "nothing reflects";
    EXPECT_EQ(r[1].E.x, 0.0) << "the emitter is one-sided";
}

TEST(Tracer, SpotLightCone) {
    Scene s = point_over_floor(0.0f, {0, 1, 0}, 10.0f);
    s.lights[0].type = LightType::Spot;
    s.lights[0].direction = {0, -1, 0};
    s.lights[0].inner_cone = 0.3f;
    s.lights[0].outer_cone = 0.5f;
    const Tracer tracer = make(s);
    const double inside = std::tan(0.2), outside = std::tan(0.6);
    const std::vector<QueryPoint> pts = {{"in", {inside, 0, 0}, {0, 1, 0}}, {"out", {outside, 0, 0}, {0, 1, 0}}};
    const auto r = tracer.irradiance(pts, fixed(16));
    const double d = std::sqrt(1 + inside * inside);
    EXPECT_NEAR(r[0].E.x, 10.0 / (d * d) / d, 1e-5);
    EXPECT_EQ(r[1].E.x, 0.0);
}

// A closed sphere of triangles, front (counter-clockwise) facing inward.
Mesh inward_sphere(float radius, int rings, int segments) {
    Mesh m;
    m.name = "sphere";
    for (int i = 0; i <= rings; ++i) {
        const double th = kPi * i / rings;
        for (int j = 0; j < segments; ++j) {
            const double ph = 2 * kPi * j / segments;
            m.positions.push_back(radius * glm::vec3(float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                                                     float(std::sin(th) * std::sin(ph))));
        }
    }
    auto id = [&](int i, int j) { return std::uint32_t(i * segments + (j % segments)); };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const std::uint32_t a = id(i, j), b = id(i, j + 1), c = id(i + 1, j + 1), d = id(i + 1, j);
            if (i > 0) m.indices.insert(m.indices.end(), {a, c, b});
            if (i < rings - 1) m.indices.insert(m.indices.end(), {a, d, c});
        }
    finish_normals(m);
    return m;
}

TEST(Tracer, FurnaceSphereRadianceIsLeOverOneMinusAlbedo) {
    const float a = 0.5f, Le = 1.0f;
    Scene s;
    s.materials.push_back(Material{"furnace", glm::vec3(a), -1, glm::vec3(Le)});
    s.meshes.push_back(inward_sphere(1.0f, 24, 48));
    // The winding must face inward for the emission to reach the inside.
    const glm::vec3 c = (s.meshes[0].positions[s.meshes[0].indices[0]] + s.meshes[0].positions[s.meshes[0].indices[1]] +
                         s.meshes[0].positions[s.meshes[0].indices[2]]) / 3.0f;
    ASSERT_LT(glm::dot(s.meshes[0].normals[s.meshes[0].indices[0]], c), 0.0f);
    const Tracer tracer = make(s);
    const std::vector<QueryPoint> pts = {{"centre", {0, 0, 0}, {0, 1, 0}},
                                         {"off", {0.3, -0.5, 0.2}, glm::normalize(glm::dvec3(1, 1, -1))},
                                         {"wall", {0, -0.99, 0}, {0, 1, 0}}};
    for (int bounces : {0, 1, 3, kUnlimitedBounces}) {
        const double geometric = bounces == kUnlimitedBounces ? 1.0 / (1.0 - a) : (1.0 - std::pow(a, bounces + 1)) / (1.0 - a);
        const double expected = kPi * Le * geometric;
        const auto r = tracer.irradiance(pts, fixed(20000, bounces));
        for (std::size_t i = 0; i < pts.size(); ++i) {
            // The tessellated wall covers a little less than the full sphere of directions near the wall.
            EXPECT_NEAR(r[i].E.x, expected, 4.0 * r[i].stderr_E.x + 2e-3 * expected)
                << pts[i].name << " bounces " << bounces;
            EXPECT_LT(r[i].stderr_E.x, 0.01 * expected);
        }
    }
}

// Closed unit cube with a lamp patch in its ceiling, uniform albedo rho: all emitted power is absorbed, so
// (1 - rho) times the irradiance integrated over every inner surface equals the lamp's power pi Le A_lamp.
TEST(Tracer, EnergyConservationInClosedBox) {
    const float rho = 0.6f, Le = 5.0f, lo = 0.35f, hi = 0.65f;
    Scene s;
    s.materials.push_back(Material{"wall", glm::vec3(rho), -1, glm::vec3(0.0f)});
    s.materials.push_back(Material{"lamp", glm::vec3(rho), -1, glm::vec3(Le)});
    Mesh walls, lamp;
    walls.material = 0;
    lamp.material = 1;
    // Faces counter-clockwise seen from inside the box [0,1]^3.
    add_quad(walls, {0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0});  // y = 0
    add_quad(walls, {0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0});  // z = 0
    add_quad(walls, {0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1});  // z = 1
    add_quad(walls, {0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1});  // x = 0
    add_quad(walls, {1, 0, 0}, {1, 0, 1}, {1, 1, 1}, {1, 1, 0});  // x = 1
    // Ceiling y = 1: a frame of four quads around the lamp patch.
    auto ceiling = [](Mesh& m, float x0, float z0, float x1, float z1) {
        add_quad(m, {x0, 1, z0}, {x1, 1, z0}, {x1, 1, z1}, {x0, 1, z1});
    };
    ceiling(walls, 0, 0, 1, lo);
    ceiling(walls, 0, hi, 1, 1);
    ceiling(walls, 0, lo, lo, hi);
    ceiling(walls, hi, lo, 1, hi);
    ceiling(lamp, lo, lo, hi, hi);
    finish_normals(walls);
    finish_normals(lamp);
    // Every face's normal must point into the box.
    for (const Mesh* m : {&walls, &lamp})
        for (std::size_t t = 0; t < m->triangle_count(); ++t) {
            const glm::vec3 c = (m->positions[m->indices[3 * t]] + m->positions[m->indices[3 * t + 1]] +
                                 m->positions[m->indices[3 * t + 2]]) / 3.0f;
            ASSERT_GT(glm::dot(m->normals[m->indices[3 * t]], glm::vec3(0.5f) - c), 0.0f) << "triangle " << t;
        }
    s.meshes = {walls, lamp};
    const Tracer tracer = make(s);

    // Stratified points on the six inner faces: an n x n grid of cell centres per face.
    const int n = 12;
    std::vector<QueryPoint> pts;
    for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side)
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    glm::dvec3 p(0.0), nn(0.0);
                    p[axis] = side;
                    p[(axis + 1) % 3] = (i + 0.5) / n;
                    p[(axis + 2) % 3] = (j + 0.5) / n;
                    nn[axis] = side == 0 ? 1.0 : -1.0;
                    pts.push_back({"p", p, nn});
                }
    const auto r = tracer.irradiance(pts, fixed(2000));
    double mean = 0.0;
    for (const PointIrradiance& e : r) mean += e.E.x;
    mean /= double(r.size());
    const double absorbed = (1.0 - rho) * mean * 6.0;
    const double emitted = kPi * Le * (hi - lo) * (hi - lo);
    EXPECT_NEAR(absorbed / emitted, 1.0, 0.02);
}

TEST(Tracer, DeterministicForSeedWhateverTheThreads) {
    const Tracer tracer = make(point_over_floor(0.7f, {0, 2, 0}, 10.0f));
    std::vector<QueryPoint> pts;
    for (int i = 0; i < 16; ++i) pts.push_back({"p", {0.1 * i, 0.5, 0.0}, {0, -1, 0}});
    PointOptions one = fixed(500);
    one.trace.threads = 1;
    PointOptions four = fixed(500);
    four.trace.threads = 4;
    const auto a = tracer.irradiance(pts, one), b = tracer.irradiance(pts, four);
    const auto c = tracer.irradiance(pts, fixed(500, kUnlimitedBounces, 8));
    int differ = 0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        EXPECT_EQ(a[i].E.x, b[i].E.x);
        EXPECT_EQ(a[i].stderr_E.z, b[i].stderr_E.z);
        differ += a[i].E.x != c[i].E.x;
    }
    EXPECT_GT(differ, 8) << "another seed must give other samples";
}

TEST(Tracer, AdaptiveStopsAtRequestedError) {
    const Tracer tracer = make(point_over_floor(0.6f, {0, 3, 0}, 100.0f));
    const std::vector<QueryPoint> pts = {{"q", {0, 1, 0}, {0, -1, 0}}, {"q2", {2, 0.5, 0}, {0, -1, 0}}};
    PointOptions o = fixed(1 << 22);
    o.rel_error = 0.02;
    o.min_spp = 256;
    const auto r = tracer.irradiance(pts, o);
    for (const PointIrradiance& e : r) {
        EXPECT_LT(e.samples, std::uint64_t(1) << 22) << "must stop before the cap";
        EXPECT_LT(e.stderr_luminance, 0.02 * luminance(e.E));
        EXPECT_GT(e.stderr_luminance, 0.015 * luminance(e.E)) << "stops soon after reaching the target";
    }
}

TEST(Tracer, FurnaceImageIsUniform) {
    const float a = 0.5f, Le = 1.0f;
    Scene s;
    s.materials.push_back(Material{"furnace", glm::vec3(a), -1, glm::vec3(Le)});
    s.meshes.push_back(inward_sphere(1.0f, 16, 32));
    const Tracer tracer = make(s);
    Camera cam;
    cam.eye = {0, 0, 0.2f};
    cam.target = {0, 0, -1};
    ImageOptions o;
    o.width = 16;
    o.height = 12;
    o.spp = 64;
    o.trace.progress = false;
    auto img = tracer.render(cam, o);
    ASSERT_TRUE(img.ok()) << img.error().message;
    double L = 0.0, E = 0.0;
    for (const glm::vec3& p : img->radiance.pixels) L += p.x;
    for (const glm::vec3& p : img->irradiance.pixels) E += p.x;
    L /= double(img->radiance.pixels.size());
    E /= double(img->irradiance.pixels.size());
    EXPECT_NEAR(L, Le / (1 - a), 0.02 * Le / (1 - a));
    EXPECT_NEAR(E, kPi * Le / (1 - a), 0.02 * kPi * Le / (1 - a));
}

TEST(Pfm, RoundTrip) {
    Image img;
    img.width = 3;
    img.height = 2;
    for (int i = 0; i < 6; ++i) img.pixels.push_back({float(i), 0.5f * float(i), -1.0f});
    const auto bytes = encode_pfm(img);
    auto back = decode_pfm(bytes);
    ASSERT_TRUE(back.ok()) << back.error().message;
    EXPECT_EQ(back->width, 3);
    EXPECT_EQ(back->height, 2);
    for (std::size_t i = 0; i < 6; ++i) EXPECT_EQ(back->pixels[i], img.pixels[i]);
    const std::vector<unsigned char> junk = {'P', '6', '\n'};
    EXPECT_FALSE(decode_pfm(junk).ok());
}

TEST(Tracer, RejectsBadMeshes) {
    Scene s;
    Mesh m;
    m.name = "broken";
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.indices = {0, 1, 5};
    s.meshes.push_back(m);
    auto t = Tracer::create(s);
    ASSERT_FALSE(t.ok());
    EXPECT_NE(t.error().message.find("broken"), std::string::npos);
}

// builtin:cutout: the grille's holes let rays through and its bars stop them, for camera-like rays
// (first_hit), shadow rays (visible) and the irradiance estimate's streamed and single rays alike; the
// BLEND panel (alpha 0.3) stops nothing. The grille made opaque stops the same rays.
// The same scene written as OBJ + MTL (tests/support/cutout_obj.h): map_d cuts the grille's holes and
// Tr 0.7 the panel, as alphaMode does.
TEST(Tracer, ObjCutoutSurfacesLetRaysThroughTheirHoles) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("skelgi_tracer_objcut_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    Result<Scene> scene = load_scene(skelgi::test::write_cutout_obj(dir).string());
    ASSERT_TRUE(scene) << scene.error().message;
    Result<Tracer> t = Tracer::create(*scene);
    ASSERT_TRUE(t);
    const glm::dvec3 up(0, 1, 0);
    EXPECT_NEAR(t->first_hit({-0.15, 0.5, -0.15}, up).distance, 1.5, 1e-4);  // through a hole to the ceiling
    EXPECT_NEAR(t->first_hit({0.05, 0.5, 0.05}, up).distance, 0.7, 1e-4);    // stopped by the bars
    EXPECT_NEAR(t->first_hit({0.0, 0.45, 0.5}, {0, 0, -1}).distance, 1.5, 1e-4);  // through the panel
    const glm::dvec3 lamp(0, 1.8, 0);
    EXPECT_TRUE(t->visible(lamp, {-0.45, 0.0, -0.45}));
    EXPECT_FALSE(t->visible(lamp, {0.15, 0.0, 0.15}));
    std::filesystem::remove_all(dir);
}

TEST(Tracer, CutoutSurfacesLetRaysThroughTheirHoles) {
    Result<Scene> scene = load_scene("builtin:cutout");
    ASSERT_TRUE(scene) << scene.error().message;
    Scene opaque = *scene;
    for (Material& m : opaque.materials) m.alpha_mode = AlphaMode::Opaque;
    Result<Tracer> t = Tracer::create(*scene);
    Result<Tracer> o = Tracer::create(opaque);
    ASSERT_TRUE(t && o);
    // Straight up through the hole centred at texel (6, 6) = (-0.15, -0.15) reaches the ceiling (y = 2);
    // through the bars crossing at texel (8, 8) = (0.05, 0.05) it stops at the grille (y = 1.2).
    const glm::dvec3 up(0, 1, 0);
    EXPECT_NEAR(t->first_hit({-0.15, 0.5, -0.15}, up).distance, 1.5, 1e-4);
    EXPECT_NEAR(t->first_hit({0.05, 0.5, 0.05}, up).distance, 0.7, 1e-4);
    EXPECT_NEAR(o->first_hit({-0.15, 0.5, -0.15}, up).distance, 0.7, 1e-4);
    // Through the panel at z = -0.4 to the back wall at z = -1.
    EXPECT_NEAR(t->first_hit({0.0, 0.45, 0.5}, {0, 0, -1}).distance, 1.5, 1e-4);
    EXPECT_NEAR(o->first_hit({0.0, 0.45, 0.5}, {0, 0, -1}).distance, 0.9, 1e-4);
    // Shadow rays from the lamp (0, 1.8, 0) to the floor: (-0.45, 0, -0.45) crosses y = 1.2 at the hole
    // (-0.15, -0.15), (0.15, 0, 0.15) at the bars' crossing (0.05, 0.05).
    const glm::dvec3 lamp(0, 1.8, 0), lit(-0.45, 0.0, -0.45), shaded(0.15, 0.0, 0.15);
    EXPECT_TRUE(t->visible(lamp, lit));
    EXPECT_FALSE(t->visible(lamp, shaded));
    EXPECT_FALSE(o->visible(lamp, lit));
    for (bool streams : {true, false}) {
        SCOPED_TRACE(streams);
        PointOptions po;
        po.spp = 256;
        po.trace.max_bounces = 0;
        po.trace.progress = false;
        po.trace.threads = 1;
        po.trace.streams = streams;
        const std::vector<QueryPoint> points = {{"lit", lit + glm::dvec3(0, 1e-4, 0), up},
                                                {"shaded", shaded + glm::dvec3(0, 1e-4, 0), up}};
        const std::vector<PointIrradiance> e = t->irradiance(points, po);
        const std::vector<PointIrradiance> eo = o->irradiance(points, po);
        const glm::dvec3 to = lamp - lit;
        const double expect = 10.0 * (to.y / glm::length(to)) / glm::dot(to, to);
        EXPECT_NEAR(e[0].E_direct.x, expect, 1e-3 * expect);
        EXPECT_EQ(e[1].E_direct.x, 0.0);
        EXPECT_EQ(eo[0].E_direct.x, 0.0);
    }
}

}  // namespace
}  // namespace skelgi::reference
