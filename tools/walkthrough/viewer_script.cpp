// The walkthrough's replay: each frame's script events (replay.h) applied before the frame is drawn.
#include <chrono>

#include <GLFW/glfw3.h>
#include <fmt/core.h>

#include "tools/walkthrough/viewer_app.h"
#include "util/timing.h"

namespace skelgi::walkthrough {

namespace {

using Clock = std::chrono::steady_clock;
constexpr auto kWaitLimit = std::chrono::minutes(5);

}  // namespace

Status Walkthrough::apply_event(const ReplayEvent& e, const vk::FrameInput& in) {
    auto at = [&](const Status& s) -> Status {
        if (s) return s;
        return make_error(fmt::format("{}:{}: {}", options_.script_name, e.line, s.error().message));
    };
    switch (e.command) {
        case ReplayCommand::Key:
            if (e.action == KeyAction::Down) {
                script_keys_.insert(e.key);
                key_event(e.key, GLFW_PRESS, e.mods);
            } else if (e.action == KeyAction::Up) {
                script_keys_.erase(e.key);
            } else {
                key_event(e.key, GLFW_PRESS, e.mods);
            }
            return Ok{};
        case ReplayCommand::Camera: {
            Camera c;
            c.eye = e.a;
            c.target = e.b;
            c.fov_y_deg = e.fov_deg > 0.0f ? e.fov_deg : fly_.fov_y_deg;
            const float speed = fly_.speed;
            fly_ = vk::FlyCamera::from(c, {});
            fly_.speed = speed;
            return Ok{};
        }
        case ReplayCommand::Mouse:
            script_mouse_ = {true, e.a.x, e.a.y, e.text == "left", e.text == "right"};
            if (e.mods & GLFW_MOD_CONTROL) script_keys_.insert(GLFW_KEY_LEFT_CONTROL);
            else script_keys_.erase(GLFW_KEY_LEFT_CONTROL);
            return Ok{};
        case ReplayCommand::LightMove: return at(move_light(e.light, e.a));
        case ReplayCommand::Range:
            if (e.on) fit_pending_ = true;
            else set_range({e.a.x, e.a.y});
            return Ok{};
        case ReplayCommand::LightTurn: return at(turn_light(e.light, glm::radians(e.a.x), glm::radians(e.a.y)));
        case ReplayCommand::LightIntensity: return at(set_intensity(e.light, e.a));
        case ReplayCommand::LightAdd: add_light(); return Ok{};
        case ReplayCommand::LightRemove:
            if (e.light >= int(lights_.size())) return at(make_error(fmt::format("no light {}", e.light)));
            remove_light(e.light);
            return Ok{};
        case ReplayCommand::Select:
            if (e.light >= int(lights_.size())) return at(make_error(fmt::format("no light {}", e.light)));
            selected_ = e.light;
            return Ok{};
        case ReplayCommand::View: {
            if (e.text == "reference") {
                set_reference();
                return Ok{};
            }
            Result<vk::View> v = vk::parse_view(e.text);
            if (!v) return at(v.error());
            set_view(*v);
            return Ok{};
        }
        case ReplayCommand::Heuristic: set_heuristic(*parse_heuristic(e.text)); return Ok{};
        case ReplayCommand::Door: return at(set_door(e.text == "closed"));
        case ReplayCommand::WaitJob: {
            const Clock::time_point t0 = Clock::now();
            if (!job_->wait_settled(kWaitLimit))
                return at(make_error("wait-job: the skeleton job did not finish: " + job_->last_error()));
            if (Status s = sync_snapshot(); !s) return at(s);
            say(fmt::format("wait-job: generation {} after {:.0f} ms", snapshot_ ? snapshot_->generation : 0, ms_since(t0)));
            return Ok{};
        }
        case ReplayCommand::WaitReference: {
            if (in.minimised) return at(make_error("wait-reference: the window is minimised"));
            if (Status s = settle(); !s) return at(s);
            if (!reference_->wait(reference_key(in))) return at(make_error(reference_->status()));
            say("wait-reference: " + reference_->status());
            return Ok{};
        }
        case ReplayCommand::Screenshot:  // now, so that later events of the same frame do not show in it
            if (in.minimised) return at(make_error("screenshot: the window is minimised"));
            if (Status s = settle(); !s) return at(s);
            return at(screenshot(e.text, in));
        case ReplayCommand::Capture:
            pending_capture_ = e.text;
            capture_line_ = e.line;
            return Ok{};
        case ReplayCommand::Resize:
            if (!vk::resize_window(in.window, e.width, e.height))
                return at(make_error(fmt::format("resize: the window did not take {}x{}", e.width, e.height)));
            return Ok{};
        case ReplayCommand::Minimise: vk::minimise_window(in.window); return Ok{};
        case ReplayCommand::Restore: vk::restore_window(in.window); return Ok{};
        case ReplayCommand::Panel: ui_on_ = e.on; return Ok{};
        case ReplayCommand::Exposure:
            if (e.on) {
                compensation_ev_ = e.ev;
                set_auto_exposure(true);
            } else {
                set_fixed_exposure(e.ev);
            }
            return Ok{};
        case ReplayCommand::Quit: quit_ = true; return Ok{};
    }
    return Ok{};
}

Status Walkthrough::run_script(const vk::FrameInput& in) {
    while (next_event_ < options_.script.size() && options_.script[next_event_].frame <= in.tick && !quit_) {
        const ReplayEvent& e = options_.script[next_event_++];
        // Any event may change the image but a door edit (idle_seconds) and a key, which key_event judges.
        if (e.command != ReplayCommand::Door && e.command != ReplayCommand::Key) changed_ = true;
        if (Status s = apply_event(e, in); !s) return s;
    }
    return Ok{};
}

}  // namespace skelgi::walkthrough
