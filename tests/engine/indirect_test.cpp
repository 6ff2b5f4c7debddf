// The skeleton's indirect light in the lighting pass: it equals the CPU implementation of the renderer's
// lookup rule (engine/pipeline/indirect_lookup.h) at the same surface points, and, where that rule picks the node
// skeleton's node_for_surface_point picks, the node's indirect share (skeleton/bounce.h) that the point
// estimates add to exact direct light; it is exactly zero without a skeleton, and final = direct + indirect.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <future>
#include <string>

#include <gtest/gtest.h>

#include "engine/pipeline/estimate_points.h"
#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/pipeline.h"
#include "engine/vk/renderer.h"
#include "reference/surface_rays.h"
#include "tests/engine/engine_test.h"

namespace skelgi::vk::test {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr std::uint32_t kW = 64, kH = 64;

glm::vec3 rgb_at(const RenderedImage& img, std::uint32_t x, std::uint32_t y) {
    const std::size_t i = 3 * (std::size_t(y) * img.width + x);
    return {img.rgb[i], img.rgb[i + 1], img.rgb[i + 2]};
}

float farthest_corner(const Aabb& b, glm::vec3 from) {
    float far = 0.0f;
    for (int i = 0; i < 8; ++i)
        far = std::max(far, glm::length(glm::vec3((i & 1) ? b.max.x : b.min.x, (i & 2) ? b.max.y : b.min.y,
                                                  (i & 4) ? b.max.z : b.min.z) - from));
    return far;
}

class Indirect : public EngineTest {
public:
    Result<RenderedImage> render(Renderer& r, const Camera& cam, View view, bool smooth = false) {
        RenderSettings s{kW, kH, view, 0.0f};
        s.smooth_indirect = smooth;
        return r.render(cam, s);
    }
};

TEST_F(Indirect, WithoutASkeletonIndirectIsZeroAndFinalEqualsDirect) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(r) << r.error().message;
    const Camera& cam = scene->cameras.front();
    Result<RenderedImage> ind = render(**r, cam, View::Indirect, true), fin = render(**r, cam, View::Final, true),
                          dir = render(**r, cam, View::Direct, true);
    ASSERT_TRUE(ind && fin && dir);
    EXPECT_TRUE(std::all_of(ind->rgb.begin(), ind->rgb.end(), [](float v) { return v == 0.0f; }));
    EXPECT_EQ(fin->rgb, dir->rgb);
}

