// `skelgi view --script` end to end under a private Xvfb: each replay in this folder runs
// with validation on, must exit 0 with no validation message, and its screenshots are checked against
// `skelgi render` for the same camera, size and skeleton, and against each other.
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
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

std::string fmt_num(double v) {  // enough digits that a float read back is the float written
    char b[32];
    std::snprintf(b, sizeof b, "%.9g", v);
    return b;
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
    void replay(const std::string& scene, const std::string& name, const std::string& extra = "",
                const std::string& size = kSize) {
        setenv("SKELGI_VALIDATION", "1", 1);
        const fs::path log = out / (name + ".log");
        const int rc = skelgi("view '" + scene + "' --script " + std::string(SKELGI_REPLAY_DIR) + "/" + name +
                                  ".replay --out '" + out.string() + "' " + size + " " + kSkeleton + " " + extra,
                              log);
        unsetenv("SKELGI_VALIDATION");
        const std::string text = slurp(log);
        EXPECT_EQ(rc, 0) << text;
        EXPECT_EQ(text.find("validation error"), std::string::npos) << text;
        EXPECT_EQ(text.find("validation warning"), std::string::npos) << text;
        EXPECT_NE(text.find("replay"), std::string::npos) << text;
    }
    // The offscreen renderer's image for the same scene, camera, view and skeleton, at 0 EV (the scripts
    // that compare with it fix the window's exposure there with `exposure 0`).
    vk::Rgba8Image render(const std::string& scene, const std::string& args, const std::string& file,
                          const std::string& exposure = "0") {
        const fs::path png = out / file;
        const int rc = skelgi("render '" + scene + "' --out '" + png.string() + "' --force --exposure " + exposure + " " +
                                  kSkeleton + " " + args,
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
    EXPECT_GT(d.changed, 0.05) << "moving the lamp into the other room did not change the indirect image (mean diff " << d.mean << ")";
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

TEST_F(Replay, TimeOfDayTurnsTheSun) {
    replay("builtin:atrium", "sun");
    const vk::Rgba8Image start = load("sun_final_start.png");
    // The same image as skelgi render up to the pixels on geometry edges (the fly camera's yaw and pitch
    // give a view a rounding away from the scene camera's): in the sunlit court an edge pixel between a lit
    // and a shaded face differs by ~26 levels, where two-rooms' soft light hides it.
    const Diff same = diff(start, render("builtin:atrium", kSize, "r_sun_final.png", "-3"));
    EXPECT_LT(same.mean, 0.5) << "the sunlit courtyard vs skelgi render";
    EXPECT_LT(same.changed, 0.015) << "the sunlit courtyard vs skelgi render";
    EXPECT_GT(diff(load("sun_direct_start.png"), load("sun_direct_hour.png")).changed, 0.02)
        << "an hour later the sun's shadows did not move";
    EXPECT_GT(diff(start, load("sun_final_hour.png")).changed, 0.02) << "T did not turn the sun";
    EXPECT_EQ(diff(start, load("sun_final_back.png")).mean, 0.0) << "Shift+T did not turn the sun back exactly";
}

// An area light moves as a rigid body: the renderer's emitter at once, the job's light on the current skeleton,
// the geometry once it rests. After the rebuild the window shows what `skelgi render` gives for a scene with
// the panel placed there from the start.
TEST_F(Replay, AnAreaLightMovesAndTurns) {
    const std::string scene = std::string(SKELGI_REPLAY_DIR) + "/../scenes/lamp-room.json";
    replay(scene, "lamp");
    const std::string log = slurp(out / "lamp.log");
    // The panel moved by (-1, -0.6, -0.8) and turned 45 degrees about +y (glm's right-handed rotation).
    const double c = std::cos(M_PI / 4.0), s = std::sin(M_PI / 4.0);
    const double corner[3] = {-1.0 + (-0.25 * c - 0.25 * s), 2.3, -0.8 + (0.25 * s - 0.25 * c)};
    const fs::path moved = out / "lamp-room-moved.json";
    fs::copy_file(fs::path(SKELGI_REPLAY_DIR) / "../scenes/lamp-room.obj", out / "lamp-room.obj");
    {
        std::ofstream f(moved);
        f << "{\"meshes\": [{\"path\": \"lamp-room.obj\", \"name\": \"room\", \"material\": \"white\"}], \"materials\": {\"white\": {\"albedo\": 0.7}},"
          << " \"lights\": [{\"type\": \"quad\", \"name\": \"panel\", \"radiance\": 20, \"corner\": ["
          << fmt_num(corner[0]) << ", " << fmt_num(corner[1]) << ", " << fmt_num(corner[2]) << "], \"edge_u\": ["
          << fmt_num(0.5 * c) << ", 0, " << fmt_num(-0.5 * s) << "], \"edge_v\": [" << fmt_num(0.5 * s) << ", 0, "
          << fmt_num(0.5 * c) << "]}], \"cameras\": [{\"name\": \"default\", \"eye\": [1.8, 1.3, 1.8], "
          << "\"target\": [-0.6, 1.4, -0.6], \"up\": [0, 1, 0], \"fov\": 60}]}\n";
    }
    const vk::Rgba8Image start = load("lamp_final_start.png"), rebuilt = load("lamp_final_rebuilt.png");
    expect_same(start, render(scene, kSize, "r_lamp_start.png"), "the lamp room vs skelgi render");
    expect_same(rebuilt, render(moved.string(), kSize, "r_lamp_moved.png"),
                "the moved panel after its rebuild vs skelgi render of the scene with the panel there");
    EXPECT_GT(diff(load("lamp_direct_start.png"), load("lamp_direct_moved.png")).changed, 0.05)
        << "the direct light did not follow the panel at once";
    // The room is a handful of nodes at res 32: its indirect light is nearly flat, and the move changes its level.
    EXPECT_GT(diff(load("lamp_indirect_start.png"), load("lamp_indirect_relit.png")).mean, 2.0)
        << "the indirect light did not follow the panel before the rebuild";
    EXPECT_GT(diff(load("lamp_direct_moved.png"), load("lamp_direct_tilted.png")).changed, 0.05)
        << "tilting the panel did not change its direct light";
    expect_same(start, load("lamp_final_back.png"), "the panel moved and turned back");
    EXPECT_NE(log.find("2 emitter rebuilds shown"), std::string::npos) << log;
    const std::string key = "emitter rebuilt: the new indirect light is on screen ";
    const std::size_t at = log.find(key);
    ASSERT_NE(at, std::string::npos) << log;
    double ms = -1.0;
    ASSERT_EQ(std::sscanf(log.c_str() + at + key.size(), "%lf ms", &ms), 1) << log.substr(at);
    std::printf("emitter rebuild on screen after %.0f ms\n", ms);
    EXPECT_GT(ms, 0.0);
}

// Pixels of the legend strip that stand out from their column (the strip's colour changes along x only),
// outside the decade ticks (columns that stand out over most of the strip): the numbers and the unit.
std::size_t legend_text_pixels(const vk::Rgba8Image& a) {
    const std::uint32_t rows = std::max<std::uint32_t>(8u, a.height / 16u);  // util/legend.h legend_strip_rows
    std::size_t n = 0;
    for (std::uint32_t x = 0; x < a.width; ++x) {
        std::array<std::vector<int>, 3> column;
        for (std::uint32_t y = a.height - rows; y < a.height; ++y)
            for (int c = 0; c < 3; ++c) column[std::size_t(c)].push_back(a.rgba[4 * (std::size_t(y) * a.width + x) + std::size_t(c)]);
        int median[3];
        for (int c = 0; c < 3; ++c) {
            std::vector<int> v = column[std::size_t(c)];
            std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(v.size() / 2), v.end());
            median[c] = v[v.size() / 2];
        }
        std::uint32_t off = 0;
        for (std::uint32_t r = 0; r < rows; ++r) {
            int d = 0;
            for (int c = 0; c < 3; ++c) d += std::abs(column[std::size_t(c)][r] - median[c]);
            if (d > 90) ++off;
        }
        if (off < rows / 2) n += off;
    }
    return n;
}

TEST_F(Replay, TheIrradianceRangeIsFittedOrFixedAndTheLegendHasItsNumbers) {
    const std::string size = "--width 480 --height 360";  // a strip of 22 rows: room for the numbers
    replay("builtin:two-rooms", "legend", "", size);
    const std::string log = slurp(out / "legend.log");
    EXPECT_NE(log.find("W/m^2 (2nd-98th percentile of this view"), std::string::npos) << log;
    const vk::Rgba8Image fitted = load("legend_fitted.png"), fixed = load("legend_fixed.png");
    expect_same(fitted, render("builtin:two-rooms", size + " --view irradiance", "r_fitted.png"),
                "the fitted range vs skelgi render's percentile range");
    expect_same(fixed, render("builtin:two-rooms", size + " --view irradiance --range 0.01,100", "r_fixed.png"),
                "range 0.01 100 vs skelgi render --range 0.01,100");
    EXPECT_GT(diff(fitted, fixed).changed, 0.05) << "the fixed range coloured the view as the fitted one did";
    EXPECT_EQ(diff(fixed, load("legend_fixed_again.png")).mean, 0.0) << "a fixed range changed on re-entering the view";
    EXPECT_EQ(diff(fitted, load("legend_refit.png")).mean, 0.0) << "range fit did not fit the range again";
    // The window's own strip carries the numbers (drawn by the panel's layer, the panel being off).
    const vk::Rgba8Image window = load("legend_fitted_window.png");
    std::printf("legend text pixels: window %zu, skelgi render %zu, the window's final view %zu\n", legend_text_pixels(window),
                legend_text_pixels(fitted), legend_text_pixels(load("legend_final_window.png")));
    EXPECT_LT(legend_text_pixels(load("legend_final_window.png")), 10u) << "the measure sees text where there is none";
    EXPECT_GT(legend_text_pixels(window), 30u) << "no legend numbers in the window's strip";
    EXPECT_GT(legend_text_pixels(fitted), 30u) << "no legend numbers in skelgi render's strip";
}

// A spot light turns about its position: the window shows what `skelgi render` gives for the scene with
// the spot aimed the new way (its axis turned 90 degrees about +y: (x, y, z) -> (z, y, -x)).
TEST_F(Replay, ASpotLightTurns) {
    const std::string scene = std::string(SKELGI_REPLAY_DIR) + "/../scenes/spot-room.json";
    replay(scene, "spot");
    const fs::path turned = out / "spot-room-turned.json";
    fs::copy_file(fs::path(SKELGI_REPLAY_DIR) / "../scenes/lamp-room.obj", out / "lamp-room.obj");
    {
        std::ofstream f(turned);
        f << "{\"meshes\": [{\"path\": \"lamp-room.obj\", \"name\": \"room\", \"material\": \"white\"}],"
          << " \"materials\": {\"white\": {\"albedo\": 0.7}}, \"lights\": [{\"type\": \"spot\", \"name\": \"spot\","
          << " \"position\": [-1.6, 2.6, -1.6], \"direction\": [0.6, -0.5, -0.6], \"intensity\": 20,"
          << " \"inner_cone_deg\": 15, \"outer_cone_deg\": 25}], \"cameras\": [{\"name\": \"default\","
          << " \"eye\": [1.8, 1.3, 1.8], \"target\": [-0.6, 1.0, -0.6], \"up\": [0, 1, 0], \"fov\": 60}]}\n";
    }
    const vk::Rgba8Image start = load("spot_start.png"), now = load("spot_turned.png");
    expect_same(start, render(scene, std::string(kSize) + " --view direct", "r_spot.png"), "the spot room vs skelgi render");
    expect_same(now, render(turned.string(), std::string(kSize) + " --view direct", "r_spot_turned.png"),
                "the turned spot vs skelgi render of the scene with the spot aimed that way");
    EXPECT_GT(diff(start, now).changed, 0.05) << "turning the spot did not move its light";
    expect_same(start, load("spot_back.png"), "the spot turned back");
}

// O with no wait after it, the door's skeleton re-collapsed around it: the viewer measures each door edit
// from the request to the end of the first frame drawn with its skeleton and reports it, and the new light
// does show without a wait-job.
TEST_F(Replay, TheDoorToIndirectLightLatencyIsMeasuredAndTheNewLightShows) {
    // The job's default: the door's skeleton is first an edit of the other state's (same topology, and at
    // res 32 the same image as skelgi render's whole build, checked below), then built whole once idle.
    replay("builtin:two-rooms", "door_latency");
    const std::string log = slurp(out / "door_latency.log");
    int edits = 0;
    for (const char* state : {"closed", "open"}) {
        const std::string key = std::string("door ") + state + ": the new indirect light is on screen ";
        const std::size_t at = log.find(key);
        ASSERT_NE(at, std::string::npos) << "no latency reported for the door " << state << ":\n" << log;
        double ms = -1.0;
        int frames = -1;
        ASSERT_EQ(std::sscanf(log.c_str() + at + key.size(), "%lf ms and %d frames", &ms, &frames), 2) << log.substr(at);
        std::printf("door %s: on screen after %.0f ms, %d frames\n", state, ms, frames);
        EXPECT_GT(ms, 0.0);
        EXPECT_GE(frames, 0);
        // The bound: the new light within 6 frames of the key (the pacing draws none while the job
        // rebuilds, so 0 is expected; docs/walkthrough.md, "Door to indirect light").
        EXPECT_LE(frames, 6);
        ++edits;
    }
    EXPECT_NE(log.find(std::to_string(edits) + " door edits shown by the indirect light"), std::string::npos) << log;
    EXPECT_NE(log.find(", 0 not shown"), std::string::npos) << log;
    const vk::Rgba8Image open = load("l_open.png"), closed = load("l_closed.png");
    expect_same(closed, render("builtin:two-rooms?door=closed", std::string(kSize) + " --camera dark", "r_closed.png"),
                "the door closed, no wait-job");
    EXPECT_LT(mean_level(closed), mean_level(open)) << "the dark room did not get darker with the door closed";
    // Without a wait-job the reopened door shows its edit, or already the whole build that follows it
    // (7 of 255 apart on average here, from where the edit's curve ends sit); settled, the whole build,
    // which is the first open door's.
    const vk::Rgba8Image reopened = load("l_reopened.png");
    EXPECT_GT(mean_level(reopened), 0.8 * mean_level(open)) << "the reopened door did not show without a wait-job";
    EXPECT_LT(diff(open, reopened).mean, 16.0) << "the reopened door's edit is far from the open door's light";
    EXPECT_EQ(diff(open, load("l_settled.png")).mean, 0.0) << "settled, the reopened door is not the open door's whole build";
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
    EXPECT_GT(diff(bare, panel).changed, 0.01) << "the panel did not show in the presented window";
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

// Fraction of pixels with a channel at 255.
double saturated(const vk::Rgba8Image& a) {
    std::size_t n = 0;
    for (std::size_t p = 0; p < std::size_t(a.width) * a.height; ++p)
        if (a.rgba[4 * p] == 255 || a.rgba[4 * p + 1] == 255 || a.rgba[4 * p + 2] == 255) ++n;
    return double(n) / (double(a.width) * a.height);
}

// The exposed radiance x behind an 8-bit value: sRGB decoding, then the inverse of the tone map's filmic
// curve y = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) (shaders/tonemap.frag), a quadratic in x.
double exposed(std::uint8_t v) {
    const double c = v / 255.0;
    const double y = c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
    const double a = 2.43 * y - 2.51, b = 0.59 * y - 0.03, k = 0.14 * y;
    return (-b - std::sqrt(b * b - 4.0 * a * k)) / (2.0 * a);
}

// Sum of exposed radiance of b over a's, over the channels that are neither dark nor clipped in either
// (so that 8-bit rounding and the clip do not bias the ratio).
double exposed_ratio(const vk::Rgba8Image& a, const vk::Rgba8Image& b) {
    double sa = 0.0, sb = 0.0;
    for (std::size_t p = 0; p < std::size_t(a.width) * a.height; ++p)
        for (int c = 0; c < 3; ++c) {
            const std::uint8_t va = a.rgba[4 * p + c], vb = b.rgba[4 * p + c];
            if (std::min(va, vb) < 24 || std::max(va, vb) > 235) continue;
            sa += exposed(va);
            sb += exposed(vb);
        }
    return sa > 0.0 ? sb / sa : 0.0;
}

TEST_F(Replay, AutoExposureAdaptsToABrightLightAndEvKeysScaleTheImage) {
    replay("builtin:two-rooms", "exposure");
    const vk::Rgba8Image fixed = load("x_fixed.png"), first = load("x_first.png"), adapted = load("x_adapted.png"),
                         ev = load("x_ev.png"), plus1 = load("x_ev_plus1.png"), plus05 = load("x_ev_plus05.png");
    EXPECT_GT(saturated(fixed), 0.25) << "the bright light does not saturate the image at 0 EV (the test shows nothing)";
    EXPECT_LT(saturated(adapted), 0.03) << "automatic exposure left the image saturated";
    EXPECT_GT(saturated(first), saturated(adapted) + 0.1) << "the exposure jumped in one frame instead of adapting";
    EXPECT_EQ(diff(adapted, ev).mean, 0.0) << "X changed the exposure instead of fixing it where it was";
    const double up1 = exposed_ratio(ev, plus1), down05 = exposed_ratio(plus1, plus05);
    std::printf("pixels at 255: %.1f %% at 0 EV, %.1f %% one frame into adaptation, %.2f %% adapted; exposed radiance "
                "x%.3f for ] ], x%.3f for [\n",
                100.0 * saturated(fixed), 100.0 * saturated(first), 100.0 * saturated(adapted), up1, down05);
    EXPECT_NEAR(up1, 2.0, 0.1) << "] ] is +1 EV: twice the exposed radiance";
    EXPECT_NEAR(down05, std::exp2(-0.5), 0.04) << "[ is -0.5 EV";
}

// Fraction of the window the panel covers: pixels that differ between captures with and without it.
double covered(const vk::Rgba8Image& bare, const vk::Rgba8Image& panel) {
    if (bare.width != panel.width || bare.height != panel.height) return 1.0;
    std::size_t n = 0;
    for (std::size_t p = 0; p < std::size_t(bare.width) * bare.height; ++p)
        for (int c = 0; c < 3; ++c)
            if (bare.rgba[4 * p + c] != panel.rgba[4 * p + c]) {
                ++n;
                break;
            }
    return double(n) / (double(bare.width) * bare.height);
}

TEST_F(Replay, ThePanelStartsCollapsedInASmallWindowAndStaysOnScreenAfterAResize) {
    replay("builtin:two-rooms", "panel_small", "", "--width 640 --height 480");
    const vk::Rgba8Image bare = load("p_bare.png");
    const double before = covered(bare, load("p_panel.png")), after = covered(bare, load("p_after_resize.png"));
    std::printf("640x480: the panel covers %.2f %% of the window, %.2f %% after a resize to 1x1 and back\n", 100.0 * before,
                100.0 * after);
    EXPECT_GT(before, 0.005) << "no readable title line in the capture";
    EXPECT_LT(before, 0.05) << "the panel did not start collapsed to its title line";
    EXPECT_NEAR(after, before, 0.1 * before) << "after 1x1 and back the panel is not where and what it was";
}

TEST_F(Replay, ThePanelCoversUnderAThirdOfALargeWindowAndLeavesClicksToTheScene) {
    replay("builtin:two-rooms", "panel_large", "", "--width 1280 --height 720");
    const double c = covered(load("p_bare.png"), load("p_panel.png"));
    std::printf("1280x720: the panel covers %.1f %% of the window\n", 100.0 * c);
    EXPECT_GT(c, 0.05) << "the panel is not open in a large window";
    EXPECT_LT(c, 1.0 / 3.0) << "the panel covers a third of the window or more";
    const std::string log = slurp(out / "panel_large.log");
    const std::size_t tab = log.find("selected light 0 (lamp)"), click = log.find("selected light 1 (added_1)");
    EXPECT_TRUE(tab != std::string::npos && click != std::string::npos && click > tab)
        << "the click on light 1's marker did not select it:\n" << log;
    EXPECT_EQ(diff(load("p_before_drag.png"), load("p_after_drag.png")).mean, 0.0)
        << "a drag that started on the panel turned the camera";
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
    EXPECT_NE(text.find("skelgi: error: bad.replay:2: light: expected move, turn, intensity or remove, got 'spin'"), std::string::npos)
        << text;
    const int missing = skelgi("view builtin:cornell --script '" + (dir / "none.replay").string() + "'", dir / "none.log");
    EXPECT_EQ(missing, 1);
    EXPECT_NE(slurp(dir / "none.log").find("none.replay: cannot read the script"), std::string::npos) << slurp(dir / "none.log");
}

// Mistakes that depend on the scene or the output folder are found before any window opens: with DISPLAY
// naming a display that does not exist, opening a window would fail first ("window: ...").
TEST(ReplayCli, ScriptMistakesAreFoundBeforeAnyWindowOpens) {
    const fs::path dir = fs::path(SKELGI_TEST_OUT) / "check";
    fs::remove_all(dir);
    fs::create_directories(dir / "out");
    { std::ofstream(dir / "out" / "taken.png") << "x"; }
    const char* saved = std::getenv("DISPLAY");
    const std::string display = saved ? saved : "";
    setenv("DISPLAY", ":9999", 1);
    unsetenv("WAYLAND_DISPLAY");
    struct Case {
        const char* script;
        const char* scene;
        std::string message;
    };
    const Case cases[] = {
        {"frame 0 wait-job\nframe 1 view foo\n", "builtin:two-rooms",
         "s.replay:2: view: expected final, direct, albedo, normal, depth, indirect, irradiance, nodes, skeleton, direction or "
         "reference, got 'foo'"},
        {"frame 0 wait-job\nframe 1 light 5 move 0 1 0\n", "builtin:two-rooms",
         "s.replay:2: light: no light 5 (there are 1 at this point of the script)"},
        {"frame 0 wait-job\nframe 1 door closed\n", "builtin:cornell",
         "s.replay:2: door: builtin:cornell has no door (builtin:two-rooms has one)"},
        {"frame 0 view reference\nframe 1 screenshot r.png\n", "builtin:two-rooms",
         "s.replay:2: screenshot of the reference view: no wait-reference before it"},
        {"frame 0 wait-job\nframe 1 capture taken.png\n", "builtin:two-rooms",
         "s.replay:2: capture: " + (dir / "out" / "taken.png").string() + ": exists; pass --force to overwrite"},
    };
    int i = 0;
    for (const Case& c : cases) {
        { std::ofstream(dir / "s.replay") << c.script; }
        const fs::path log = dir / ("case" + std::to_string(i++) + ".log");
        const int rc = skelgi(std::string("view ") + c.scene + " --script '" + (dir / "s.replay").string() + "' --out '" +
                                  (dir / "out").string() + "'",
                              log);
        const std::string text = slurp(log);
        EXPECT_EQ(rc, 1) << text;
        EXPECT_EQ(text, "skelgi: error: " + c.message + "\n") << c.script;
    }
    if (saved) setenv("DISPLAY", display.c_str(), 1);
    else unsetenv("DISPLAY");
}

TEST(ReplayCli, AScriptNeedsADisplay) {
    const fs::path dir = fs::path(SKELGI_TEST_OUT) / "nodisplay";
    fs::create_directories(dir);
    const int rc = skelgi("view builtin:two-rooms --headless --script " + std::string(SKELGI_REPLAY_DIR) + "/door.replay",
                          dir / "log");
    EXPECT_EQ(rc, 1);
    EXPECT_NE(slurp(dir / "log").find("a replay needs a display"), std::string::npos) << slurp(dir / "log");
}

}  // namespace
}  // namespace skelgi::test
