#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"
#include "tests/scene/test_util.h"
#include "skeleton/voxelize_cpu.h"

namespace skelgi {
namespace {

// Signed volume enclosed by a mesh (divergence theorem): positive and equal to the enclosed volume only
// when the surface is closed and its normals face out.
double signed_volume(const Mesh& m) {
    double v = 0.0;
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::dvec3 a = m.positions[m.indices[t]], b = m.positions[m.indices[t + 1]],
                         c = m.positions[m.indices[t + 2]];
        v += glm::dot(a, glm::cross(b, c)) / 6.0;
    }
    return v;
}

bool inside_box(glm::dvec3 p, const Aabb& b) {
    return p.x > b.min.x && p.y > b.min.y && p.z > b.min.z && p.x < b.max.x && p.y < b.max.y && p.z < b.max.z;
}

TEST(Builtin, BoxIsClosedWithOutwardNormals) {
    Mesh m;
    add_box(m, {1, 2, 3}, {0.5f, 1.0f, 2.0f}, 30.0f);
    EXPECT_EQ(m.triangle_count(), 12u);
    EXPECT_NEAR(signed_volume(m), 1.0 * 2.0 * 4.0, 1e-4);
    for (std::size_t t = 0; t < m.indices.size(); t += 3) {
        const glm::vec3 n = face_normal(m.positions[m.indices[t]], m.positions[m.indices[t + 1]], m.positions[m.indices[t + 2]]);
        EXPECT_GT(glm::dot(n, m.normals[m.indices[t]]), 0.999f);  // winding agrees with the stored normal
    }
}

TEST(Builtin, AllScenesLoadWithLightsAndCameras) {
    for (const char* spec : {"builtin:cornell", "builtin:two-rooms", "builtin:two-rooms?door=closed", "builtin:corridor", "builtin:cutout",
                             "builtin:thin-wall", "builtin:thin-wall?wall=0.01&shift=0.032&tilt=20"}) {
        SCOPED_TRACE(spec);
        Result<Scene> s = load_scene(spec);
        ASSERT_TRUE(s) << s.error().message;
        EXPECT_EQ(s->source, spec);
        EXPECT_GT(s->triangle_count(), 12u);
        ASSERT_EQ(s->lights.size(), 1u);
        ASSERT_FALSE(s->cameras.empty());
        EXPECT_EQ(s->cameras[0].name, "default");
        const Aabb b = s->bounds();
        // Every closed wall box is a positive volume, and the light and cameras sit inside the shell.
        // (the cut-out scene's grille is a pair of open quads)
        for (const Mesh& m : s->meshes)
            if (!s->materials[m.material].cut_out() || m.name == "ghost") {
                EXPECT_GT(signed_volume(m), 0.0) << m.name;
            }
        EXPECT_TRUE(inside_box(s->lights[0].position, b));
        for (const Camera& c : s->cameras) EXPECT_TRUE(inside_box(c.eye, b)) << c.name;
        EXPECT_GT(b.max.y - b.min.y, 1.5);
        EXPECT_LT(b.max.x - b.min.x, 20.0);  // metres-like, rooms a few metres
    }
}

// builtin:atrium: three cameras in the bounds, a sun (a directional light: the grid does not grow for it),
// and every wall box between 0.5 and 1 voxel thick at res 128.
TEST(Builtin, AtriumHasThinWallsThreeCamerasAndASun) {
    Result<Scene> s = load_scene("builtin:atrium");
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->cameras.size(), 3u);
    EXPECT_EQ(s->cameras[0].name, "default");
    EXPECT_NE(find_camera(*s, "gallery"), nullptr);
    EXPECT_NE(find_camera(*s, "side_room"), nullptr);
    const Aabb b = s->bounds();
    for (const Camera& c : s->cameras) EXPECT_TRUE(inside_box(c.eye, b)) << c.name;
    ASSERT_EQ(s->lights.size(), 1u);
    EXPECT_EQ(s->lights[0].type, LightType::Directional);
    EXPECT_LT(s->lights[0].direction.y, -0.8f) << "the sun stands about 60 degrees high";
    Result<VoxelGrid> g = make_grid(b, 128, std::size_t(1) << 30);
    ASSERT_TRUE(g) << g.error().message;
    int boxes = 0;
    for (const Mesh& m : s->meshes) {
        ASSERT_EQ(m.indices.size() % 36, 0u) << m.name;  // closed boxes of 12 triangles
        for (std::size_t k = 0; k < m.indices.size(); k += 36) {
            glm::vec3 lo(1e30f), hi(-1e30f);
            for (std::size_t i = k; i < k + 36; ++i) {
                lo = glm::min(lo, m.positions[m.indices[i]]);
                hi = glm::max(hi, m.positions[m.indices[i]]);
            }
            const glm::vec3 e = hi - lo;
            const double thin = std::min({e.x, e.y, e.z}) / g->voxel_size;
            EXPECT_GE(thin, 0.5) << m.name << " box " << k / 36;
            EXPECT_LE(thin, 1.0) << m.name << " box " << k / 36;
            ++boxes;
        }
    }
    EXPECT_GT(boxes, 200);
}

