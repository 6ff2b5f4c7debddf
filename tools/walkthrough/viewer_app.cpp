#include "tools/walkthrough/viewer_app.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <GLFW/glfw3.h>
#include <fmt/core.h>
#include <glm/gtc/matrix_transform.hpp>

#include "engine/pipeline/scene_lights.h"
#include "reference/surface_rays.h"
#include "engine/vk/image_io.h"
#include "util/atomic_file.h"
#include "util/timing.h"

namespace skelgi::walkthrough {

namespace {

using Clock = std::chrono::steady_clock;

constexpr double kScriptDt = 1.0 / 30.0;  // a script's frames advance time by exactly this
constexpr float kIntensityStep = 1.25f;
// Automatic exposure follows the frame's log-average EV exponentially in log space with this time
// constant: a light that moves or flickers for a frame shifts the exposure by dt/tau of the change, and a
// lasting change is 95 % adapted after 3 tau.
constexpr double kExposureTau = 0.5;  // seconds
constexpr float kExposureStep = 0.5f;  // EV per [ or ] press
constexpr float kExposureLimit = 24.0f;  // the range auto_exposure_ev clamps to
// The sun: the arrow keys turn it at this rate; T steps it by an hour of azimuth (15 degrees about +y);
// its elevation stays between just below the horizon (dusk: no direct sun) and just short of the zenith.
constexpr float kSunTurnRate = 0.5f;                  // radians per second
constexpr float kSunHour = 0.2617994f;                // 15 degrees
constexpr float kSunLowest = -0.1745329f, kSunHighest = 1.5533430f;  // -10 and 89 degrees
// Frame pacing while the job rebuilds the skeleton (idle_seconds): an unchanged window is redrawn this
// often (its panel's job state and fps), and the job's publish is looked for this often.
constexpr double kRebuildRedraw = 1.0;  // seconds
constexpr double kIdleSlice = 0.005;    // seconds
// A moved area light's geometry (its voxels, the skeleton, the transport's emitter points) is rebuilt once
// the emitter has rested this long, so that a drag does not queue a rebuild per frame.
constexpr double kEmitterSettle = 0.5;  // seconds
// Spot lights and area lights turn at this rate under , and . (yaw) and Home and End (pitch).
constexpr float kTurnRate = 0.5f;  // radians per second

LightSource source_of(const Light& light) {  // point and spot lights need nothing but the light
    Scene one;
    one.lights = {light};
    return light_sources(one).front();
}

}  // namespace

Walkthrough::Walkthrough(WalkthroughOptions options) : options_(std::move(options)), heuristic_(options_.heuristic) {
    has_door_ = scene_has_door(*options_.scene);
    if (options_.range) set_range(*options_.range);
    door_closed_ = options_.scene->source == "builtin:two-rooms?door=closed";
}

Walkthrough::~Walkthrough() { stop(); }

void Walkthrough::stop() {
    reference_.reset();
    renderer_.reset();
    job_.reset();
}

std::vector<Light> Walkthrough::lights() const {
    std::vector<Light> out;
    for (const WalkLight& l : lights_) out.push_back(l.light);
    return out;
}

void Walkthrough::say(std::string message) {
    if (!options_.script.empty()) fmt::print("skelgi view: {}\n", message);
    message_ = std::move(message);
}

Status Walkthrough::start(vk::Context& ctx) {
    ctx_ = &ctx;
    const Scene& scene = *options_.scene;
    Camera start;
    if (!scene.cameras.empty()) start = scene.cameras.front();
    fly_ = vk::FlyCamera::from(start, scene.bounds());
    JobOptions jo;
    jo.res = options_.res;
    jo.heuristic.heuristic = heuristic_;
    jo.surface_rays = reference::make_surface_rays;  // for the transport mode
    jo.incremental_edits = options_.incremental_edits;
    job_ = std::make_unique<SkeletonJob>(jo);
    job_scene_ = options_.scene;
    geometry_ticket_ = last_ticket_ = job_->set_geometry({job_scene_, nullptr});
    const std::vector<LightSource> sources = light_sources(scene);
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const SkeletonJob::Added a = job_->add_light(sources[i]);
        WalkLight l;
        l.light = scene.lights[i];
        l.source = sources[i];
        l.id = a.id;
        if (l.light.type == LightType::Area && l.light.mesh < scene.meshes.size()) {
            l.emitter = std::make_shared<const Mesh>(scene.meshes[l.light.mesh]);
            l.loaded_centre = glm::vec3(sources[i].position);
            l.loaded_normal = sources[i].normal;
        }
        lights_.push_back(std::move(l));
        last_ticket_ = a.ticket;
    }
    reference_ = std::make_unique<BackgroundReference>(options_.reference_spp, options_.reference_downscale);
    return make_renderer(options_.scene);  // draws direct light until the first snapshot arrives
}

Status Walkthrough::make_renderer(std::shared_ptr<const Scene> geometry) {
    const Clock::time_point t0 = Clock::now();
    Scene s = posed(*geometry);  // an emitter moved since `geometry` was sent stays where it is now
    s.lights = lights();
    renderer_.reset();  // the viewer waited for the last frame: nothing of the old renderer is in use
    Result<std::unique_ptr<vk::Renderer>> r = vk::Renderer::create(*ctx_, s);
    if (!r) return make_error(geometry->source + ": " + r.error().message);
    renderer_ = std::move(r).value();
    drawn_scene_ = std::move(geometry);
    snapshot_.reset();
    recorded_ = false;
    lights_dirty_ = false;
    last_renderer_ms_ = ms_since(t0);
    return Ok{};
}