// Per pixel: the G-buffer point from the depth view, the camera-facing normal from the normal view, the
// albedo from the albedo view; the GPU's unsmoothed indirect radiance against (a) the CPU lookup rule with
// the same node terms, every pixel, and (b) the node's indirect share where the lookup picks
// node_for_surface_point's node. Tolerance: 1e-3 relative + 1e-6 absolute (float
// against double, half-float normals). Pixels whose CPU node changes within 0.05 voxel of the point (a
// region border, where float rounding of the reconstructed position picks either side) are skipped.
TEST_F(Indirect, GpuIndirectEqualsTheCpuLookupAndTheCpuEstimate) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    ASSERT_EQ(scene->lights.size(), 1u);  // one light: the point's direction is that light's node direction
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 32, Heuristic::Backward);
    ASSERT_TRUE(sk) << sk.error().message;
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(r) << r.error().message;
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    ASSERT_TRUE((*r)->set_skeleton((*sk)->grid, (*sk)->skeleton.map, (*sk)->skeleton.graph, lights));
    const Camera& cam = scene->cameras.front();
    Result<RenderedImage> ind = render(**r, cam, View::Indirect), depth = render(**r, cam, View::Depth),
                          normal = render(**r, cam, View::Normal), albedo = render(**r, cam, View::Albedo);
    ASSERT_TRUE(ind && depth && normal && albedo);

    const VoxelGrid& grid = (*sk)->grid;
    const std::uint32_t node_count = (*sk)->skeleton.graph.node_count();
    const std::vector<gpu::NodeTerm> terms = node_terms(node_count, lights);
    const std::vector<gpu::LookupCell> field =
        lookup_field(grid, void_voxel_nodes(grid, (*sk)->skeleton.map, (*sk)->skeleton.graph));
    auto cpu_node = [&](glm::vec3 p, glm::vec3 n) {
        return lookup_node(grid.dims, glm::vec3(grid.origin), float(grid.voxel_size), field, p, n).node;
    };

    const CameraMatrices m = camera_matrices(cam, float(kW) / float(kH), scene->bounds()).value();
    const glm::mat4 inv = glm::inverse(m.view_proj);
    const float far = farthest_corner(scene->bounds(), cam.eye);
    std::vector<QueryPoint> points;
    std::vector<glm::uvec2> pixels;
    for (std::uint32_t y = 2; y < kH; y += 4)
        for (std::uint32_t x = 2; x < kW; x += 4) {
            const float d = rgb_at(*depth, x, y).x;
            if (!(d > 0.0f && d < 1.0f)) continue;
            const glm::vec2 ndc((float(x) + 0.5f) / kW * 2.0f - 1.0f, (float(y) + 0.5f) / kH * 2.0f - 1.0f);
            const glm::vec4 a = inv * glm::vec4(ndc, 1.0f, 1.0f);
            const glm::vec3 ray = glm::normalize(glm::vec3(a) / a.w - cam.eye);
            const glm::dvec3 p = glm::dvec3(cam.eye + ray * (d * far));
            const glm::dvec3 n = glm::normalize(glm::dvec3(rgb_at(*normal, x, y)) * 2.0 - 1.0);
            points.push_back({std::to_string(x) + "," + std::to_string(y), p, n});
            pixels.push_back({x, y});
        }
    ASSERT_GE(points.size(), 200u);
    Result<std::vector<PointEstimate>> cpu =
        estimate_points(*scene, (*sk)->grid, (*sk)->skeleton, points, Heuristic::Backward, {});
    ASSERT_TRUE(cpu) << cpu.error().message;

    std::size_t compared = 0, lit = 0, same_node = 0;
    for (std::size_t i = 0; i < points.size(); ++i) {
        const glm::vec3 p(points[i].p), n(points[i].n);
        const std::uint32_t node = cpu_node(p, n);
        bool stable = true;
        for (int k = 0; k < 6 && stable; ++k) {
            glm::vec3 q = p;
            q[k / 2] += (k % 2 ? -0.05f : 0.05f) * float(grid.voxel_size);
            stable = cpu_node(q, n) == node;
        }
        if (!stable) continue;
        ++compared;
        const glm::vec3 albedo_px = rgb_at(*albedo, pixels[i].x, pixels[i].y);
        const glm::vec3 gpu = rgb_at(*ind, pixels[i].x, pixels[i].y);
        const glm::vec3 expected =
            node == SKELGI_NO_NODE ? glm::vec3(0.0f) : albedo_px / kPi * node_term_value(terms[node], n);
        if (expected.x + expected.y + expected.z > 0.0f) ++lit;
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(gpu[c], expected[c], 1e-3 * std::abs(expected[c]) + 1e-6)
                << "pixel " << points[i].name << " channel " << c << " node " << node;
        // The same node as skeleton's rule: then also the node's indirect share that estimate_points adds to
        // exact direct light (it has no direction, so no cosine).
        const PointEstimate& e = (*cpu)[i];
        if (e.node != node || node == SKELGI_NO_NODE) continue;
        ++same_node;
        const glm::dvec3 estimate =
            glm::dvec3(albedo_px) / double(kPi) * glm::dvec3((*sk)->lighting.lights[0].indirect.irradiance[e.node]);
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(gpu[c], estimate[c], 1e-3 * std::abs(estimate[c]) + 1e-6)
                << "pixel " << e.name << " channel " << c << " node " << e.node;
    }
    EXPECT_GE(compared, 150u);
    EXPECT_GE(lit, 120u);  // the comparison is about light, not zeros
    // How often the precomputed lookup reads the node of skeleton's march (docs/rendering.md).
    std::printf("lookup: %zu stable pixels, %zu lit, %zu (%.1f %%) on node_for_surface_point's node\n", compared, lit,
                same_node, 100.0 * double(same_node) / double(std::max<std::size_t>(compared, 1)));
    EXPECT_GE(double(same_node), 0.85 * double(compared));
}

