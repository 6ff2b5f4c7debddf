// The alpha test (engine/scene/alpha.h), the cut-out surfaces both voxelizers read, and glTF's alphaMode.
#include <algorithm>
#include <cmath>
#include <tuple>
#include <filesystem>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/scene/alpha.h"
#include "engine/scene/scene.h"
#include "tests/scene/test_util.h"
#include "tests/support/cutout_obj.h"

namespace skelgi {
namespace {

using nlohmann::json;

Texture alpha_ramp() {  // 4 x 2 texels, alpha 0, 85, 170, 255 along x; row 1 is all 255
    Texture t{"ramp", 4, 2, {}};
    for (int y = 0; y < 2; ++y)
        for (int x = 0; x < 4; ++x) t.rgba8.insert(t.rgba8.end(), {10, 20, 30, std::uint8_t(y ? 255 : 85 * x)});
    return t;
}

TEST(Alpha, NearestTexelWithRepeatAndCutoff) {
    const Texture t = alpha_ramp();
    Material m;
    m.alpha = 1.0f;
    m.alpha_mode = AlphaMode::Mask;
    m.alpha_cutoff = 0.5f;
    EXPECT_FLOAT_EQ(surface_alpha(m, &t, {0.1f, 0.2f}), 0.0f);
    EXPECT_FLOAT_EQ(surface_alpha(m, &t, {0.3f, 0.2f}), 85.0f / 255.0f);
    EXPECT_FLOAT_EQ(surface_alpha(m, &t, {0.6f, 0.2f}), 170.0f / 255.0f);
    EXPECT_FLOAT_EQ(surface_alpha(m, &t, {0.6f, 0.7f}), 1.0f);        // row 1 (v >= 0.5)
    EXPECT_FLOAT_EQ(surface_alpha(m, &t, {1.6f, -0.8f}), 170.0f / 255.0f);  // repeat: (0.6, 0.2)
    EXPECT_FALSE(alpha_test(m, &t, {0.3f, 0.2f}));
    EXPECT_TRUE(alpha_test(m, &t, {0.6f, 0.2f}));
    m.alpha_cutoff = 0.3f;  // the cutoff is what decides
    EXPECT_TRUE(alpha_test(m, &t, {0.3f, 0.2f}));
    m.alpha = 0.5f;  // the factor multiplies the texel: 0.5 * 170 / 255 = 0.33
    EXPECT_TRUE(alpha_test(m, &t, {0.6f, 0.2f}));
    m.alpha_cutoff = 0.5f;
    EXPECT_FALSE(alpha_test(m, &t, {0.6f, 0.2f}));
    m.alpha_mode = AlphaMode::Blend;  // read as MASK at 0.5, whatever alpha_cutoff says
    m.alpha = 1.0f;
    EXPECT_FALSE(alpha_test(m, &t, {0.3f, 0.2f}));
    EXPECT_TRUE(alpha_test(m, &t, {0.6f, 0.2f}));
    m.alpha_mode = AlphaMode::Opaque;  // alpha ignored
    EXPECT_TRUE(alpha_test(m, &t, {0.1f, 0.2f}));
    EXPECT_FLOAT_EQ(surface_alpha(m, nullptr, {0.1f, 0.2f}), 1.0f);
}

TEST(Alpha, SubdivisionFollowsTexelsAndVoxels) {
    const Texture t = alpha_ramp();
    const glm::vec3 p[3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    const glm::vec2 uv[3] = {{0, 0}, {10, 0}, {0, 1}};  // 40 texels along the first edge
    // L = sqrt(2): V = L / voxel_size; n = ceil(max(2 V, min(T = 40, 4 V))).
    EXPECT_EQ(alpha_subdivision(p, uv, &t, 1.0), 6);     // 4 V = 5.66 caps the texels
    EXPECT_EQ(alpha_subdivision(p, uv, &t, 0.1), 40);    // the texels, between 2 V = 28.3 and 4 V = 56.6
    EXPECT_EQ(alpha_subdivision(p, uv, &t, 0.01), config::kAlphaMaxSubdivision);  // 2 V = 283 > 256
    EXPECT_EQ(alpha_subdivision(p, uv, nullptr, 0.1), 29);  // no texture: 2 V
}

// The built-in cut-out scene: the grille keeps about its opaque share of its area (bars on 7 of every 16
// texels: 1 - (12/16)^2 = 0.4375), the BLEND panel of alpha 0.3 is dropped whole, the rest is untouched.
TEST(Alpha, CutoutSceneVoxelSurfaces) {
    Result<Scene> s = load_scene("builtin:cutout");
    ASSERT_TRUE(s) << s.error().message;
    const VoxelSurfaces v = voxel_surfaces(*s, 0.02);
    ASSERT_EQ(v.soups.size(), s->meshes.size());
    for (std::size_t i = 0; i < s->meshes.size(); ++i) {
        const Mesh& m = s->meshes[i];
        SCOPED_TRACE(m.name);
        const VoxelSurfaces::Soup& soup = v.soups[i];
        if (m.name == "ghost") {
            EXPECT_TRUE(soup.indices.empty());
        } else if (m.name.starts_with("grille")) {
            Mesh cut;
            cut.positions.assign(soup.positions.begin(), soup.positions.end());
            cut.indices.assign(soup.indices.begin(), soup.indices.end());
            const double share = test::mesh_area(cut) / test::mesh_area(m);
            EXPECT_NEAR(share, 0.4375, 0.02);
            // No kept sub-triangle lies wholly inside a hole: each centroid maps to a bar texel.
            for (std::size_t k = 0; k < cut.indices.size(); k += 3) {
                const glm::vec3 c = (cut.positions[cut.indices[k]] + cut.positions[cut.indices[k + 1]] +
                                     cut.positions[cut.indices[k + 2]]) / 3.0f;
                const int tx = int((c.x + 0.8f) / 1.6f * 16.0f), tz = int((c.z + 0.8f) / 1.6f * 16.0f);
                ASSERT_TRUE(tx % 4 == 0 || tz % 4 == 0) << c.x << " " << c.z;
            }
        } else {
            EXPECT_EQ(soup.positions.data(), m.positions.data());  // opaque meshes are passed as they are
            EXPECT_EQ(soup.indices.size(), m.indices.size());
        }
    }
    EXPECT_GT(v.cut_triangles, 0u);
    // The same scene with the grille opaque keeps every triangle.
    for (Material& m : s->materials) m.alpha_mode = AlphaMode::Opaque;
    const VoxelSurfaces all = voxel_surfaces(*s, 0.02);
    EXPECT_EQ(all.cut_triangles, 0u);
    for (std::size_t i = 0; i < s->meshes.size(); ++i) EXPECT_EQ(all.soups[i].indices.size(), s->meshes[i].indices.size());
}

// builtin:cutout as OBJ + MTL (tests/support/cutout_obj.h: the grille's mask as map_d, the panel's alpha
// as Tr): the same materials' alpha and the same voxel surfaces, position for position.
TEST(Alpha, ObjCutoutGivesTheBuiltinVoxelSurfaces) {
    const std::filesystem::path obj = test::write_cutout_obj(test::fresh_dir());
    Result<Scene> o = load_scene(obj.string());
    Result<Scene> b = load_scene("builtin:cutout");
    ASSERT_TRUE(o && b) << (o ? b.error().message : o.error().message);
    ASSERT_EQ(o->warnings.size(), 1u);  // the panel, d = 0.3: cut out whole
    EXPECT_NE(o->warnings[0].find("'ghost' has dissolve 0.3"), std::string::npos) << o->warnings[0];
    const VoxelSurfaces vo = voxel_surfaces(*o, 0.02), vb = voxel_surfaces(*b, 0.02);
    EXPECT_EQ(vo.cut_triangles, vb.cut_triangles);
    EXPECT_EQ(vo.kept_subtriangles, vb.kept_subtriangles);
    std::vector<glm::vec3> po, pb;
    for (const auto* v : {&vo, &vb})
        for (const VoxelSurfaces::Soup& soup : v->soups)
            for (std::uint32_t i : soup.indices) (v == &vo ? po : pb).push_back(soup.positions[i]);
    EXPECT_EQ(po.size(), pb.size());
    std::sort(po.begin(), po.end(), [](glm::vec3 a, glm::vec3 c) { return std::tie(a.x, a.y, a.z) < std::tie(c.x, c.y, c.z); });
    std::sort(pb.begin(), pb.end(), [](glm::vec3 a, glm::vec3 c) { return std::tie(a.x, a.y, a.z) < std::tie(c.x, c.y, c.z); });
    EXPECT_TRUE(po == pb);
}

json masked_quad(const json& material) {
    // A unit quad with uvs and a 2 x 1 PNG-less material (no texture): alpha comes from the factor.
    return json{
        {"asset", {{"version", "2.0"}}},
        {"meshes", {{{"primitives", {{{"attributes", {{"POSITION", 0}}}, {"material", 0}}}}}}},
        {"nodes", {{{"mesh", 0}}}},
        {"materials", {material}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 3}, {"type", "VEC3"},
                        {"min", {0, 0, 0}}, {"max", {1, 1, 0}}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteLength", 36}}}},
        // Three vertices (0,0,0), (1,0,0), (0,1,0) as little-endian floats.
        {"buffers", {{{"byteLength", 36}, {"uri", "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}}}},
    };
}

TEST(Alpha, GltfAlphaModeAndCutoff) {
    const std::filesystem::path dir = test::fresh_dir();
    struct Case {
        json material;
        AlphaMode mode;
        float alpha, cutoff;
    };
    const Case cases[] = {
        {{{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.25}}}}}, AlphaMode::Opaque, 0.25f, 0.5f},
        {{{"alphaMode", "MASK"}, {"alphaCutoff", 0.2}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.25}}}}},
         AlphaMode::Mask, 0.25f, 0.2f},
        {{{"alphaMode", "MASK"}}, AlphaMode::Mask, 1.0f, 0.5f},  // the default cutoff
        {{{"alphaMode", "BLEND"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.4}}}}}, AlphaMode::Blend, 0.4f, 0.5f},
    };
    int i = 0;
    for (const Case& c : cases) {
        SCOPED_TRACE(c.material.dump());
        const auto file = test::write_text(dir / ("q" + std::to_string(i++) + ".gltf"), masked_quad(c.material).dump());
        Result<Scene> s = load_scene(file.string());
        ASSERT_TRUE(s) << s.error().message;
        ASSERT_EQ(s->materials.size(), 1u);
        const Material& m = s->materials[0];
        EXPECT_EQ(m.alpha_mode, c.mode);
        EXPECT_FLOAT_EQ(m.alpha, c.alpha);
        EXPECT_FLOAT_EQ(m.alpha_cutoff, c.cutoff);
    }
    // MASK 0.2 keeps the quad of alpha 0.25; BLEND (0.5) drops the quad of alpha 0.4.
    Result<Scene> kept = load_scene((dir / "q1.gltf").string());
    Result<Scene> dropped = load_scene((dir / "q3.gltf").string());
    ASSERT_TRUE(kept && dropped);
    EXPECT_EQ(voxel_surfaces(*kept, 0.1).soups[0].indices.size(), 3u);
    EXPECT_TRUE(voxel_surfaces(*dropped, 0.1).soups[0].indices.empty());
}