// The newest snapshot, if the job published one since the last upload. A door edit arrives with a new
// scene: the renderer is made again for that geometry (so direct and indirect light change together).
Status Walkthrough::sync_snapshot() {
    if (snapshot_ && job_->published_generation() == snapshot_->generation) return Ok{};
    std::shared_ptr<const SkeletonSnapshot> next = job_->latest();
    if (!next || (snapshot_ && next->generation == snapshot_->generation)) return Ok{};
    if (!next->error.empty()) say("skeleton job: " + next->error);
    bool new_geometry = next->scene != drawn_scene_;
    const auto same_owner = [&](const std::weak_ptr<const Scene>& w) { return !w.owner_before(next->scene) && !next->scene.owner_before(w); };
    if (new_geometry && std::any_of(emitter_scenes_.begin(), emitter_scenes_.end(), same_owner)) {
        drawn_scene_ = next->scene;  // only emitters moved: the renderer has drawn them at their pose already
        new_geometry = false;
    } else if (new_geometry) {
        if (Status s = make_renderer(next->scene); !s) return s;
    }
    const Clock::time_point t0 = Clock::now();
    std::vector<const NodeIrradiance*> values;
    for (const SnapshotLight& l : next->lights)
        if (l.indirect) values.push_back(l.indirect.get());
    // Same geometry and lookup as the uploaded snapshot (a light or heuristic change): only the node values.
    const bool lights_only = snapshot_ && !changes_between(snapshot_.get(), *next).geometry;
    if (Status s = lights_only ? renderer_->set_skeleton_lights(values)
                               : renderer_->set_skeleton(*next->grid, next->lookup_map(), next->lookup_graph(), values);
        !s)
        return s;
    last_swap_ms_ = ms_since(t0);
    if (!lights_only) range_fitted_ = false;  // new geometry (the first skeleton, a door): an automatic range refits
    if (!lights_only && !new_geometry && snapshot_ && snapshot_->skeleton->stats.rebuild.incremental &&
        !next->skeleton->stats.rebuild.incremental)
        say(fmt::format("skeleton job: the edited skeleton is replaced by a whole build of the same grid ({:.0f} ms "
                        "of skeleton)", next->timings.skeleton));
    snapshot_ = std::move(next);
    changed_ = true;
    if (move_ticket_ != 0 && snapshot_->ticket >= move_ticket_) {
        latencies_.push_back({std::chrono::duration<double, std::milli>(Clock::now() - move_at_).count(), frames_ - move_frame_});
        move_ticket_ = 0;
    }
    const Clock::time_point now = Clock::now();
    for (GeometryEdit& d : geometry_edits_)
        if (d.shown_frame < 0 && snapshot_->ticket >= d.ticket) {
            d.shown_frame = frames_;  // this tick's frame
            d.published_ms = std::chrono::duration<double, std::milli>(snapshot_->published_at - d.at).count();
            d.uploaded_ms = std::chrono::duration<double, std::milli>(now - d.at).count();
            d.skeleton_ms = snapshot_->timings.skeleton;
            d.job_ms = snapshot_->timings.total;
            d.renderer_ms = new_geometry ? last_renderer_ms_ : 0.0;
            d.upload_ms = last_swap_ms_;
        }
    return Ok{};
}

// The frame drawn with a geometry edit's snapshot is done: that edit's latency ends.
void Walkthrough::frame_finished() {
    const Clock::time_point now = Clock::now();
    finished_at_ = now;
    for (auto it = geometry_edits_.begin(); it != geometry_edits_.end();) {
        if (it->shown_frame < 0 || it->shown_frame >= frames_) {
            ++it;
            continue;
        }
        const double ms = std::chrono::duration<double, std::milli>(now - it->at).count();
        (it->emitter ? emitter_latencies_ : door_latencies_).push_back({ms, it->shown_frame - it->frame});
        std::string passes;  // that frame's GPU time per pass (the frame is this renderer's, and done)
        for (const vk::PassTiming& t : renderer_->read_timings()) passes += fmt::format(" {} {:.0f}", t.pass, t.gpu_ms);
        say(fmt::format("{}: the new indirect light is on screen {:.0f} ms and {} frames after the request (job "
                        "published at {:.0f} ms, its batch {:.0f} ms with {:.0f} ms of skeleton; uploaded at {:.0f} ms: "
                        "renderer {:.0f} ms, skeleton upload {:.0f} ms; frame done at {:.0f} ms, GPU ms:{})",
                        it->what, ms, it->shown_frame - it->frame, it->published_ms, it->job_ms,
                        it->skeleton_ms, it->uploaded_ms, it->renderer_ms, it->upload_ms, ms, passes));
        it = geometry_edits_.erase(it);
    }
}

// The newest snapshot and the current lights, in the renderer.
Status Walkthrough::settle() {
    if (Status s = sync_snapshot(); !s) return s;
    if (lights_dirty_) {
        if (Status s = renderer_->set_lights(lights()); !s) say(s.error().message);
        lights_dirty_ = false;
    }
    return Ok{};
}

bool Walkthrough::held(const vk::FrameInput& in, int key) const {
    if (script_keys_.count(key)) return true;
    return !in.ui_wants_keyboard && glfwGetKey(in.window, key) == GLFW_PRESS;
}