// The corridor's corner wedges: no surface pixel that faces lit void (a voxel with a lit node within 3
// voxels on its normal's side) may read no node or a node no light reaches (a pocket of void, such as the
// grid's margin beyond a thin wall), and a pixel whose indirect light is zero must be one whose node term is
// zero for its normal, never a dark pocket.
void expect_no_dark_surface_facing_lit_void(Indirect& t, Context& ctx, const std::string& spec) {
    LoadOptions load;
    load.shared_root = SKELGI_SHARED_SCENES;
    Result<Scene> scene = load_scene(spec, load);
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 64, Heuristic::Backward);
    ASSERT_TRUE(sk) << sk.error().message;
    Result<std::unique_ptr<Renderer>> r = Renderer::create(ctx, *scene);
    ASSERT_TRUE(r) << r.error().message;
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    ASSERT_TRUE((*r)->set_skeleton((*sk)->grid, (*sk)->skeleton.map, (*sk)->skeleton.graph, lights));
    const Camera& cam = scene->cameras.front();
    Result<RenderedImage> ind = t.render(**r, cam, View::Indirect), depth = t.render(**r, cam, View::Depth),
                          normal = t.render(**r, cam, View::Normal), albedo = t.render(**r, cam, View::Albedo);
    ASSERT_TRUE(ind && depth && normal && albedo);
    const VoxelGrid& grid = (*sk)->grid;
    const std::uint32_t node_count = (*sk)->skeleton.graph.node_count();
    const std::vector<gpu::NodeTerm> terms = node_terms(node_count, lights);
    const std::vector<std::uint8_t> live = lit_nodes(terms);
    const std::vector<std::uint32_t> voxel_node = void_voxel_nodes(grid, (*sk)->skeleton.map, (*sk)->skeleton.graph);
    const std::vector<gpu::LookupCell> field = lookup_field(grid, voxel_node);
    const CameraMatrices m = camera_matrices(cam, float(kW) / float(kH), scene->bounds()).value();
    const glm::mat4 inv = glm::inverse(m.view_proj);
    const float far = farthest_corner(scene->bounds(), cam.eye);
    std::size_t surface = 0, facing_lit_void = 0, missed = 0, reads_dark = 0, zero = 0, dark_pocket = 0;
    for (std::uint32_t y = 0; y < kH; ++y)
        for (std::uint32_t x = 0; x < kW; ++x) {
            const float d = rgb_at(*depth, x, y).x;
            if (!(d > 0.0f && d < 1.0f)) continue;
            ++surface;
            const glm::vec2 ndc((float(x) + 0.5f) / kW * 2.0f - 1.0f, (float(y) + 0.5f) / kH * 2.0f - 1.0f);
            const glm::vec4 a = inv * glm::vec4(ndc, 1.0f, 1.0f);
            const glm::vec3 p = cam.eye + glm::normalize(glm::vec3(a) / a.w - cam.eye) * (d * far);
            const glm::vec3 n = glm::normalize(rgb_at(*normal, x, y) * 2.0f - 1.0f);
            bool lit_void = false;
            const glm::ivec3 c = grid.voxel_of(glm::dvec3(p));
            for (int dz = -3; dz <= 3 && !lit_void; ++dz)
                for (int dy = -3; dy <= 3 && !lit_void; ++dy)
                    for (int dx = -3; dx <= 3 && !lit_void; ++dx) {
                        const glm::ivec3 v = c + glm::ivec3(dx, dy, dz);
                        if (!grid.inside(v) || glm::dot(glm::vec3(grid.voxel_center(v)) - p, n) < 0.0f) continue;
                        const std::uint32_t k = voxel_node[grid.index(v.x, v.y, v.z)];
                        lit_void = k != SKELGI_NO_NODE && live[k];
                    }
            const LookupHit hit = lookup_node(grid.dims, glm::vec3(grid.origin), float(grid.voxel_size), field, p, n);
            if (lit_void) ++facing_lit_void;
            if (lit_void && hit.node == SKELGI_NO_NODE) ++missed;
            if (lit_void && hit.node != SKELGI_NO_NODE && !live[hit.node]) ++reads_dark;
            const glm::vec3 e = rgb_at(*ind, x, y);
            if (e.x + e.y + e.z > 0.0f || glm::length(rgb_at(*albedo, x, y)) == 0.0f) continue;
            ++zero;
            // Zero light on a lit node: only where the term vanishes for this normal (an ambient cube face
            // that is 0: an opposed wall).
            if (hit.node != SKELGI_NO_NODE) {
                const glm::vec3 v = node_term_value(terms[hit.node], n);
                float scale = 0.0f;
                for (const glm::vec4& f : terms[hit.node].face) scale = std::max(scale, glm::length(glm::vec3(f)));
                if (v.x + v.y + v.z > 1e-3f * scale) ++dark_pocket;
            }
        }
    std::printf("%s: %zu surface pixels, %zu face lit void, %zu of those without a node, %zu reading a node no "
                "light reaches, %zu with zero indirect (%zu not explained by an opposed normal)\n",
                spec.c_str(), surface, facing_lit_void, missed, reads_dark, zero, dark_pocket);
    EXPECT_GT(facing_lit_void, surface / 2);
    EXPECT_EQ(missed, 0u);
    EXPECT_EQ(reads_dark, 0u);
    EXPECT_EQ(dark_pocket, 0u);
}

