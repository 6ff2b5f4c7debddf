#include "engine/pipeline/skeleton_job.h"

#include <algorithm>
#include <utility>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

#include "engine/pipeline/scene_lights.h"
#include "util/parallel.h"
#include "util/timing.h"

namespace skelgi {
namespace {

using Clock = std::chrono::steady_clock;

// Lowers the calling thread's priority (only ever lowers: raising needs privileges). On Linux a nice value
// set with PRIO_PROCESS and a thread id applies to that thread alone. Failure is harmless: the job then
// runs at the caller's priority.
void lower_this_thread(int nice) {
#ifdef __linux__
    if (nice > 0) setpriority(PRIO_PROCESS, id_t(syscall(SYS_gettid)), std::min(nice, 19));
#else
    (void)nice;
#endif
}

// build_light_table reads only these fields of a light (where it starts, and its name for messages), so a
// change of intensity, colour or spot cone keeps the table and reruns only the heuristic.
bool same_table_inputs(const LightSource& a, const LightSource& b) {
    return a.name == b.name && a.kind == b.kind && a.position == b.position && a.flat == b.flat &&
           a.normal == b.normal;
}

// One light's work, computed off the worker's state into its own slot (pure: safe on any helper thread).
struct LightWork {
    const LightSource* source = nullptr;
    std::shared_ptr<const LightTable> table;  // in: the table to reuse (null: build one); out: the table
    std::shared_ptr<const NodeIrradiance> irradiance, indirect;
    std::shared_ptr<const NodeIrradiance> previous;  // the transport's last result on this geometry: its start
    std::string error;
    bool built_table = false;
    bool done = false;
    double table_ms = 0, heuristic_ms = 0;  // wall time of this light's table build and heuristic pass
};

}  // namespace

const SnapshotLight* SkeletonSnapshot::light(LightId id) const {
    auto it = std::lower_bound(lights.begin(), lights.end(), id,
                               [](const SnapshotLight& l, LightId v) { return l.id < v; });
    return it != lights.end() && it->id == id ? &*it : nullptr;
}

SnapshotChanges changes_between(const SkeletonSnapshot* uploaded, const SkeletonSnapshot& next) {
    SnapshotChanges c;
    c.geometry = uploaded == nullptr || uploaded->geometry_generation != next.geometry_generation ||
                 uploaded->regions != next.regions;
    for (const SnapshotLight& l : next.lights) {
        const SnapshotLight* before = c.geometry ? nullptr : uploaded->light(l.id);
        if (before == nullptr || before->revision != l.revision) c.changed.push_back(l.id);
    }
    if (uploaded != nullptr)
        for (const SnapshotLight& l : uploaded->lights)
            if (next.light(l.id) == nullptr) c.removed.push_back(l.id);
    return c;
}

SkeletonJob::SkeletonJob(JobOptions options) : options_(std::move(options)), heuristic_(options_.heuristic) {
    worker_ = std::thread([this] { run(); });
}

SkeletonJob::~SkeletonJob() {
    {
        // Under the mutex, so the worker cannot miss the wake-up between its predicate check and its wait.
        std::lock_guard lock(mutex_);
        stop_.store(true, std::memory_order_release);
        refine_cancel_.store(true, std::memory_order_relaxed);
    }
    work_cv_.notify_all();
    processed_cv_.notify_all();
    worker_.join();
}

Ticket SkeletonJob::enqueue(const std::function<void(Pending&, Ticket)>& change) {
    Ticket t;
    {
        std::lock_guard lock(mutex_);
        t = next_ticket_++;
        change(pending_, t);
        pending_.ticket = t;
        ++counters_.requests;
        refine_cancel_.store(true, std::memory_order_relaxed);  // a whole build owed for an edit waits for this
    }
    work_cv_.notify_one();
    return t;
}

Ticket SkeletonJob::set_geometry(GeometryEdit edit) {
    return enqueue([&](Pending& p, Ticket t) {
        p.geometry = std::move(edit);
        p.geometry_ticket = t;
    });
}

Ticket SkeletonJob::set_scene(Scene scene) {
    return set_geometry(GeometryEdit{std::make_shared<const Scene>(std::move(scene)), nullptr});
}

SkeletonJob::Added SkeletonJob::add_light(const LightSource& light) {
    const LightId id = next_light_id_.fetch_add(1, std::memory_order_relaxed);
    const Ticket t = enqueue([&](Pending& p, Ticket) { p.lights[id] = LightRequest{light, true}; });
    return {id, t};
}

Ticket SkeletonJob::update_light(LightId id, const LightSource& light) {
    return enqueue([&](Pending& p, Ticket) {
        auto it = p.lights.find(id);
        if (it == p.lights.end()) {
            p.lights.emplace(id, LightRequest{light, false});
        } else if (it->second.source) {  // a queued add or update: keep the newest state
            it->second.source = light;
        }  // else: removed while queued; the update of a removed light is dropped
    });
}

Ticket SkeletonJob::remove_light(LightId id) {
    return enqueue([&](Pending& p, Ticket) {
        auto it = p.lights.find(id);
        if (it != p.lights.end() && it->second.added)
            p.lights.erase(it);  // the worker never saw it
        else
            p.lights[id] = LightRequest{std::nullopt, false};
    });
}

Ticket SkeletonJob::set_heuristic(const HeuristicChoice& choice) {
    return enqueue([&](Pending& p, Ticket) { p.heuristic = choice; });
}

std::shared_ptr<const SkeletonSnapshot> SkeletonJob::latest() const {
    std::lock_guard lock(snapshot_mutex_);
    return latest_;
}

bool SkeletonJob::wait(Ticket ticket, std::chrono::milliseconds timeout) const {
    std::unique_lock lock(mutex_);
    processed_cv_.wait_for(lock, timeout, [&] { return processed_ >= ticket || stopping(); });
    return processed_ >= ticket;
}

bool SkeletonJob::wait_settled(std::chrono::milliseconds timeout) const {
    std::unique_lock lock(mutex_);
    auto settled = [&] { return processed_ + 1 >= next_ticket_ && pending_.empty() && !refine_owed_; };
    processed_cv_.wait_for(lock, timeout, [&] { return settled() || stopping(); });
    return settled();
}

std::string SkeletonJob::last_error() const {
    std::lock_guard lock(mutex_);
    return last_error_;
}

JobCounters SkeletonJob::counters() const {
    std::lock_guard lock(mutex_);
    return counters_;
}

void SkeletonJob::run() {
    lower_this_thread(options_.worker_nice);
    for (;;) {
        Pending batch;
        bool refine = false;
        {
            std::unique_lock lock(mutex_);
            work_cv_.wait(lock, [&] { return stopping() || !pending_.empty() || refine_owed_; });
            if (stopping()) break;
            if (pending_.empty()) {  // idle, and the geometry is an incremental edit: build it whole
                refine = true;
                refine_cancel_.store(false, std::memory_order_relaxed);  // under mutex_: no request is lost
                batch.geometry = GeometryEdit{geometry_.scene, geometry_.grid};
                batch.ticket = processed_;  // it answers no request
            } else {
                batch = std::exchange(pending_, Pending{});
                ++counters_.batches;
            }
        }
        process(std::move(batch), refine);
        if (stopping()) break;
        trim_retired();
    }
}

void SkeletonJob::process(Pending batch, bool refine) {
    const auto t0 = Clock::now();
    const std::uint64_t generation = generation_ + 1;
    SnapshotTimings timings;
    std::string error;
    Ticket ticket = batch.ticket;
    std::map<LightId, LightRequest> late_lights;
    std::optional<HeuristicChoice> late_heuristic;

    if (batch.geometry) {
        const bool built = rebuild(*batch.geometry, refine, timings, error);
        if (built) geometry_.generation = generation;
        if (refine && !built) {
            // Cancelled by a request or the destructor: owed again once idle. Failed otherwise (the same grid
            // built before, so only a resource limit): the edit stays as replayed.
            const bool cancelled = refine_cancel_.load(std::memory_order_relaxed);
            {
                std::lock_guard lock(mutex_);
                if (cancelled)
                    ++counters_.refinements_cancelled;
                else
                    refine_owed_ = false;
            }
            if (!cancelled) processed_cv_.notify_all();
            return;
        }
        {
            std::lock_guard lock(mutex_);
            ++(refine ? counters_.refinements : counters_.rebuilds);
            // An edit owes a whole build from now; the whole build pays it only once its snapshot is
            // published (mark_processed), so that wait_settled never returns before it is latest().
            if (built && !refine) {
                const SkeletonRebuild& r = geometry_.skeleton->stats.rebuild;
                refine_owed_ = options_.refine_edits && r.incremental && !r.changed.empty();
            }
            // Light and heuristic requests that arrived during the rebuild join this batch, so they are
            // computed once, on the new skeleton. A newer geometry edit waits for the next batch; the
            // snapshot then reflects only the requests before it.
            if (!pending_.lights.empty() || pending_.heuristic) {
                late_lights = std::move(pending_.lights);
                pending_.lights.clear();
                late_heuristic = std::exchange(pending_.heuristic, std::nullopt);
                ticket = std::max(ticket, pending_.geometry ? pending_.geometry_ticket - 1 : pending_.ticket);
                if (!pending_.geometry) pending_.ticket = 0;
            }
        }
        if (stopping()) return;
    }
    if (batch.heuristic) apply_heuristic(*batch.heuristic);
    apply_lights(batch.lights);
    if (late_heuristic) apply_heuristic(*late_heuristic);
    apply_lights(late_lights);

    if (!geometry_.skeleton) {  // nothing to compute on yet: the lights wait for the first geometry
        {
            std::lock_guard lock(mutex_);
            if (!error.empty()) last_error_ = error;
        }
        mark_processed(ticket);
        return;
    }
    compute_dirty_lights(generation, timings);
    if (stopping()) return;

    auto snap = std::make_shared<SkeletonSnapshot>();
    snap->generation = generation;
    snap->ticket = ticket;
    snap->geometry_generation = geometry_.generation;
    snap->scene = geometry_.scene;
    snap->grid = geometry_.grid;
    snap->skeleton = geometry_.skeleton;
    if (heuristic_.heuristic == Heuristic::Transport && geometry_.transport.transport)
        snap->regions = geometry_.transport.transport->partition;
    snap->heuristic = heuristic_;
    snap->lights.reserve(lights_.size());
    for (const auto& [id, w] : lights_) snap->lights.push_back(w.snap);
    snap->error = error;
    timings.total = ms_since(t0);
    snap->timings = timings;
    generation_ = generation;
    snap->published_at = Clock::now();
    publish(std::move(snap));
    mark_processed(ticket, refine);
}

bool SkeletonJob::rebuild(const GeometryEdit& edit, bool whole, SnapshotTimings& timings, std::string& error) {
    if (!edit.scene) {
        error = "geometry edit: no scene given";
        return false;
    }
    GeometryOptions geometry;
    geometry.res = options_.res;
    geometry.skeleton = options_.skeleton;
    // The destructor does not wait for the whole build, nor does a request wait for a refinement.
    geometry.skeleton.cancel = whole ? &refine_cancel_ : &stop_;
    geometry.skeleton.keep_history = options_.incremental_edits;
    geometry.memory_budget = options_.memory_budget;
    geometry.voxelize = options_.voxelize;
    std::shared_ptr<const VoxelGrid> grid = edit.grid;
    if (!grid) {
        const auto t = Clock::now();
        Result<VoxelGrid> g = voxelize_geometry(*edit.scene, geometry);
        timings.voxelize = ms_since(t);
        if (!g) {
            error = "geometry edit: " + g.error().message;
            return false;
        }
        grid = std::make_shared<const VoxelGrid>(std::move(*g));
    }
    if (stopping()) return false;
    if (options_.incremental_edits && !whole && geometry_.skeleton && geometry_.grid) {
        geometry.edit_of_grid = geometry_.grid.get();
        geometry.edit_of_skeleton = geometry_.skeleton.get();
    }
    const auto t = Clock::now();
    Result<Skeleton> skeleton = skeletonize_geometry(*edit.scene, *grid, geometry);
    timings.skeleton = ms_since(t);
    if (!skeleton) {
        error = "geometry edit: " + skeleton.error().message;
        return false;
    }
    geometry_ = Geometry{};
    geometry_.scene = edit.scene;
    geometry_.grid = std::move(grid);
    geometry_.skeleton = std::make_shared<const Skeleton>(std::move(*skeleton));
    for (auto& [id, w] : lights_) w.table_dirty = w.heuristic_dirty = true;
    return true;
}

void SkeletonJob::apply_heuristic(const HeuristicChoice& choice) {
    heuristic_ = choice;
    for (auto& [id, w] : lights_) w.heuristic_dirty = true;
}

void SkeletonJob::apply_lights(const std::map<LightId, LightRequest>& requests) {
    for (const auto& [id, r] : requests) {
        if (!r.source) {
            lights_.erase(id);
            continue;
        }
        auto it = lights_.find(id);
        if (it == lights_.end()) {
            if (!r.added) continue;  // an update of a light removed before
            WorkerLight w;
            w.snap.id = id;
            w.snap.source = *r.source;
            lights_.emplace(id, std::move(w));
            continue;
        }
        WorkerLight& w = it->second;
        if (!same_table_inputs(w.snap.source, *r.source)) w.table_dirty = true;
        w.heuristic_dirty = true;
        w.snap.source = *r.source;
    }
}

void SkeletonJob::compute_dirty_lights(std::uint64_t generation, SnapshotTimings& timings) {
    std::vector<WorkerLight*> dirty;
    for (auto& [id, w] : lights_)
        if (w.table_dirty || w.heuristic_dirty) {
            if (!w.snap.table) w.table_dirty = true;
            dirty.push_back(&w);
        }
    if (dirty.empty()) return;

    const Geometry& g = geometry_;
    if (!g.reflectivity) {  // once per geometry: the reflective heuristic and every light's indirect share
        const auto t = Clock::now();
        geometry_.reflectivity = std::make_shared<const NodeReflectivity>(scene_reflectivity(
            *g.scene, *g.grid, g.skeleton->map, g.skeleton->graph.node_count()));
        geometry_.bounce = std::make_shared<const BounceGather>(bounce_gather(g.skeleton->graph, *g.grid, *g.reflectivity));
        timings.reflectivity = ms_since(t);
    }
    const bool transport = heuristic_.heuristic == Heuristic::Transport;
    if (transport && !g.transport.transport && g.transport_error.empty()) {  // once per geometry
        const auto t = Clock::now();
        TransportSetup setup;
        setup.rays = options_.surface_rays;
        setup.options = options_.transport;
        setup.options.threads = std::max(1, options_.light_threads);
        Result<SceneTransport> built = build_scene_transport(*g.scene, *g.grid, *g.skeleton, setup);
        if (built)
            geometry_.transport = std::move(*built);
        else
            geometry_.transport_error = built.error().message;
        timings.transport = ms_since(t);
    }
    const auto t0 = Clock::now();

    std::vector<LightWork> work(dirty.size());
    for (std::size_t i = 0; i < dirty.size(); ++i) {
        work[i].source = &dirty[i]->snap.source;
        if (!dirty[i]->table_dirty) work[i].table = dirty[i]->snap.table;
        // A moved light's transport starts from its last solution, if that was on this geometry.
        if (transport && dirty[i]->snap.irradiance && dirty[i]->snap.revision >= geometry_.generation)
            work[i].previous = dirty[i]->snap.irradiance;
    }
    const SkeletonGraph& graph = g.skeleton->graph;
    const VoxelGrid& grid = *g.grid;
    HeuristicSettings settings;
    settings.heuristic = heuristic_.heuristic;
    settings.forward = heuristic_.forward;
    settings.placement = options_.placement;
    settings.reflectivity = g.reflectivity.get();
    if (transport && g.transport.transport) settings.transport = g.transport.step();
    const BounceGather* bounce = g.bounce.get();
    auto compute = [&](LightWork& w) {
        const LightSource& src = *w.source;
        if (Status v = validate_light(src); !v) {
            w.error = v.error().message;
            w.table.reset();
            w.done = true;
            return;
        }
        if (!w.table) {
            const Clock::time_point t_table = Clock::now();
            Result<LightTable> t = build_light_table(*g.skeleton, grid, src, options_.placement);
            w.built_table = true;
            if (!t) {
                w.error = t.error().message;
                w.done = true;
                return;
            }
            w.table = std::make_shared<const LightTable>(std::move(*t));
            w.table_ms = ms_since(t_table);
        }
        if (transport && !settings.transport) {  // the transfers could not be built: say why
            w.error = g.transport_error.empty() ? "transport: no region transfers" : g.transport_error;
            w.table.reset();
            w.done = true;
            return;
        }
        const Clock::time_point t_heuristic = Clock::now();
        Result<NodeIrradiance> e = node_values(graph, grid, *w.table, src, settings, w.previous.get());
        if (!e) {
            w.error = e.error().message;
            w.table.reset();
            w.done = true;
            return;
        }
        if (transport) {  // the transport's term is the indirect light itself
            w.irradiance = std::make_shared<const NodeIrradiance>(std::move(*e));
            w.indirect = w.irradiance;
        } else {
            w.indirect = std::make_shared<const NodeIrradiance>(indirect_share(*bounce, graph, grid, *w.table, *e));
            w.irradiance = std::make_shared<const NodeIrradiance>(std::move(*e));
        }
        w.heuristic_ms = ms_since(t_heuristic);
        w.done = true;
    };

    // Each slot is written by exactly one thread and read only after parallel_for returns. The helpers run
    // at the worker's nice value too (a no-op on a thread already lowered).
    parallel_for(work.size(), std::min(int(work.size()), std::max(1, options_.light_threads)), nullptr,
                 [&](std::size_t i) {
                     lower_this_thread(options_.worker_nice);
                     if (!stopping()) compute(work[i]);
                 });
    if (stopping()) return;

    for (std::size_t i = 0; i < dirty.size(); ++i) {
        WorkerLight& w = *dirty[i];
        LightWork& r = work[i];
        w.snap.table = std::move(r.table);
        w.snap.irradiance = std::move(r.irradiance);
        w.snap.indirect = std::move(r.indirect);
        w.snap.error = std::move(r.error);
        if (!w.snap.irradiance) w.snap.table.reset();
        w.snap.revision = generation;
        if (r.built_table) {
            w.snap.table_ms = r.table_ms;
            ++w.snap.table_builds;
            ++timings.tables_built;
        }
        if (w.snap.irradiance) {
            w.snap.heuristic_ms = r.heuristic_ms;
            ++w.snap.heuristic_runs;
            ++timings.heuristics_run;
        }
        w.table_dirty = w.heuristic_dirty = false;
    }
    timings.lights = ms_since(t0);
}

void SkeletonJob::publish(std::shared_ptr<const SkeletonSnapshot> snapshot) {
    const std::uint64_t generation = snapshot->generation;
    std::shared_ptr<const SkeletonSnapshot> old;
    {
        std::lock_guard lock(snapshot_mutex_);
        old = std::exchange(latest_, std::move(snapshot));
    }
    published_generation_.store(generation, std::memory_order_release);
    if (old) retired_.push_back(std::move(old));
    trim_retired();
    std::lock_guard lock(mutex_);
    ++counters_.published;
}

void SkeletonJob::mark_processed(Ticket ticket, bool refined) {
    {
        std::lock_guard lock(mutex_);
        processed_ = std::max(processed_, ticket);
        if (refined) refine_owed_ = false;
    }
    processed_cv_.notify_all();
}

void SkeletonJob::trim_retired() {
    // use_count() == 1: no other thread holds it, and none can obtain it (it is no longer latest_).
    std::erase_if(retired_, [](const std::shared_ptr<const SkeletonSnapshot>& s) { return s.use_count() == 1; });
}

}  // namespace skelgi
