// The walkthrough's on-screen panel (Dear ImGui, F1 toggles it) and the light markers drawn over the frame.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <fstream>

#include <imgui.h>
#include <fmt/core.h>

#include "tools/walkthrough/viewer_app.h"

namespace skelgi::walkthrough {

namespace {

double resident_mib() {  // this process's resident set, from /proc (0 where there is none)
    std::ifstream f("/proc/self/statm");
    std::size_t pages = 0, resident = 0;
    if (!(f >> pages >> resident)) return 0.0;
    return double(resident) * 4096.0 / (1024.0 * 1024.0);
}

// The panel: at most this share of the window's width; collapsed at first below this window size.
constexpr float kPanelWidth = 0.3f;
constexpr std::uint32_t kPanelOpenWidth = 1000, kPanelOpenHeight = 600;

const char* kHelp =
    "W/A/S/D, Q/E   fly (Shift: faster); drag: look\n"
    "Tab/Shift+Tab  select light\n"
    "arrows, PgUp/PgDn  move it (camera space); a sun: turn it\n"
    ", / .  Home/End  turn it (a spot, an area light, a sun)\n"
    "T / Shift+T    time of day: the sun one hour on / back\n"
    "Ctrl+left drag move it in the image plane\n"
    "L or Insert    add a point light ahead\n"
    "Delete         remove the selected light\n"
    "+ / -          its intensity x1.25 / /1.25\n"
    "O              open/close the door (two-rooms)\n"
    "1-9, V/Shift+V views (V reaches direction); 0 reference\n"
    "H              next heuristic\n"
    "[ / ]          exposure -/+ 0.5 EV; X auto on/off\n"
    "R              irradiance view: fit its range to the view\n"
    "P or F12       screenshot (Shift: the window, panel included)\n"
    "F1 panel; Esc quit";

}  // namespace

// The legend strip's numbers and unit over the irradiance view, where util/legend.h puts them in an
// offscreen image (the same layout, in the panel's font), in black.
void Walkthrough::draw_window_legend(const vk::FrameInput& in) const {
    const float rows = float(legend_strip_rows(in.height));
    const float size = std::clamp(rows * 0.7f, 10.0f, 28.0f);
    if (rows < size || in.height < legend_strip_rows(in.height)) return;
    ImFont* font = ImGui::GetFont();
    const auto width = [&](const std::string& s) { return font->CalcTextSizeA(size, FLT_MAX, 0.0f, s.c_str()).x; };
    const LegendLayout layout = legend_layout(in.width, range_, width, 2.0f);
    if (layout.unit.text.empty()) return;
    ImDrawList* draw = ImGui::GetBackgroundDrawList();
    const float y = float(in.height) - rows + 0.5f * (rows - size);
    const ImU32 black = IM_COL32(0, 0, 0, 255);
    draw->AddText(font, size, ImVec2(layout.unit.x, y), black, "W/m\u00b2");  // the font has Latin-1's superscript two
    for (const LegendText& t : layout.numbers) draw->AddText(font, size, ImVec2(t.x, y), black, t.text.c_str());
}

void Walkthrough::ui(const vk::FrameInput& in) {
    if (showing_irradiance()) draw_window_legend(in);
    if (!ui_on_) return;  // the legend alone (F1 hides the panel and the markers)
    // Light markers: a circle at each point or spot light and each area light's centre in view, the
    // selected one in yellow. On the
    // background list, under the panel: a marker the panel hides is not clickable either (clicks on the
    // panel go to the panel).
    Result<vk::CameraMatrices> m = vk::camera_matrices(fly_.camera(), float(in.width) / float(std::max(1u, in.height)),
                                                       drawn_scene_->bounds());
    if (m) {
        ImDrawList* draw = ImGui::GetBackgroundDrawList();
        for (std::size_t i = 0; i < lights_.size(); ++i) {
            const std::optional<glm::vec3> at = marker(lights_[i]);
            if (!at) continue;
            const std::optional<glm::vec2> w = vk::project_to_window(*m, *at, in.width, in.height);
            if (!w) continue;
            const ImVec2 p(w->x, w->y);
            const ImU32 colour = int(i) == selected_ ? IM_COL32(255, 230, 0, 255) : IM_COL32(255, 255, 255, 160);
            draw->AddCircle(p, int(i) == selected_ ? 9.0f : 6.0f, colour, 16, 2.0f);
            draw->AddText(ImVec2(p.x + 10.0f, p.y - 7.0f), colour, std::to_string(i).c_str());
        }
    }

    // The panel follows the window: text scaled with its height (1 at 720 rows), at most kPanelWidth of
    // its width and its height less a margin (so by default it covers under a third of the window), collapsed
    // to its title line when the window is small, and moved back inside the window after any resize.
    const float win_w = float(in.width), win_h = float(in.height);
    ImGui::GetIO().FontGlobalScale = std::clamp(win_h / 720.0f, 0.75f, 2.0f);
    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowCollapsed(in.width < kPanelOpenWidth || in.height < kPanelOpenHeight, ImGuiCond_FirstUseEver);
    // The title is the one-line summary a collapsed panel shows ("###" keeps the window's identity); the
    // panel is at least as wide as it (up to the window's width), collapsed or not.
    const std::string title = fmt::format("{}  {}  {:+.1f} EV{}  {:.1f} fps###skelgi",
                                          mode_ == Mode::Reference ? "reference" : vk::view_name(view_),
                                          heuristic_name(heuristic_), exposure_ev(), auto_exposure_ ? " auto" : "",
                                          ImGui::GetIO().Framerate);
    const ImGuiStyle& style = ImGui::GetStyle();
    const float title_w = ImGui::CalcTextSize(title.c_str(), nullptr, true).x + ImGui::GetFontSize() +
                          4.0f * style.FramePadding.x + 2.0f * style.WindowPadding.x;
    const ImVec2 max_size(std::max({1.0f, win_w * kPanelWidth, std::min(title_w, win_w)}), std::max(1.0f, win_h - 16.0f));
    ImGui::SetNextWindowSizeConstraints(ImVec2(std::min(title_w, max_size.x), 0), max_size);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin(title.c_str(), nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_HorizontalScrollbar);
    {
        const ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
        const ImVec2 inside(std::clamp(pos.x, 0.0f, std::max(0.0f, win_w - size.x)),
                            std::clamp(pos.y, 0.0f, std::max(0.0f, win_h - size.y)));
        if (inside.x != pos.x || inside.y != pos.y) ImGui::SetWindowPos(inside);
        panel_min_ = glm::vec2(inside.x, inside.y);
        panel_max_ = panel_min_ + glm::vec2(size.x, size.y);
    }
    if (ImGui::IsWindowCollapsed()) {
        ImGui::End();
        return;
    }
    ImGui::Text("%s  %ux%u  %.1f fps", options_.scene->source.c_str(), in.width, in.height, ImGui::GetIO().Framerate);
    ImGui::Text("view %s   heuristic %s", mode_ == Mode::Reference ? "reference" : vk::view_name(view_),
                std::string(heuristic_name(heuristic_)).c_str());
    if (mode_ == Mode::Reference)
        ImGui::TextWrapped("reference: path traced, %d spp at 1/%d size, cached per camera: %s%s", reference_->spp(),
                           reference_->downscale(), reference_->status().c_str(),
                           reference_image_ ? "" : " (showing the skeleton's irradiance meanwhile)");
    if (has_door_) ImGui::Text("door %s", door_closed_ ? "closed" : "open");
    if (showing_irradiance()) {
        // The range in decades of W/m^2; moving a slider fixes it (R fits it to this view again).
        ImGui::Text("irradiance range %s..%s W/m^2 (%s)", legend_number(std::pow(10.0, double(range_.min))).c_str(),
                    legend_number(std::pow(10.0, double(range_.max))).c_str(), range_auto_ ? "fitted" : "fixed");
        float lo = range_.min, hi = range_.max;
        const bool moved = ImGui::SliderFloat("low (log10 W/m^2)", &lo, -6.0f, 6.0f, "%.2f") |
                           ImGui::SliderFloat("high (log10 W/m^2)", &hi, -6.0f, 6.0f, "%.2f");
        if (moved && hi > lo + 0.05f) set_range({lo, hi});
        if (ImGui::Button("fit to this view (R)")) fit_pending_ = true;
    }

    // Exposure: the EV on screen; auto adapts to the frame's log-average luminance (as `skelgi render`
    // picks it), the slider then sets the compensation.
    ImGui::Text("exposure %+.2f EV (%s)", exposure_ev(), auto_exposure_ ? "auto" : "fixed");
    bool automatic = auto_exposure_;
    if (ImGui::Checkbox("auto exposure (X)", &automatic)) set_auto_exposure(automatic);
    if (auto_exposure_) {
        float c = compensation_ev_;
        if (ImGui::SliderFloat("compensation EV", &c, -8.0f, 8.0f, "%+.1f")) compensation_ev_ = c;
        ImGui::Text("frame log-average %+.2f EV (%.1f ms CPU)", measured_ev_, exposure_host_ms_);
    } else {
        float ev = fixed_ev_;
        if (ImGui::SliderFloat("EV", &ev, -16.0f, 16.0f, "%+.1f")) fixed_ev_ = ev;
    }

    if (ImGui::CollapsingHeader("GPU (ms, last frame)")) {
        double total = 0.0;
        for (const vk::PassTiming& p : timings_) {
            ImGui::Text("%-10s %7.2f", p.pass.c_str(), p.gpu_ms);
            total += p.gpu_ms;
        }
        ImGui::Text("%-10s %7.2f", "total", total);
        ImGui::Text("skeleton upload %.1f ms, renderer made in %.0f ms", last_swap_ms_, last_renderer_ms_);
    }

    if (ImGui::CollapsingHeader("Skeleton job")) {
        const bool idle = snapshot_ && snapshot_->ticket >= last_ticket_;
        const JobCounters c = job_->counters();
        const bool rebuilding = !snapshot_ || snapshot_->ticket < geometry_ticket_;
        ImGui::Text("%s   generation %llu (published %llu)", idle ? "idle" : rebuilding ? "rebuilding the skeleton" : "updating lights",
                    (unsigned long long)(snapshot_ ? snapshot_->generation : 0), (unsigned long long)job_->published_generation());
        ImGui::Text("requests %llu, batches %llu, rebuilds %llu", (unsigned long long)c.requests,
                    (unsigned long long)c.batches, (unsigned long long)c.rebuilds);
        ImGui::Text("edits built whole when idle %llu (%llu cancelled by newer requests)",
                    (unsigned long long)c.refinements, (unsigned long long)c.refinements_cancelled);
        if (snapshot_) {
            const SkeletonRebuild& r = snapshot_->skeleton->stats.rebuild;
            if (r.incremental)
                ImGui::Text("skeleton: an edit (%zu faces collapsed anew, %zu steps replayed)", r.live_faces, r.replayed);
            else
                ImGui::Text("skeleton: a whole build");
            const SnapshotTimings& t = snapshot_->timings;
            ImGui::Text("res %d: %zu nodes, %zu edges", options_.res, std::size_t(snapshot_->skeleton->graph.node_count()),
                        snapshot_->skeleton->graph.edges.size());
            const SkeletonTimings& b = snapshot_->skeleton->timings;
            ImGui::Text("skeleton build ms: %.1f (distance %.1f, opening %.1f,", b.total, b.distance, b.opening);
            ImGui::Text("  collapse %.1f, graph %.1f, mapping %.1f)", b.collapse, b.graph, b.mapping);
            ImGui::Text("last batch ms: voxelize %.1f skeleton %.1f reflectivity %.1f transport %.1f", t.voxelize,
                        t.skeleton, t.reflectivity, t.transport);
            ImGui::Text("  lights %.2f (%u tables, %u heuristic runs), total %.1f", t.lights, t.tables_built,
                        t.heuristics_run, t.total);
            if (!snapshot_->error.empty()) ImGui::TextWrapped("error: %s", snapshot_->error.c_str());
        } else {
            ImGui::Text("building the first skeleton (direct light only meanwhile)");
        }
        if (!latencies_.empty())
            ImGui::Text("last light edit -> indirect light: %.1f ms, %d frames", latencies_.back().ms, latencies_.back().frames);
        const std::size_t sk_bytes = snapshot_ ? snapshot_->skeleton->memory.skeleton + snapshot_->skeleton->memory.grid : 0;
        ImGui::Text("memory: process %.0f MiB, grid+skeleton %.1f MiB", resident_mib(), double(sk_bytes) / (1024.0 * 1024.0));
    }

    if (ImGui::CollapsingHeader("Lights", ImGuiTreeNodeFlags_DefaultOpen)) {
        for (std::size_t i = 0; i < lights_.size(); ++i) {
            const WalkLight& l = lights_[i];
            const SnapshotLight* s = snapshot_ ? snapshot_->light(l.id) : nullptr;
            const char* kind = l.light.type == LightType::Point  ? "point"
                               : l.light.type == LightType::Spot ? "spot"
                               : l.light.type == LightType::Area ? "area"
                                                                 : "sun";
            std::string line = fmt::format("{}{} {} {}", int(i) == selected_ ? "> " : "  ", i, l.light.name, kind);
            if (l.light.type == LightType::Directional) {
                const SunAngles a = sun_angles(l.light.direction);
                line += fmt::format(" elevation {:.1f} deg, azimuth {:.1f} deg, E {:.3g} W/m^2", glm::degrees(a.elevation),
                                    glm::degrees(a.azimuth),
                                    (l.light.intensity.x + l.light.intensity.y + l.light.intensity.z) / 3.0f);
            } else if (l.light.type == LightType::Area) {
                line += fmt::format(" centre {:.2f} {:.2f} {:.2f}", l.source.position.x, l.source.position.y, l.source.position.z);
                if (l.source.flat)
                    line += fmt::format(", facing {:.2f} {:.2f} {:.2f}", l.source.normal.x, l.source.normal.y, l.source.normal.z);
            } else
                line += fmt::format(" at {:.2f} {:.2f} {:.2f}, I {:.3g} W/sr", l.light.position.x, l.light.position.y,
                                    l.light.position.z, (l.light.intensity.x + l.light.intensity.y + l.light.intensity.z) / 3.0f);
            if (s)
                line += fmt::format("  [rev {}, {} tables, table {:.2f} ms, heuristic {:.2f} ms]", s->revision,
                                    s->table_builds, s->table_ms, s->heuristic_ms);
            ImGui::TextUnformatted(line.c_str());
            if (s && !s->error.empty()) ImGui::TextWrapped("    refused: %s", s->error.c_str());
        }
        if (lights_.empty()) ImGui::Text("no lights (L adds one)");
        if (selected_ < int(lights_.size()) && lights_[selected_].light.type == LightType::Directional) {
            // Time of day for the selected sun: its azimuth and elevation in degrees (set_sun clamps).
            const SunAngles a = sun_angles(lights_[selected_].light.direction);
            float azimuth = glm::degrees(a.azimuth), elevation = glm::degrees(a.elevation);
            const bool turned = ImGui::SliderFloat("sun azimuth", &azimuth, -180.0f, 180.0f, "%.1f deg") |
                                ImGui::SliderFloat("sun elevation", &elevation, -10.0f, 89.0f, "%.1f deg");
            if (turned)
                if (Status st = set_sun(selected_, {glm::radians(azimuth), glm::radians(elevation)}); !st)
                    say(st.error().message);
        }
    }
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
    if (ImGui::CollapsingHeader("Keys")) ImGui::TextUnformatted(kHelp);
    ImGui::End();
}

}  // namespace skelgi::walkthrough