void Walkthrough::key_event(int key, int action, int mods) {
    if (action != GLFW_PRESS && action != GLFW_REPEAT) return;
    const bool shift = mods & GLFW_MOD_SHIFT;
    if (action == GLFW_REPEAT && key != GLFW_KEY_KP_ADD && key != GLFW_KEY_EQUAL && key != GLFW_KEY_MINUS &&
        key != GLFW_KEY_KP_SUBTRACT && key != GLFW_KEY_LEFT_BRACKET && key != GLFW_KEY_RIGHT_BRACKET)
        return;  // only the intensity and exposure keys repeat; movement keys are read as held every frame
    if (key != GLFW_KEY_O) changed_ = true;  // the door shows when its snapshot arrives (idle_seconds)
    switch (key) {
        case GLFW_KEY_ESCAPE: quit_ = true; break;
        case GLFW_KEY_F1: ui_on_ = !ui_on_; break;
        case GLFW_KEY_TAB: select(shift ? -1 : 1); break;
        case GLFW_KEY_INSERT:
        case GLFW_KEY_L: add_light(); break;
        case GLFW_KEY_DELETE:
        case GLFW_KEY_BACKSPACE: remove_light(selected_); break;
        case GLFW_KEY_KP_ADD:
        case GLFW_KEY_EQUAL:
            if (selected_ < int(lights_.size()))
                if (Status s = set_intensity(selected_, lights_[selected_].light.intensity * kIntensityStep); !s) say(s.error().message);
            break;
        case GLFW_KEY_MINUS:
        case GLFW_KEY_KP_SUBTRACT:
            if (selected_ < int(lights_.size()))
                if (Status s = set_intensity(selected_, lights_[selected_].light.intensity / kIntensityStep); !s) say(s.error().message);
            break;
        case GLFW_KEY_O:
            if (Status s = set_door(!door_closed_); !s) say(s.error().message);
            break;
        case GLFW_KEY_T: {  // the selected light if it is a sun, else the first sun
            int sun = selected_ < int(lights_.size()) && lights_[selected_].light.type == LightType::Directional ? selected_ : -1;
            for (int i = 0; sun < 0 && i < int(lights_.size()); ++i)
                if (lights_[i].light.type == LightType::Directional) sun = i;
            if (sun < 0) say("no sun in this scene (T turns one)");
            else if (Status s = turn_sun(sun, shift ? -kSunHour : kSunHour, 0.0f); !s) say(s.error().message);
            break;
        }
        case GLFW_KEY_H: {
            const Heuristic order[] = {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective,
                                       Heuristic::Transport};
            int i = 0;
            while (order[i] != heuristic_) ++i;
            set_heuristic(order[(i + 1) % 4]);
            break;
        }
        case GLFW_KEY_V: cycle_view(shift ? -1 : 1); break;
        case GLFW_KEY_RIGHT_BRACKET: step_exposure(kExposureStep); break;
        case GLFW_KEY_LEFT_BRACKET: step_exposure(-kExposureStep); break;
        case GLFW_KEY_X: set_auto_exposure(!auto_exposure_); break;
        case GLFW_KEY_0: set_reference(); break;
        case GLFW_KEY_R: fit_pending_ = true; break;
        case GLFW_KEY_F12:
        case GLFW_KEY_P:  // the first free name: never replaces an earlier screenshot
            if (shift) {
                pending_capture_ = free_name("window", "");
                capture_line_ = 0;
            }
            else pending_screenshots_.push_back(free_name("screenshot", mode_ == Mode::Reference ? "reference" : vk::view_name(view_)));
            break;
        default:
            if (key >= GLFW_KEY_1 && key <= GLFW_KEY_9 && key - GLFW_KEY_1 < int(std::size(vk::kAllViews)))
                set_view(vk::kAllViews[key - GLFW_KEY_1]);
            break;
    }
}

std::filesystem::path Walkthrough::free_name(const char* prefix, const char* suffix) {
    std::filesystem::path name;
    do {
        name = fmt::format("{}_{:03}{}{}.png", prefix, next_key_screenshot_++, *suffix ? "_" : "", suffix);
    } while (std::filesystem::exists(options_.out / name) && next_key_screenshot_ < 100000);
    return name;
}

void Walkthrough::select(int delta) {
    if (lights_.empty()) return say("no light to select (L adds one)");
    const int n = int(lights_.size());
    selected_ = ((selected_ + delta) % n + n) % n;
    say(fmt::format("selected light {} ({})", selected_, lights_[selected_].light.name));
}

Status Walkthrough::move_light(int index, glm::vec3 offset) {
    if (index < 0 || index >= int(lights_.size())) return make_error(fmt::format("no light {} (there are {})", index, lights_.size()));
    WalkLight& l = lights_[index];
    if (l.light.type == LightType::Directional)
        return make_error(l.light.name + ": a sun has no position; the arrow keys turn it and T steps the time of day");
    if (l.light.type == LightType::Area) {
        if (!l.emitter) return make_error(l.light.name + ": its emitting mesh does not exist");
        const glm::dvec3 was = l.source.position;
        l.source.position += glm::dvec3(offset);
        if (Status s = pose_emitter(l); !s) {
            l.source.position = was;
            return s;
        }
        return Ok{};
    }
    l.light.position += offset;
    l.source.position = glm::dvec3(l.light.position);
    light_moved(l);
    return Ok{};
}

Status Walkthrough::turn_light(int index, float yaw, float pitch) {
    if (index < 0 || index >= int(lights_.size())) return make_error(fmt::format("no light {} (there are {})", index, lights_.size()));
    WalkLight& l = lights_[index];
    if (l.light.type == LightType::Directional) return turn_sun(index, yaw, pitch);
    if (l.light.type == LightType::Point)
        return make_error(l.light.name + ": a point light shines the same every way; there is nothing to turn");
    const glm::mat3 turn = glm::mat3(glm::rotate(glm::mat4(1.0f), yaw, glm::vec3(0.0f, 1.0f, 0.0f)) *
                                     glm::rotate(glm::mat4(1.0f), pitch, fly_.right()));
    if (l.light.type == LightType::Spot) {
        l.light.direction = glm::normalize(turn * l.light.direction);
        l.source.spot_axis = glm::dvec3(l.light.direction);
        light_moved(l);
        return Ok{};
    }
    if (!l.emitter) return make_error(l.light.name + ": its emitting mesh does not exist");
    const glm::mat3 was = l.rotation;
    l.rotation = turn * l.rotation;
    if (Status s = pose_emitter(l); !s) {
        l.rotation = was;
        return s;
    }
    return Ok{};
}

// An area light's emitter at its pose: the loaded mesh turned about the loaded centre and carried to the
// current one (its triangles and uvs are the loaded ones).
void Walkthrough::posed_emitter(const WalkLight& l, std::vector<glm::vec3>& positions, std::vector<glm::vec3>& normals) {
    const Mesh& m = *l.emitter;
    const glm::vec3 centre(l.source.position);
    positions.resize(m.positions.size());
    normals.resize(m.normals.size());
    for (std::size_t v = 0; v < positions.size(); ++v) positions[v] = centre + l.rotation * (m.positions[v] - l.loaded_centre);
    for (std::size_t v = 0; v < normals.size(); ++v) normals[v] = glm::normalize(l.rotation * m.normals[v]);
}