TEST_F(Indirect, NoSurfaceFacingLitVoidIsLeftWithoutIndirectLight) {
    expect_no_dark_surface_facing_lit_void(*this, *ctx, "builtin:corridor");
}

// A room open to the sky: its void and the sky's are one component, whose skeleton is a single node in the
// grid's thin margin. The component is still wide (its void is), so the room keeps its lookup.
TEST_F(Indirect, NoSurfaceFacingLitVoidIsLeftWithoutIndirectLightUnderTheSky) {
    expect_no_dark_surface_facing_lit_void(*this, *ctx, "builtin:thin-wall?light=sun");
}

TEST_F(Indirect, NoSurfaceFacingLitVoidIsLeftWithoutIndirectLightInTheCorridorScene) {
    if (!std::filesystem::is_directory(SKELGI_SHARED_SCENES))
        GTEST_SKIP() << "needs the shared scenes in " << SKELGI_SHARED_SCENES << " (absent)";
    expect_no_dark_surface_facing_lit_void(*this, *ctx, std::string(SKELGI_SOURCE_DIR) + "/tests/scenes/corridor.json");
}

// set_skeleton_lights (only the per-light values change) renders exactly what a full set_skeleton with the
// same values renders: when the values only scale and when a light goes dark (the lookup field does not
// depend on the lights, so only the node terms change).
TEST_F(Indirect, SetSkeletonLightsEqualsAFullUpload) {
    Result<Scene> scene = load_scene("builtin:two-rooms");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 32, Heuristic::Backward);
    ASSERT_TRUE(sk) << sk.error().message;
    const Skeleton& s = (*sk)->skeleton;
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    ASSERT_EQ(lights.size(), 1u);
    NodeIrradiance brighter = *lights[0], dark = *lights[0];
    for (glm::vec3& e : brighter.irradiance) e *= 3.0f;
    for (glm::vec3& e : dark.irradiance) e = glm::vec3(0.0f);
    for (glm::vec3& d : dark.direction) d = glm::vec3(0.0f);
    const Camera& cam = scene->cameras.front();
    Result<std::unique_ptr<Renderer>> a = Renderer::create(*ctx, *scene), b = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE((*a)->set_skeleton((*sk)->grid, s.map, s.graph, lights));
    Result<RenderedImage> before = render(**a, cam, View::Final, true);
    ASSERT_TRUE(before);
    for (const NodeIrradiance* next : {&brighter, &dark}) {
        const std::vector<const NodeIrradiance*> one = {next};
        ASSERT_TRUE((*a)->set_skeleton_lights(one));
        ASSERT_TRUE((*b)->set_skeleton((*sk)->grid, s.map, s.graph, one));
        Result<RenderedImage> ia = render(**a, cam, View::Final, true), ib = render(**b, cam, View::Final, true);
        ASSERT_TRUE(ia && ib);
        EXPECT_EQ(ia->rgb, ib->rgb);
        EXPECT_NE(ia->rgb, before->rgb);
    }
    // Wrong node count: an error, the values stay.
    NodeIrradiance short_one;
    const std::vector<const NodeIrradiance*> bad = {&short_one};
    EXPECT_FALSE((*a)->set_skeleton_lights(bad));
    Result<std::unique_ptr<Renderer>> c = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(c);
    EXPECT_FALSE((*c)->set_skeleton_lights(lights));  // before any set_skeleton
}

