// The walkthrough behind `skelgi view` with a display (docs/walkthrough.md): a vk::ViewerApp that drives a
// SkeletonJob. The renderer draws with the last snapshot the job published and swaps when a newer
// generation appears; light moves and door edits are queued to the job and shown by the direct light at
// once (Renderer::set_lights), by the indirect light when the job catches up. The image never waits for
// the job (except for a script's explicit wait-job).
#pragma once
#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "engine/pipeline/skeleton_job.h"
#include "engine/scene/scene.h"
#include "engine/vk/renderer.h"
#include "engine/vk/viewer.h"
#include "util/legend.h"
#include "tools/walkthrough/replay.h"
#include "tools/walkthrough/viewer_reference.h"

namespace skelgi::walkthrough {

struct WalkthroughOptions {
    std::shared_ptr<const Scene> scene;
    int res = config::kDefaultDrawSkeletonRes;
    Heuristic heuristic = Heuristic::Backward;
    std::filesystem::path out = "skelgi-out";  // screenshots
    bool force = false;                        // replace existing screenshots outside skelgi-out
    std::vector<ReplayEvent> script;           // empty: interactive
    std::string script_name;
    int reference_spp = 16;
    int reference_downscale = 4;
    // The job's JobOptions::incremental_edits: a door or a rested emitter re-collapses only around the
    // change, and the job builds it whole once idle.
    bool incremental_edits = true;
    // The irradiance view's range (log10 W/m^2; --range); none: fitted to the view when it is entered.
    std::optional<Log10Range> range;
    int max_frames = 0;  // quit after this many drawn frames (0: until closed)  // the reference image is traced at 1/N of the window size per axis
};

// Where a sun stands, from its direction of travel: azimuth about +y (from +x towards +z) and elevation
// above the horizon, radians.
struct SunAngles {
    float azimuth = 0.0f, elevation = 0.0f;
};
SunAngles sun_angles(glm::vec3 direction);

class Walkthrough : public vk::ViewerApp {
public:
    explicit Walkthrough(WalkthroughOptions options);
    ~Walkthrough() override;

    Status start(vk::Context& ctx) override;
    void key_event(int key, int action, int mods) override;
    Status frame(const vk::FrameInput& in, vk::FrameSetup& out) override;
    void ui(const vk::FrameInput& in) override;  // viewer_panel.cpp
    void window_captured(std::uint32_t width, std::uint32_t height, std::vector<std::uint8_t> rgba) override;
    bool done() const override { return quit_ || (options_.max_frames > 0 && frames_ >= options_.max_frames); }
    void stop() override;
    void frame_finished() override;

    int screenshots_written() const { return screenshots_; }
    // Frame intervals (wall, ms, one per drawn frame after the first), light move -> indirect image
    // latencies (request to the frame that uploads the snapshot carrying it) and door -> indirect light
    // latencies (request to the end of the first frame drawn with the new skeleton): "skelgi view" prints
    // them after a replay.
    std::string stats() const;

private:
    struct WalkLight {
        Light light;
        LightSource source;
        LightId id = 0;
        // An area light moves as a rigid body: its mesh as loaded (`emitter`, centre `loaded_centre`,
        // facing `loaded_normal`), turned by `rotation` about that centre and carried to `source.position`.
        std::shared_ptr<const Mesh> emitter;
        glm::vec3 loaded_centre{0.0f};
        glm::dvec3 loaded_normal{0.0};
        glm::mat3 rotation{1.0f};
    };
    enum class Mode { Render, Reference };

    Status run_script(const vk::FrameInput& in);
    Status apply_event(const ReplayEvent& e, const vk::FrameInput& in);
    void held_keys(const vk::FrameInput& in, double dt);
    void mouse(const vk::FrameInput& in);
    int light_under(double x, double y, const vk::FrameInput& in) const;  // -1: none within 12 px
    Status sync_snapshot();
    double idle_seconds(const vk::FrameInput& in) const;  // frame pacing while the job rebuilds
    Status settle();
    Status make_renderer(std::shared_ptr<const Scene> geometry);
    Status screenshot(const std::filesystem::path& file, const vk::FrameInput& in);
    Status write_png(const std::filesystem::path& name, std::uint32_t width, std::uint32_t height,
                     const std::vector<std::uint8_t>& rgba);
    std::filesystem::path free_name(const char* prefix, const char* suffix);
    const ReferenceKey& reference_key(const vk::FrameInput& in);
    bool held(const vk::FrameInput& in, int key) const;