Status Walkthrough::pose_emitter(WalkLight& l) {
    std::vector<glm::vec3> positions, normals;
    posed_emitter(l, positions, normals);
    if (Status s = renderer_->set_mesh_vertices(l.light.mesh, positions, normals); !s) return make_error(l.light.name + ": " + s.error().message);
    if (l.source.flat) l.source.normal = glm::normalize(glm::dmat3(l.rotation) * l.loaded_normal);
    ++pose_version_;
    emitter_pending_ = true;
    emitter_moved_at_ = walk_time_;
    light_moved(l);  // the job relights the current skeleton from the new centre and facing at once
    return Ok{};
}

Scene Walkthrough::posed(Scene scene) const {
    for (const WalkLight& l : lights_) {
        if (!l.emitter || l.light.mesh >= scene.meshes.size()) continue;
        Mesh& m = scene.meshes[l.light.mesh];
        if (m.positions.size() != l.emitter->positions.size() || m.normals.size() != l.emitter->normals.size())
            continue;  // not the mesh it was loaded with
        posed_emitter(l, m.positions, m.normals);
    }
    return scene;
}

// The emitters have rested: the job rebuilds the geometry with them where they are (like a door edit; the
// lights stay the job's, by id).
void Walkthrough::rebuild_moved_emitters() {
    emitter_pending_ = false;
    auto scene = std::make_shared<const Scene>(posed(*job_scene_));
    std::erase_if(emitter_scenes_, [](const std::weak_ptr<const Scene>& w) { return w.expired(); });
    emitter_scenes_.push_back(scene);
    job_scene_ = std::move(scene);
    geometry_ticket_ = last_ticket_ = job_->set_geometry({job_scene_, nullptr});
    geometry_edits_.push_back({geometry_ticket_, "emitter rebuilt", true, Clock::now(), frames_});
    say("emitter moved: rebuilding the skeleton around it (its light follows the emitter meanwhile)");
}

std::optional<glm::vec3> Walkthrough::marker(const WalkLight& l) const {
    if (l.light.type == LightType::Directional) return std::nullopt;
    if (l.light.type == LightType::Area) return l.emitter ? std::optional<glm::vec3>(glm::vec3(l.source.position)) : std::nullopt;
    return l.light.position;
}

// The renderer's irradiance view of this camera at the window's size with the range left to render()'s
// percentile rule (an extra offscreen frame, only when the range is fitted).
Status Walkthrough::fit_range(const vk::FrameInput& in) {
    fit_pending_ = false;
    range_fitted_ = true;
    vk::RenderSettings settings{in.width, in.height, vk::View::Irradiance, 0.0f};
    settings.irradiance_auto_range = true;
    Result<vk::RenderedImage> img = renderer_->render(fly_.camera(), settings);
    if (!img) return img.error();
    range_ = {img->irradiance_log10_min, img->irradiance_log10_max};
    changed_ = true;
    say(fmt::format("irradiance range {}..{} W/m^2 (2nd-98th percentile of this view{})",
                    legend_number(std::pow(10.0, double(range_.min))), legend_number(std::pow(10.0, double(range_.max))),
                    range_auto_ ? "; refitted on entering the view and on R" : "; R fits it again"));
    return Ok{};
}

void Walkthrough::set_range(Log10Range r) {
    range_ = r;
    range_auto_ = false;
    changed_ = true;
}

SunAngles sun_angles(glm::vec3 direction) {
    const glm::vec3 to_sun = -direction;
    return {std::atan2(to_sun.z, to_sun.x), std::asin(std::clamp(to_sun.y, -1.0f, 1.0f))};
}

Status Walkthrough::set_sun(int index, SunAngles angles) {
    if (index < 0 || index >= int(lights_.size())) return make_error(fmt::format("no light {} (there are {})", index, lights_.size()));
    WalkLight& l = lights_[index];
    if (l.light.type != LightType::Directional) return make_error(l.light.name + ": only a sun turns");
    const float az = angles.azimuth, el = std::clamp(angles.elevation, kSunLowest, kSunHighest);
    l.light.direction = -glm::vec3(std::cos(el) * std::cos(az), std::sin(el), std::cos(el) * std::sin(az));
    l.source.direction = glm::dvec3(l.light.direction);
    light_moved(l);
    return Ok{};
}

Status Walkthrough::turn_sun(int index, float azimuth, float elevation) {
    if (index < 0 || index >= int(lights_.size())) return make_error(fmt::format("no light {} (there are {})", index, lights_.size()));
    const SunAngles a = sun_angles(lights_[index].light.direction);
    return set_sun(index, {a.azimuth + azimuth, a.elevation + elevation});
}

void Walkthrough::light_moved(const WalkLight& l) {
    last_ticket_ = job_->update_light(l.id, l.source);
    lights_dirty_ = true;
    if (move_ticket_ == 0) {
        move_ticket_ = last_ticket_;
        move_at_ = Clock::now();
        move_frame_ = frames_;
    }
}

Status Walkthrough::set_intensity(int index, glm::vec3 intensity) {
    if (index < 0 || index >= int(lights_.size())) return make_error(fmt::format("no light {} (there are {})", index, lights_.size()));
    WalkLight& l = lights_[index];
    if (l.light.type == LightType::Area)
        return make_error(l.light.name + ": an area light's radiance is its material's emission (not editable here)");
    l.light.intensity = intensity;
    const bool sun = l.light.type == LightType::Directional;
    (sun ? l.source.irradiance : l.source.intensity) = glm::dvec3(intensity);
    last_ticket_ = job_->update_light(l.id, l.source);
    lights_dirty_ = true;
    say(fmt::format("light {} {} {:.3g} {:.3g} {:.3g} {}", index, sun ? "irradiance" : "intensity", intensity.x, intensity.y,
                    intensity.z, sun ? "W/m^2" : "W/sr"));
    return Ok{};
}