// prepare_skeleton on another thread, then set_skeleton(prepared), renders exactly what set_skeleton does.
TEST_F(Indirect, SkeletonPreparedOnAnotherThreadRendersTheSame) {
    Result<Scene> scene = load_scene("builtin:corridor");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 32, Heuristic::Backward);
    ASSERT_TRUE(sk) << sk.error().message;
    const Skeleton& s = (*sk)->skeleton;
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    auto prepared = std::async(std::launch::async,
                               [&] { return Renderer::prepare_skeleton((*sk)->grid, s.map, s.graph, lights); }).get();
    ASSERT_TRUE(prepared) << prepared.error().message;
    Result<std::unique_ptr<Renderer>> a = Renderer::create(*ctx, *scene), b = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(a && b);
    ASSERT_TRUE((*a)->set_skeleton(**prepared));
    ASSERT_TRUE((*b)->set_skeleton((*sk)->grid, s.map, s.graph, lights));
    const Camera& cam = scene->cameras.front();
    for (View v : {View::Final, View::Skeleton, View::Direction}) {
        Result<RenderedImage> ia = render(**a, cam, v, true), ib = render(**b, cam, v, true);
        ASSERT_TRUE(ia && ib);
        EXPECT_EQ(ia->rgba8, ib->rgba8) << view_name(v);
    }
    // Bad input is refused by the preparing half already.
    NodeIrradiance short_one;
    const std::vector<const NodeIrradiance*> bad = {&short_one};
    EXPECT_FALSE(Renderer::prepare_skeleton((*sk)->grid, s.map, s.graph, bad));
}

// Smoothing only blends nodes around the lookup point: the smoothed image stays within the range of
// node values the unsmoothed one shows, differs from it at region borders, and final = direct + indirect.
TEST_F(Indirect, SmoothedIndirectBlendsNodesAndFinalIsDirectPlusIndirect) {
    Result<Scene> scene = load_scene("builtin:two-rooms");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 32, Heuristic::Backward);
    ASSERT_TRUE(sk) << sk.error().message;
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(r) << r.error().message;
    const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
    ASSERT_TRUE((*r)->set_skeleton((*sk)->grid, (*sk)->skeleton.map, (*sk)->skeleton.graph, lights));
    const Camera& cam = scene->cameras.front();
    Result<RenderedImage> sharp = render(**r, cam, View::Indirect, false), smooth = render(**r, cam, View::Indirect, true),
                          fin = render(**r, cam, View::Final, true), dir = render(**r, cam, View::Direct, true);
    ASSERT_TRUE(sharp && smooth && fin && dir);
    float lo = 1e30f, hi = 0.0f;
    for (float v : sharp->rgb)
        if (v > 0.0f) lo = std::min(lo, v), hi = std::max(hi, v);
    ASSERT_LT(lo, hi);
    std::size_t differ = 0;
    for (std::size_t i = 0; i < smooth->rgb.size(); ++i) {
        if (smooth->rgb[i] != sharp->rgb[i]) ++differ;
        EXPECT_LE(smooth->rgb[i], hi * 1.0001f);
        EXPECT_NEAR(fin->rgb[i], dir->rgb[i] + smooth->rgb[i], 1e-5f * std::max(1.0f, fin->rgb[i]));
    }
    EXPECT_GT(differ, 0u);
}

// A sealed room gets no light: builtin:two-rooms with its door closed, seen from the camera in the room the
// lamp is not in, reads exactly 0 indirect irradiance at every surface pixel, for every heuristic and the
// region transport (traced on the triangles, looked up through its own regions), smoothed and not, at
// resolutions where the 0.1 m divider is 0.4 (res 32), 0.8 (64) and 1.6 (128) voxels thick.
TEST_F(Indirect, ASealedRoomGetsNoIndirectLight) {
    Result<Scene> scene = load_scene("builtin:two-rooms?door=closed");
    ASSERT_TRUE(scene) << scene.error().message;
    const Camera* dark = find_camera(*scene, "dark");
    ASSERT_NE(dark, nullptr);
    Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(r) << r.error().message;
    for (int res : {32, 64, 128}) {
        for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport}) {
            TransportSetup transport;
            transport.rays = reference::make_surface_rays;
            Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, res, h, &transport);
            ASSERT_TRUE(sk) << sk.error().message;
            ASSERT_TRUE((*r)->set_skeleton((*sk)->grid, (*sk)->lookup_map(), (*sk)->lookup_graph(), (*sk)->indirect()));
            for (bool smooth : {false, true}) {
                RenderSettings s{kW, kH, View::Indirect, 0.0f};
                s.smooth_indirect = smooth;
                s.irradiance_output = true;
                Result<RenderedImage> img = (*r)->render(*dark, s);
                ASSERT_TRUE(img) << img.error().message;
                std::size_t surface = 0, lit = 0;
                for (std::size_t i = 0; i < img->rgb.size(); i += 3) {
                    if (img->rgb[i] == float(SKELGI_NOT_SURFACE)) continue;
                    ++surface;
                    if (img->rgb[i] != 0.0f || img->rgb[i + 1] != 0.0f || img->rgb[i + 2] != 0.0f) ++lit;
                }
                EXPECT_GT(surface, std::size_t(kW) * kH / 2);
                EXPECT_EQ(lit, 0u) << heuristic_name(h) << " res " << res << (smooth ? " smoothed" : "") << ": " << lit
                                   << " of " << surface << " pixels lit";
            }
        }
    }
}

