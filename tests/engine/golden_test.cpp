// Golden-image tests, described in golden.json (scene, camera, view, size, exposure, tolerance).
// On failure the actual image and a diff image are written under SKELGI_TEST_OUT and named in the message.
// SKELGI_BLESS=1 rewrites the goldens in assets/golden instead of comparing.
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/pipeline/pipeline.h"
#include "engine/vk/image_io.h"
#include "engine/vk/renderer.h"
#include "tests/engine/engine_test.h"
#include "tests/engine/image_compare.h"

namespace skelgi::vk::test {
namespace {

namespace fs = std::filesystem;

struct GoldenCase {
    std::string name, scene, camera, view;
    std::uint32_t width = 256, height = 256;
    float exposure = 0.0f;
    Tolerance tolerance;
    bool needs_shared = false;  // the scene reads meshes from SKELGI_SHARED_SCENES
    int skeleton_res = 0;       // > 0: build a skeleton (like `skelgi render --res`) for the indirect light
    std::string heuristic = "backward";
    std::string error;  // the description itself is broken
};

// gtest prints a parameter in test listings: the case's name, not its bytes.
void PrintTo(const GoldenCase& g, std::ostream* os) { *os << g.name << " (" << g.scene << ", " << g.view << ")"; }

Tolerance read_tolerance(const nlohmann::json& j, Tolerance t) {
    t.pixel_threshold = j.value("pixel_threshold", t.pixel_threshold);
    t.max_failing_fraction = j.value("max_failing_fraction", t.max_failing_fraction);
    t.max_abs = j.value("max_abs", t.max_abs);
    return t;
}

std::vector<GoldenCase> load_cases() {
    std::ifstream in(SKELGI_GOLDEN_JSON);
    GoldenCase broken;
    broken.name = "golden_json";
    if (!in) {
        broken.error = std::string(SKELGI_GOLDEN_JSON) + ": cannot open";
        return {broken};
    }
    try {
        const nlohmann::json doc = nlohmann::json::parse(in);
        const Tolerance base = read_tolerance(doc.at("tolerance"), Tolerance{});
        std::vector<GoldenCase> cases;
        for (const nlohmann::json& c : doc.at("cases")) {
            GoldenCase g;
            g.name = c.at("name");
            g.scene = c.at("scene");
            g.camera = c.value("camera", "");
            g.view = c.at("view");
            g.width = c.value("width", 256u);
            g.height = c.value("height", 256u);
            g.exposure = c.value("exposure", 0.0f);
            g.tolerance = read_tolerance(c.value("tolerance", nlohmann::json::object()), base);
            g.needs_shared = c.value("needs_shared", false);
            if (c.contains("skeleton")) {
                g.skeleton_res = c["skeleton"].value("res", 64);
                g.heuristic = c["skeleton"].value("heuristic", "backward");
            }
            cases.push_back(g);
        }
        return cases;
    } catch (const nlohmann::json::exception& e) {
        broken.error = std::string(SKELGI_GOLDEN_JSON) + ": " + e.what();
        return {broken};
    }
}

bool blessing() {
    const char* b = std::getenv("SKELGI_BLESS");
    return b && std::strcmp(b, "1") == 0;
}

void write_png(const fs::path& path, std::uint32_t w, std::uint32_t h, const std::vector<std::uint8_t>& rgba) {
    Result<std::vector<unsigned char>> png = encode_png(w, h, rgba);
    ASSERT_TRUE(png) << png.error().message;
    fs::create_directories(path.parent_path());
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(png->data()), std::streamsize(png->size()));
    ASSERT_TRUE(out.good()) << path << ": cannot write";
}

class Golden : public EngineTest, public ::testing::WithParamInterface<GoldenCase> {};

TEST_P(Golden, MatchesItsGoldenImage) {
    const GoldenCase& g = GetParam();
    ASSERT_TRUE(g.error.empty()) << g.error;
    if (g.needs_shared && !fs::is_directory(SKELGI_SHARED_SCENES))
        GTEST_SKIP() << g.name << ": needs the shared scenes in " << SKELGI_SHARED_SCENES << " (absent)";
    // Scene files are named relative to the project root.
    const std::string spec = g.scene.rfind("builtin:", 0) == 0 ? g.scene : (fs::path(SKELGI_SOURCE_DIR) / g.scene).string();
    LoadOptions load;
    load.shared_root = SKELGI_SHARED_SCENES;
    Result<Scene> scene = load_scene(spec, load);
    ASSERT_TRUE(scene) << scene.error().message;
    const Camera* camera = g.camera.empty() ? (scene->cameras.empty() ? nullptr : &scene->cameras[0])
                                            : find_camera(*scene, g.camera);
    ASSERT_NE(camera, nullptr) << g.scene << ": no camera '" << g.camera << "'";
    Result<View> view = parse_view(g.view);
    ASSERT_TRUE(view) << view.error().message;
    Result<std::unique_ptr<Renderer>> renderer = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(renderer) << renderer.error().message;
    if (g.skeleton_res > 0) {
        const std::optional<Heuristic> h = parse_heuristic(g.heuristic);
        ASSERT_TRUE(h) << g.name << ": unknown heuristic " << g.heuristic;
        Result<std::unique_ptr<SceneSkeleton>> sk = build_scene_skeleton(*scene, g.skeleton_res, *h);
        ASSERT_TRUE(sk) << sk.error().message;
        const std::vector<const NodeIrradiance*> lights = (*sk)->indirect();
        ASSERT_TRUE((*renderer)->set_skeleton((*sk)->grid, (*sk)->skeleton.map, (*sk)->skeleton.graph, lights));
    }
    Result<RenderedImage> img = (*renderer)->render(*camera, {g.width, g.height, *view, g.exposure});
    ASSERT_TRUE(img) << img.error().message;

    const fs::path golden = fs::path(SKELGI_GOLDEN_DIR) / (g.name + ".png");
    if (blessing()) {
        write_png(golden, img->width, img->height, img->rgba8);
        std::cout << "blessed " << golden.string() << "\n";
        return;
    }
    ASSERT_TRUE(fs::exists(golden)) << golden << ": missing; render it with SKELGI_BLESS=1 and look at it";
    Result<Rgba8Image> expected = read_png(golden);
    ASSERT_TRUE(expected) << expected.error().message;
    ASSERT_EQ(expected->width, img->width) << golden;
    ASSERT_EQ(expected->height, img->height) << golden;
    const Comparison c = compare_images(img->width, img->height, expected->rgba, img->rgba8, g.tolerance);
    if (!c.passes(g.tolerance)) {
        const fs::path out = fs::path(SKELGI_TEST_OUT) / "golden";
        write_png(out / (g.name + "_actual.png"), img->width, img->height, img->rgba8);
        write_png(out / (g.name + "_diff.png"), img->width, img->height, c.diff_rgba);
        FAIL() << g.name << ": " << c.summary(g.tolerance) << "\n  expected " << golden.string() << "\n  actual   "
               << (out / (g.name + "_actual.png")).string() << "\n  diff     " << (out / (g.name + "_diff.png")).string();
    }
}

INSTANTIATE_TEST_SUITE_P(Images, Golden, ::testing::ValuesIn(load_cases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& p) { return p.param.name; });

// The comparison must be able to fail: a small wrong patch, a wrong colour and a different size are caught,
// while noise below the threshold and an identical image pass.
TEST(GoldenComparison, FailsOnDeliberatelyWrongImagesAndPassesNearMatches) {
    const std::uint32_t w = 64, h = 64;
    std::vector<std::uint8_t> base(std::size_t(w) * h * 4);
    for (std::size_t i = 0; i < base.size(); ++i) base[i] = std::uint8_t((i * 37u) % 200u + 20u);
    const Tolerance t;
    EXPECT_TRUE(compare_images(w, h, base, base, t).passes(t));

    std::vector<std::uint8_t> noisy = base;
    for (std::size_t i = 0; i < noisy.size(); ++i) noisy[i] = std::uint8_t(noisy[i] + (i % 3 == 0 ? 3 : 0));
    EXPECT_TRUE(compare_images(w, h, base, noisy, t).passes(t));

    std::vector<std::uint8_t> patch = base;  // a 3x3 patch off by 40: 9 pixels = 0.2 % fails... plus one more
    for (std::uint32_t y = 10; y < 14; ++y)
        for (std::uint32_t x = 10; x < 13; ++x) patch[4 * (y * w + x)] = std::uint8_t(patch[4 * (y * w + x)] + 40);
    const Comparison pc = compare_images(w, h, base, patch, t);
    EXPECT_EQ(pc.failing_pixels, 12u);
    EXPECT_FALSE(pc.passes(t)) << pc.summary(t);
    EXPECT_EQ(pc.diff_rgba[4 * (10 * w + 10) + 1], 0);  // failing pixels drawn red

    std::vector<std::uint8_t> one_bad = base;  // a single pixel far off: under the fraction, over max_abs
    one_bad[4 * (5 * w + 5) + 2] = std::uint8_t(one_bad[4 * (5 * w + 5) + 2] >= 128 ? 0 : 255);
    EXPECT_FALSE(compare_images(w, h, base, one_bad, t).passes(t));

    std::vector<std::uint8_t> smaller(std::size_t(w) * (h - 1) * 4);
    EXPECT_FALSE(compare_images(w, h, base, smaller, t).passes(t));
}

// The renderer's own output, altered, fails against itself: the check works on real images too.
class GoldenSelf : public EngineTest {};
TEST_F(GoldenSelf, AWrongRenderFailsAgainstTheRightOne) {
    Result<Scene> scene = load_scene("builtin:cornell");
    ASSERT_TRUE(scene) << scene.error().message;
    Result<std::unique_ptr<Renderer>> renderer = Renderer::create(*ctx, *scene);
    ASSERT_TRUE(renderer) << renderer.error().message;
    Result<RenderedImage> right = (*renderer)->render(scene->cameras[0], {96, 96, View::Final, 0.0f});
    Result<RenderedImage> brighter = (*renderer)->render(scene->cameras[0], {96, 96, View::Final, 0.5f});
    Result<RenderedImage> albedo = (*renderer)->render(scene->cameras[0], {96, 96, View::Albedo, 0.0f});
    ASSERT_TRUE(right && brighter && albedo);
    const Tolerance t;
    EXPECT_TRUE(compare_images(96, 96, right->rgba8, right->rgba8, t).passes(t));
    EXPECT_FALSE(compare_images(96, 96, right->rgba8, brighter->rgba8, t).passes(t));
    EXPECT_FALSE(compare_images(96, 96, right->rgba8, albedo->rgba8, t).passes(t));
}

}  // namespace
}  // namespace skelgi::vk::test