    // Actions (keys, script, panel).
    void select(int delta);
    Status move_light(int index, glm::vec3 offset);
    // Turns a light about its centre by `yaw` about +y and `pitch` about the camera's right axis (radians):
    // a spot's axis, an area light's emitter, a sun's azimuth and elevation; a point light has nothing to turn.
    Status turn_light(int index, float yaw, float pitch);
    // An area light's emitter at its pose: the renderer's mesh at once, the job's light; the geometry
    // (voxels, skeleton, the transport's emitter points) follows once the emitter has rested kEmitterSettle.
    Status pose_emitter(WalkLight& l);
    static void posed_emitter(const WalkLight& l, std::vector<glm::vec3>& positions, std::vector<glm::vec3>& normals);
    void rebuild_moved_emitters();
    // `scene` with every area light's emitter at its current pose (scenes share the loaded mesh indices).
    Scene posed(Scene scene) const;
    // Where a light's marker is drawn and picked: a point or spot light's position, an area light's centre.
    std::optional<glm::vec3> marker(const WalkLight& l) const;
    // A sun turns instead of moving: set_sun gives it these angles (elevation kept within [kSunLowest,
    // kSunHighest]), turn_sun changes its angles by these (radians).
    Status set_sun(int index, SunAngles angles);
    Status turn_sun(int index, float azimuth, float elevation);
    // A moved light (position or direction) goes to the job; the first edit not yet shown starts the
    // latency clock.
    void light_moved(const WalkLight& l);
    Status set_intensity(int index, glm::vec3 intensity);
    void add_light();
    void remove_light(int index);
    void cycle_view(int delta);
    void set_view(vk::View view);
    void set_reference();
    void set_heuristic(Heuristic h);
    // Exposure: automatic (the headless rule, auto_exposure_ev, adapted over time plus a compensation) or
    // fixed. step_exposure moves the compensation (auto) or the fixed EV (manual).
    void set_auto_exposure(bool on);
    void set_fixed_exposure(float ev);
    void step_exposure(float delta);
    void adapt_exposure(double dt);  // after a frame finished: its measured EV pulls the adapted one
    float exposure_ev() const;       // what this frame is drawn with
    Status set_door(bool closed);
    // The irradiance view's range, shared by the renderer's irradiance view and the reference view so the two
    // compare colour for colour. Automatic (the default without --range): fitted to the 2nd-98th percentile of
    // the renderer's irradiance for this view when an irradiance view is entered and on R, fixed in between
    // (a light move shows as a change of colour, not of scale); set_range fixes it.
    bool showing_irradiance() const { return mode_ == Mode::Reference || view_ == vk::View::Irradiance; }
    Status fit_range(const vk::FrameInput& in);
    void set_range(Log10Range r);
    void draw_window_legend(const vk::FrameInput& in) const;  // the strip's numbers over the window (viewer_panel.cpp)
    void say(std::string message);  // the panel's status line (and stdout in scripted runs)
    std::vector<Light> lights() const;

