#include "tools/walkthrough/replay.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include <GLFW/glfw3.h>
#include <fmt/core.h>

#include "engine/vk/renderer.h"

namespace skelgi::walkthrough {

namespace {

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

class LineParser {
public:
    LineParser(const std::string& name, int line, std::vector<std::string> words)
        : name_(name), line_(line), words_(std::move(words)) {}

    Error error(const std::string& what) const { return Error{fmt::format("{}:{}: {}", name_, line_, what)}; }
    bool done() const { return at_ >= words_.size(); }
    std::optional<std::string> word() { return done() ? std::nullopt : std::optional(words_[at_++]); }
    Result<std::string> need(const char* what) {
        if (done()) return error(fmt::format("{}: expected {}", command_, what));
        return words_[at_++];
    }
    Result<double> number(const char* what) {
        Result<std::string> w = need(what);
        if (!w) return w.error();
        double v = 0.0;
        const char* end = w->data() + w->size();
        auto [p, ec] = std::from_chars(w->data(), end, v);
        if (ec != std::errc() || p != end || !std::isfinite(v))
            return error(fmt::format("{}: expected {} (a number), got '{}'", command_, what, *w));
        return v;
    }
    Result<long long> integer(const char* what, long long lo, long long hi) {
        Result<std::string> w = need(what);
        if (!w) return w.error();
        long long v = 0;
        const char* end = w->data() + w->size();
        auto [p, ec] = std::from_chars(w->data(), end, v);
        if (ec != std::errc() || p != end || v < lo || v > hi)
            return error(fmt::format("{}: expected {} (an integer {}..{}), got '{}'", command_, what, lo, hi, *w));
        return v;
    }
    Result<glm::vec3> vec3(const char* what) {
        glm::vec3 v;
        for (int i = 0; i < 3; ++i) {
            Result<double> x = number(what);
            if (!x) return x.error();
            v[i] = float(*x);
        }
        return v;
    }
    Status expect(const char* keyword) {
        Result<std::string> w = need(keyword);
        if (!w) return w.error();
        if (lower(*w) != keyword) return error(fmt::format("{}: expected '{}', got '{}'", command_, keyword, *w));
        return Ok{};
    }
    Status end() const {
        if (!done()) return error(fmt::format("{}: unexpected '{}'", command_, words_[at_]));
        return Ok{};
    }
    void set_command(std::string c) { command_ = std::move(c); }
    LineParser& operator--() {  // give the last word back
        if (at_ > 0) --at_;
        return *this;
    }

private:
    std::string name_;
    int line_;
    std::vector<std::string> words_;
    std::size_t at_ = 0;
    std::string command_ = "frame";
};

// "final, direct, ..., direction or reference": every name `view` accepts.
std::string view_names() {
    std::string out;
    for (vk::View v : vk::kAllViews) out += std::string(vk::view_name(v)) + ", ";
    out.resize(out.size() - 2);
    return out + " or reference";
}

Status parse_command(LineParser& p, ReplayEvent& e) {
    Result<std::string> cmd_word = p.need("a command");
    if (!cmd_word) return cmd_word.error();
    const std::string cmd = lower(*cmd_word);
    p.set_command(cmd);
    if (cmd == "key") {
        e.command = ReplayCommand::Key;
        Result<std::string> name = p.need("a key name");
        if (!name) return name.error();
        const std::optional<int> code = key_code(*name);
        if (!code) return p.error(fmt::format("key: unknown key '{}'", *name));
        e.key = *code;
        Result<std::string> action = p.need("down, up or press");
        if (!action) return action.error();
        const std::string a = lower(*action);
        if (a == "down") e.action = KeyAction::Down;
        else if (a == "up") e.action = KeyAction::Up;
        else if (a == "press") e.action = KeyAction::Press;
        else return p.error(fmt::format("key: expected down, up or press, got '{}'", *action));
        while (std::optional<std::string> m = p.word()) {
            const std::string mod = lower(*m);
            if (mod == "shift") e.mods |= GLFW_MOD_SHIFT;
            else if (mod == "ctrl") e.mods |= GLFW_MOD_CONTROL;
            else if (mod == "alt") e.mods |= GLFW_MOD_ALT;
            else return p.error(fmt::format("key: expected shift, ctrl or alt, got '{}'", *m));
        }
        return Ok{};
    }
    if (cmd == "camera") {
        e.command = ReplayCommand::Camera;
        if (Status s = p.expect("eye"); !s) return s;
        Result<glm::vec3> eye = p.vec3("eye x y z");
        if (!eye) return eye.error();
        if (Status s = p.expect("target"); !s) return s;
        Result<glm::vec3> target = p.vec3("target x y z");
        if (!target) return target.error();
        if (*eye == *target) return p.error("camera: eye and target are the same point");
        e.a = *eye;
        e.b = *target;
        if (!p.done()) {
            if (Status s = p.expect("fov"); !s) return s;
            Result<double> fov = p.number("fov degrees");
            if (!fov) return fov.error();
            if (!(*fov > 0.0 && *fov < 180.0)) return p.error("camera: fov must be in (0, 180) degrees");
            e.fov_deg = float(*fov);
        }
        return p.end();
    }
    if (cmd == "mouse") {
        e.command = ReplayCommand::Mouse;
        Result<double> x = p.number("x");
        if (!x) return x.error();
        Result<double> y = p.number("y");
        if (!y) return y.error();
        e.a = glm::vec3(float(*x), float(*y), 0.0f);
        e.text = "none";
        while (std::optional<std::string> w = p.word()) {
            const std::string v = lower(*w);
            if (v == "left" || v == "right" || v == "none") e.text = v;
            else if (v == "ctrl") e.mods |= GLFW_MOD_CONTROL;
            else return p.error(fmt::format("mouse: expected left, right, none or ctrl, got '{}'", *w));
        }
        return Ok{};
    }
    if (cmd == "light") {
        Result<std::string> first = p.need("an index or 'add'");
        if (!first) return first.error();
        if (lower(*first) == "add") {
            e.command = ReplayCommand::LightAdd;
            return p.end();
        }
        int index = 0;
        auto [ptr, ec] = std::from_chars(first->data(), first->data() + first->size(), index);
        if (ec != std::errc() || ptr != first->data() + first->size() || index < 0)
            return p.error(fmt::format("light: expected an index or 'add', got '{}'", *first));
        e.light = index;
        Result<std::string> what = p.need("move, turn, intensity or remove");
        if (!what) return what.error();
        const std::string w = lower(*what);
        if (w == "turn") {
            e.command = ReplayCommand::LightTurn;
            Result<double> yaw = p.number("yaw (degrees)");
            if (!yaw) return yaw.error();
            Result<double> pitch = p.number("pitch (degrees)");
            if (!pitch) return pitch.error();
            if (std::abs(*yaw) > 360.0 || std::abs(*pitch) > 360.0)
                return p.error("light: turn by at most 360 degrees a step");
            e.a = glm::vec3(float(*yaw), float(*pitch), 0.0f);
        } else if (w == "move" || w == "intensity") {
            e.command = w == "move" ? ReplayCommand::LightMove : ReplayCommand::LightIntensity;
            Result<glm::vec3> v = p.vec3(w == "move" ? "dx dy dz" : "r g b");
            if (!v) return v.error();
            if (e.command == ReplayCommand::LightIntensity && (v->x < 0 || v->y < 0 || v->z < 0))
                return p.error("light: intensity must not be negative");
            e.a = *v;
        } else if (w == "remove") {
            e.command = ReplayCommand::LightRemove;
        } else {
            return p.error(fmt::format("light: expected move, turn, intensity or remove, got '{}'", *what));
        }
        return p.end();
    }
    if (cmd == "select") {
        e.command = ReplayCommand::Select;
        Result<long long> i = p.integer("a light index", 0, 1 << 20);
        if (!i) return i.error();
        e.light = int(*i);
        return p.end();
    }
    if (cmd == "view" || cmd == "heuristic" || cmd == "door" || cmd == "screenshot" || cmd == "capture") {
        const bool file = cmd == "screenshot" || cmd == "capture";
        e.command = cmd == "view" ? ReplayCommand::View
                    : cmd == "heuristic" ? ReplayCommand::Heuristic
                    : cmd == "door" ? ReplayCommand::Door
                    : cmd == "capture" ? ReplayCommand::Capture : ReplayCommand::Screenshot;
        Result<std::string> w = p.need(file ? "a file name" : "a name");
        if (!w) return w.error();
        e.text = file ? *w : lower(*w);
        if (e.command == ReplayCommand::Door && e.text != "open" && e.text != "closed")
            return p.error(fmt::format("door: expected open or closed, got '{}'", *w));
        if (e.command == ReplayCommand::View && e.text != "reference" && !vk::parse_view(e.text))
            return p.error(fmt::format("view: expected {}, got '{}'", view_names(), *w));
        if (e.command == ReplayCommand::Heuristic && e.text != "backward" && e.text != "forward" && e.text != "reflective")
            return p.error(fmt::format("heuristic: expected backward, forward, reflective or transport, got '{}'", *w));
        if (file) {
            const std::filesystem::path f(e.text);
            if (f.is_absolute() || e.text.find("..") != std::string::npos || f.extension() != ".png")
                return p.error(fmt::format("{}: expected a relative .png name inside --out, got '{}'", cmd, e.text));
        }
        return p.end();
    }
    if (cmd == "resize") {
        e.command = ReplayCommand::Resize;
        Result<long long> w = p.integer("width", 1, 16384);
        if (!w) return w.error();
        Result<long long> h = p.integer("height", 1, 16384);
        if (!h) return h.error();
        e.width = int(*w);
        e.height = int(*h);
        return p.end();
    }
    if (cmd == "panel") {
        e.command = ReplayCommand::Panel;
        Result<std::string> w = p.need("on or off");
        if (!w) return w.error();
        if (lower(*w) != "on" && lower(*w) != "off") return p.error(fmt::format("panel: expected on or off, got '{}'", *w));
        e.on = lower(*w) == "on";
        return p.end();
    }
    if (cmd == "range") {
        e.command = ReplayCommand::Range;
        Result<std::string> w = p.need("'fit' or MIN MAX in W/m^2");
        if (!w) return w.error();
        e.on = lower(*w) == "fit";
        if (!e.on) {
            --p;
            Result<double> lo = p.number("MIN (W/m^2)");
            if (!lo) return lo.error();
            Result<double> hi = p.number("MAX (W/m^2)");
            if (!hi) return hi.error();
            if (!(*lo > 0.0) || !(*hi > *lo)) return p.error("range: expected 0 < MIN < MAX");
            e.a = glm::vec3(float(std::log10(*lo)), float(std::log10(*hi)), 0.0f);
        }
        return p.end();
    }
    if (cmd == "exposure") {
        e.command = ReplayCommand::Exposure;
        Result<std::string> w = p.need("auto or an EV");
        if (!w) return w.error();
        e.on = lower(*w) == "auto";
        if (!e.on) --p;  // the word is the EV
        if (!e.on || !p.done()) {
            Result<double> ev = p.number(e.on ? "a compensation in EV" : "'auto' or an EV");
            if (!ev) return ev.error();
            if (std::abs(*ev) > 24.0) return p.error(fmt::format("exposure: {} EV is outside -24..24", *ev));
            e.ev = float(*ev);
        }
        return p.end();
    }
    static const std::pair<const char*, ReplayCommand> bare[] = {
        {"wait-job", ReplayCommand::WaitJob}, {"wait-reference", ReplayCommand::WaitReference},
        {"minimise", ReplayCommand::Minimise}, {"minimize", ReplayCommand::Minimise},
        {"restore", ReplayCommand::Restore},   {"quit", ReplayCommand::Quit}};
    for (const auto& [word, command] : bare)
        if (cmd == word) {
            e.command = command;
            return p.end();
        }
    return p.error(fmt::format("unknown command '{}'", *cmd_word));
}

}  // namespace

std::optional<int> key_code(std::string_view name) {
    const std::string n = lower(name);
    if (n.size() == 1 && n[0] >= 'a' && n[0] <= 'z') return GLFW_KEY_A + (n[0] - 'a');
    if (n.size() == 1 && n[0] >= '0' && n[0] <= '9') return GLFW_KEY_0 + (n[0] - '0');
    if (n.size() >= 2 && n.size() <= 3 && n[0] == 'f') {
        int f = 0;
        auto [p, ec] = std::from_chars(n.data() + 1, n.data() + n.size(), f);
        if (ec == std::errc() && p == n.data() + n.size() && f >= 1 && f <= 12) return GLFW_KEY_F1 + f - 1;
    }
    static const std::pair<const char*, int> named[] = {
        {"tab", GLFW_KEY_TAB},          {"escape", GLFW_KEY_ESCAPE},     {"esc", GLFW_KEY_ESCAPE},
        {"enter", GLFW_KEY_ENTER},      {"space", GLFW_KEY_SPACE},       {"left", GLFW_KEY_LEFT},
        {"right", GLFW_KEY_RIGHT},      {"up", GLFW_KEY_UP},             {"down", GLFW_KEY_DOWN},
        {"pageup", GLFW_KEY_PAGE_UP},   {"pagedown", GLFW_KEY_PAGE_DOWN}, {"insert", GLFW_KEY_INSERT},
        {"delete", GLFW_KEY_DELETE},    {"backspace", GLFW_KEY_BACKSPACE}, {"home", GLFW_KEY_HOME},
        {"end", GLFW_KEY_END},          {"plus", GLFW_KEY_KP_ADD},       {"minus", GLFW_KEY_MINUS},
        {"equal", GLFW_KEY_EQUAL},      {"leftshift", GLFW_KEY_LEFT_SHIFT}, {"leftbracket", GLFW_KEY_LEFT_BRACKET},
        {"rightbracket", GLFW_KEY_RIGHT_BRACKET}, {"comma", GLFW_KEY_COMMA}, {"period", GLFW_KEY_PERIOD}};
    for (const auto& [word, code] : named)
        if (n == word) return code;
    return std::nullopt;
}

Result<std::vector<ReplayEvent>> parse_replay(std::string_view text, const std::string& name) {
    std::vector<ReplayEvent> events;
    std::istringstream in{std::string(text)};
    std::string raw;
    int line = 0;
    std::uint64_t last_frame = 0;
    while (std::getline(in, raw)) {
        ++line;
        if (const std::size_t hash = raw.find('#'); hash != std::string::npos) raw.resize(hash);
        std::istringstream words_in(raw);
        std::vector<std::string> words;
        for (std::string w; words_in >> w;) words.push_back(w);
        if (words.empty()) continue;
        LineParser p(name, line, words);
        if (Status s = p.expect("frame"); !s) return p.error(fmt::format("expected 'frame N <command>', got '{}'", words[0]));
        Result<long long> frame = p.integer("a frame number", 0, 100'000'000);
        if (!frame) return frame.error();
        if (std::uint64_t(*frame) < last_frame)
            return p.error(fmt::format("frame {} comes after frame {}: frames must not go back", *frame, last_frame));
        last_frame = std::uint64_t(*frame);
        ReplayEvent e;
        e.frame = last_frame;
        e.line = line;
        if (Status s = parse_command(p, e); !s) return s.error();
        events.push_back(std::move(e));
    }
    if (events.empty()) return Error{fmt::format("{}: no events (expected lines like 'frame 10 key W down')", name)};
    return events;
}

Result<std::vector<ReplayEvent>> load_replay(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return Error{fmt::format("{}: cannot read the script", path.string())};
    std::ostringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    if (text.size() > (std::size_t(16) << 20)) return Error{fmt::format("{}: script over 16 MiB", path.string())};
    return parse_replay(text, path.filename().string());
}

namespace {
// Whether check_writable lets an existing `file` be replaced (what a second write of it needs).
bool replaceable(const std::filesystem::path& file, const OutputPolicy& policy) {
    if (policy.force) return true;
    if (policy.default_folder.empty()) return false;
    std::error_code ec;
    const std::filesystem::path folder = std::filesystem::weakly_canonical(policy.default_folder, ec);
    return !ec && std::filesystem::weakly_canonical(file, ec).parent_path() == folder && !ec;
}
}  // namespace

bool scene_has_door(const Scene& scene) { return scene.source.rfind("builtin:two-rooms", 0) == 0; }

Status check_replay(const std::vector<ReplayEvent>& events, const std::string& name, const ReplayTarget& target) {
    struct ScriptLight {
        std::string name;
        bool area = false;
        bool sun = false;
        bool point = false;
    };
    std::vector<ScriptLight> lights;
    for (const Light& l : target.scene->lights)
        lights.push_back({l.name, l.type == LightType::Area, l.type == LightType::Directional, l.type == LightType::Point});
    int selected = 0;
    bool selection_known = true;  // a mouse click may select a light the check cannot predict
    const int views = int(std::size(vk::kAllViews)) + 1;  // + reference, the last; V cycles through them
    int view = 0;
    bool reference_ready = false;  // a wait-reference since the last change of what the reference shows
    int reference_changed_line = 0;
    std::map<int, int> held;       // keys held down (-> their line): each frame they move the camera or a light
    std::uint64_t frame = 0;
    std::map<std::filesystem::path, int> written;  // output file -> the line that writes it first
    const bool has_door = scene_has_door(*target.scene);

    for (const ReplayEvent& e : events) {
        auto fail = [&](const std::string& what) { return make_error(fmt::format("{}:{}: {}", name, e.line, what)); };
        auto changed = [&] {
            reference_ready = false;
            reference_changed_line = e.line;
        };
        if (e.frame != frame && !held.empty()) {
            reference_ready = false;
            reference_changed_line = 0;
            for (const auto& [key, line] : held) reference_changed_line = std::max(reference_changed_line, line);
        }
        frame = e.frame;
        auto check_index = [&](const char* command) -> Status {
            if (e.light >= 0 && e.light < int(lights.size())) return Ok{};
            return fail(fmt::format("{}: no light {} (there are {} at this point of the script)", command, e.light, lights.size()));
        };
        auto add = [&] {
            lights.push_back({fmt::format("added_{}", lights.size()), false, false, true});
            selected = int(lights.size()) - 1;
            selection_known = true;
            changed();
        };
        auto remove = [&](int index) {
            lights.erase(lights.begin() + index);
            selected = lights.empty() ? 0 : std::min(selected, int(lights.size()) - 1);
            changed();
        };
        switch (e.command) {
            case ReplayCommand::Key: {
                if (e.action == KeyAction::Up) {
                    held.erase(e.key);
                    break;
                }
                const bool shift = e.mods & GLFW_MOD_SHIFT;
                switch (e.key) {
                    case GLFW_KEY_L:
                    case GLFW_KEY_INSERT: add(); break;
                    case GLFW_KEY_DELETE:
                    case GLFW_KEY_BACKSPACE:
                        if (!lights.empty()) {
                            if (!selection_known) {
                                // Which light went is not known: from here on only the count is checked.
                                for (ScriptLight& l : lights) l.area = l.sun = l.point = false;
                            }
                            remove(selection_known ? selected : 0);
                        }
                        break;
                    case GLFW_KEY_TAB:
                        if (!lights.empty()) {
                            const int n = int(lights.size());
                            selected = ((selected + (shift ? -1 : 1)) % n + n) % n;
                        }
                        break;
                    case GLFW_KEY_V: view = ((view + (shift ? -1 : 1)) % views + views) % views; break;
                    case GLFW_KEY_0: view = views - 1; break;
                    case GLFW_KEY_O:
                    case GLFW_KEY_T:
                    case GLFW_KEY_EQUAL:
                    case GLFW_KEY_KP_ADD:
                    case GLFW_KEY_MINUS:
                    case GLFW_KEY_KP_SUBTRACT: changed(); break;
                    default:
                        if (e.key >= GLFW_KEY_1 && e.key <= GLFW_KEY_9) view = e.key - GLFW_KEY_1;
                        break;
                }
                if (e.action == KeyAction::Down) held[e.key] = e.line;
                break;
            }
            case ReplayCommand::Camera: changed(); break;
            case ReplayCommand::Mouse:
                changed();  // a drag turns the camera or moves a light; a click may select one
                if (e.text == "left") selection_known = false;
                break;
            case ReplayCommand::LightMove:
            case ReplayCommand::LightTurn:
            case ReplayCommand::LightIntensity:
                if (Status s = check_index("light"); !s) return s;
                if (e.command == ReplayCommand::LightIntensity && lights[std::size_t(e.light)].area)
                    return fail(fmt::format("light {}: {} is an area light (its emissive mesh): it takes its radiance "
                                            "from its material", e.light, lights[std::size_t(e.light)].name));
                if (e.command == ReplayCommand::LightTurn && lights[std::size_t(e.light)].point)
                    return fail(fmt::format("light {}: {} is a point light: it shines the same every way, there is "
                                            "nothing to turn", e.light, lights[std::size_t(e.light)].name));
                if (e.command == ReplayCommand::LightMove && lights[std::size_t(e.light)].sun)
                    return fail(fmt::format("light {}: {} is a sun: it has no position (T and the arrow keys turn it)", e.light,
                                            lights[std::size_t(e.light)].name));
                changed();
                break;
            case ReplayCommand::LightAdd: add(); break;
            case ReplayCommand::LightRemove:
                if (Status s = check_index("light"); !s) return s;
                remove(e.light);
                break;
            case ReplayCommand::Select:
                if (Status s = check_index("select"); !s) return s;
                selected = e.light;
                selection_known = true;
                break;
            case ReplayCommand::View:
                if (e.text == "reference") view = views - 1;
                else
                    for (int i = 0; i < views - 1; ++i)
                        if (e.text == vk::view_name(vk::kAllViews[i])) view = i;
                break;
            case ReplayCommand::Door:
                if (!has_door)
                    return fail(fmt::format("door: {} has no door (builtin:two-rooms has one)", target.scene->source));
                changed();
                break;
            case ReplayCommand::WaitReference: reference_ready = true; break;
            case ReplayCommand::Resize: changed(); break;
            case ReplayCommand::Screenshot:
            case ReplayCommand::Capture: {
                const bool screenshot = e.command == ReplayCommand::Screenshot;
                if (screenshot && view == views - 1 && !reference_ready)
                    return fail(reference_changed_line > 0
                                    ? fmt::format("screenshot of the reference view: no wait-reference after line {} "
                                                  "changed what it shows",
                                                  reference_changed_line)
                                    : std::string("screenshot of the reference view: no wait-reference before it"));
                const std::filesystem::path file = target.out / e.text;
                if (auto [it, first] = written.emplace(file, e.line); !first) {
                    if (!replaceable(file, target.policy))
                        return fail(fmt::format("{}: {} is written at line {} already; pass --force to overwrite",
                                                screenshot ? "screenshot" : "capture", file.string(), it->second));
                } else if (Status s = check_writable(file, target.policy); !s) {
                    return fail(fmt::format("{}: {}", screenshot ? "screenshot" : "capture", s.error().message));
                }
                break;
            }
            default: break;
        }
    }
    return Ok{};
}

}  // namespace skelgi::walkthrough
