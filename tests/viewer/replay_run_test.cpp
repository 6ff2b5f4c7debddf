// `skelgi view --script` end to end under a private Xvfb: each replay in this folder runs
// with validation on, must exit 0 with no validation message, and its screenshots are checked against
// `skelgi render` for the same camera, size and skeleton, and against each other.
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "engine/vk/image_io.h"
#include "tests/viewer/xvfb.h"

namespace skelgi::test {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSize = "--width 160 --height 120";
constexpr const char* kSkeleton = "--res 32";  // the viewer's job and `skelgi render` build the same skeleton

std::string slurp(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

// Runs `skelgi ARGS`, output into LOG; the exit code (-1 when it did not exit normally).
int skelgi(const std::string& args, const fs::path& log) {
    const std::string cmd = std::string(SKELGI_BIN) + " " + args + " > '" + log.string() + "' 2>&1";
    const int rc = std::system(cmd.c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

struct Diff {
    double mean = 0.0;      // mean absolute difference per channel, 0..255
    double changed = 0.0;   // fraction of pixels with a channel differing by more than 16
};

Diff diff(const vk::Rgba8Image& a, const vk::Rgba8Image& b) {
    Diff d;
    if (a.width != b.width || a.height != b.height) return {255.0, 1.0};
    std::size_t changed = 0;
    double sum = 0.0;
    for (std::size_t p = 0; p < std::size_t(a.width) * a.height; ++p) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int x = std::abs(int(a.rgba[4 * p + c]) - int(b.rgba[4 * p + c]));
            sum += x;
            worst = std::max(worst, x);
        }
        if (worst > 16) ++changed;
    }
    const double n = double(a.width) * a.height;
    return {sum / (3.0 * n), double(changed) / n};
}

double mean_level(const vk::Rgba8Image& a) {
    double sum = 0.0;
    for (std::size_t p = 0; p < std::size_t(a.width) * a.height; ++p) sum += a.rgba[4 * p] + a.rgba[4 * p + 1] + a.rgba[4 * p + 2];
    return sum / (3.0 * a.width * a.height);
}

class Replay : public ::testing::Test {
protected:
    void SetUp() override {
        if (!xvfb.installed()) GTEST_SKIP() << xvfb.why_not();
        ASSERT_FALSE(xvfb.display().empty()) << xvfb.why_not();
        setenv("DISPLAY", xvfb.display().c_str(), 1);
        unsetenv("WAYLAND_DISPLAY");
        out = fs::path(SKELGI_TEST_OUT) / ::testing::UnitTest::GetInstance()->current_test_info()->name();
        fs::remove_all(out);
        fs::create_directories(out);
    }
    // Replays tests/viewer/NAME.replay on SCENE with validation on: exit 0, no validation message.
    void replay(const std::string& scene, const std::string& name, const std::string& extra = "") {
        setenv("SKELGI_VALIDATION", "1", 1);
        const fs::path log = out / (name + ".log");
        const int rc = skelgi("view '" + scene + "' --script " + std::string(SKELGI_REPLAY_DIR) + "/" + name +
                                  ".replay --out '" + out.string() + "' " + kSize + " " + kSkeleton + " " + extra,
                              log);
        unsetenv("SKELGI_VALIDATION");
        const std::string text = slurp(log);
        EXPECT_EQ(rc, 0) << text;
        EXPECT_EQ(text.find("validation error"), std::string::npos) << text;
        EXPECT_EQ(text.find("validation warning"), std::string::npos) << text;
        EXPECT_NE(text.find("replay"), std::string::npos) << text;
    }
    // The offscreen renderer's image for the same scene, camera, view and skeleton, at the viewer's 0 EV
    // (without --exposure, `skelgi render` picks the exposure automatically).
    vk::Rgba8Image render(const std::string& scene, const std::string& args, const std::string& file) {
        const fs::path png = out / file;
        const int rc = skelgi("render '" + scene + "' --out '" + png.string() + "' --force --exposure 0 " + kSkeleton + " " + args,
                              out / (file + ".log"));
        EXPECT_EQ(rc, 0) << slurp(out / (file + ".log"));
        return load(file);
    }
    vk::Rgba8Image load(const std::string& file) {
        Result<vk::Rgba8Image> img = vk::read_png(out / file);
        EXPECT_TRUE(img) << file << ": " << (img ? "" : img.error().message);
        return img ? *img : vk::Rgba8Image{};
    }
    Xvfb xvfb;
    fs::path out;
};

// Same camera, lights and skeleton as the offscreen renderer: the same image up to rounding.
void expect_same(const vk::Rgba8Image& a, const vk::Rgba8Image& b, const char* what) {
    const Diff d = diff(a, b);
    EXPECT_LT(d.mean, 0.5) << what;
    EXPECT_LT(d.changed, 0.005) << what;
}

TEST_F(Replay, ALightMoveChangesTheIndirectImageAfterTheJob) {
    replay("builtin:two-rooms", "light_move");
    const vk::Rgba8Image before = load("indirect_before.png"), moved = load("indirect_moved.png"),
                         back = load("indirect_back.png");
    expect_same(before, render("builtin:two-rooms", std::string(kSize) + " --view indirect", "r_indirect.png"),
                "the viewer's indirect view vs skelgi render");
    expect_same(load("final.png"), render("builtin:two-rooms", kSize, "r_final.png"), "final vs skelgi render");
    const Diff d = diff(before, moved);
    EXPECT_GT(d.changed, 0.05) << "moving the lamp 1.9 m did not change the indirect image (mean diff " << d.mean << ")";
    EXPECT_EQ(diff(before, back).mean, 0.0) << "moving the lamp back did not restore the image exactly";
    EXPECT_GT(diff(load("direct_before.png"), load("direct_moved.png")).changed, 0.05)
        << "the direct light did not follow the move at once";
}

TEST_F(Replay, TheDoorRebuildsTheSkeletonAndTheGeometry) {
    replay("builtin:two-rooms", "door");
    const vk::Rgba8Image open = load("door_open.png"), closed = load("door_closed.png");
    expect_same(open, render("builtin:two-rooms", std::string(kSize) + " --camera dark", "r_open.png"), "door open");
    expect_same(closed, render("builtin:two-rooms?door=closed", std::string(kSize) + " --camera dark", "r_closed.png"),
                "door closed");
    const vk::Rgba8Image lamp_side = load("door_closed_lamp_side.png");
    expect_same(lamp_side, render("builtin:two-rooms?door=closed", kSize, "r_closed_lamp_side.png"), "the door from the lamp's side");
    EXPECT_GT(diff(lamp_side, render("builtin:two-rooms", kSize, "r_open_lamp_side.png")).changed, 0.02)
        << "the closed door does not show from the lamp's side";
    EXPECT_GT(diff(open, closed).changed, 0.05) << "closing the door did not change the dark room";
    EXPECT_LT(mean_level(closed), mean_level(open)) << "the dark room got brighter with the door closed";
    EXPECT_EQ(diff(open, load("door_reopened.png")).mean, 0.0) << "O did not reopen the door exactly";
}

TEST_F(Replay, KeysAddBrightenRemoveAndMoveLights) {
    replay("builtin:two-rooms", "controls");
    const vk::Rgba8Image before = load("c_before.png"), added = load("c_added.png"), brighter = load("c_brighter.png"),
                         removed = load("c_removed.png"), moved = load("c_keys_moved.png");
    EXPECT_GT(mean_level(added), mean_level(before) + 1.0) << "L did not add a light";
    EXPECT_GT(mean_level(brighter), mean_level(added) + 0.5) << "= did not brighten the added light";
    EXPECT_EQ(diff(before, removed).mean, 0.0) << "Delete did not remove the added light";
    EXPECT_GT(diff(removed, moved).mean, 0.2) << "holding Right did not move the lamp";
    EXPECT_TRUE(fs::exists(out / "screenshot_000_indirect.png")) << "F12 wrote no screenshot";
    EXPECT_FALSE(fs::exists(out / "never.png")) << "Escape did not quit";
}

TEST_F(Replay, ClickSelectsCtrlDragMovesTheLightDragLooks) {
    replay("builtin:two-rooms", "mouse");
    const std::string log = slurp(out / "mouse.log");
    const std::size_t tab = log.find("selected light 0 (lamp)"), click = log.find("selected light 1 (added_1)");
    EXPECT_TRUE(tab != std::string::npos && click != std::string::npos && click > tab)
        << "the click on light 1's marker did not select it:\n" << log;
    const vk::Rgba8Image before = load("m_before.png"), added = load("m_added.png"), dragged = load("m_dragged.png"),
                         removed = load("m_removed.png"), looked = load("m_looked.png");
    EXPECT_GT(diff(added, dragged).changed, 0.01) << "Ctrl + drag did not move the light";
    EXPECT_EQ(diff(before, removed).mean, 0.0) << "Ctrl + drag moved the camera (or Delete did not remove the light)";
    EXPECT_GT(diff(removed, looked).changed, 0.05) << "a plain drag did not turn the camera";
}

TEST_F(Replay, ResizeMinimiseRestoreAndTheReferenceView) {
    replay("builtin:two-rooms", "window", "--reference-spp 8");
    const vk::Rgba8Image resized = load("resized.png"), reference = load("reference.png"), irradiance = load("irradiance.png");
    EXPECT_EQ(resized.width, 200u);
    EXPECT_EQ(resized.height, 140u);
    expect_same(resized, render("builtin:two-rooms", "--width 200 --height 140", "r_resized.png"), "after the resize");
    const vk::Rgba8Image restored = load("restored.png"), bare = load("window_nopanel.png"), panel = load("window_panel.png");
    EXPECT_EQ(diff(resized, restored).mean, 0.0) << "the image changed across minimise/restore";
    EXPECT_EQ(diff(restored, bare).mean, 0.0) << "the presented window is not the renderer's image";
    EXPECT_GT(diff(bare, panel).changed, 0.02) << "the panel did not show in the presented window";
    ASSERT_EQ(reference.width, 200u);
    ASSERT_EQ(reference.height, 140u);
    // The legend strip (bottom 8 rows at this size) is the irradiance view's; the picture above it is
    // the path tracer's, in the same colours: similar but not equal to the skeleton's estimate.
    vk::Rgba8Image legend_ref = reference, legend_irr = irradiance, top_ref = reference, top_irr = irradiance;
    const std::size_t row = 200 * 4, legend_rows = 8;
    legend_ref.rgba.assign(reference.rgba.end() - legend_rows * row, reference.rgba.end());
    legend_irr.rgba.assign(irradiance.rgba.end() - legend_rows * row, irradiance.rgba.end());
    legend_ref.height = legend_irr.height = legend_rows;
    EXPECT_LT(diff(legend_ref, legend_irr).changed, 0.02) << "the reference legend differs from the irradiance view's";
    top_ref.rgba.resize(reference.rgba.size() - legend_rows * row);
    top_irr.rgba.resize(irradiance.rgba.size() - legend_rows * row);
    top_ref.height = top_irr.height = 140 - legend_rows;
    EXPECT_GT(mean_level(top_ref), 20.0) << "the reference image is (nearly) black";
    EXPECT_GT(diff(top_ref, top_irr).mean, 0.0) << "the reference view shows the skeleton's image";
}

// Without a script: real time, the job builds in the background, --frames ends the run.
TEST_F(Replay, WithoutAScriptFramesEndsTheWindow) {
    setenv("SKELGI_VALIDATION", "1", 1);
    const int rc = skelgi("view builtin:cornell --frames 6 --res 32 --width 96 --height 64", out / "frames.log");
    unsetenv("SKELGI_VALIDATION");
    const std::string text = slurp(out / "frames.log");
    EXPECT_EQ(rc, 0) << text;
    EXPECT_EQ(text.find("validation"), std::string::npos) << text;
}

TEST(ReplayCli, ABadScriptIsOneErrorWithItsLine) {
    const fs::path dir = fs::path(SKELGI_TEST_OUT) / "bad";
    fs::create_directories(dir);
    { std::ofstream(dir / "bad.replay") << "frame 0 wait-job\nframe 1 light 0 spin\n"; }
    const int rc = skelgi("view builtin:cornell --script '" + (dir / "bad.replay").string() + "'", dir / "bad.log");
    const std::string text = slurp(dir / "bad.log");
    EXPECT_EQ(rc, 1) << text;
    EXPECT_NE(text.find("skelgi: error: bad.replay:2: light: expected move, intensity or remove, got 'spin'"), std::string::npos)
        << text;
    const int missing = skelgi("view builtin:cornell --script '" + (dir / "none.replay").string() + "'", dir / "none.log");
    EXPECT_EQ(missing, 1);
    EXPECT_NE(slurp(dir / "none.log").find("none.replay: cannot read the script"), std::string::npos) << slurp(dir / "none.log");
}

TEST(ReplayCli, AScriptNeedsADisplay) {
    const fs::path dir = fs::path(SKELGI_TEST_OUT) / "nodisplay";
    fs::create_directories(dir);
    const int rc = skelgi("view builtin:cornell --headless --script " + std::string(SKELGI_REPLAY_DIR) + "/door.replay",
                          dir / "log");
    EXPECT_EQ(rc, 1);
    EXPECT_NE(slurp(dir / "log").find("a replay needs a display"), std::string::npos) << slurp(dir / "log");
}

}  // namespace
}  // namespace skelgi::test
