// The asynchronous skeleton job: a worker thread that owns voxel grid -> skeleton -> light
// tables -> per-node irradiance, and publishes the results as immutable snapshots. The render thread never
// waits for it: it reads the newest complete snapshot (a pointer copy under a mutex held for nothing else)
// and keeps drawing with it until a newer one is published. Design and measurements: docs/skeleton_job.md.
//
// No Vulkan here: a GPU voxelizer plugs in through JobOptions::voxelize or a grid given with the edit.
#pragma once
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/transport.h"
#include "engine/scene/scene.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/light_table.h"
#include "skeleton/bounce.h"
#include "skeleton/reflectivity.h"
#include "skeleton/skeleton.h"
#include "util/config.h"
#include "util/result.h"

namespace skelgi {

using LightId = std::uint32_t;
// Every request gets the next ticket (1, 2, ...); a snapshot carries the newest ticket it reflects, so
// "is my edit visible yet" is `snapshot->ticket >= my_ticket`.
using Ticket = std::uint64_t;

// The heuristic and its knobs: changing it recomputes every light's per-node values but no light table.
struct HeuristicChoice {
    Heuristic heuristic = Heuristic::Backward;
    ForwardOptions forward;
};

// A geometry edit: a new grid and skeleton (with JobOptions::incremental_edits, the collapse replayed away
// from the change when the grid has the previous one's dimensions). The scene supplies the triangles (when
// no grid is given) and the surface samples of the reflective heuristic; its lights are NOT used (lights are
// managed with add/update/remove).
struct GeometryEdit {
    std::shared_ptr<const Scene> scene;
    // A grid already voxelized for this scene (the GPU voxelizer's output); null: JobOptions::voxelize.
    std::shared_ptr<const VoxelGrid> grid;
};

struct JobOptions {
    int res = 64;                        // voxels along the scene's longest side
    SkeletonOptions skeleton;
    LightTableOptions placement;
    HeuristicChoice heuristic;           // initial choice
    std::size_t memory_budget = config::kGridMemoryBudget;
    // Runs on the job's worker thread; empty: the CPU voxelizer (voxelize_scene). A Vulkan implementation
    // must synchronize its own queue access.
    VoxelizeFn voxelize;
    // Threads that compute light tables and heuristics when several lights need it at once (a rebuild, a
    // heuristic change): the worker plus light_threads - 1 helpers. Lights are independent pure functions
    // of (skeleton, light), each written to its own slot, so the result does not depend on this number.
    int light_threads = 1;
    // Nice value of the worker and its helpers (Linux, per thread: setpriority on the thread id), so a
    // renderer's threads (lavapipe's included) keep the CPU during rebuilds; 0 keeps the caller's priority.
    // docs/skeleton_job.md says why nice rather than SCHED_IDLE.
    int worker_nice = 19;
    // Heuristic::Transport: the ray queries its region transfers are traced with (reference::make_surface_rays),
    // made on the worker once per geometry when the transport is first chosen for it; empty: lights report
    // that the transport cannot run. `transport` tunes the build (its threads are light_threads).
    SurfaceRaysFn surface_rays;
    TransportOptions transport;
    // A geometry edit on the same grid (a door, an object moved) re-collapses only around the voxels that
    // changed (rebuild_skeleton): each skeleton keeps its collapse history (about 45 bytes per void voxel,
    // within skeleton.history_budget). Off: every edit is a whole build.
    bool incremental_edits = true;
    // An edited skeleton depends on the edits before it (docs/skeleton.md, "Edits": the lamp room's one node
    // sat 0.8 m from a whole build's after a panel moved and back). So once the queue is empty after an
    // incremental edit, the worker builds the same grid whole and publishes that too: the edit shows first,
    // and the skeleton every later edit replays is the one a whole build gives whatever came before. Any
    // new request cancels that build (it is owed again once the queue is empty). Off: edits stay as replayed.
    bool refine_edits = true;
};

// One light in a snapshot. `table` and `irradiance` are shared with the snapshots before it as long as they
// did not change, so a renderer can tell what to re-upload by pointer or by `revision`.
struct SnapshotLight {
    LightId id = 0;
    LightSource source;
    std::shared_ptr<const LightTable> table;            // null when the light was refused (see error)
    std::shared_ptr<const NodeIrradiance> irradiance;   // the heuristic's, per node of `skeleton`, null when refused
    std::shared_ptr<const NodeIrradiance> indirect;     // its indirect share (skeleton/bounce.h): what the renderer shows
    std::string error;                                  // why the light has no table (one line)
    std::uint64_t revision = 0;     // generation of the snapshot that first carried this irradiance
    std::uint64_t table_builds = 0;     // light tables built for this light since it was added
    std::uint64_t heuristic_runs = 0;   // heuristic passes run for this light since it was added
    double table_ms = 0;      // wall time of this light's most recent light-table build
    double heuristic_ms = 0;  // wall time of its most recent heuristic pass
};

struct SnapshotTimings {  // milliseconds, wall, of the work that made this snapshot (0 for a skipped step)
    double voxelize = 0, skeleton = 0, reflectivity = 0, transport = 0, lights = 0, total = 0;
    std::uint32_t tables_built = 0, heuristics_run = 0;
};

// Immutable once published; hold the shared_ptr as long as it is drawn.
struct SkeletonSnapshot {
    std::uint64_t generation = 0;           // 1, 2, ... one per publish
    Ticket ticket = 0;                      // every request with a ticket <= this one is reflected
    std::uint64_t geometry_generation = 0;  // generation that built grid/skeleton (re-upload the map when new)
    std::shared_ptr<const Scene> scene;
    std::shared_ptr<const VoxelGrid> grid;     // dims, origin, voxel_size, solid bits
    std::shared_ptr<const Skeleton> skeleton;  // graph, voxel->node map, stats, build timings
    // Heuristic::Transport: its regions, which the lights' indirect terms are indexed by; null otherwise.
    std::shared_ptr<const RegionPartition> regions;
    HeuristicChoice heuristic;
    std::vector<SnapshotLight> lights;      // ascending id
    std::string error;  // a geometry edit that failed since the previous snapshot (the old geometry stays)
    SnapshotTimings timings;
    // When the worker published it (steady clock): request -> image latency for benchmarks and the viewer.
    std::chrono::steady_clock::time_point published_at;

