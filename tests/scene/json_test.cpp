#include <gtest/gtest.h>

#include "engine/scene/geometry.h"
#include "tests/scene/test_util.h"

namespace skelgi {
namespace {

using test::fresh_dir;
using test::write_text;

constexpr const char* kTriangle = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

TEST(Json, TransformsMaterialsLightsCameras) {
    const auto dir = fresh_dir();
    write_text(dir / "meshes/tri.obj", std::string("usemtl paint\n") + kTriangle);
    write_text(dir / "s.json", R"({
      "meshes": [
        {"path": "meshes/tri.obj", "name": "moved", "transform": {"translate": [1, 2, 3], "scale": 2}},
        {"path": "meshes/tri.obj", "name": "turned", "transform": {"rotate": {"axis": [0, 0, 1], "degrees": 90}}},
        {"path": "meshes/tri.obj", "name": "steps", "material": "ink",
         "transform": [{"matrix": [1,0,0,5, 0,1,0,0, 0,0,1,0, 0,0,0,1]}, {"scale": [-1, 1, 1]}]}
      ],
      "materials": {"paint": {"albedo": [0.1, 0.2, 0.3]}, "ink": {"albedo": 0.05, "emission": [1, 2, 3]}},
      "lights": [
        {"type": "point", "name": "bulb", "position": [0, 1, 0], "intensity": [5, 5, 5]},
        {"type": "spot", "position": [0, 2, 0], "direction": [0, -2, 0], "intensity": 3, "outer_cone_deg": 30},
        {"type": "quad", "name": "panel", "corner": [0, 3, 0], "edge_u": [0, 0, 1], "edge_v": [1, 0, 0], "radiance": 7},
        {"type": "sun", "name": "noon", "direction": [0, -2, 0], "irradiance": [9, 8, 7], "angular_radius_deg": 0.5}
      ],
      "cameras": [{"name": "main", "eye": [0, 1, 5], "target": [0, 1, 0], "fov": 50}, {"eye": [1, 1, 1], "target": [0, 0, 0]}]
    })");
    Result<Scene> s = load_scene((dir / "s.json").string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->meshes.size(), 4u);
    const Mesh& moved = s->meshes[0];
    EXPECT_EQ(moved.name, "moved");
    EXPECT_EQ(moved.positions[moved.indices[1]], glm::vec3(3, 2, 3));  // scale first, then translate
    const Mesh& turned = s->meshes[1];
    EXPECT_NEAR(turned.positions[turned.indices[1]].y, 1.0f, 1e-6f);
    EXPECT_EQ(s->materials[moved.material].albedo, glm::vec3(0.1f, 0.2f, 0.3f));
    // Steps apply in order: translate x by 5, then mirror x; the winding is flipped back to the normal.
    const Mesh& steps = s->meshes[2];
    EXPECT_EQ(steps.positions[steps.indices[0]].x, -5.0f);
    const glm::vec3 g = face_normal(steps.positions[steps.indices[0]], steps.positions[steps.indices[1]],
                                    steps.positions[steps.indices[2]]);
    EXPECT_GT(glm::dot(g, steps.normals[steps.indices[0]]), 0.99f);
    EXPECT_EQ(s->materials[steps.material].name, "ink");
    EXPECT_EQ(s->materials[steps.material].albedo, glm::vec3(0.05f));
    // Point, spot, the quad, the sun and the emissive "ink" mesh.
    ASSERT_EQ(s->lights.size(), 5u);
    EXPECT_EQ(s->lights[0].name, "bulb");
    EXPECT_EQ(s->lights[1].type, LightType::Spot);
    EXPECT_EQ(s->lights[1].direction, glm::vec3(0, -1, 0));
    EXPECT_NEAR(s->lights[1].outer_cone, glm::radians(30.0f), 1e-6f);
    const Light* sun = nullptr;
    for (const Light& l : s->lights)
        if (l.name == "noon") sun = &l;
    ASSERT_NE(sun, nullptr);
    EXPECT_EQ(sun->type, LightType::Directional);
    EXPECT_EQ(sun->direction, glm::vec3(0, -1, 0));  // normalised
    EXPECT_EQ(sun->intensity, glm::vec3(9, 8, 7));
    EXPECT_NEAR(sun->angular_radius, glm::radians(0.5f), 1e-7f);
    int area = 0;
    for (const Light& l : s->lights) {
        if (l.type != LightType::Area) continue;
        ++area;
        if (l.name == "panel") {
            const Mesh& q = s->meshes[l.mesh];
            EXPECT_EQ(q.triangle_count(), 2u);
            EXPECT_NEAR(test::mesh_area(q), 1.0, 1e-6);
            EXPECT_EQ(q.normals[0], glm::vec3(0, 1, 0));  // cross(edge_u, edge_v)
            EXPECT_EQ(s->materials[q.material].emission, glm::vec3(7.0f));
        }
    }
    EXPECT_EQ(area, 2);
    ASSERT_EQ(s->cameras.size(), 2u);
    EXPECT_EQ(s->cameras[0].name, "main");
    EXPECT_EQ(s->cameras[0].fov_y_deg, 50.0f);
    EXPECT_EQ(s->cameras[1].name, "camera1");
}

TEST(Json, SharedPathsResolveAgainstTheSharedRoot) {
    const auto dir = fresh_dir();
    write_text(dir / "shared/room/tri.obj", kTriangle);
    write_text(dir / "scene/s.json", R"({"meshes": [{"path": "shared:room/tri.obj"}]})");
    LoadOptions o;
    o.shared_root = dir / "shared";
    Result<Scene> s = load_scene((dir / "scene/s.json").string(), o);
    ASSERT_TRUE(s) << s.error().message;
    write_text(dir / "scene/bad.json", R"({"meshes": [{"path": "shared:../scene/s.json"}]})");
    s = load_scene((dir / "scene/bad.json").string(), o);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("leaves the folder"), std::string::npos) << s.error().message;
}