TEST(Alpha, GltfBadAlphaIsOneLineError) {
    const std::filesystem::path dir = test::fresh_dir();
    const json bad[] = {
        {{"alphaMode", "CUTOUT"}},
        {{"alphaMode", "MASK"}, {"alphaCutoff", -0.5}},
        {{"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 1.5}}}}},
    };
    const char* expect[] = {"alphaMode \"CUTOUT\"", "alphaCutoff", "baseColorFactor alpha"};
    for (int i = 0; i < 3; ++i) {
        const auto file = test::write_text(dir / ("b" + std::to_string(i) + ".gltf"), masked_quad(bad[i]).dump());
        Result<Scene> s = load_scene(file.string());
        ASSERT_FALSE(s) << bad[i].dump();
        EXPECT_NE(s.error().message.find(expect[i]), std::string::npos) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos);
    }
}

// A skelgi JSON scene makes an OBJ material a cut-out one (alpha_mode, alpha_cutoff, alpha); bad values
// are one-line errors.
// A cut-out mesh asking for more than config::kAlphaMaxSubtriangles sub-triangles gets all its n scaled
// down alike: 200 big textured triangles at a tiny voxel size stay within the budget.
TEST(Alpha, SubTrianglesStayWithinTheBudget) {
    Scene s;
    s.textures.push_back(alpha_ramp());
    Material m;
    m.albedo_texture = 0;
    m.alpha_mode = AlphaMode::Mask;
    s.materials.push_back(m);
    Mesh mesh;
    for (int k = 0; k < 200; ++k) {
        const auto b = std::uint32_t(mesh.positions.size());
        mesh.positions.insert(mesh.positions.end(), {{0, 0, float(k)}, {1, 0, float(k)}, {0, 1, float(k)}});
        mesh.uvs.insert(mesh.uvs.end(), {{0, 0}, {1, 0}, {0, 1}});
        mesh.indices.insert(mesh.indices.end(), {b, b + 1, b + 2});
    }
    s.meshes.push_back(mesh);
    // n = 256 each: 200 * 65536 = 13M sub-triangles wanted, 4M allowed: n = floor(256 * 0.566) = 144.
    const VoxelSurfaces v = voxel_surfaces(s, 0.001);
    const double full = 200.0 * 144.0 * 144.0;  // every sub-triangle of n = 144
    EXPECT_LE(double(v.kept_subtriangles), config::kAlphaMaxSubtriangles);
    // The ramp keeps alpha >= 0.5 (texels 2 and 3 of row 0, all of row 1): half of each triangle.
    EXPECT_NEAR(double(v.kept_subtriangles), 0.5 * full, 0.02 * full);
}

TEST(Alpha, JsonMaterialOverride) {
    const std::filesystem::path dir = test::fresh_dir();
    test::write_text(dir / "tri.obj", "usemtl leaf\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    test::write_text(dir / "s.json", R"({"meshes": [{"path": "tri.obj"}],
        "materials": {"leaf": {"albedo": 0.5, "alpha_mode": "mask", "alpha_cutoff": 0.3, "alpha": 0.25}}})");
    Result<Scene> s = load_scene((dir / "s.json").string());
    ASSERT_TRUE(s) << s.error().message;
    const Material& m = s->materials[s->meshes[0].material];
    EXPECT_EQ(m.alpha_mode, AlphaMode::Mask);
    EXPECT_FLOAT_EQ(m.alpha_cutoff, 0.3f);
    EXPECT_FLOAT_EQ(m.alpha, 0.25f);
    EXPECT_TRUE(voxel_surfaces(*s, 0.1).soups[0].indices.empty());  // 0.25 < 0.3: cut out whole
    for (const char* bad : {R"("alpha_mode": "cutout")", R"("alpha": 1.5)", R"("alpha_cutoff": -1)", R"("alpha_mode": 3)"}) {
        test::write_text(dir / "b.json", std::string(R"({"meshes": [{"path": "tri.obj"}], "materials": {"leaf": {)") + bad + "}}}");
        Result<Scene> b = load_scene((dir / "b.json").string());
        ASSERT_FALSE(b) << bad;
        EXPECT_NE(b.error().message.find("materials.leaf"), std::string::npos) << b.error().message;
        EXPECT_EQ(b.error().message.find('\n'), std::string::npos);
    }
}

}  // namespace
}  // namespace skelgi