    const SnapshotLight* light(LightId id) const;
    // What the renderer looks the lights' indirect terms up with: the transport's regions, else the nodes.
    const VoxelNodeMap& lookup_map() const { return regions ? regions->map : skeleton->map; }
    const SkeletonGraph& lookup_graph() const { return regions ? regions->graph : skeleton->graph; }
};

// What a renderer holding `uploaded` (null: nothing uploaded yet) must re-upload to show `next`.
struct SnapshotChanges {
    bool geometry = false;            // grid, graph or map (or the lookup's regions) changed: every buffer is stale
    std::vector<LightId> changed;     // added or recomputed lights (ascending id)
    std::vector<LightId> removed;     // lights in `uploaded` that `next` no longer has
};
SnapshotChanges changes_between(const SkeletonSnapshot* uploaded, const SkeletonSnapshot& next);

// Counters for tests and the viewer's panel (monotonic since the job started).
struct JobCounters {
    std::uint64_t requests = 0;   // tickets handed out
    std::uint64_t batches = 0;    // times the worker took the queue
    std::uint64_t rebuilds = 0;   // geometry edits built (successful or not)
    std::uint64_t published = 0;
    std::uint64_t refinements = 0;  // whole builds that replaced an incremental edit (JobOptions::refine_edits)
    std::uint64_t refinements_cancelled = 0;  // such builds given up for a newer request (and owed again)
};

class SkeletonJob {
public:
    explicit SkeletonJob(JobOptions options = {});
    // Stops the worker: the step in progress finishes (voxelize, skeleton, or the current light), the rest
    // of the queue is dropped, and waiters are woken.
    ~SkeletonJob();
    SkeletonJob(const SkeletonJob&) = delete;
    SkeletonJob& operator=(const SkeletonJob&) = delete;

    // Requests: each returns at once with its ticket. Newer requests of the same kind replace older ones
    // still queued (a light's latest state, the latest geometry, the latest heuristic).
    Ticket set_geometry(GeometryEdit edit);
    Ticket set_scene(Scene scene);  // convenience: GeometryEdit with the default voxelizer
    struct Added {
        LightId id;
        Ticket ticket;
    };
    Added add_light(const LightSource& light);
    // Move, re-aim, recolour: recomputes that light only (its table only if where it starts changed).
    Ticket update_light(LightId id, const LightSource& light);
    Ticket remove_light(LightId id);
    Ticket set_heuristic(const HeuristicChoice& choice);

