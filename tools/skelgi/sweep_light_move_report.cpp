// The outputs of `sweep --light-move` (sweep_light_move.h): JSON, the Markdown table, and the plot as SVG
// and PNG.
#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/core.h>

#include "engine/vk/image_io.h"
#include "reference/raster_plot.h"
#include "reference/svg_plot.h"
#include "tools/skelgi/sweep_light_move.h"

namespace skelgi::cli {
namespace {

nlohmann::json finite_or_inf(double v) {
    if (std::isinf(v)) return "inf";
    return v;
}

nlohmann::json vec_json(glm::dvec3 v) { return {v.x, v.y, v.z}; }

std::string display_name(const std::string& method) { return method == "path_tracer" ? "path tracer" : method; }

std::string setting_text(const LightMovePoint& p) {
    if (p.method == "probes") return fmt::format("{} ray{} per probe", p.setting, p.setting == 1 ? "" : "s");
    if (p.method == "path_tracer") return fmt::format("{} spp", p.setting);
    return "-";
}

std::string num(double v) { return std::isinf(v) ? std::string("inf") : fmt::format("{:.2f}", v); }

std::vector<reference::PlotSeries> plot_series(const LightMoveReport& rep) {
    std::vector<reference::PlotSeries> series;
    for (const LightMovePoint& p : rep.points) {
        auto it = std::find_if(series.begin(), series.end(),
                               [&](const reference::PlotSeries& s) { return s.name == display_name(p.method); });
        if (it == series.end()) {
            series.push_back({display_name(p.method), {}, {}, {}});
            it = series.end() - 1;
        }
        it->x.push_back(p.time_ms);
        it->y.push_back(p.median);
        it->labels.push_back(p.budget_ms > 0.0 ? (p.method == "probes" ? fmt::format("{} r", p.setting)
                                                                        : fmt::format("{} spp", p.setting))
                                               : std::string());
    }
    return series;
}

reference::PlotSpec plot_spec(const LightMoveReport& rep) {
    return {fmt::format("{}: after a light move ({} steps)", rep.scene, rep.path.positions.size()),
            "update per move, CPU ms on one thread (log)", "median factor error per pixel (log)", 900, 560};
}

}  // namespace

std::vector<BudgetWinner> budget_winners(const LightMoveReport& rep) {
    std::vector<BudgetWinner> out;
    for (double b : rep.options.budgets_ms) {
        BudgetWinner w;
        w.budget_ms = b;
        w.by_median = w.by_p90 = "-";
        w.median = w.p90 = std::numeric_limits<double>::infinity();
        for (const LightMovePoint& p : rep.points) {
            const bool fits = p.budget_ms == 0.0 ? p.time_ms <= b : (p.budget_ms == b && p.time_ms <= kBudgetSlack * b);
            if (!fits) continue;
            const std::string name = p.budget_ms > 0.0 ? fmt::format("{} ({})", display_name(p.method), setting_text(p))
                                                       : display_name(p.method);
            w.candidates.push_back(name);
            if (p.median < w.median) w.median = p.median, w.by_median = name;
            if (p.p90 < w.p90) w.p90 = p.p90, w.by_p90 = name;
        }
        out.push_back(std::move(w));
    }
    return out;
}

nlohmann::json light_move_json(const LightMoveReport& rep) {
    const LightMoveOptions& o = rep.options;
    nlohmann::json doc;
    doc["scene"] = rep.scene;
    doc["camera"] = rep.camera;
    doc["width"] = o.pixel.width;
    doc["height"] = o.pixel.height;
    doc["spp"] = {{"per_half", o.pixel.spp}, {"halves", 2}};
    doc["res"] = o.pixel.res;
    doc["update_threads"] = 1;
    doc["update_clock"] = "process CPU time";
    doc["repeats"] = o.repeats;
    doc["budgets_ms"] = o.budgets_ms;
    const LightMovePath& p = rep.path;
    nlohmann::json positions = nlohmann::json::array();
    for (glm::dvec3 q : p.positions) positions.push_back(vec_json(q));
    doc["path"] = {{"light", p.light_name},
                   {"light_index", p.light},
                   {"start", vec_json(p.start)},
                   {"axis", p.axis},
                   {"direction", vec_json(p.direction)},
                   {"grid_diagonal", p.grid_diagonal},
                   {"free_distance", p.free_distance},
                   {"step_fraction", o.step_fraction},
                   {"step_length", p.step_length},
                   {"shortened", p.shortened},
                   {"positions", positions}};
    nlohmann::json frames = nlohmann::json::array();
    for (const PixelCameraReport& f : rep.frames)
        frames.push_back({{"block", f.block},
                          {"median_rel_stderr", f.median_rel_stderr},
                          {"surface_pixels", f.surface_pixels},
                          {"dark_units", f.dark_units},
                          {"reference_seconds", f.reference_seconds}});
    doc["references"] = frames;
    doc["calibration"] = {{"probes", rep.probes},
                          {"ms_per_probe_ray", rep.ms_per_probe_ray},
                          {"path_tracer_ms_per_spp", rep.ms_per_spp},
                          {"transport_cold_solve_ms", rep.transport_cold_ms}};
    nlohmann::json methods = nlohmann::json::object();
    for (const LightMovePoint& m : rep.points) {
        nlohmann::json steps = nlohmann::json::array();
        for (const StepFigures& s : m.steps) {
            nlohmann::json j = {{"time_ms", s.time_ms}, {"median", finite_or_inf(s.median)}, {"p90", finite_or_inf(s.p90)}};
            if (m.method == "transport") j["sweeps"] = s.sweeps;
            steps.push_back(std::move(j));
        }
        nlohmann::json entry = {{"time_ms", m.time_ms},
                                {"median", finite_or_inf(m.median)},
                                {"p90", finite_or_inf(m.p90)},
                                {"steps", std::move(steps)}};
        if (m.budget_ms == 0.0) {
            entry["kind"] = "fixed";
            methods[m.method] = std::move(entry);
            continue;
        }
        entry["budget_ms"] = m.budget_ms;
        entry[m.method == "probes" ? "rays_per_probe" : "spp"] = m.setting;
        if (!methods.contains(m.method)) methods[m.method] = {{"kind", "budget"}, {"budgets", nlohmann::json::array()}};
        methods[m.method]["budgets"].push_back(std::move(entry));
    }
    doc["methods"] = std::move(methods);
    nlohmann::json winners = nlohmann::json::array();
    for (const BudgetWinner& w : budget_winners(rep))
        winners.push_back({{"budget_ms", w.budget_ms},
                           {"by_median", w.by_median},
                           {"median", finite_or_inf(w.median)},
                           {"by_p90", w.by_p90},
                           {"p90", finite_or_inf(w.p90)},
                           {"candidates", w.candidates}});
    doc["winners"] = std::move(winners);
    return doc;
}

std::string light_move_markdown(const LightMoveReport& rep) {
    const LightMovePath& p = rep.path;
    std::string md = fmt::format(
        "{}, camera '{}', {}x{}, reference 2 x {} spp per step, res {}; light '{}' moved {} steps of {:.3g} ({:.3g} of the "
        "grid diagonal{}) along {} from ({:.3g}, {:.3g}, {:.3g}); {} probes; update: CPU ms on one thread (median of {}); "
        "figures: the median over the steps.\n\n",
        rep.scene, rep.camera, rep.options.pixel.width, rep.options.pixel.height, rep.options.pixel.spp, rep.options.pixel.res,
        p.light_name, p.positions.size(), p.step_length, p.step_length / std::max(p.grid_diagonal, 1e-12),
        p.shortened ? ", shortened to stay half way to the wall" : "", p.axis, p.start.x, p.start.y, p.start.z, rep.probes,
        rep.options.repeats);
    md += "| method | budget ms | setting | update ms | median | p90 |\n|---|---|---|---|---|---|\n";
    for (const LightMovePoint& m : rep.points)
        md += fmt::format("| {} | {} | {} | {:.3g} | {} | {} |\n", display_name(m.method),
                          m.budget_ms > 0.0 ? fmt::format("{:g}", m.budget_ms) : std::string("-"), setting_text(m),
                          m.time_ms, num(m.median), num(m.p90));
    md += "\n| budget ms | best median (method) | best p90 (method) |\n|---|---|---|\n";
    for (const BudgetWinner& w : budget_winners(rep))
        md += fmt::format("| {:g} | {} ({}) | {} ({}) |\n", w.budget_ms, num(w.median), w.by_median, num(w.p90), w.by_p90);
    return md;
}

std::string light_move_svg(const LightMoveReport& rep) { return reference::log_log_svg(plot_spec(rep), plot_series(rep)); }

Result<std::vector<unsigned char>> light_move_png(const LightMoveReport& rep) {
    const reference::RasterPlot img = reference::log_log_rgba8(plot_spec(rep), plot_series(rep));
    return vk::encode_png(img.width, img.height, img.rgba);
}

}  // namespace skelgi::cli