// builtin:atrium?detail=N: the same surface in N^2 times the triangles (a scale test); bad N refused.
TEST(Builtin, AtriumDetailTessellatesTheSameSurface) {
    Result<Scene> one = load_scene("builtin:atrium");
    Result<Scene> seven = load_scene("builtin:atrium?detail=7");
    ASSERT_TRUE(one && seven) << (one ? seven.error().message : one.error().message);
    EXPECT_EQ(seven->triangle_count(), 49 * one->triangle_count());
    EXPECT_GT(seven->triangle_count(), 100000u);
    EXPECT_NEAR(test::scene_area(*seven), test::scene_area(*one), 1e-4 * test::scene_area(*one));
    EXPECT_EQ(seven->bounds().min, one->bounds().min);
    EXPECT_EQ(seven->bounds().max, one->bounds().max);
    for (const char* bad : {"builtin:atrium?detail=0", "builtin:atrium?detail=17", "builtin:atrium?detail=x",
                            "builtin:atrium?size=2"})
        EXPECT_FALSE(load_scene(bad)) << bad;
}

TEST(Builtin, SecondCameraInTheDarkPart) {
    for (const char* spec : {"builtin:two-rooms", "builtin:corridor"}) {
        Result<Scene> s = load_scene(spec);
        ASSERT_TRUE(s) << s.error().message;
        const Camera* dark = find_camera(*s, "dark");
        ASSERT_NE(dark, nullptr) << spec;
        EXPECT_GT(glm::distance(dark->eye, s->lights[0].position), 5.0f) << spec;
    }
}

TEST(Builtin, ClosedDoorAddsOneDoorMesh) {
    Result<Scene> open = load_scene("builtin:two-rooms");
    Result<Scene> closed = load_scene("builtin:two-rooms?door=closed");
    ASSERT_TRUE(open && closed);
    EXPECT_EQ(closed->meshes.size(), open->meshes.size() + 1);
    EXPECT_EQ(closed->meshes.back().name, "door");
    EXPECT_EQ(closed->triangle_count(), open->triangle_count() + 12);
}

// builtin:thin-wall: the divider is `wall` thick across its mid-plane's x at every corner, leans by `tilt`
// on z and y, and with `light=sun` the lit room has no ceiling above it and a sun.
TEST(Builtin, ThinWallDividerHasItsThicknessShiftAndTilt) {
    Result<Scene> s = load_scene("builtin:thin-wall?wall=0.02&shift=0.1&tilt=10");
    ASSERT_TRUE(s) << s.error().message;
    const Mesh* divider = nullptr;
    for (const Mesh& m : s->meshes)
        if (m.name == "divider") divider = &m;
    ASSERT_NE(divider, nullptr);
    const float k = std::tan(glm::radians(10.0f));
    for (const glm::vec3& p : divider->positions) {
        const float mid = 0.1f + k * (p.z + p.y - 1.5f);
        EXPECT_NEAR(std::abs(p.x - mid), 0.01f, 1e-5f);
    }
    EXPECT_GT(signed_volume(*divider), 0.0);
    EXPECT_EQ(s->lights[0].type, LightType::Point);
    Result<Scene> sun = load_scene("builtin:thin-wall?light=sun");
    ASSERT_TRUE(sun) << sun.error().message;
    ASSERT_EQ(sun->lights.size(), 1u);
    EXPECT_EQ(sun->lights[0].type, LightType::Directional);
    for (const Mesh& m : sun->meshes)
        if (m.name == "ceiling") {
            for (const glm::vec3& p : m.positions) EXPECT_GE(p.x, -0.0151f);  // over the sealed room only
        }
}

TEST(Builtin, UnknownNamesAndOptionsAreErrors) {
    for (const char* spec : {"builtin:nope", "builtin:two-rooms?door=ajar", "builtin:cornell?x=1", "builtin:",
                             "builtin:thin-wall?wall=0", "builtin:thin-wall?wall=0.6", "builtin:thin-wall?shift=1",
                             "builtin:thin-wall?tilt=45", "builtin:thin-wall?tilt=x", "builtin:thin-wall?light=spot",
                             "builtin:thin-wall?depth=2"}) {
        Result<Scene> s = load_scene(spec);
        ASSERT_FALSE(s) << spec;
        EXPECT_NE(s.error().message.find(spec), std::string::npos) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos);
    }
}

}  // namespace
}  // namespace skelgi