// A point light 15 % of the scene's diagonal in front of the camera, its power from the scene
// (added_light_power: as the first point light, else the flux of the brightest area light, else the scene's size).
void Walkthrough::add_light() {
    const Aabb b = options_.scene->bounds();
    const float reach = b.empty() ? 1.0f : float(0.15 * glm::length(glm::dvec3(b.max - b.min)));
    Light l;
    l.name = fmt::format("added_{}", lights_.size());
    l.type = LightType::Point;
    l.position = fly_.position + fly_.forward() * reach;
    std::vector<LightSource> sources;
    for (const WalkLight& w : lights_) sources.push_back(w.source);
    const AddedLightPower power = added_light_power(*options_.scene, sources);
    l.intensity = power.intensity;
    const LightSource src = source_of(l);
    const SkeletonJob::Added a = job_->add_light(src);
    last_ticket_ = a.ticket;
    WalkLight added;
    added.light = l;
    added.source = src;
    added.id = a.id;
    lights_.push_back(std::move(added));
    selected_ = int(lights_.size()) - 1;
    lights_dirty_ = true;
    say(fmt::format("added light {} at {:.2f} {:.2f} {:.2f}, {:.3g} W/sr ({})", selected_, l.position.x, l.position.y,
                    l.position.z, l.intensity.x, power.rule));
}

void Walkthrough::remove_light(int index) {
    if (index < 0 || index >= int(lights_.size())) return say(fmt::format("no light {} to remove", index));
    last_ticket_ = job_->remove_light(lights_[index].id);
    say(fmt::format("removed light {} ({})", index, lights_[index].light.name));
    lights_.erase(lights_.begin() + index);
    selected_ = lights_.empty() ? 0 : std::min(selected_, int(lights_.size()) - 1);
    lights_dirty_ = true;
}

void Walkthrough::set_view(vk::View view) {
    view_ = view;
    mode_ = Mode::Render;
    say(std::string("view ") + vk::view_name(view));
}

void Walkthrough::set_reference() {
    mode_ = Mode::Reference;
    say(fmt::format("view reference (path traced, {} spp at 1/{} size; cached per camera)", reference_->spp(),
                    reference_->downscale()));
}

void Walkthrough::cycle_view(int delta) {
    const int n = int(std::size(vk::kAllViews)) + 1;  // + reference
    int i = mode_ == Mode::Reference ? n - 1 : int(std::find(std::begin(vk::kAllViews), std::end(vk::kAllViews), view_) - std::begin(vk::kAllViews));
    i = ((i + delta) % n + n) % n;
    if (i == n - 1) set_reference();
    else set_view(vk::kAllViews[i]);
}

void Walkthrough::set_heuristic(Heuristic h) {
    heuristic_ = h;
    HeuristicChoice c;
    c.heuristic = h;
    last_ticket_ = job_->set_heuristic(c);
    say(std::string("heuristic ") + std::string(heuristic_name(h)));
}

Status Walkthrough::set_door(bool closed) {
    if (!has_door_) return make_error("this scene has no door (builtin:two-rooms has one)");
    if (closed == door_closed_) return Ok{};
    Result<Scene> s = load_scene(closed ? "builtin:two-rooms?door=closed" : "builtin:two-rooms");
    if (!s) return s.error();
    door_closed_ = closed;
    job_scene_ = std::make_shared<const Scene>(posed(std::move(s).value()));
    emitter_pending_ = false;
    geometry_ticket_ = last_ticket_ = job_->set_geometry({job_scene_, nullptr});  // the job keeps the lights by id
    geometry_edits_.push_back({geometry_ticket_, closed ? "door closed" : "door open", false, Clock::now(), frames_});
    say(closed ? "door closed (skeleton rebuilding)" : "door open (skeleton rebuilding)");
    return Ok{};
}

float Walkthrough::exposure_ev() const {
    if (!auto_exposure_) return fixed_ev_;
    return std::clamp(adapted_ev_.value_or(0.0f) + compensation_ev_, -kExposureLimit, kExposureLimit);
}

void Walkthrough::set_auto_exposure(bool on) {
    if (on == auto_exposure_) return;
    if (on) {
        // Start from the EV on screen (no jump), then adapt.
        adapted_ev_ = exposure_ev() - compensation_ev_;
    } else {
        fixed_ev_ = exposure_ev();  // keep what is on screen
    }
    auto_exposure_ = on;
    say(on ? fmt::format("exposure auto (compensation {:+.1f} EV)", compensation_ev_)
           : fmt::format("exposure fixed at {:+.2f} EV", fixed_ev_));
}

void Walkthrough::set_fixed_exposure(float ev) {
    auto_exposure_ = false;
    fixed_ev_ = std::clamp(ev, -kExposureLimit, kExposureLimit);
    say(fmt::format("exposure fixed at {:+.2f} EV", fixed_ev_));
}

void Walkthrough::step_exposure(float delta) {
    if (auto_exposure_) {
        compensation_ev_ = std::clamp(compensation_ev_ + delta, -kExposureLimit, kExposureLimit);
        say(fmt::format("exposure auto, compensation {:+.1f} EV", compensation_ev_));
    } else {
        set_fixed_exposure(fixed_ev_ + delta);
    }
}

void Walkthrough::adapt_exposure(double dt) {
    const std::optional<vk::ExposureMeasure> m = renderer_->measured_exposure();
    if (!m) return;
    measured_ev_ = m->ev;
    exposure_host_ms_ = m->host_ms;
    exposure_cpu_ms_.push_back(m->host_ms);
    if (!adapted_ev_) adapted_ev_ = m->ev;  // the first frame: no fade-in from 0 EV
    else *adapted_ev_ += float((m->ev - *adapted_ev_) * (1.0 - std::exp(-dt / kExposureTau)));
}