TEST(Json, PathsOutsideTheFolderNeedPermission) {
    const auto dir = fresh_dir();
    write_text(dir / "outside/tri.obj", kTriangle);
    const auto file = write_text(dir / "scene/s.json", R"({"meshes": [{"path": "../outside/tri.obj"}]})");
    Result<Scene> s = load_scene(file.string());
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find(file.string()), std::string::npos);
    EXPECT_NE(s.error().message.find("leaves the folder"), std::string::npos) << s.error().message;
    LoadOptions allow;
    allow.allow_outside_paths = true;
    EXPECT_TRUE(load_scene(file.string(), allow));
    const auto abs = write_text(dir / "scene/abs.json",
                                R"({"meshes": [{"path": ")" + (dir / "outside/tri.obj").string() + R"("}]})");
    s = load_scene(abs.string());
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("absolute path"), std::string::npos) << s.error().message;
    EXPECT_TRUE(load_scene(abs.string(), allow));
    // A symbolic link inside the folder that points outside it is refused like the path it points to.
    std::filesystem::create_symlink(dir / "outside/tri.obj", dir / "scene/link.obj");
    const auto linked = write_text(dir / "scene/link.json", R"({"meshes": [{"path": "link.obj"}]})");
    s = load_scene(linked.string());
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("leaves the folder"), std::string::npos) << s.error().message;
    EXPECT_TRUE(load_scene(linked.string(), allow));
}