    // Render thread: the newest complete snapshot, or null before the first geometry was built.
    std::shared_ptr<const SkeletonSnapshot> latest() const;
    // Lock-free: the generation of latest(), so a frame can skip even the pointer copy when nothing changed.
    std::uint64_t published_generation() const { return published_generation_.load(std::memory_order_acquire); }

    // Blocks until every request up to `ticket` was processed (published, or failed before any geometry
    // existed), or the timeout passes, or the job stops. True when processed.
    bool wait(Ticket ticket, std::chrono::milliseconds timeout) const;
    // Blocks until every request made so far was processed and no whole build is owed for an edit
    // (JobOptions::refine_edits), or the timeout passes, or the job stops. True when settled: latest() is
    // then what a job started on the current requests alone would end with.
    bool wait_settled(std::chrono::milliseconds timeout) const;
    // A geometry edit that failed while no geometry existed (no snapshot to carry it); empty otherwise.
    std::string last_error() const;
    JobCounters counters() const;

private:
    // A light's queued state. `added`: the worker does not know the id yet (add_light); an update of an id
    // the worker does not know (removed already) is dropped.
    struct LightRequest {
        std::optional<LightSource> source;  // nullopt: remove
        bool added = false;
    };
    struct Pending {
        std::optional<GeometryEdit> geometry;
        Ticket geometry_ticket = 0;
        std::optional<HeuristicChoice> heuristic;
        std::map<LightId, LightRequest> lights;
        Ticket ticket = 0;  // newest request in here
        bool empty() const { return !geometry && !heuristic && lights.empty(); }
    };
    struct Geometry {
        std::shared_ptr<const Scene> scene;
        std::shared_ptr<const VoxelGrid> grid;
        std::shared_ptr<const Skeleton> skeleton;
        std::shared_ptr<const NodeReflectivity> reflectivity;  // built with the first lights of a geometry
        std::shared_ptr<const BounceGather> bounce;            // the indirect share's enclosures, likewise
        SceneTransport transport;  // the region transfers, built when Heuristic::Transport first needs them
        std::string transport_error;
        std::uint64_t generation = 0;
    };
    struct WorkerLight {
        SnapshotLight snap;
        bool table_dirty = true, heuristic_dirty = true;
    };

    Ticket enqueue(const std::function<void(Pending&, Ticket)>& change);
    void run();
    // `refine`: the batch is the whole build owed for the current geometry (JobOptions::refine_edits).
    void process(Pending batch, bool refine = false);
    void apply_lights(const std::map<LightId, LightRequest>& requests);
    bool rebuild(const GeometryEdit& edit, bool whole, SnapshotTimings& timings, std::string& error);
    void compute_dirty_lights(std::uint64_t generation, SnapshotTimings& timings);
    void apply_heuristic(const HeuristicChoice& choice);
    void publish(std::shared_ptr<const SkeletonSnapshot> snapshot);
    // refined: the batch was the whole build owed for an edit, now published (refine_owed_ is paid).
    void mark_processed(Ticket ticket, bool refined = false);
    void trim_retired();
    bool stopping() const { return stop_.load(std::memory_order_acquire); }

    const JobOptions options_;

    // Shared with the requesting threads (mutex_).
    mutable std::mutex mutex_;
    std::condition_variable work_cv_;
    Pending pending_;
    Ticket next_ticket_ = 1;
    JobCounters counters_;
    std::string last_error_;
    std::atomic<LightId> next_light_id_{0};
    std::atomic<bool> stop_{false};
    // The current geometry is an incremental edit that a whole build should replace once the queue is empty.
    bool refine_owed_ = false;
    // Cancels that whole build: set by every request and by the destructor.
    std::atomic<bool> refine_cancel_{false};

    // Publication (snapshot_mutex_ guards only the pointer copy; processed_ waiters use mutex_).
    mutable std::mutex snapshot_mutex_;
    std::shared_ptr<const SkeletonSnapshot> latest_;
    std::atomic<std::uint64_t> published_generation_{0};
    mutable std::condition_variable processed_cv_;
    Ticket processed_ = 0;

    // Worker-only state.
    Geometry geometry_;
    HeuristicChoice heuristic_;
    std::map<LightId, WorkerLight> lights_;
    std::uint64_t generation_ = 0;
    // Snapshots this job published and may still be drawn: the job keeps a reference until it is the only
    // holder, so the last release (freeing the tables) happens here, not on the render thread.
    std::vector<std::shared_ptr<const SkeletonSnapshot>> retired_;

    std::thread worker_;  // last: started after every member above exists
};

}  // namespace skelgi