// Camera-space light moves: arrows along the camera's right and (horizontal) forward axes, PageUp/PageDown
// up and down; fly camera: W/A/S/D, Q/E, Shift faster.
void Walkthrough::held_keys(const vk::FrameInput& in, double dt) {
    const float boost = held(in, GLFW_KEY_LEFT_SHIFT) || held(in, GLFW_KEY_RIGHT_SHIFT) ? 4.0f : 1.0f;
    const glm::vec3 forward = fly_.forward(), right = fly_.right();
    glm::vec3 move(0.0f);
    if (held(in, GLFW_KEY_W)) move += forward;
    if (held(in, GLFW_KEY_S)) move -= forward;
    if (held(in, GLFW_KEY_D)) move += right;
    if (held(in, GLFW_KEY_A)) move -= right;
    if (held(in, GLFW_KEY_E)) move.y += 1.0f;
    if (held(in, GLFW_KEY_Q)) move.y -= 1.0f;
    if (glm::length(move) > 0.0f) {
        fly_.position += glm::normalize(move) * fly_.speed * boost * float(dt);
        changed_ = true;
    }

    const glm::vec3 flat_forward = glm::normalize(glm::vec3(forward.x, 0.0f, forward.z) + glm::vec3(1e-6f, 0, 0));
    glm::vec3 light(0.0f);
    if (held(in, GLFW_KEY_RIGHT)) light += right;
    if (held(in, GLFW_KEY_LEFT)) light -= right;
    if (held(in, GLFW_KEY_UP)) light += flat_forward;
    if (held(in, GLFW_KEY_DOWN)) light -= flat_forward;
    if (held(in, GLFW_KEY_PAGE_UP)) light.y += 1.0f;
    if (held(in, GLFW_KEY_PAGE_DOWN)) light.y -= 1.0f;
    if (selected_ < int(lights_.size()) && lights_[selected_].light.type == LightType::Directional) {
        // A sun turns: left/right its azimuth, up/down (and PgUp/PgDn) its elevation.
        const float az = (held(in, GLFW_KEY_RIGHT) ? 1.0f : 0.0f) - (held(in, GLFW_KEY_LEFT) ? 1.0f : 0.0f);
        const float el = (held(in, GLFW_KEY_UP) || held(in, GLFW_KEY_PAGE_UP) ? 1.0f : 0.0f) -
                         (held(in, GLFW_KEY_DOWN) || held(in, GLFW_KEY_PAGE_DOWN) ? 1.0f : 0.0f);
        if (az != 0.0f || el != 0.0f) {
            changed_ = true;
            if (Status s = turn_sun(selected_, az * kSunTurnRate * float(dt), el * kSunTurnRate * float(dt)); !s)
                say(s.error().message);
        }
        return;
    }
    if (glm::length(light) > 0.0f && !lights_.empty()) {
        changed_ = true;
        if (Status s = move_light(selected_, glm::normalize(light) * 0.5f * fly_.speed * boost * float(dt)); !s)
            say(s.error().message);
    }
    const float yaw = (held(in, GLFW_KEY_PERIOD) ? 1.0f : 0.0f) - (held(in, GLFW_KEY_COMMA) ? 1.0f : 0.0f);
    const float pitch = (held(in, GLFW_KEY_HOME) ? 1.0f : 0.0f) - (held(in, GLFW_KEY_END) ? 1.0f : 0.0f);
    if ((yaw != 0.0f || pitch != 0.0f) && !lights_.empty()) {
        changed_ = true;
        if (Status s = turn_light(selected_, yaw * kTurnRate * boost * float(dt), pitch * kTurnRate * boost * float(dt)); !s)
            say(s.error().message);
    }
}

// Drag with a mouse button to look; Ctrl + left drag moves the selected light in the camera's image plane
// (at the light's depth, so it follows the cursor).
int Walkthrough::light_under(double x, double y, const vk::FrameInput& in) const {
    Result<vk::CameraMatrices> m = vk::camera_matrices(fly_.camera(), float(in.width) / float(std::max(1u, in.height)),
                                                       drawn_scene_->bounds());
    if (!m) return -1;
    int best = -1;
    double best_d2 = 12.0 * 12.0;
    for (std::size_t i = 0; i < lights_.size(); ++i) {
        const std::optional<glm::vec3> at = marker(lights_[i]);
        if (!at) continue;
        const std::optional<glm::vec2> p = vk::project_to_window(*m, *at, in.width, in.height);
        if (!p) continue;
        const double d2 = (p->x - x) * (p->x - x) + (p->y - y) * (p->y - y);
        if (d2 <= best_d2) {
            best_d2 = d2;
            best = int(i);
        }
    }
    return best;
}

void Walkthrough::mouse(const vk::FrameInput& in) {
    // A press on the panel belongs to the panel until the buttons are released (the viewer already hides
    // the real mouse while ImGui wants it; this covers a script's cursor, which ImGui does not see).
    const bool any = in.mouse_left || in.mouse_right;
    if (any) changed_ = true;
    if (!any) panel_press_ = false;
    else if (!dragging_ && !panel_press_ && ui_on_ && in.mouse_x >= panel_min_.x && in.mouse_x < panel_max_.x &&
             in.mouse_y >= panel_min_.y && in.mouse_y < panel_max_.y)
        panel_press_ = true;
    if (panel_press_) {
        dragging_ = false;
        return;
    }
    const bool drag = in.mouse_left || in.mouse_right;
    const bool ctrl = held(in, GLFW_KEY_LEFT_CONTROL) || held(in, GLFW_KEY_RIGHT_CONTROL);
    if (in.mouse_left && !dragging_)  // a click on (within 12 px of) a light's marker selects it
        if (const int hit = light_under(in.mouse_x, in.mouse_y, in); hit >= 0 && hit != selected_) {
            selected_ = hit;
            say(fmt::format("selected light {} ({})", hit, lights_[hit].light.name));
        }
    if (drag && dragging_) {
        const float dx = float(in.mouse_x - last_x_), dy = float(in.mouse_y - last_y_);
        if (ctrl && in.mouse_left && selected_ < int(lights_.size()) && (dx != 0.0f || dy != 0.0f)) {
            const glm::vec3 f = fly_.forward(), r = fly_.right(), up = glm::cross(r, f);
            const float depth = std::max(0.05f, glm::dot(marker(lights_[selected_]).value_or(fly_.position) - fly_.position, f));
            const float per_px = 2.0f * depth * std::tan(glm::radians(fly_.fov_y_deg) * 0.5f) / float(std::max(1u, in.height));
            if (Status s = move_light(selected_, (r * dx - up * dy) * per_px); !s) say(s.error().message);
        } else if (!ctrl) {
            fly_.yaw += dx * 0.005f;
            fly_.pitch = std::clamp(fly_.pitch - dy * 0.005f, -1.5f, 1.5f);
        }
    }
    dragging_ = drag;
    last_x_ = in.mouse_x;
    last_y_ = in.mouse_y;
}