    WalkthroughOptions options_;
    vk::Context* ctx_ = nullptr;
    std::unique_ptr<SkeletonJob> job_;
    std::shared_ptr<const Scene> job_scene_;     // the geometry last sent to the job
    std::shared_ptr<const Scene> drawn_scene_;   // the renderer's geometry (area lights posed on top: posed())
    // Emitter moves: one not yet sent to the job as geometry (and when, in walkthrough time); the scenes
    // sent for emitter moves alone (their snapshots need no new renderer); a count for the reference's id.
    bool emitter_pending_ = false;
    double emitter_moved_at_ = 0.0;
    double walk_time_ = 0.0;  // seconds of frames (a script's advance by exactly kScriptDt each)
    std::vector<std::weak_ptr<const Scene>> emitter_scenes_;
    std::uint64_t pose_version_ = 0;
    std::unique_ptr<vk::Renderer> renderer_;
    std::shared_ptr<const SkeletonSnapshot> snapshot_;  // uploaded to renderer_
    Ticket last_ticket_ = 0;
    Ticket geometry_ticket_ = 0;  // the last geometry edit (the first scene, a door)
    std::vector<WalkLight> lights_;
    bool lights_dirty_ = false;
    int selected_ = 0;
    vk::FlyCamera fly_;
    vk::View view_ = vk::View::Final;
    Mode mode_ = Mode::Render;
    Heuristic heuristic_;
    bool door_closed_ = false;
    bool has_door_ = false;
    bool ui_on_ = true;
    bool auto_exposure_ = true;
    Log10Range range_;
    bool range_auto_ = true, range_fitted_ = false, fit_pending_ = false;
    float fixed_ev_ = 0.0f;          // manual
    float compensation_ev_ = 0.0f;   // auto: added to the adapted EV
    std::optional<float> adapted_ev_;  // auto: none until the first radiance frame was measured
    float measured_ev_ = 0.0f;       // the last frame's own auto_exposure_ev
    double exposure_host_ms_ = 0.0;  // CPU time of that measurement
    std::vector<double> exposure_gpu_ms_, exposure_cpu_ms_;  // per measured frame, for stats()
    bool quit_ = false;
    std::set<int> script_keys_;  // keys a script holds down
    struct ScriptMouse {
        bool active = false;
        double x = 0.0, y = 0.0;
        bool left = false, right = false;
    } script_mouse_;  // the cursor and buttons a script set (replaces the real ones once set)
    std::size_t next_event_ = 0;
    std::vector<std::filesystem::path> pending_screenshots_;
    std::filesystem::path pending_capture_, capture_in_flight_;  // window captures (panel included)
    int capture_line_ = 0;       // the script line of the capture in flight (0: a key's)
    std::string capture_error_;  // a capture that could not be written, returned by the next frame
    int screenshots_ = 0;
    int next_key_screenshot_ = 0;
    int frames_ = 0;  // drawn
    // Frame pacing: something to show since the last drawn frame (input, a snapshot, a light edit; a door edit
    // alone is not, its geometry waits for the snapshot), the size it was drawn at, the last tick asked for.
    bool changed_ = true;
    std::uint32_t drawn_width_ = 0, drawn_height_ = 0;
    std::optional<std::uint64_t> asked_tick_;
    std::chrono::steady_clock::time_point finished_at_{};  // the last drawn frame's GPU work ended
    std::string message_;
    bool dragging_ = false;
    bool panel_press_ = false;  // the held button went down on the panel: not a scene click or drag
    glm::vec2 panel_min_{0.0f}, panel_max_{0.0f};  // the panel's rectangle last frame (window pixels)
    double last_x_ = 0.0, last_y_ = 0.0;
    std::vector<vk::PassTiming> timings_;
    bool recorded_ = false;  // renderer_ recorded a frame (its timings are readable)
    double last_swap_ms_ = 0.0, last_renderer_ms_ = 0.0;
    std::vector<double> intervals_ms_;
    std::chrono::steady_clock::time_point last_frame_at_{};
    struct Latency {
        double ms = 0.0;
        int frames = 0;
    };
    std::vector<Latency> latencies_;
    // A geometry edit (a door, a moved emitter's rebuild), from the request until the first frame drawn
    // with its skeleton has finished on the GPU.
    struct GeometryEdit {
        Ticket ticket = 0;
        std::string what;      // "door closed", "door open", "emitter rebuilt"
        bool emitter = false;  // a moved emitter's rebuild (else a door)
        std::chrono::steady_clock::time_point at{};
        int frame = 0;        // frames_ at the request
        int shown_frame = -1; // the frame drawn with its snapshot (-1: not uploaded yet)
        double published_ms = 0.0, uploaded_ms = 0.0;  // since the request: the job's publish, the upload
        double skeleton_ms = 0.0, job_ms = 0.0;         // the snapshot's own timings (skeleton, total)
        double renderer_ms = 0.0, upload_ms = 0.0;      // renderer creation and skeleton upload
    };
    std::vector<GeometryEdit> geometry_edits_;  // not yet on screen
    std::vector<Latency> door_latencies_, emitter_latencies_;
    Ticket move_ticket_ = 0;  // the oldest light edit not yet shown by the indirect light (0: none)
    std::chrono::steady_clock::time_point move_at_{};
    int move_frame_ = 0;
    std::unique_ptr<BackgroundReference> reference_;
    std::shared_ptr<const std::vector<std::uint8_t>> reference_image_;  // shown this frame
    ReferenceKey reference_key_;  // the last one asked for
};

}  // namespace skelgi::walkthrough
