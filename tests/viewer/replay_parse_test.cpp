// The replay script format (tools/skelgi/replay.h): every command parses, and every kind of mistake is one
// error naming the script and the line.
#include <gtest/gtest.h>
#include <GLFW/glfw3.h>

#include <filesystem>
#include <fstream>

#include "tools/walkthrough/replay.h"

namespace skelgi::walkthrough {
namespace {

TEST(ReplayParse, EveryCommand) {
    const char* text =
        "# comment line\n"
        "\n"
        "frame 0 key W down shift   # trailing comment\n"
        "frame 0 key w up\n"
        "frame 1 key F12 press\n"
        "frame 2 camera eye 1 2 3 target 0 1.5 -2 fov 50\n"
        "frame 3 light 0 move 0.5 -1 2\n"
        "frame 3 light 2 intensity 1 2 3\n"
        "frame 3 light 1 turn 90 -12.5\n"
        "frame 4 light add\n"
        "frame 4 light 1 remove\n"
        "frame 5 select 1\n"
        "frame 5 view Indirect\n"
        "frame 6 heuristic forward\n"
        "frame 6 door closed\n"
        "frame 7 wait-job\n"
        "frame 7 wait-reference\n"
        "frame 8 screenshot sub/a.png\n"
        "frame 9 resize 800 600\n"
        "frame 10 minimise\n"
        "frame 11 restore\n"
        "frame 12 panel off\n"
        "frame 13 quit\n";
    Result<std::vector<ReplayEvent>> r = parse_replay(text, "t.replay");
    ASSERT_TRUE(r) << r.error().message;
    const std::vector<ReplayEvent>& e = *r;
    ASSERT_EQ(e.size(), 21u);
    EXPECT_EQ(e[0].command, ReplayCommand::Key);
    EXPECT_EQ(e[0].key, GLFW_KEY_W);
    EXPECT_EQ(e[0].action, KeyAction::Down);
    EXPECT_EQ(e[0].mods, GLFW_MOD_SHIFT);
    EXPECT_EQ(e[0].line, 3);
    EXPECT_EQ(e[1].action, KeyAction::Up);
    EXPECT_EQ(e[2].key, GLFW_KEY_F12);
    EXPECT_EQ(e[3].command, ReplayCommand::Camera);
    EXPECT_EQ(e[3].a, glm::vec3(1, 2, 3));
    EXPECT_EQ(e[3].b, glm::vec3(0, 1.5f, -2));
    EXPECT_EQ(e[3].fov_deg, 50.0f);
    EXPECT_EQ(e[4].command, ReplayCommand::LightMove);
    EXPECT_EQ(e[4].light, 0);
    EXPECT_EQ(e[4].a, glm::vec3(0.5f, -1, 2));
    EXPECT_EQ(e[5].command, ReplayCommand::LightIntensity);
    EXPECT_EQ(e[5].light, 2);
    EXPECT_EQ(e[6].command, ReplayCommand::LightTurn);
    EXPECT_EQ(e[6].light, 1);
    EXPECT_EQ(e[6].a, glm::vec3(90.0f, -12.5f, 0.0f));
    EXPECT_EQ(e[7].command, ReplayCommand::LightAdd);
    EXPECT_EQ(e[8].command, ReplayCommand::LightRemove);
    EXPECT_EQ(e[9].command, ReplayCommand::Select);
    EXPECT_EQ(e[10].text, "indirect");
    EXPECT_EQ(e[11].text, "forward");
    EXPECT_EQ(e[12].text, "closed");
    EXPECT_EQ(e[13].command, ReplayCommand::WaitJob);
    EXPECT_EQ(e[14].command, ReplayCommand::WaitReference);
    EXPECT_EQ(e[15].text, "sub/a.png");
    EXPECT_EQ(e[16].width, 800);
    EXPECT_EQ(e[16].height, 600);
    EXPECT_EQ(e[17].command, ReplayCommand::Minimise);
    EXPECT_EQ(e[18].command, ReplayCommand::Restore);
    EXPECT_FALSE(e[19].on);
    EXPECT_EQ(e[20].command, ReplayCommand::Quit);
    EXPECT_EQ(e[20].frame, 13u);
}

void expect_error(const std::string& text, const std::string& message) {
    Result<std::vector<ReplayEvent>> r = parse_replay(text, "bad.replay");
    ASSERT_FALSE(r) << "accepted: " << text;
    EXPECT_EQ(r.error().message, message) << text;
}

TEST(ReplayParse, MistakesNameTheLine) {
    expect_error("frame 1 quit\nframe 0 quit\n", "bad.replay:2: frame 0 comes after frame 1: frames must not go back");
    expect_error("\n\nfrme 1 quit\n", "bad.replay:3: expected 'frame N <command>', got 'frme'");
    expect_error("frame x quit\n", "bad.replay:1: frame: expected a frame number (an integer 0..100000000), got 'x'");
    expect_error("frame 1\n", "bad.replay:1: frame: expected a command");
    expect_error("frame 1 jump\n", "bad.replay:1: unknown command 'jump'");
    expect_error("frame 1 key Hyper down\n", "bad.replay:1: key: unknown key 'Hyper'");
    expect_error("frame 1 key W sideways\n", "bad.replay:1: key: expected down, up or press, got 'sideways'");
    expect_error("frame 1 key W down super\n", "bad.replay:1: key: expected shift, ctrl or alt, got 'super'");
    expect_error("frame 1 camera eye 1 2 target 0 0 0\n", "bad.replay:1: camera: expected eye x y z (a number), got 'target'");
    expect_error("frame 1 camera eye 1 2 3 target 1 2 3\n", "bad.replay:1: camera: eye and target are the same point");
    expect_error("frame 1 camera eye 1 2 3 target 0 0 0 fov 200\n", "bad.replay:1: camera: fov must be in (0, 180) degrees");
    expect_error("frame 1 camera eye 1 2 nan target 0 0 0\n", "bad.replay:1: camera: expected eye x y z (a number), got 'nan'");
    expect_error("frame 1 light x move 1 2 3\n", "bad.replay:1: light: expected an index or 'add', got 'x'");
    expect_error("frame 1 light 0 spin\n", "bad.replay:1: light: expected move, turn, intensity or remove, got 'spin'");
    expect_error("frame 1 light 0 turn 10\n", "bad.replay:1: light: expected pitch (degrees)");
    expect_error("frame 1 light 0 turn 400 0\n", "bad.replay:1: light: turn by at most 360 degrees a step");
    expect_error("frame 1 light 0 move 1 2\n", "bad.replay:1: light: expected dx dy dz");
    expect_error("frame 1 light 0 intensity 1 -2 3\n", "bad.replay:1: light: intensity must not be negative");
    expect_error("frame 1 door ajar\n", "bad.replay:1: door: expected open or closed, got 'ajar'");
    expect_error("frame 1 heuristic sideways\n", "bad.replay:1: heuristic: expected backward, forward, reflective or transport, got 'sideways'");
    expect_error("frame 1 screenshot /tmp/x.png\n", "bad.replay:1: screenshot: expected a relative .png name inside --out, got '/tmp/x.png'");
    expect_error("frame 1 screenshot ../x.png\n", "bad.replay:1: screenshot: expected a relative .png name inside --out, got '../x.png'");
    expect_error("frame 1 screenshot x.jpg\n", "bad.replay:1: screenshot: expected a relative .png name inside --out, got 'x.jpg'");
    expect_error("frame 1 resize 0 10\n", "bad.replay:1: resize: expected width (an integer 1..16384), got '0'");
    expect_error("frame 1 quit now\n", "bad.replay:1: quit: unexpected 'now'");
    expect_error("frame 1 panel maybe\n", "bad.replay:1: panel: expected on or off, got 'maybe'");
    expect_error("# nothing\n", "bad.replay: no events (expected lines like 'frame 10 key W down')");
}

TEST(ReplayParse, Capture) {
    Result<std::vector<ReplayEvent>> r = parse_replay("frame 3 capture w.png\n", "c.replay");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ(r->front().command, ReplayCommand::Capture);
    EXPECT_EQ(r->front().text, "w.png");
    expect_error("frame 1 capture w.bmp\n", "bad.replay:1: capture: expected a relative .png name inside --out, got 'w.bmp'");
}

TEST(ReplayParse, Mouse) {
    Result<std::vector<ReplayEvent>> r = parse_replay("frame 3 mouse 10 20.5 left ctrl\nframe 4 mouse 1 2\n", "m.replay");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ((*r)[0].command, ReplayCommand::Mouse);
    EXPECT_EQ((*r)[0].a, glm::vec3(10, 20.5f, 0));
    EXPECT_EQ((*r)[0].text, "left");
    EXPECT_EQ((*r)[0].mods, GLFW_MOD_CONTROL);
    EXPECT_EQ((*r)[1].text, "none");
    expect_error("frame 1 mouse 1 2 middle\n", "bad.replay:1: mouse: expected left, right, none or ctrl, got 'middle'");
    expect_error("frame 1 mouse 1\n", "bad.replay:1: mouse: expected y");
}

TEST(ReplayParse, Exposure) {
    Result<std::vector<ReplayEvent>> r =
        parse_replay("frame 1 exposure auto\nframe 2 exposure auto -1.5\nframe 3 exposure 2.25\nframe 4 exposure -3\n", "x.replay");
    ASSERT_TRUE(r) << r.error().message;
    ASSERT_EQ(r->size(), 4u);
    EXPECT_EQ((*r)[0].command, ReplayCommand::Exposure);
    EXPECT_TRUE((*r)[0].on);
    EXPECT_EQ((*r)[0].ev, 0.0f);
    EXPECT_TRUE((*r)[1].on);
    EXPECT_EQ((*r)[1].ev, -1.5f);
    EXPECT_FALSE((*r)[2].on);
    EXPECT_EQ((*r)[2].ev, 2.25f);
    EXPECT_EQ((*r)[3].ev, -3.0f);
    expect_error("frame 1 exposure bright\n", "bad.replay:1: exposure: expected 'auto' or an EV (a number), got 'bright'");
    expect_error("frame 1 exposure auto up\n", "bad.replay:1: exposure: expected a compensation in EV (a number), got 'up'");
    expect_error("frame 1 exposure 30\n", "bad.replay:1: exposure: 30 EV is outside -24..24");
    expect_error("frame 1 exposure 1 2\n", "bad.replay:1: exposure: unexpected '2'");
    expect_error("frame 1 exposure\n", "bad.replay:1: exposure: expected auto or an EV");
}

TEST(ReplayParse, KeyNames) {
    EXPECT_EQ(key_code("LeftBracket"), GLFW_KEY_LEFT_BRACKET);
    EXPECT_EQ(key_code("rightbracket"), GLFW_KEY_RIGHT_BRACKET);
    EXPECT_EQ(key_code("a"), GLFW_KEY_A);
    EXPECT_EQ(key_code("Z"), GLFW_KEY_Z);
    EXPECT_EQ(key_code("7"), GLFW_KEY_7);
    EXPECT_EQ(key_code("F1"), GLFW_KEY_F1);
    EXPECT_EQ(key_code("f12"), GLFW_KEY_F12);
    EXPECT_EQ(key_code("PageUp"), GLFW_KEY_PAGE_UP);
    EXPECT_EQ(key_code("tab"), GLFW_KEY_TAB);
    EXPECT_EQ(key_code("comma"), GLFW_KEY_COMMA);
    EXPECT_EQ(key_code("Period"), GLFW_KEY_PERIOD);
    EXPECT_FALSE(key_code("F13"));
    EXPECT_FALSE(key_code("F0"));
    EXPECT_EQ(key_code("F"), GLFW_KEY_F);
    EXPECT_FALSE(key_code(""));
}

// check_replay: what depends on the scene and the output folder, checked before any window opens (the
// CLI test ReplayCli.ScriptMistakesAreFoundBeforeAnyWindowOpens shows the order).
std::string check_error(const std::string& text, const std::string& scene_spec = "builtin:two-rooms",
                        const std::filesystem::path& out = "skelgi-out", bool force = false) {
    Result<std::vector<ReplayEvent>> r = parse_replay(text, "s.replay");
    EXPECT_TRUE(r) << (r ? "" : r.error().message);
    if (!r) return "";
    Result<Scene> scene = load_scene(scene_spec);
    EXPECT_TRUE(scene);
    if (!scene) return "";
    const Status s = check_replay(*r, "s.replay", {&*scene, out, {force, "skelgi-out"}});
    return s ? "" : s.error().message;
}

TEST(ReplayCheck, LightIndicesFollowAddsRemovesAndKeys) {
    // builtin:two-rooms has one light (the lamp).
    EXPECT_EQ(check_error("frame 1 light 0 move 1 0 0\n"), "");
    EXPECT_EQ(check_error("frame 1 wait-job\nframe 2 light 5 move 1 0 0\n"),
              "s.replay:2: light: no light 5 (there are 1 at this point of the script)");
    EXPECT_EQ(check_error("frame 1 light add\nframe 2 light 1 intensity 1 1 1\nframe 3 light 1 remove\nframe 4 select 1\n"),
              "s.replay:4: select: no light 1 (there are 1 at this point of the script)");
    EXPECT_EQ(check_error("frame 1 key L press\nframe 2 key Insert down\nframe 3 key Insert up\nframe 4 light 2 move 0 1 0\n"), "");
    EXPECT_EQ(check_error("frame 1 key Delete press\nframe 2 light 0 remove\n"),
              "s.replay:2: light: no light 0 (there are 0 at this point of the script)");
}

TEST(ReplayCheck, AreaLightsMoveAndTurnButKeepTheirRadiance) {
    const std::string scene = std::string(SKELGI_REPLAY_DIR) + "/../scenes/lamp-room.json";  // light 0: an area light
    EXPECT_EQ(check_error("frame 1 light 0 move 0 -0.1 0\nframe 2 light 0 turn 30 -15\n", scene), "");
    EXPECT_EQ(check_error("frame 1 light 0 intensity 1 1 1\n", scene),
              "s.replay:1: light 0: panel is an area light (its emissive mesh): it takes its radiance from its material");
    // An added light is a point light: it moves, and has nothing to turn.
    EXPECT_EQ(check_error("frame 1 light add\nframe 2 light 1 move 0 -0.1 0\nframe 3 light 1 turn 10 0\n", scene),
              "s.replay:3: light 1: added_1 is a point light: it shines the same every way, there is nothing to turn");
}

TEST(ReplayCheck, ASunTurnsButDoesNotMove) {
    EXPECT_EQ(check_error("frame 1 light 0 move 0 1 0\n", "builtin:atrium"),
              "s.replay:1: light 0: sun is a sun: it has no position (T and the arrow keys turn it)");
    EXPECT_EQ(check_error("frame 1 key T press\nframe 2 light 0 intensity 5 5 5\n", "builtin:atrium"), "");
    EXPECT_EQ(check_error("frame 1 light 0 turn 15 5\n", "builtin:atrium"), "");
}

TEST(ReplayCheck, DoorNeedsTwoRooms) {
    EXPECT_EQ(check_error("frame 3 door closed\n"), "");
    EXPECT_EQ(check_error("frame 1 wait-job\nframe 3 door closed\n", "builtin:cornell"),
              "s.replay:2: door: builtin:cornell has no door (builtin:two-rooms has one)");
}

TEST(ReplayCheck, AReferenceScreenshotNeedsAWaitReferenceAfterTheLastChange) {
    EXPECT_EQ(check_error("frame 1 view reference\nframe 2 wait-reference\nframe 3 screenshot r.png\n"), "");
    EXPECT_EQ(check_error("frame 1 view reference\nframe 3 screenshot r.png\n"),
              "s.replay:2: screenshot of the reference view: no wait-reference before it");
    EXPECT_EQ(check_error("frame 1 wait-reference\nframe 2 key 0 press\nframe 2 camera eye 0 1 0 target 1 1 0\n"
                          "frame 3 screenshot r.png\n"),
              "s.replay:4: screenshot of the reference view: no wait-reference after line 3 changed what it shows");
    // Held keys move the camera every frame: a wait in an earlier frame does not cover the screenshot.
    EXPECT_EQ(check_error("frame 1 view reference\nframe 1 key W down\nframe 2 wait-reference\nframe 3 screenshot r.png\n"),
              "s.replay:4: screenshot of the reference view: no wait-reference after line 2 changed what it shows");
    EXPECT_EQ(check_error("frame 1 view reference\nframe 1 key W down\nframe 2 wait-reference\nframe 2 screenshot r.png\n"), "");
    // Back in a rendered view (key 1), the screenshot needs no trace.
    EXPECT_EQ(check_error("frame 1 view reference\nframe 2 key 1 press\nframe 3 screenshot r.png\n"), "");
}

TEST(ReplayCheck, OutputFilesThatCannotBeWrittenNameTheirLine) {
    const std::filesystem::path out = std::filesystem::path(SKELGI_TEST_OUT) / "check_out";
    std::filesystem::create_directories(out);
    { std::ofstream(out / "old.png") << "x"; }
    EXPECT_EQ(check_error("frame 1 wait-job\nframe 2 screenshot old.png\n", "builtin:two-rooms", out),
              "s.replay:2: screenshot: " + (out / "old.png").string() + ": exists; pass --force to overwrite");
    EXPECT_EQ(check_error("frame 1 capture old.png\n", "builtin:two-rooms", out),
              "s.replay:1: capture: " + (out / "old.png").string() + ": exists; pass --force to overwrite");
    EXPECT_EQ(check_error("frame 1 screenshot new.png\nframe 2 capture new.png\n", "builtin:two-rooms", out),
              "s.replay:2: capture: " + (out / "new.png").string() + " is written at line 1 already; pass --force to overwrite");
    EXPECT_EQ(check_error("frame 1 screenshot old.png\nframe 2 screenshot old.png\n", "builtin:two-rooms", out, true), "");
    EXPECT_FALSE(std::filesystem::exists(out / "new.png")) << "the check wrote a file";
}

TEST(ReplayParse, ViewNamesAreAllListed) {
    expect_error("frame 1 view foo\n", "bad.replay:1: view: expected final, direct, albedo, normal, depth, indirect, "
                                        "irradiance, nodes, skeleton, direction or reference, got 'foo'");
    Result<std::vector<ReplayEvent>> r = parse_replay("frame 1 view reference\nframe 2 view Direction\n", "v.replay");
    ASSERT_TRUE(r) << r.error().message;
    EXPECT_EQ((*r)[1].text, "direction");
}

}  // namespace
}  // namespace skelgi::walkthrough