// The scene copy (with the current lights) is made only when the id changes, not every frame.
const ReferenceKey& Walkthrough::reference_key(const vk::FrameInput& in) {
    const Camera camera = fly_.camera();
    const std::vector<Light> current = lights();
    const std::string id = reference_id(camera, in.width, in.height, drawn_scene_.get(), current) +
                           fmt::format(" emitters {}", pose_version_);
    if (id != reference_key_.id) {
        auto traced = std::make_shared<Scene>(posed(*drawn_scene_));
        traced->lights = current;
        reference_key_ = {id, camera, in.width, in.height, std::move(traced), {}};
    }
    reference_key_.range = {range_.min, range_.max};
    return reference_key_;
}

Status Walkthrough::screenshot(const std::filesystem::path& name, const vk::FrameInput& in) {
    const std::filesystem::path file = options_.out / name;
    if (Status s = check_writable(file, {options_.force, "skelgi-out"}); !s) return s;
    std::vector<std::uint8_t> rgba;
    if (mode_ == Mode::Reference) {
        std::shared_ptr<const std::vector<std::uint8_t>> img = reference_->get(reference_key(in), true);
        if (!img) return make_error(fmt::format("{}: the reference image is not traced yet (wait-reference first)", file.string()));
        rgba = *img;
    } else {
        vk::RenderSettings settings{in.width, in.height, view_, exposure_ev()};
        settings.irradiance_log10_min = range_.min;
        settings.irradiance_log10_max = range_.max;
        Result<vk::RenderedImage> img = renderer_->render(fly_.camera(), settings);
        if (!img) return img.error();
        rgba = std::move(img->rgba8);
    }
    return write_png(name, in.width, in.height, rgba);
}

Status Walkthrough::write_png(const std::filesystem::path& name, std::uint32_t width, std::uint32_t height,
                              const std::vector<std::uint8_t>& rgba) {
    const std::filesystem::path file = options_.out / name;
    if (Status s = check_writable(file, {options_.force, "skelgi-out"}); !s) return s;
    Result<std::vector<unsigned char>> png = vk::encode_png(width, height, rgba);
    if (!png) return png.error();
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    if (Status s = write_file_atomic(file, *png); !s) return s;
    ++screenshots_;
    say(fmt::format("screenshot {}x{} -> {}", width, height, file.string()));
    return Ok{};
}

void Walkthrough::window_captured(std::uint32_t width, std::uint32_t height, std::vector<std::uint8_t> rgba) {
    if (Status s = write_png(capture_in_flight_, width, height, rgba); !s)
        capture_error_ = capture_line_ > 0 ? fmt::format("{}:{}: capture: {}", options_.script_name, capture_line_, s.error().message)
                                           : s.error().message;
    capture_in_flight_.clear();
}

Status Walkthrough::frame(const vk::FrameInput& in, vk::FrameSetup& out) {
    if (!capture_error_.empty()) {
        if (!options_.script.empty()) return make_error(capture_error_);
        say(capture_error_);
        capture_error_.clear();
    }
    // A script's time advances per tick: a tick asked for again after an idle one (idle_seconds) adds none.
    const double dt = options_.script.empty() ? in.dt : asked_tick_ == in.tick ? 0.0 : kScriptDt;
    asked_tick_ = in.tick;
    // The previous frame finished: its GPU times and its exposure are readable (before the script, so that
    // a screenshot of this frame uses this frame's exposure).
    if (recorded_ && !in.minimised) {
        timings_ = renderer_->read_timings();
        for (const vk::PassTiming& t : timings_)
            if (t.pass == "exposure") exposure_gpu_ms_.push_back(t.gpu_ms);
        adapt_exposure(dt);
        recorded_ = false;
    }
    if (!options_.script.empty())
        if (Status s = run_script(in); !s) return s;
    if (in.minimised) return Ok{};
    if (quit_ && pending_capture_.empty()) {  // Esc or quit: no last frame (on lavapipe one can take 0.3 s)
        out.idle = kIdleSlice;
        return Ok{};
    }
    walk_time_ += dt;
    held_keys(in, dt);
    if (script_mouse_.active) {
        vk::FrameInput scripted = in;
        scripted.mouse_x = script_mouse_.x;
        scripted.mouse_y = script_mouse_.y;
        scripted.mouse_left = script_mouse_.left;
        scripted.mouse_right = script_mouse_.right;
        mouse(scripted);
    } else {
        mouse(in);
    }
    if (emitter_pending_ && walk_time_ - emitter_moved_at_ >= kEmitterSettle) rebuild_moved_emitters();
    if (Status s = settle(); !s) return s;
    if (!showing_irradiance()) range_fitted_ = false;  // an automatic range is fitted again on coming back
    else if (fit_pending_ || (range_auto_ && !range_fitted_))
        if (Status s = fit_range(in); !s) {
            if (!options_.script.empty()) return s;
            say(s.error().message);
        }
    for (const std::filesystem::path& f : pending_screenshots_)
        if (Status s = screenshot(f, in); !s) {
            if (!options_.script.empty()) return s;
            say(s.error().message);
        }
    pending_screenshots_.clear();
    if (const double idle = idle_seconds(in); idle > 0.0) {
        out.idle = idle;
        return Ok{};
    }
    changed_ = false;
    drawn_width_ = in.width;
    drawn_height_ = in.height;

    out.renderer = renderer_.get();
    out.camera = fly_.camera();
    out.settings.view = mode_ == Mode::Reference ? vk::View::Irradiance : view_;
    out.settings.exposure_ev = exposure_ev();
    out.settings.measure_exposure = auto_exposure_;
    out.settings.irradiance_log10_min = range_.min;
    out.settings.irradiance_log10_max = range_.max;
    out.ui = ui_on_ || showing_irradiance();  // the legend's numbers are drawn with the panel's layer
    if (!pending_capture_.empty() && capture_in_flight_.empty()) {
        out.capture = true;
        capture_in_flight_ = std::move(pending_capture_);
        pending_capture_.clear();
    }
    reference_image_ = nullptr;
    if (mode_ == Mode::Reference) {
        reference_image_ = reference_->get(reference_key(in), true);
        out.image = reference_image_.get();  // until it is traced: the skeleton's irradiance view
    }
    recorded_ = !out.image;
    const Clock::time_point now = Clock::now();
    if (frames_ > 0) intervals_ms_.push_back(std::chrono::duration<double, std::milli>(now - last_frame_at_).count());
    last_frame_at_ = now;
    ++frames_;
    return Ok{};
}

