// The walkthrough's on-screen panel (Dear ImGui, F1 toggles it) and the light markers drawn over the frame.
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

const char* kHelp =
    "W/A/S/D, Q/E   fly (Shift: faster); drag: look\n"
    "Tab/Shift+Tab  select light\n"
    "arrows, PgUp/PgDn  move it (camera space)\n"
    "Ctrl+left drag move it in the image plane\n"
    "L or Insert    add a point light ahead\n"
    "Delete         remove the selected light\n"
    "+ / -          its intensity x1.25 / /1.25\n"
    "O              open/close the door (two-rooms)\n"
    "1-9, V/Shift+V views (V reaches direction); 0 reference\n"
    "H              next heuristic\n"
    "P or F12       screenshot (Shift: the window, panel included)\n"
    "F1 panel; Esc quit";

}  // namespace

void Walkthrough::ui(const vk::FrameInput& in) {
    // Light markers: a circle at each point or spot light in view, the selected one in yellow.
    Result<vk::CameraMatrices> m = vk::camera_matrices(fly_.camera(), float(in.width) / float(std::max(1u, in.height)),
                                                       drawn_scene_->bounds());
    if (m) {
        ImDrawList* draw = ImGui::GetForegroundDrawList();
        for (std::size_t i = 0; i < lights_.size(); ++i) {
            const Light& l = lights_[i].light;
            if (l.type == LightType::Area) continue;
            const std::optional<glm::vec2> w = vk::project_to_window(*m, l.position, in.width, in.height);
            if (!w) continue;
            const ImVec2 p(w->x, w->y);
            const ImU32 colour = int(i) == selected_ ? IM_COL32(255, 230, 0, 255) : IM_COL32(255, 255, 255, 160);
            draw->AddCircle(p, int(i) == selected_ ? 9.0f : 6.0f, colour, 16, 2.0f);
            draw->AddText(ImVec2(p.x + 10.0f, p.y - 7.0f), colour, std::to_string(i).c_str());
        }
    }

    ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowBgAlpha(0.75f);
    ImGui::Begin("skelgi", nullptr, ImGuiWindowFlags_AlwaysAutoResize);
    ImGui::Text("%s  %ux%u  %.1f fps", options_.scene->source.c_str(), in.width, in.height, ImGui::GetIO().Framerate);
    ImGui::Text("view %s   heuristic %s", mode_ == Mode::Reference ? "reference" : vk::view_name(view_),
                std::string(heuristic_name(heuristic_)).c_str());
    if (mode_ == Mode::Reference)
        ImGui::TextWrapped("reference: path traced, %d spp at 1/%d size, cached per camera: %s%s", reference_->spp(),
                           reference_->downscale(), reference_->status().c_str(),
                           reference_image_ ? "" : " (showing the skeleton's irradiance meanwhile)");
    if (has_door_) ImGui::Text("door %s", door_closed_ ? "closed" : "open");

    if (ImGui::CollapsingHeader("GPU (ms, last frame)", ImGuiTreeNodeFlags_DefaultOpen)) {
        double total = 0.0;
        for (const vk::PassTiming& p : timings_) {
            ImGui::Text("%-10s %7.2f", p.pass.c_str(), p.gpu_ms);
            total += p.gpu_ms;
        }
        ImGui::Text("%-10s %7.2f", "total", total);
        ImGui::Text("skeleton upload %.1f ms, renderer made in %.0f ms", last_swap_ms_, last_renderer_ms_);
    }

    if (ImGui::CollapsingHeader("Skeleton job", ImGuiTreeNodeFlags_DefaultOpen)) {
        const bool idle = snapshot_ && snapshot_->ticket >= last_ticket_;
        const JobCounters c = job_->counters();
        const bool rebuilding = !snapshot_ || snapshot_->ticket < geometry_ticket_;
        ImGui::Text("%s   generation %llu (published %llu)", idle ? "idle" : rebuilding ? "rebuilding the skeleton" : "updating lights",
                    (unsigned long long)(snapshot_ ? snapshot_->generation : 0), (unsigned long long)job_->published_generation());
        ImGui::Text("requests %llu, batches %llu, rebuilds %llu", (unsigned long long)c.requests,
                    (unsigned long long)c.batches, (unsigned long long)c.rebuilds);
        if (snapshot_) {
            const SnapshotTimings& t = snapshot_->timings;
            ImGui::Text("res %d: %zu nodes, %zu edges", options_.res, std::size_t(snapshot_->skeleton->graph.node_count()),
                        snapshot_->skeleton->graph.edges.size());
            const SkeletonTimings& b = snapshot_->skeleton->timings;
            ImGui::Text("skeleton build ms: %.1f (distance %.1f, opening %.1f,", b.total, b.distance, b.opening);
            ImGui::Text("  collapse %.1f, graph %.1f, mapping %.1f)", b.collapse, b.graph, b.mapping);
            ImGui::Text("last batch ms: voxelize %.1f skeleton %.1f reflectivity %.1f", t.voxelize, t.skeleton, t.reflectivity);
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
            const char* kind = l.light.type == LightType::Point ? "point" : l.light.type == LightType::Spot ? "spot" : "area";
            std::string line = fmt::format("{}{} {} {}", int(i) == selected_ ? "> " : "  ", i, l.light.name, kind);
            if (l.light.type != LightType::Area)
                line += fmt::format(" at {:.2f} {:.2f} {:.2f}, I {:.3g} W/sr", l.light.position.x, l.light.position.y,
                                    l.light.position.z, (l.light.intensity.x + l.light.intensity.y + l.light.intensity.z) / 3.0f);
            if (s)
                line += fmt::format("  [rev {}, {} tables, table {:.2f} ms, heuristic {:.2f} ms]", s->revision,
                                    s->table_builds, s->table_ms, s->heuristic_ms);
            ImGui::TextUnformatted(line.c_str());
            if (s && !s->error.empty()) ImGui::TextWrapped("    refused: %s", s->error.c_str());
        }
        if (lights_.empty()) ImGui::Text("no lights (L adds one)");
    }
    if (!message_.empty()) ImGui::TextWrapped("%s", message_.c_str());
    if (ImGui::CollapsingHeader("Keys")) ImGui::TextUnformatted(kHelp);
    ImGui::End();
}

}  // namespace skelgi::walkthrough