TEST(Json, BadDocumentsAreOneLineErrors) {
    const std::pair<const char*, const char*> cases[] = {
        {R"({"meshes": [{"path": "tri.obj"}], "lihgts": []})", "unknown key 'lihgts'"},
        {R"({"meshes": [{"path": "tri.obj"}])", "invalid JSON"},
        {R"({"meshes": []})", "non-empty array"},
        {R"({"meshes": [{"path": "missing.obj"}]})", "not found"},
        {R"({"meshes": [{"path": "tri.obj", "transform": {"scale": 0}}]})", "singular"},
        {R"({"meshes": [{"path": "tri.obj", "transform": {"matrix": [1,0,0]}}]})", "16 numbers"},
        {R"({"meshes": [{"path": "tri.obj", "material": "nope"}]})", "not defined"},
        {R"({"meshes": [{"path": "tri.obj"}], "materials": {"nope": {"albedo": 0.5}}})", "no mesh uses"},
        {R"({"meshes": [{"path": "tri.obj"}], "materials": {"": {"albedo": 1.5}}})", "above 1"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "point", "position": [0, 0], "intensity": 1}]})", "3 numbers"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "point", "position": [0, 0, 0], "intensity": -1}]})", "negative"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "laser"}]})", "expected point, spot, sun or quad"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "sun", "direction": [0, 0, 0], "irradiance": 1}]})", "zero vector"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "sun", "direction": [0, -1, 0]}]})", "missing 'irradiance'"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "sun", "direction": [0, -1, 0], "irradiance": 1, "angular_radius_deg": 30}]})", "angular_radius_deg"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "sun", "direction": [0, -1, 0], "irradiance": -2}]})", "negative"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "sun", "direction": [0, -1, 0], "irradiance": 1, "position": [0, 0, 0]}]})", "unknown key 'position'"},
        {R"({"meshes": [{"path": "tri.obj"}], "lights": [{"type": "quad", "corner": [0,0,0], "edge_u": [1,0,0], "edge_v": [2,0,0], "radiance": 1}]})", "parallel"},
        {R"({"meshes": [{"path": "tri.obj"}], "cameras": [{"eye": [0,0,0], "target": [0,1,0]}]})", "parallel to the view"},
        {R"({"meshes": [{"path": "tri.obj"}], "cameras": [{"eye": [0,0,1], "target": [0,0,0], "fov": 180}]})", "field of view"},
        {R"({"meshes": [{"path": "s.json"}]})", "is not an .obj"},
        {R"([1, 2, 3])", "expected an object"},
    };
    for (const auto& [text, expect] : cases) {
        SCOPED_TRACE(text);
        const auto dir = fresh_dir();
        write_text(dir / "tri.obj", kTriangle);
        const auto file = write_text(dir / "s.json", text);
        Result<Scene> s = load_scene(file.string());
        ASSERT_FALSE(s);
        EXPECT_NE(s.error().message.find(file.string()), std::string::npos) << s.error().message;
        EXPECT_NE(s.error().message.find(expect), std::string::npos) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
    }
}

TEST(Json, CorridorSceneFile) {
    if (!test::shared_scenes_present()) GTEST_SKIP() << "shared scenes not found at " SKELGI_SHARED_SCENES;
    Result<Scene> s = load_scene(SKELGI_TEST_SCENES "/corridor.json");
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->lights.size(), 1u);
    const Light& l = s->lights[0];
    ASSERT_EQ(l.type, LightType::Area);
    const Mesh& q = s->meshes[l.mesh];
    EXPECT_EQ(q.normals[0], glm::vec3(-1, 0, 0));  // faces -x, down the bottom leg
    EXPECT_NEAR(test::mesh_area(q), 4.0, 1e-5);
    EXPECT_EQ(s->materials[q.material].emission, glm::vec3(100000.0f));
    bool red = false;
    for (const Mesh& m : s->meshes)
        if (s->materials[m.material].name == "red") red = s->materials[m.material].albedo == glm::vec3(0.75f, 0.15f, 0.15f);
    EXPECT_TRUE(red);
    EXPECT_EQ(s->cameras[0].fov_y_deg, 45.0f);
    const Aabb b = s->bounds();
    EXPECT_NEAR(b.max.y, 7.5, 1e-5);
}

TEST(Json, VeachDoorSceneFile) {
    if (!test::shared_scenes_present()) GTEST_SKIP() << "shared scenes not found at " SKELGI_SHARED_SCENES;
    Result<Scene> s = load_scene(SKELGI_TEST_SCENES "/veach-door.json");
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->meshes.size(), 22u);
    EXPECT_EQ(s->textures.size(), 5u);
    ASSERT_EQ(s->lights.size(), 1u);
    const Mesh& lamp = s->meshes[s->lights[0].mesh];
    EXPECT_EQ(lamp.name, "lamp");
    EXPECT_EQ(s->materials[lamp.material].emission, glm::vec3(1420, 1552, 1642));
    // Mitsuba's toWorld maps the OBJ's (x, y, z) to (x, z, -y): the lamp, behind the door wall at
    // z ~ -74, faces +z towards the door.
    for (const glm::vec3& n : lamp.normals) EXPECT_NEAR(n.z, 1.0f, 1e-5f);
    EXPECT_LT(lamp.positions[0].z, -300.0f);
    const Aabb b = s->bounds();
    EXPECT_NEAR(b.min.y, 0.0, 1e-3);     // the floor
    EXPECT_GT(b.max.y, 140.0);           // the ceiling at 145
    EXPECT_NEAR(s->cameras[0].fov_y_deg, 32.379f, 1e-3f);
}

}  // namespace
}  // namespace skelgi