// Frame pacing. While the job rebuilds the skeleton for a geometry edit (the door, the first scene), the
// window has nothing new to show until the snapshot arrives, and every frame drawn meanwhile takes CPU from
// the job: on lavapipe the rasterizer threads keep both cores busy and the nice-19 worker gets almost none
// (docs/walkthrough.md, "Frame pacing"). So a tick with no change is not drawn, except once per
// kRebuildRedraw; with input (keys, mouse buttons, a new size) frames are drawn, each after a pause as long
// as the last frame's GPU time, which leaves the job at least about half of the time (both pauses count
// from the end of the last frame). Returns how long the viewer may wait before asking again (0: draw now);
// the wait is sliced so that the job's publish is seen within kIdleSlice.
double Walkthrough::idle_seconds(const vk::FrameInput& in) const {
    // (A first geometry that failed leaves no snapshot, only the job's last_error: nothing to wait for.)
    const bool rebuilding = snapshot_ ? snapshot_->ticket < geometry_ticket_ : job_->last_error().empty();
    if (!rebuilding || frames_ == 0 || mode_ == Mode::Reference || !pending_capture_.empty() ||
        in.width != drawn_width_ || in.height != drawn_height_)
        return 0.0;
    const bool buttons = in.window && (glfwGetMouseButton(in.window, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS ||
                                       glfwGetMouseButton(in.window, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS);
    double gap = kRebuildRedraw;
    if (changed_ || buttons) {  // the panel's buttons included, which ImGui holds from the app
        gap = 0.0;
        for (const vk::PassTiming& t : timings_) gap += t.gpu_ms / 1000.0;
    }
    // From the end of the last frame: at 1280x720 on lavapipe a frame can take over a second by itself.
    const double since = std::chrono::duration<double>(Clock::now() - finished_at_).count();
    return since < gap ? std::min(kIdleSlice, gap - since) : 0.0;
}

std::string Walkthrough::stats() const {
    auto pct = [](std::vector<double> v, double q) {
        if (v.empty()) return 0.0;
        std::sort(v.begin(), v.end());
        return v[std::min(v.size() - 1, std::size_t(q * double(v.size() - 1) + 0.5))];  // nearest rank
    };
    std::vector<double> ms, frames, door_ms, door_frames, emitter_ms;
    for (const Latency& l : latencies_) {
        ms.push_back(l.ms);
        frames.push_back(double(l.frames));
    }
    for (const Latency& l : door_latencies_) {
        door_ms.push_back(l.ms);
        door_frames.push_back(double(l.frames));
    }
    for (const Latency& l : emitter_latencies_) emitter_ms.push_back(l.ms);
    std::size_t doors_pending = 0;
    for (const GeometryEdit& e : geometry_edits_) doors_pending += e.emitter ? 0 : 1;
    return fmt::format("{} frames drawn, frame interval p50 {:.2f} ms p99 {:.2f} ms; {} light moves shown by the indirect "
                       "light after p50 {:.2f} ms / {:.0f} frames (max {:.2f} ms / {:.0f} frames); {} door edits shown by "
                       "the indirect light after p50 {:.2f} ms / {:.0f} frames (max {:.2f} ms / {:.0f} frames), {} not "
                       "shown; {} emitter rebuilds shown after p50 {:.2f} ms (max {:.2f} ms), {} not shown; automatic exposure measured {} frames: HDR copy p50 {:.2f} ms GPU, log-average p50 "
                       "{:.2f} ms CPU",
                       frames_, pct(intervals_ms_, 0.5), pct(intervals_ms_, 0.99), latencies_.size(), pct(ms, 0.5),
                       pct(frames, 0.5), pct(ms, 1.0), pct(frames, 1.0), door_latencies_.size(), pct(door_ms, 0.5),
                       pct(door_frames, 0.5), pct(door_ms, 1.0), pct(door_frames, 1.0), doors_pending,
                       emitter_latencies_.size(), pct(emitter_ms, 0.5), pct(emitter_ms, 1.0), geometry_edits_.size() - doors_pending,
                       exposure_cpu_ms_.size(), pct(exposure_gpu_ms_, 0.5), pct(exposure_cpu_ms_, 0.5));
}

}  // namespace skelgi::walkthrough
