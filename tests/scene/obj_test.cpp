#include <cmath>
#include <vector>

#include <gtest/gtest.h>
#include <stb/stb_image_write.h>

#include "engine/scene/alpha.h"
#include "engine/scene/geometry.h"
#include "tests/scene/test_util.h"

namespace skelgi {
namespace {

using test::fresh_dir;
using test::write_text;

double signed_area_2d(const std::vector<glm::dvec3>& poly, const std::vector<std::uint32_t>& tris, glm::dvec3 n) {
    double sum = 0.0;
    for (std::size_t t = 0; t < tris.size(); t += 3)
        sum += 0.5 * glm::dot(glm::cross(poly[tris[t + 1]] - poly[tris[t]], poly[tris[t + 2]] - poly[tris[t]]), n);
    return sum;
}

double abs_area(const std::vector<glm::dvec3>& poly, const std::vector<std::uint32_t>& tris) {
    double sum = 0.0;
    for (std::size_t t = 0; t < tris.size(); t += 3)
        sum += 0.5 * glm::length(glm::cross(poly[tris[t + 1]] - poly[tris[t]], poly[tris[t + 2]] - poly[tris[t]]));
    return sum;
}

// The corridor's floor outline (x, z) in the order the OBJ's floor face lists it, at y = 0.
std::vector<glm::dvec3> corridor_floor() {
    const double xz[12][2] = {{-13.1972, -6.17269}, {-13.1972, 3.86231}, {1.91587, 3.86231}, {1.91587, 4.53909},
                              {-13.1972, 4.53909},  {-13.1972, 10.7213}, {7.38623, 10.7213}, {7.38623, -0.478412},
                              {-7.61244, -0.478412}, {-7.61244, -1.10852}, {7.38623, -1.10852}, {7.38623, -6.1727}};
    std::vector<glm::dvec3> p;
    for (const auto& v : xz) p.push_back({v[0], 0.0, v[1]});
    return p;
}

TEST(Triangulate, NonConvexTwelveGonKeepsItsArea) {
    const std::vector<glm::dvec3> poly = corridor_floor();
    const glm::dvec3 n = newell_normal(poly);
    const double area = 0.5 * glm::length(n);
    const std::vector<std::uint32_t> tris = triangulate_polygon(poly);
    ASSERT_EQ(tris.size(), 3 * (poly.size() - 2));
    // Every triangle wound like the polygon and none overlapping: signed and unsigned sums both equal
    // the polygon's area (a fan from vertex 0 fails this).
    EXPECT_NEAR(signed_area_2d(poly, tris, glm::normalize(n)), area, 1e-6 * area);
    EXPECT_NEAR(abs_area(poly, tris), area, 1e-6 * area);
    std::vector<std::uint32_t> fan;
    for (std::uint32_t i = 1; i + 1 < poly.size(); ++i) fan.insert(fan.end(), {0, i, i + 1});
    EXPECT_GT(abs_area(poly, fan), area * 1.05);  // the check above can fail
}

TEST(Triangulate, TiltedNonPlanarAndDegeneratePolygonsTerminate) {
    // An L shape tilted out of every axis plane.
    std::vector<glm::dvec3> l = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}};
    const glm::dmat3 rot = glm::dmat3(glm::dvec3(0.6, 0.8, 0), glm::dvec3(-0.48, 0.36, 0.8), glm::dvec3(0.64, -0.48, 0.6));
    for (auto& p : l) p = rot * p;
    const auto tris = triangulate_polygon(l);
    EXPECT_NEAR(abs_area(l, tris), 3.0, 1e-9);
    // All points on a line: still n - 2 triangles, no hang.
    std::vector<glm::dvec3> line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {3, 0, 0}, {4, 0, 0}};
    EXPECT_EQ(triangulate_polygon(line).size(), 9u);
}

