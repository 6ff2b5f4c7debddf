// `skelgi view --script FILE`: timed input events replayed frame by frame, so that a test can drive the
// walkthrough deterministically (docs/walkthrough.md lists the commands). One event per line:
//
//   frame N <command> [arguments]      # N: the viewer's frame counter (minimised frames count too)
//
// Frames never go back; several events may share a frame and run in file order. `#` starts a comment.
#pragma once
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"
#include "util/atomic_file.h"
#include "util/result.h"

namespace skelgi::walkthrough {

enum class ReplayCommand {
    Key,             // key NAME down|up|press [shift] [ctrl] [alt]
    Camera,          // camera eye X Y Z target X Y Z [fov DEG]
    Mouse,           // mouse X Y [left|right|none] [ctrl]   (cursor in window pixels, buttons held from now on)
    LightMove,       // light I move DX DY DZ        (world units; I: the viewer's light index, 0-based)
    LightTurn,       // light I turn YAW PITCH       (degrees: about +y, and about the camera's right axis)
    LightIntensity,  // light I intensity R G B      (W/sr; point and spot lights)
    LightAdd,        // light add                    (a point light in front of the camera, as the key does)
    LightRemove,     // light I remove
    Select,          // select I
    View,            // view NAME   (final, direct, ..., reference)
    Heuristic,       // heuristic backward|forward|reflective|transport
    Door,            // door open|closed              (builtin:two-rooms)
    WaitJob,         // wait-job: block until the skeleton job has published every request made so far and
                     // the whole build owed for an incremental edit
    WaitReference,   // wait-reference: block until the reference image for this camera is done
    Screenshot,      // screenshot FILE.png          (relative to --out; the renderer's image, no panel)
    Capture,         // capture FILE.png             (the presented window, panel included, after this frame)
    Resize,          // resize W H
    Minimise,        // minimise
    Restore,         // restore
    Panel,           // panel on|off
    Exposure,        // exposure auto [COMPENSATION_EV] | exposure EV   (automatic, or fixed at EV)
    Range,           // range MIN MAX | range fit    (the irradiance view's range in W/m^2, or fitted as R does)
    Quit,            // quit
};

enum class KeyAction { Down, Up, Press };

struct ReplayEvent {
    std::uint64_t frame = 0;
    int line = 0;  // 1-based line in the script, for messages
    ReplayCommand command = ReplayCommand::Quit;
    int key = 0;  // GLFW key code
    KeyAction action = KeyAction::Press;
    int mods = 0;  // GLFW modifier bits
    int light = -1;
    glm::vec3 a{0.0f}, b{0.0f};  // camera eye/target, light offset/intensity
    float fov_deg = 0.0f;       // 0: keep the current one
    int width = 0, height = 0;
    std::string text;  // view, heuristic, door state, screenshot file
    bool on = true;    // panel; exposure: auto
    float ev = 0.0f;   // exposure: the compensation (auto) or the fixed EV
};

// Errors name the script and line: "walk.replay:12: light: expected an index, got 'x'".
Result<std::vector<ReplayEvent>> parse_replay(std::string_view text, const std::string& name);
Result<std::vector<ReplayEvent>> load_replay(const std::filesystem::path& path);

// The scenes with a door the walkthrough can open and close (builtin:two-rooms and its ?door= variants).
bool scene_has_door(const Scene& scene);

// What a script is checked against before any window opens.
struct ReplayTarget {
    const Scene* scene = nullptr;   // its lights (index, name, area or not) and whether it has a door
    std::filesystem::path out;      // --out: where screenshots and captures go
    OutputPolicy policy;            // --force and the default folder
};
// Replays the script's effect on the light list, the selection and the view without a window and checks
// what depends on the scene and the output folder: light indices (added and removed lights counted,
// the L/Insert and Delete/Backspace keys included), intensity changes of area lights, moves of suns, turns
// of point lights, `door` on
// a scene without one, a screenshot in the reference view with no `wait-reference` after the last change of
// camera, lights, door or size, and output files that exist or that the script writes twice where they may
// not be replaced. Errors name the script and line like parse_replay's.
Status check_replay(const std::vector<ReplayEvent>& events, const std::string& name, const ReplayTarget& target);

// GLFW key code for a name in scripts (A-Z, 0-9, F1-F12, Tab, Escape, Enter, Space, Left, Right, Up, Down,
// PageUp, PageDown, Insert, Delete, Backspace, Home, End, Plus, Minus, Equal, LeftBracket, RightBracket,
// Comma, Period).
std::optional<int> key_code(std::string_view name);

}  // namespace skelgi::walkthrough
