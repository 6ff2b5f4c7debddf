#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <stb/stb_image_write.h>

#include "engine/scene/geometry.h"
#include "tests/scene/test_util.h"

namespace skelgi {
namespace {

using nlohmann::json;
using test::fresh_dir;
using test::write_text;

std::string base64(const std::vector<unsigned char>& in) {
    static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (std::size_t i = 0; i < in.size(); i += 3) {
        const unsigned v = unsigned(in[i]) << 16 | (i + 1 < in.size() ? unsigned(in[i + 1]) << 8 : 0u) |
                           (i + 2 < in.size() ? unsigned(in[i + 2]) : 0u);
        out += t[(v >> 18) & 63];
        out += t[(v >> 12) & 63];
        out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
        out += i + 2 < in.size() ? t[v & 63] : '=';
    }
    return out;
}

template <class T>
void append(std::vector<unsigned char>& bytes, const std::vector<T>& values) {
    const std::size_t at = bytes.size();
    bytes.resize(at + values.size() * sizeof(T));
    std::memcpy(bytes.data() + at, values.data(), values.size() * sizeof(T));
}

// A unit quad in the z = 0 plane facing +z: 4 positions, 4 normals (+z), 6 uint16 indices (2 triangles).
struct QuadGltf {
    std::vector<unsigned char> bin;
    json doc;
};

QuadGltf quad_gltf() {
    QuadGltf q;
    append(q.bin, std::vector<float>{0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0});  // 48 bytes
    append(q.bin, std::vector<float>{0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1});  // 48 bytes
    append(q.bin, std::vector<std::uint16_t>{0, 1, 2, 0, 2, 3});           // 12 bytes
    q.doc = {
        {"asset", {{"version", "2.0"}}},
        {"scene", 0},
        {"scenes", {{{"nodes", {0}}}}},
        {"nodes", {{{"mesh", 0}, {"translation", {10, 0, 0}}, {"scale", {2, 2, 2}}}}},
        {"meshes", {{{"name", "quad"}, {"primitives", {{{"attributes", {{"POSITION", 0}, {"NORMAL", 1}}}, {"indices", 2}, {"material", 0}}}}}}},
        {"materials", {{{"name", "paint"}, {"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.4, 0.6, 1.0}}}}}}},
        {"accessors", {{{"bufferView", 0}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                       {{"bufferView", 1}, {"componentType", 5126}, {"count", 4}, {"type", "VEC3"}},
                       {{"bufferView", 2}, {"componentType", 5123}, {"count", 6}, {"type", "SCALAR"}}}},
        {"bufferViews", {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", 48}},
                         {{"buffer", 0}, {"byteOffset", 48}, {"byteLength", 48}},
                         {{"buffer", 0}, {"byteOffset", 96}, {"byteLength", 12}}}},
        {"buffers", {{{"byteLength", 108}}}},
    };
    return q;
}

std::filesystem::path write_gltf(const std::filesystem::path& file, QuadGltf q) {
    if (!q.doc["buffers"][0].contains("uri"))
        q.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(q.bin);
    return write_text(file, q.doc.dump());
}

std::string glb_bytes(const json& doc, const std::vector<unsigned char>& bin) {
    std::string j = doc.dump();
    while (j.size() % 4) j += ' ';
    std::vector<unsigned char> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::string out;
    const auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(0x46546C67u);
    u32(2);
    u32(std::uint32_t(12 + 8 + j.size() + 8 + b.size()));
    u32(std::uint32_t(j.size()));
    u32(0x4E4F534Au);
    out += j;
    u32(std::uint32_t(b.size()));
    u32(0x004E4942u);
    out.append(reinterpret_cast<const char*>(b.data()), b.size());
    return out;
}

TEST(Gltf, MeshNodeTransformMaterialsLightsCamera) {
    const auto dir = fresh_dir();
    QuadGltf q = quad_gltf();
    q.doc["materials"].push_back({{"name", "glow"}, {"emissiveFactor", {1.0, 0.5, 0.25}},
                                  {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 4.0}}}}}});
    q.doc["meshes"].push_back({{"name", "panel"}, {"primitives", {{{"attributes", {{"POSITION", 0}}}, {"indices", 2}, {"material", 1}}}}});
    q.doc["extensionsUsed"] = {"KHR_lights_punctual", "KHR_materials_emissive_strength"};
    q.doc["extensions"] = {{"KHR_lights_punctual", {{"lights", {
        {{"type", "point"}, {"name", "bulb"}, {"color", {1.0, 0.5, 0.5}}, {"intensity", 8.0}},
        {{"type", "spot"}, {"intensity", 2.0}, {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
        {{"type", "directional"}}}}}}};
    q.doc["cameras"] = {{{"type", "perspective"}, {"name", "cam"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}};
    // Node 0: the quad at x + 10, scale 2; node 1: a parent rotating its children by 90 degrees about +y.
    q.doc["nodes"].push_back({{"rotation", {0.0, 0.7071068, 0.0, 0.7071068}}, {"translation", {0, 5, 0}}, {"children", {2, 3, 4, 5}}});
    q.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    q.doc["nodes"].push_back({{"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}, {"translation", {0, 1, 0}}});
    q.doc["nodes"].push_back({{"camera", 0}, {"translation", {0, 0, 3}}});
    q.doc["nodes"].push_back({{"mesh", 1}, {"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
    q.doc["scenes"][0]["nodes"] = {0, 1};
    const auto file = write_gltf(dir / "s.gltf", q);
    Result<Scene> s = load_scene(file.string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->meshes.size(), 2u);
    const Mesh& quad = s->meshes[0];
    EXPECT_EQ(quad.name, "quad");
    EXPECT_EQ(quad.positions[2], glm::vec3(12, 2, 0));
    EXPECT_NEAR(test::mesh_area(quad), 4.0, 1e-6);
    EXPECT_EQ(s->materials[quad.material].albedo, glm::vec3(0.2f, 0.4f, 0.6f));
    // The rotated panel: its +z normal turned to +x; no NORMAL attribute, so normals were computed.
    const Mesh& panel = s->meshes[1];
    for (const glm::vec3& n : panel.normals) EXPECT_NEAR(n.x, 1.0f, 1e-5f);
    EXPECT_EQ(s->materials[panel.material].emission, glm::vec3(4.0f, 2.0f, 1.0f));
    ASSERT_EQ(s->lights.size(), 4u);  // point, spot, directional, the emissive panel
    EXPECT_EQ(s->lights[0].name, "bulb");
    EXPECT_EQ(s->lights[0].intensity, glm::vec3(8.0f, 4.0f, 4.0f));
    EXPECT_NEAR(s->lights[0].position.y, 5.0f, 1e-6f);
    EXPECT_EQ(s->lights[1].type, LightType::Spot);
    EXPECT_NEAR(s->lights[1].direction.x, -1.0f, 1e-5f);  // -z turned by +90 degrees about y
    EXPECT_NEAR(s->lights[1].position.y, 6.0f, 1e-5f);
    EXPECT_FLOAT_EQ(s->lights[1].outer_cone, 0.5f);
    // The directional light shines along its node's -z, turned with its parent; 1 lx read as 1 W/m^2.
    EXPECT_EQ(s->lights[2].type, LightType::Directional);
    EXPECT_NEAR(s->lights[2].direction.x, -1.0f, 1e-5f);
    EXPECT_NEAR(s->lights[2].direction.z, 0.0f, 1e-5f);
    EXPECT_EQ(s->lights[2].intensity, glm::vec3(1.0f));
    EXPECT_EQ(s->lights[2].angular_radius, 0.0f);
    EXPECT_EQ(s->lights[3].type, LightType::Area);
    EXPECT_TRUE(s->warnings.empty()) << s->warnings.front();
    ASSERT_EQ(s->cameras.size(), 1u);
    EXPECT_EQ(s->cameras[0].name, "cam");
    EXPECT_NEAR(s->cameras[0].eye.x, 3.0f, 1e-5f);
    EXPECT_NEAR(s->cameras[0].fov_y_deg, 28.6479f, 1e-3f);
}

TEST(Gltf, GlbAndExternalBufferAndTexture) {
    const auto dir = fresh_dir();
    QuadGltf q = quad_gltf();
    const std::string glb = glb_bytes(q.doc, q.bin);
    write_text(dir / "s.glb", glb);
    Result<Scene> s = load_scene((dir / "s.glb").string());
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->triangle_count(), 2u);

    std::vector<unsigned char> bin = q.bin;
    write_text(dir / "data/quad.bin", std::string(bin.begin(), bin.end()));
    q.doc["buffers"][0]["uri"] = "data/quad%2Ebin";
    const unsigned char px[3 * 3 * 3] = {10, 20, 30};
    ASSERT_TRUE(stbi_write_png((dir / "data/t.png").c_str(), 3, 3, 3, px, 9));
    q.doc["images"] = {{{"uri", "data/t.png"}}};
    q.doc["textures"] = {{{"source", 0}}};
    q.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    const auto file = write_gltf(dir / "ext.gltf", q);
    s = load_scene(file.string());
    ASSERT_TRUE(s) << s.error().message;
    ASSERT_EQ(s->textures.size(), 1u);
    EXPECT_EQ(s->textures[0].width, 3);
    EXPECT_EQ(s->textures[0].rgba8[2], 30);
    EXPECT_EQ(s->materials[s->meshes[0].material].albedo_texture, 0);
    LoadOptions small;
    small.max_texture_size = 2;
    s = load_scene(file.string(), small);
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("3x3"), std::string::npos) << s.error().message;
}

TEST(Gltf, MirroredNodeKeepsTrianglesFacingTheirNormals) {
    const auto dir = fresh_dir();
    QuadGltf q = quad_gltf();
    q.doc["nodes"][0]["scale"] = {1, 1, -1};
    Result<Scene> s = load_scene(write_gltf(dir / "s.gltf", q).string());
    ASSERT_TRUE(s) << s.error().message;
    const Mesh& m = s->meshes[0];
    const glm::vec3 g = face_normal(m.positions[m.indices[0]], m.positions[m.indices[1]], m.positions[m.indices[2]]);
    EXPECT_NEAR(m.normals[0].z, -1.0f, 1e-6f);
    EXPECT_NEAR(g.z, -1.0f, 1e-6f);
}

struct Mutation {
    const char* name;
    void (*apply)(QuadGltf&);
    const char* expect;
};

TEST(Gltf, HostileFilesAreOneLineErrors) {
    const Mutation cases[] = {
        {"cycle", [](QuadGltf& q) { q.doc["nodes"].push_back({{"children", {2}}}); q.doc["nodes"].push_back({{"children", {1}}}); }, "cycle"},
        {"two_parents", [](QuadGltf& q) { q.doc["nodes"].push_back(json::object()); q.doc["nodes"].push_back({{"children", {1}}}); q.doc["nodes"].push_back({{"children", {1}}}); }, "more than one parent"},
        {"self", [](QuadGltf& q) { q.doc["nodes"][0]["children"] = {0}; }, "own child"},
        {"loop", [](QuadGltf& q) { q.doc["nodes"].push_back({{"children", {2}}}); q.doc["nodes"].push_back({{"children", {3}}}); q.doc["nodes"].push_back({{"children", {1}}}); }, "cycle"},
        {"child_range", [](QuadGltf& q) { q.doc["nodes"][0]["children"] = {7}; }, "child index out of range"},
        {"count_2_32", [](QuadGltf& q) { q.doc["accessors"][0]["count"] = 4294967295u; }, "count"},
        {"count_huge", [](QuadGltf& q) { q.doc["accessors"][2]["count"] = 4611686018427387904ull; }, "count"},
        {"view_past_buffer", [](QuadGltf& q) { q.doc["bufferViews"][2]["byteLength"] = 1200; }, "past the end"},
        {"accessor_past_view", [](QuadGltf& q) { q.doc["accessors"][0]["count"] = 5; }, "past the end"},
        {"offset_past_view", [](QuadGltf& q) { q.doc["accessors"][2]["byteOffset"] = 8; }, "past the end"},
        {"index_range", [](QuadGltf& q) { q.bin[96] = 200; }, "out of range"},
        {"nan", [](QuadGltf& q) { const float nan = std::nanf(""); std::memcpy(q.bin.data() + 4, &nan, 4); }, "NaN"},
        {"no_mesh_triangles", [](QuadGltf& q) { q.doc["nodes"][0].erase("mesh"); }, "no triangles"},
        {"mesh_range", [](QuadGltf& q) { q.doc["nodes"][0]["mesh"] = 3; }, "out of range"},
        {"bad_uri", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "../../../etc/passwd"; }, "leaves the folder"},
        {"abs_uri", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "/etc/passwd"; }, "absolute path"},
        {"data_not_base64", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "data:application/octet-stream,abc"; }, "not base64"},
        {"data_bad", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@"; }, "cannot load glTF"},
        {"missing_bin", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "nothere.bin"; }, "not found"},
        {"sparse_count", [](QuadGltf& q) { q.doc["accessors"][0]["sparse"] = {{"count", 5}, {"indices", {{"bufferView", 2}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}}; }, "sparse count"},
        {"sparse_order", [](QuadGltf& q) { q.doc["accessors"][0]["sparse"] = {{"count", 4}, {"indices", {{"bufferView", 2}, {"componentType", 5123}}}, {"values", {{"bufferView", 0}}}}; }, "not increasing"},
        {"used_buffer_no_uri", [](QuadGltf& q) { q.doc["buffers"].push_back({{"byteLength", 4}}); q.doc["bufferViews"].push_back({{"buffer", 1}, {"byteLength", 4}}); }, "buffers[1] has no uri, and bufferViews[3] reads it"},
        {"used_buffer_http", [](QuadGltf& q) { q.doc["buffers"][0]["uri"] = "http://example.com/q.bin"; }, "scheme 'http', which is not supported"},
        {"half_integer", [](QuadGltf& q) { q.doc["accessors"][0]["count"] = 4.5; }, "non-negative integer"},
        {"int_positions", [](QuadGltf& q) { q.doc["accessors"][0]["componentType"] = 5123; }, "VEC3 of FLOAT"},
        {"not_multiple_of_3", [](QuadGltf& q) { q.doc["accessors"][2]["count"] = 5; }, "multiple of 3"},
        {"nan_transform", [](QuadGltf& q) { q.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 1e308, 1e308, 0, 1}; q.doc["nodes"][0]["scale"] = {1e308, 1e308, 1}; }, "NaN"},
        {"image_neither_uri_nor_view", [](QuadGltf& q) { q.doc["images"] = {json::object()}; q.doc["textures"] = {{{"source", 0}}}; q.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}}; }, "neither uri nor bufferView"},
        {"scene_range", [](QuadGltf& q) { q.doc["scene"] = 4; }, "out of range"},
        {"deep_extras", [](QuadGltf& q) {
             json deep = json::array();
             for (int i = 0; i < 300; ++i) deep = json::array({std::move(deep)});  // past the 256-level limit
             q.doc["extras"] = std::move(deep);
         }, "nested deeper"},
    };
    for (const Mutation& c : cases) {
        SCOPED_TRACE(c.name);
        const auto dir = fresh_dir();
        QuadGltf q = quad_gltf();
        c.apply(q);
        const auto file = write_gltf(dir / (std::string(c.name) + ".gltf"), q);
        Result<Scene> s = load_scene(file.string());
        ASSERT_FALSE(s);
        EXPECT_NE(s.error().message.find(file.string()), std::string::npos) << s.error().message;
        EXPECT_NE(s.error().message.find(c.expect), std::string::npos) << s.error().message;
        EXPECT_EQ(s.error().message.find('\n'), std::string::npos) << s.error().message;
    }
}

// Valid files with parts this loader does not read: each part is dropped with one warning, the rest loads.
TEST(Gltf, ValidButUnsupportedPartsAreDroppedWithOneWarningEach) {
    const auto dir = fresh_dir();
    QuadGltf q = quad_gltf();
    // Integers written as floats, everywhere the schema asks for an integer.
    for (const char* kind : {"accessors", "bufferViews", "buffers"})
        for (json& item : q.doc[kind])
            for (auto& [key, value] : item.items())
                if (value.is_number_integer()) value = value.get<double>();
    q.doc["nodes"][0]["mesh"] = 0.0;
    // Sparse: vertex 2 replaced by (3, 3, 0); TEXCOORD_0 without a buffer view: all zeros.
    append(q.bin, std::vector<std::uint16_t>{2, 0});   // 108: sparse index (padded to 4 bytes)
    append(q.bin, std::vector<float>{3, 3, 0});        // 112: sparse value
    q.doc["buffers"][0]["byteLength"] = 124.0;
    q.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 108}, {"byteLength", 2}});
    q.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", 112}, {"byteLength", 12}});
    q.doc["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", 3}, {"componentType", 5123}}}, {"values", {{"bufferView", 4}}}};
    q.doc["accessors"].push_back({{"componentType", 5126}, {"count", 4}, {"type", "VEC2"}});
    q.doc["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 3;
    // Buffers no view reads: one without uri, one remote (warned); one local (silently not read).
    q.doc["buffers"].push_back({{"byteLength", 64}});
    q.doc["buffers"].push_back({{"byteLength", 64}, {"uri", "http://example.com/b.bin"}});
    q.doc["buffers"].push_back({{"byteLength", 64}, {"uri", "not-there.bin"}});
    // Materials whose textures cannot be read keep their factor: a missing file (two materials share it:
    // one warning), undecodable bytes, a webp image, a remote image, a texture only in EXT_texture_webp.
    q.doc["images"] = {{{"uri", "missing.png"}},
                       {{"uri", "data:image/png;base64,AAAA"}},
                       {{"uri", "data:image/webp;base64,UklGRhoAAABXRUJQ"}, {"mimeType", "image/webp"}},
                       {{"uri", "https://example.com/t.png"}}};
    q.doc["textures"] = {{{"source", 0}}, {{"source", 1}}, {{"source", 2}}, {{"source", 3}},
                         {{"extensions", {{"EXT_texture_webp", {{"source", 2}}}}}}};
    q.doc["extensionsUsed"] = {"EXT_texture_webp"};
    for (int t = 0; t < 5; ++t)
        q.doc["materials"].push_back({{"name", "m" + std::to_string(t)},
                                      {"pbrMetallicRoughness", {{"baseColorFactor", {0.1, 0.2, 0.3, 1.0}}, {"baseColorTexture", {{"index", t}}}}}});
    q.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    const auto file = write_gltf(dir / "valid.gltf", q);
    Result<Scene> s = load_scene(file.string());
    ASSERT_TRUE(s) << s.error().message;
    const Mesh& m = s->meshes[0];
    EXPECT_EQ(m.positions[2], glm::vec3(16, 6, 0));  // (3, 3, 0) through the node's scale 2 and x + 10
    EXPECT_EQ(m.positions[1], glm::vec3(12, 0, 0));
    ASSERT_EQ(m.uvs.size(), 4u);
    for (const glm::vec2& uv : m.uvs) EXPECT_EQ(uv, glm::vec2(0.0f));
    EXPECT_TRUE(s->textures.empty());
    for (const Material& mat : s->materials) EXPECT_EQ(mat.albedo_texture, -1) << mat.name;
    EXPECT_EQ(s->materials[m.material].albedo, glm::vec3(0.2f, 0.4f, 0.6f));  // the factor of the dropped texture's material
    const std::vector<const char*> expected = {"buffers[1] has no uri", "buffers[2] has a URI of scheme 'http'", "missing.png",
                                               "images[1]", "image/webp", "URI scheme 'https' not supported",
                                               "only EXT_texture_webp"};
    std::string all;
    for (const std::string& w : s->warnings) all += w + "\n";
    EXPECT_EQ(s->warnings.size(), expected.size()) << all;
    for (const char* e : expected) EXPECT_NE(all.find(e), std::string::npos) << e << " in\n" << all;
    for (const std::string& w : s->warnings) {
        EXPECT_EQ(w.rfind(file.string(), 0), 0u) << w;
        EXPECT_EQ(w.find('\n'), std::string::npos) << w;
    }

    // The same in a .glb: the BIN chunk survives the rewritten JSON chunk.
    QuadGltf g = quad_gltf();
    g.doc["buffers"][0]["byteLength"] = 108.0;
    g.doc["images"] = {{{"uri", "missing.png"}}};
    g.doc["textures"] = {{{"source", 0}}};
    g.doc["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {{"index", 0}};
    write_text(dir / "valid.glb", glb_bytes(g.doc, g.bin));
    s = load_scene((dir / "valid.glb").string());
    ASSERT_TRUE(s) << s.error().message;
    EXPECT_EQ(s->triangle_count(), 2u);
    ASSERT_EQ(s->warnings.size(), 1u);
    EXPECT_NE(s->warnings[0].find("not found"), std::string::npos) << s->warnings[0];
}

TEST(Gltf, AccessorWithoutBufferViewIsBounded) {
    const auto dir = fresh_dir();
    QuadGltf q = quad_gltf();
    q.doc["accessors"][1].erase("bufferView");
    q.doc["accessors"][1]["count"] = 30000000;  // 360 MB of zero normals from a few bytes of JSON
    Result<Scene> s = load_scene(write_gltf(dir / "s.gltf", q).string());
    ASSERT_FALSE(s);
    EXPECT_NE(s.error().message.find("without a buffer view would take"), std::string::npos) << s.error().message;
}

TEST(Gltf, BrokenGlbContainers) {
    QuadGltf q = quad_gltf();
    const std::string good = glb_bytes(q.doc, q.bin);
    std::string bad_magic = good, long_chunk = good, bin_past = good;
    bad_magic[0] = 'X';
    const std::uint32_t huge = 0xFFFFFFF0u;
    std::memcpy(long_chunk.data() + 12, &huge, 4);
    std::memcpy(bin_past.data() + bin_past.size() - q.bin.size() - 8, &huge, 4);
    const std::pair<std::string, const char*> cases[] = {
        {good.substr(0, 10), "truncated"}, {bad_magic, "wrong magic"}, {long_chunk, "JSON chunk runs past"},
        {bin_past, "BIN chunk runs past"}, {good.substr(0, good.size() - 4), "header says"}};
    for (const auto& [bytes, expect] : cases) {
        SCOPED_TRACE(expect);
        const auto dir = fresh_dir();
        const auto file = write_text(dir / "s.glb", bytes);
        Result<Scene> s = load_scene(file.string());
        ASSERT_FALSE(s);
        EXPECT_NE(s.error().message.find(expect), std::string::npos) << s.error().message;
    }
}

}  // namespace
}  // namespace skelgi