TEST(Obj, CorridorFromSharedScenesHasExactArea) {
    const std::string file = SKELGI_SHARED_SCENES "/corridor/corridor.obj";
    if (!test::shared_scenes_present()) GTEST_SKIP() << "shared scenes not found at " SKELGI_SHARED_SCENES;
    Result<Scene> s = load_scene(file);
    ASSERT_TRUE(s) << s.error().message;
    const std::vector<glm::dvec3> floor = corridor_floor();
    const double floor_area = 0.5 * glm::length(newell_normal(floor));
    double perimeter = 0.0;
    for (std::size_t i = 0; i < floor.size(); ++i) perimeter += glm::distance(floor[i], floor[(i + 1) % floor.size()]);
    EXPECT_NEAR(test::scene_area(*s), 2.0 * floor_area + 7.5 * perimeter, 1e-3);
    EXPECT_EQ(s->triangle_count(), 12u * 2u + 2u * 10u);
    // No MTL is published: the names survive with the default albedo.
    bool beige = false, red = false;
    for (const Mesh& m : s->meshes) {
        const Material& mat = s->materials[m.material];
        beige = beige || mat.name == "beige";
        red = red || mat.name == "red";
        EXPECT_EQ(mat.albedo, glm::vec3(config::kDefaultAlbedo));
    }
    EXPECT_TRUE(beige && red);
}

TEST(Obj, MtlAlbedoEmissionTextureAndComputedNormals) {
    const auto dir = fresh_dir();
    const unsigned char pixels[2 * 2 * 3] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
    ASSERT_TRUE(stbi_write_png((dir / "tex.png").c_str(), 2, 2, 3, pixels, 6));
    write_text(dir / "m.mtl", "newmtl wall\nKd 0.2 0.4 0.6\nmap_Kd tex.png\nnewmtl glow\nKd 0.5 0.5 0.5\nKe 10 20 30\n");
    write_text(dir / "s.obj",
               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
               "usemtl wall\nf 1/1 2/2 3/3 4/4\nv 0 0 1\nv 0 1 1\nv 1 0 1\nusemtl glow\nf 5 7 6\n");
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->meshes.size(), 2u);
    const Mesh& wall = s->meshes[0];
    EXPECT_EQ(wall.triangle_count(), 2u);
    EXPECT_EQ(s->materials[wall.material].albedo, glm::vec3(0.2f, 0.4f, 0.6f));
    ASSERT_EQ(s->textures.size(), 1u);
    EXPECT_EQ(s->textures[0].width, 2);
    EXPECT_EQ(s->textures[0].rgba8[0], 255);  // top-left red, alpha added
    EXPECT_EQ(s->textures[0].rgba8[3], 255);
    EXPECT_EQ(s->materials[wall.material].albedo_texture, 0);
    ASSERT_EQ(wall.uvs.size(), wall.positions.size());
    for (const glm::vec3& n : wall.normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);  // counter-clockwise seen from +z
    ASSERT_EQ(s->lights.size(), 1u);
    EXPECT_EQ(s->lights[0].type, LightType::Area);
    EXPECT_EQ(s->materials[s->meshes[s->lights[0].mesh].material].emission, glm::vec3(10, 20, 30));
}

TEST(Obj, SuppliedNormalsFixTheWinding) {
    const auto dir = fresh_dir();
    // Wound clockwise seen from -y, but its normal says it faces -y (like the Veach lamp).
    write_text(dir / "s.obj", "v 0 0 0\nv 0 0 1\nv 1 0 1\nvn 0 -1 0\nf 1//1 3//1 2//1\n");
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    const Mesh& m = s->meshes[0];
    const glm::vec3 g = face_normal(m.positions[m.indices[0]], m.positions[m.indices[1]], m.positions[m.indices[2]]);
    EXPECT_NEAR(g.y, -1.0f, 1e-6f);
}

TEST(Obj, SharedCornersAreWeldedOnlyWhenAllAttributesMatch) {
    const auto dir = fresh_dir();
    // Two quads sharing the edge 2-5; the second quad uses another normal index at vertex 5.
    write_text(dir / "s.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nvn 0 0 1\nvn 0 0 1\n"
                              "f 1//1 2//1 5//1 4//1\nf 2//1 3//1 6//1 5//2\n");
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->meshes.size(), 1u);
    EXPECT_EQ(s->meshes[0].positions.size(), 7u);  // 6 positions, vertex 5 twice (two normal indices)
    EXPECT_EQ(s->meshes[0].triangle_count(), 4u);
    EXPECT_NEAR(test::mesh_area(s->meshes[0]), 2.0, 1e-9);
}