// builtin:thin-wall: the divider between the lit room and the sealed one is 3 cm (0.47 voxel at res 128)
// or 1 cm thick, on a voxel boundary, half a voxel off it, or leaning 7 or 20 degrees on two axes; the lit
// room has a point light or is open to a sun. The sealed room's nodes (or regions) hold exactly 0 and
// camera `dark` reads exactly 0 indirect at every surface pixel, smoothed and not. Before the lookup's
// thin-wall check, floor, ceiling and wall pixels at the divider's foot read the lit room's node
// (docs/heuristics.md, "Thin walls"), and the transport's rays that hit there counted their light for the
// sealed room's regions (all of camera `dark` lit under the sun, and at a 20 degree tilt).
TEST_F(Indirect, ThinWallsLetNoIndirectLightThrough) {
    const char* specs[] = {"builtin:thin-wall",          "builtin:thin-wall?shift=0.032",
                           "builtin:thin-wall?tilt=20",  "builtin:thin-wall?tilt=7&wall=0.01",
                           "builtin:thin-wall?light=sun", "builtin:thin-wall?light=sun&tilt=20"};
    for (const char* spec : specs) {
        Result<Scene> scene = load_scene(spec);
        ASSERT_TRUE(scene) << scene.error().message;
        const Camera* dark = find_camera(*scene, "dark");
        ASSERT_NE(dark, nullptr);
        Result<std::unique_ptr<Renderer>> r = Renderer::create(*ctx, *scene);
        ASSERT_TRUE(r) << r.error().message;
        for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective, Heuristic::Transport}) {
            SCOPED_TRACE(std::string(spec) + " " + std::string(heuristic_name(h)));
            TransportSetup transport;
            transport.rays = reference::make_surface_rays;
            Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, 128, h, &transport);
            ASSERT_TRUE(sk) << sk.error().message;
            // The divider lies within x < 1.4 at every tilt here: nodes beyond are the sealed room's.
            const SkeletonGraph& graph = (*sk)->lookup_graph();
            std::size_t sealed = 0, lit_sealed = 0, lit = 0;
            for (const NodeIrradiance* values : (*sk)->indirect())
                for (std::uint32_t k = 0; k < graph.node_count(); ++k) {
                    const glm::dvec3 x = graph.position[k];
                    const bool inside = x.x > 1.6 && x.x < 4.0 && x.y > 0.0 && x.y < 3.0 && std::abs(x.z) < 2.0;
                    const bool any = glm::length(values->irradiance[k]) > 0.0f;
                    sealed += inside;
                    lit_sealed += inside && any;
                    lit += !inside && any;
                }
            EXPECT_GT(sealed, 0u);
            EXPECT_EQ(lit_sealed, 0u);
            // Under the sun the lit room and the sky are one piece of void whose skeleton is a single node at
            // the building's outer corner, 1.7 voxels wide; the piece is wide (thin_components reads its
            // void), so every method lights the room, the transport included.
            EXPECT_GT(lit, 0u);
            ASSERT_TRUE((*r)->set_skeleton((*sk)->grid, (*sk)->lookup_map(), (*sk)->lookup_graph(), (*sk)->indirect()));
            for (bool smooth : {false, true}) {
                RenderSettings st{160, 120, View::Indirect, 0.0f};  // the compare --pixels size: a leak is a few pixels
                st.smooth_indirect = smooth;
                st.irradiance_output = true;
                Result<RenderedImage> img = (*r)->render(*dark, st);
                ASSERT_TRUE(img) << img.error().message;
                std::size_t surface = 0, lit_pixels = 0;
                for (std::size_t i = 0; i < img->rgb.size(); i += 3) {
                    if (img->rgb[i] == float(SKELGI_NOT_SURFACE)) continue;
                    ++surface;
                    if (img->rgb[i] != 0.0f || img->rgb[i + 1] != 0.0f || img->rgb[i + 2] != 0.0f) ++lit_pixels;
                }
                EXPECT_GT(surface, std::size_t(160) * 120 / 2);
                EXPECT_EQ(lit_pixels, 0u) << (smooth ? "smoothed: " : "") << lit_pixels << " of " << surface << " pixels lit";
            }
        }
    }
}

}  // namespace
}  // namespace skelgi::vk::test