TEST(Obj, MissingMtlGivesDefaultAlbedo) {
    const auto dir = fresh_dir();
    write_text(dir / "s.obj", "mtllib nowhere.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl paint\nf 1 2 3\n");
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->materials[s->meshes[0].material].name, "paint");
    EXPECT_EQ(s->materials[s->meshes[0].material].albedo, glm::vec3(config::kDefaultAlbedo));
    EXPECT_EQ(s->materials[s->meshes[0].material].alpha_mode, AlphaMode::Opaque);  // not cut out by a zero d
    EXPECT_TRUE(s->warnings.empty());
}

struct BadObj {
    const char* name;
    const char* text;
    const char* expect;  // part of the message
};

TEST(Obj, BadInputIsAOneLineErrorNamingTheFile) {
    const BadObj cases[] = {
        {"index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "out of range"},
        {"nan", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "NaN"},
        {"inf", "v 0 0 0\nv 1e999 0 0\nv 0 1 0\nf 1 2 3\n", "NaN or infinite"},
        {"empty", "# nothing\n", "no triangles"},
        {"lines", "v 0 0 0\nv 1 0 0\nl 1 2\n", "no triangles"},
        {"escape", "mtllib ../../etc/x.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "leaves the folder"},
        {"absolute", "mtllib /etc/passwd\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "absolute path"},
        {"normal_index", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//5 3//1\n", "out of range"},
    };
    for (const BadObj& c : cases) {
        SCOPED_TRACE(c.name);
        const auto dir = fresh_dir();
        const auto file = write_text(dir / (std::string(c.name) + ".obj"), c.text);
        Result<Scene> s = load_scene(file.string());
        ASSERT_FALSE(s);
        EXPECT_NE(s.error().message.find(file.string()), std::string::npos) << s.error().message;
        EXPECT_NE(s.error().message.find(c.expect), std::string::npos) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
    }
}

TEST(Obj, LimitsOnTrianglesAndTextures) {
    const auto dir = fresh_dir();
    write_text(dir / "s.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    LoadOptions few;
    few.max_triangles = 1;
    Result<Scene> s = load_scene((dir / "s.obj").string(), few);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("max_triangles"), std::string::npos) << s.error().message;

    std::vector<unsigned char> px(8 * 8 * 3, 128);
    ASSERT_TRUE(stbi_write_png((dir / "big.png").c_str(), 8, 8, 3, px.data(), 24));
    write_text(dir / "m.mtl", "newmtl a\nmap_Kd big.png\n");
    write_text(dir / "t.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    LoadOptions small;
    small.max_texture_size = 4;
    s = load_scene((dir / "t.obj").string(), small);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("8x8"), std::string::npos) << s.error().message;
    EXPECT_TRUE(load_scene((dir / "t.obj").string()));
}

// MTL dissolve: d < 1 (or Tr, read as 1 - d when no d is given) makes a material masked at 0.5 with
// alpha d; d 1 or none leaves it opaque; d wins over Tr; below 0.5 the material is cut out whole, with a
// warning; a dissolve outside [0, 1] is refused.
TEST(Obj, DissolveAndTrMakeMaskedMaterials) {
    const auto dir = fresh_dir();
    write_text(dir / "m.mtl",
               "newmtl plain\nKd 1 1 1\nnewmtl one\nd 1\nnewmtl glass\nd 0.3\nnewmtl tr\nTr 0.25\n"
               "newmtl both\nd 0.8\nTr 0.9\n");
    std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    for (const char* m : {"plain", "one", "glass", "tr", "both"}) obj += std::string("usemtl ") + m + "\nf 1 2 3\n";
    write_text(dir / "s.obj", obj);
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    const auto material = [&](const char* name) -> const Material& {
        for (const Material& m : s->materials)
            if (m.name == name) return m;
        ADD_FAILURE() << name;
        return s->materials.front();
    };
    EXPECT_EQ(material("plain").alpha_mode, AlphaMode::Opaque);
    EXPECT_EQ(material("one").alpha_mode, AlphaMode::Opaque);
    for (const auto& [name, alpha] : {std::pair{"glass", 0.3f}, std::pair{"tr", 0.75f}, std::pair{"both", 0.8f}}) {
        SCOPED_TRACE(name);
        const Material& m = material(name);
        EXPECT_EQ(m.alpha_mode, AlphaMode::Mask);
        EXPECT_FLOAT_EQ(m.alpha, alpha);
        EXPECT_FLOAT_EQ(m.cutoff(), 0.5f);
        EXPECT_EQ(m.albedo_texture, -1);  // no texture is made for a constant alpha
    }
    int whole = 0;
    for (const std::string& w : s->warnings) whole += w.find("'glass'") != std::string::npos && w.find("cut out whole") != std::string::npos;
    EXPECT_EQ(whole, 1);
    EXPECT_TRUE(s->textures.empty());

    write_text(dir / "bad.mtl", "newmtl over\nd 1.5\n");
    write_text(dir / "bad.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl over\nf 1 2 3\n");
    Result<Scene> bad = load_scene((dir / "bad.obj").string());
    ASSERT_FALSE(bad);
    EXPECT_NE(bad.error().message.find("'over' has dissolve 1.5 outside [0, 1]"), std::string::npos) << bad.error().message;
    EXPECT_EQ(bad.error().message.find('\n'), std::string::npos);
}

// map_d becomes the alpha of the material's one texture: a grey mask gives its grey (luminance), an RGBA
// one its alpha channel, -imfchan r its red; map_Kd is read at the larger size (nearest texel) and keeps
// its colour; without map_d a masked material's map_Kd alpha is made opaque (only d cuts).
TEST(Obj, MapDBecomesTheTexturesAlpha) {
    const auto dir = fresh_dir();
    const unsigned char kd[2 * 2 * 4] = {255, 0, 0, 0, 0, 255, 0, 0, 0, 0, 255, 0, 9, 9, 9, 0};  // alpha 0
    ASSERT_TRUE(stbi_write_png((dir / "kd.png").c_str(), 2, 2, 4, kd, 8));
    unsigned char grey[4 * 4];
    for (int i = 0; i < 16; ++i) grey[i] = std::uint8_t(i * 17);  // 0, 17, ..., 255 row by row
    ASSERT_TRUE(stbi_write_png((dir / "grey.png").c_str(), 4, 4, 1, grey, 4));
    const unsigned char rgba[2 * 1 * 4] = {10, 20, 30, 0, 200, 20, 30, 255};
    ASSERT_TRUE(stbi_write_png((dir / "rgba.png").c_str(), 2, 1, 4, rgba, 8));
    write_text(dir / "m.mtl",
               "newmtl leaf\nmap_Kd kd.png\nmap_d grey.png\nnewmtl bare\nKd 0.5 0.5 0.5\nmap_d rgba.png\n"
               "newmtl red\nmap_d -imfchan r rgba.png\nnewmtl veil\nd 0.9\nmap_Kd kd.png\n");
    std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
    for (const char* m : {"leaf", "bare", "red", "veil"}) obj += std::string("usemtl ") + m + "\nf 1/1 2/2 3/3\n";
    write_text(dir / "s.obj", obj);
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_TRUE(s->warnings.empty()) << s->warnings.front();
    const auto texture = [&](const char* name) -> const Texture* {
        for (const Material& m : s->materials)
            if (m.name == name) {
                EXPECT_EQ(m.alpha_mode, AlphaMode::Mask) << name;
                if (m.albedo_texture < 0) return nullptr;
                return &s->textures[std::size_t(m.albedo_texture)];
            }
        return nullptr;
    };
    const auto texel = [](const Texture& t, int x, int y, int c) { return int(t.rgba8[4 * std::size_t(y * t.width + x) + std::size_t(c)]); };
    const Texture* leaf = texture("leaf");
    ASSERT_TRUE(leaf);
    ASSERT_EQ(leaf->width, 4);
    ASSERT_EQ(leaf->height, 4);
    for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 4; ++x) {
            EXPECT_EQ(texel(*leaf, x, y, 3), (4 * y + x) * 17);          // the mask's grey
            EXPECT_EQ(texel(*leaf, x, y, 0), kd[4 * ((y / 2) * 2 + x / 2)]);  // map_Kd's nearest texel
        }
    const Texture* bare = texture("bare");
    ASSERT_TRUE(bare);
    EXPECT_EQ(bare->width, 2);
    EXPECT_EQ(texel(*bare, 0, 0, 0), 255);  // white: the albedo is Kd
    EXPECT_EQ(texel(*bare, 0, 0, 3), 0);    // the alpha channel
    EXPECT_EQ(texel(*bare, 1, 0, 3), 255);
    const Texture* red = texture("red");
    ASSERT_TRUE(red);
    EXPECT_EQ(texel(*red, 0, 0, 3), 10);
    EXPECT_EQ(texel(*red, 1, 0, 3), 200);
    const Texture* veil = texture("veil");
    ASSERT_TRUE(veil);
    EXPECT_EQ(texel(*veil, 1, 1, 0), 9);
    for (int i = 0; i < 4; ++i) EXPECT_EQ(texel(*veil, i % 2, i / 2, 3), 255);
    // The alpha test reads it: leaf's texel (0, 0) has grey 0 (cut), texel (3, 3) 255 (kept).
    for (const Material& m : s->materials)
        if (m.name == "leaf") {
            EXPECT_FALSE(alpha_test(m, leaf, {0.1f, 0.1f}));
            EXPECT_TRUE(alpha_test(m, leaf, {0.9f, 0.9f}));
        }
}

// A map_d that is missing or cannot be decoded is one warning per file, however many materials use it, and
// the material is cut by d alone (opaque at d 1); a map_d path out of the scene's folder is refused.
TEST(Obj, MissingOrUndecodableMapDWarnsOnce) {
    const auto dir = fresh_dir();
    write_text(dir / "junk.png", "not an image");
    write_text(dir / "m.mtl", "newmtl a\nmap_d gone.png\nnewmtl b\nd 0.7\nmap_d gone.png\nnewmtl c\nmap_d junk.png\n");
    std::string obj = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";
    for (const char* m : {"a", "b", "c"}) obj += std::string("usemtl ") + m + "\nf 1/1 2/2 3/3\n";
    write_text(dir / "s.obj", obj);
    Result<Scene> s = load_scene((dir / "s.obj").string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->warnings.size(), 2u);
    EXPECT_NE(s->warnings[0].find("map_d 'gone.png' is not read"), std::string::npos) << s->warnings[0];
    EXPECT_NE(s->warnings[1].find("map_d 'junk.png' is not read"), std::string::npos) << s->warnings[1];
    for (const std::string& w : s->warnings) EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    for (const Material& m : s->materials) {
        if (m.name == "a" || m.name == "c") {
            EXPECT_EQ(m.alpha_mode, AlphaMode::Opaque) << m.name;
        } else if (m.name == "b") {
            EXPECT_EQ(m.alpha_mode, AlphaMode::Mask);
            EXPECT_FLOAT_EQ(m.alpha, 0.7f);
        }
    }
    write_text(dir / "out.mtl", "newmtl a\nmap_d ../../mask.png\n");
    write_text(dir / "out.obj", "mtllib out.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n");
    Result<Scene> out = load_scene((dir / "out.obj").string());
    ASSERT_FALSE(out);
    EXPECT_NE(out.error().message.find("leaves the folder"), std::string::npos) << out.error().message;
}

TEST(Scene, MissingFileAndUnknownExtension) {
    Result<Scene> s = load_scene("/nonexistent/x.obj");
    ASSERT_FALSE(s);
    EXPECT_EQ(s.error().message, "/nonexistent/x.obj: no such file");
    const auto dir = fresh_dir();
    const auto f = write_text(dir / "x.fbx", "hello");
    s = load_scene(f.string());
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("unknown scene format"), std::string::npos);
}

}  // namespace
}  // namespace skelgi
