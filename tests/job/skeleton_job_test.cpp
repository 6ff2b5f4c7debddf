// The asynchronous skeleton job: per-light recomputation, queued edits during a rebuild, coalescing,
// complete snapshots (bit for bit against a synchronous build), clean shutdown, the door edit.
#include <algorithm>
#include <atomic>
#include <condition_variable>
#include <cstdio>
#include <future>
#include <mutex>
#include <thread>

#include <gtest/gtest.h>

#include "tests/job/job_test_util.h"

namespace skelgi {
namespace {

using namespace jobtest;

constexpr int kRes = 48;  // small enough for ThreadSanitizer; both rooms' doorway stays open

// A voxelizer whose calls from `hold_from_call` on (1-based) announce that they started and then wait for
// release(): a rebuild the test holds open while it queues more requests.
class GateVoxelizer {
public:
    explicit GateVoxelizer(int hold_from_call) : hold_from_(hold_from_call) {}
    VoxelizeFn fn() {
        return [this](const Scene& scene, int res) {
            {
                std::unique_lock lock(m_);
                if (++calls_ >= hold_from_) {
                    started_ = true;
                    cv_.notify_all();
                    cv_.wait_for(lock, kTimeout, [&] { return released_; });
                }
            }
            return voxelize_scene(scene, res);
        };
    }
    bool wait_started() {
        std::unique_lock lock(m_);
        return cv_.wait_for(lock, kTimeout, [&] { return started_; });
    }
    void release() {
        std::lock_guard lock(m_);
        released_ = true;
        cv_.notify_all();
    }

private:
    std::mutex m_;
    std::condition_variable cv_;
    int hold_from_;
    int calls_ = 0;
    bool started_ = false, released_ = false;
};

// Declared after the job: lets a held rebuild go on even when a test returns early, so the job can stop.
struct ReleaseOnExit {
    GateVoxelizer& gate;
    ~ReleaseOnExit() { gate.release(); }
};

// Whole builds for every edit: these tests count snapshots and compare them with synchronous whole builds.
// The default (an incremental edit, then the whole build once idle) has tests of its own below.
JobOptions options_at(int res) {
    JobOptions o;
    o.res = res;
    o.incremental_edits = false;
    return o;
}
// The job's defaults at `res`: edits replayed, then built whole once idle.
JobOptions defaults_at(int res) {
    JobOptions o;
    o.res = res;
    return o;
}

struct Started {
    std::vector<LightId> ids;
    std::shared_ptr<const SkeletonSnapshot> snap;
};

// Geometry plus every light, waited for.
Started start(SkeletonJob& job, const Scene& scene, const std::vector<LightSource>& lights) {
    Started s;
    job.set_scene(scene);
    Ticket last = 0;
    for (const LightSource& l : lights) {
        const SkeletonJob::Added a = job.add_light(l);
        s.ids.push_back(a.id);
        last = a.ticket;
    }
    EXPECT_TRUE(job.wait(last, kTimeout));
    s.snap = job.latest();
    return s;
}

TEST(SkeletonJob, NoSnapshotBeforeTheFirstGeometry) {
    SkeletonJob job(options_at(kRes));
    EXPECT_EQ(job.latest(), nullptr);
    EXPECT_EQ(job.published_generation(), 0u);
    const SkeletonJob::Added a = job.add_light(point_light("p", {0, 1, 0}, {1, 1, 1}));
    EXPECT_TRUE(job.wait(a.ticket, kTimeout));  // processed: kept for the first geometry
    EXPECT_EQ(job.latest(), nullptr);
}

TEST(SkeletonJob, SnapshotsMatchASynchronousBuildBitForBit) {
    const std::string spec = "builtin:two-rooms";
    const Scene scene = load(spec);
    const JobOptions options = options_at(kRes);
    const SyncBuild sync = sync_build(scene, options);
    SkeletonJob job(options);
    Started s = start(job, scene, test_lights(spec, scene));
    ASSERT_TRUE(s.snap);
    EXPECT_EQ(s.snap->lights.size(), 4u);
    expect_snapshot_matches(*s.snap, scene, sync, options);
    for (Heuristic h : {Heuristic::Forward, Heuristic::Reflective, Heuristic::Backward}) {
        SCOPED_TRACE(std::string(heuristic_name(h)));
        HeuristicChoice c;
        c.heuristic = h;
        ASSERT_TRUE(job.wait(job.set_heuristic(c), kTimeout));
        auto snap = job.latest();
        EXPECT_EQ(snap->heuristic.heuristic, h);
        EXPECT_EQ(snap->timings.tables_built, 0u);  // a heuristic change reuses every table
        EXPECT_EQ(snap->timings.heuristics_run, 4u);
        expect_snapshot_matches(*snap, scene, sync, options);
    }
}

TEST(SkeletonJob, LightMoveRecomputesOnlyThatLight) {
    const std::string spec = "builtin:two-rooms";
    const Scene scene = load(spec);
    const JobOptions options = options_at(kRes);
    SkeletonJob job(options);
    Started s = start(job, scene, test_lights(spec, scene));
    ASSERT_TRUE(s.snap);
    const auto before = s.snap;
    for (const SnapshotLight& l : before->lights) {
        EXPECT_EQ(l.table_builds, 1u) << l.source.name;
        EXPECT_EQ(l.heuristic_runs, 1u) << l.source.name;
        // Per-light timings (the walkthrough's panel shows them) are recorded for the work that ran.
        EXPECT_GT(l.table_ms, 0.0) << l.source.name;
        EXPECT_GT(l.heuristic_ms, 0.0) << l.source.name;
    }

    const LightId moved = s.ids[1];
    LightSource src = before->light(moved)->source;
    src.position += glm::dvec3(0.5, 0.3, 0.4);
    ASSERT_TRUE(job.wait(job.update_light(moved, src), kTimeout));
    const auto after = job.latest();
    EXPECT_EQ(after->generation, before->generation + 1);
    EXPECT_EQ(after->skeleton, before->skeleton);  // geometry shared, not rebuilt
    EXPECT_EQ(after->timings.tables_built, 1u);
    EXPECT_EQ(after->timings.heuristics_run, 1u);
    for (const SnapshotLight& l : after->lights) {
        SCOPED_TRACE(l.source.name);
        const SnapshotLight* b = before->light(l.id);
        ASSERT_NE(b, nullptr);
        if (l.id == moved) {
            EXPECT_EQ(l.table_builds, 2u);
            EXPECT_EQ(l.revision, after->generation);
            EXPECT_NE(l.table, b->table);
            EXPECT_TRUE(same_bytes(l.source.position, src.position));
        } else {
            EXPECT_EQ(l.table_builds, 1u);
            EXPECT_EQ(l.heuristic_runs, 1u);
            EXPECT_EQ(l.revision, b->revision);
            EXPECT_EQ(l.table, b->table);  // the very same immutable data
            EXPECT_EQ(l.irradiance, b->irradiance);
        }
    }
    const SnapshotChanges c = changes_between(before.get(), *after);
    EXPECT_FALSE(c.geometry);
    EXPECT_EQ(c.changed, std::vector<LightId>{moved});
    EXPECT_TRUE(c.removed.empty());

    // An intensity change keeps the table and reruns only the heuristic; the result is still exact.
    const LightId dimmed = s.ids[0];
    LightSource d = after->light(dimmed)->source;
    d.intensity *= 0.25;
    ASSERT_TRUE(job.wait(job.update_light(dimmed, d), kTimeout));
    const auto dim = job.latest();
    EXPECT_EQ(dim->timings.tables_built, 0u);
    EXPECT_EQ(dim->light(dimmed)->table, after->light(dimmed)->table);
    EXPECT_EQ(dim->light(dimmed)->heuristic_runs, 2u);
    expect_snapshot_matches(*dim, scene, sync_build(scene, options), options);

    // Removing one light touches no other.
    ASSERT_TRUE(job.wait(job.remove_light(s.ids[2]), kTimeout));
    const auto removed = job.latest();
    EXPECT_EQ(removed->lights.size(), 3u);
    EXPECT_EQ(removed->timings.heuristics_run, 0u);
    const SnapshotChanges rc = changes_between(dim.get(), *removed);
    EXPECT_TRUE(rc.changed.empty());
    EXPECT_EQ(rc.removed, std::vector<LightId>{s.ids[2]});
}

TEST(SkeletonJob, RequestsQueuedDuringARebuildAreAppliedToTheNewSkeleton) {
    const std::string spec = "builtin:two-rooms";
    const Scene open = load(spec);
    const Scene closed = load(spec + "?door=closed");
    GateVoxelizer gate(2);  // the first build runs freely, the door edit is held
    JobOptions options = options_at(kRes);
    options.voxelize = gate.fn();
    SkeletonJob job(options);
    ReleaseOnExit release{gate};
    Started s = start(job, open, test_lights(spec, open));
    ASSERT_TRUE(s.snap);
    const std::uint64_t published_before = job.counters().published;

    const Ticket edit = job.set_scene(closed);
    ASSERT_TRUE(gate.wait_started());
    // While the rebuild runs: move one light, remove one, add one, change the heuristic.
    LightSource moved = s.snap->light(s.ids[1])->source;
    moved.position = {-1.5, 2.0, 1.0};
    job.update_light(s.ids[1], moved);
    job.remove_light(s.ids[3]);
    const SkeletonJob::Added added = job.add_light(point_light("added", {-3.0, 2.0, 1.5}, {3, 3, 3}));
    HeuristicChoice forward;
    forward.heuristic = Heuristic::Forward;
    const Ticket last = job.set_heuristic(forward);
    EXPECT_FALSE(job.wait(edit, std::chrono::milliseconds(0)));  // still held
    EXPECT_EQ(job.latest(), s.snap);                              // the renderer keeps the old one
    gate.release();

    ASSERT_TRUE(job.wait(last, kTimeout));
    const auto snap = job.latest();
    EXPECT_GE(snap->ticket, last);
    EXPECT_EQ(job.counters().published, published_before + 1);  // one snapshot: rebuild and the late requests
    EXPECT_EQ(snap->scene->meshes.size(), closed.meshes.size());
    EXPECT_EQ(snap->geometry_generation, snap->generation);
    EXPECT_EQ(snap->heuristic.heuristic, Heuristic::Forward);
    ASSERT_EQ(snap->lights.size(), 4u);
    EXPECT_EQ(snap->light(s.ids[3]), nullptr);
    ASSERT_NE(snap->light(added.id), nullptr);
    EXPECT_TRUE(same_bytes(snap->light(s.ids[1])->source.position, moved.position));
    for (const SnapshotLight& l : snap->lights) {
        // Computed exactly once on the new skeleton (the old lights once before, on the open door).
        EXPECT_EQ(l.table_builds, l.id == added.id ? 1u : 2u) << l.source.name;
        EXPECT_EQ(l.heuristic_runs, l.id == added.id ? 1u : 2u) << l.source.name;
    }
    expect_snapshot_matches(*snap, closed, sync_build(closed, options_at(kRes)), options);
    const SnapshotChanges c = changes_between(s.snap.get(), *snap);
    EXPECT_TRUE(c.geometry);
    EXPECT_EQ(c.changed.size(), 4u);
    EXPECT_EQ(c.removed, std::vector<LightId>{s.ids[3]});
}

TEST(SkeletonJob, AFloodOfRequestsCoalesces) {
    const std::string spec = "builtin:corridor";
    const Scene scene = load(spec);
    GateVoxelizer gate(2);
    JobOptions options = options_at(kRes);
    options.voxelize = gate.fn();
    SkeletonJob job(options);
    ReleaseOnExit release{gate};
    Started s = start(job, scene, test_lights(spec, scene));
    ASSERT_TRUE(s.snap);
    const JobCounters c0 = job.counters();

    job.set_scene(scene);
    ASSERT_TRUE(gate.wait_started());
    LightSource src = s.snap->light(s.ids[0])->source;
    Ticket last = 0;
    for (int i = 0; i < 1000; ++i) {
        src.position.x = 0.6 + 0.005 * i;  // along the first leg
        last = job.update_light(s.ids[0], src);
    }
    for (int i = 0; i < 101; ++i) {
        HeuristicChoice h;
        h.heuristic = i % 2 ? Heuristic::Backward : Heuristic::Forward;
        last = job.set_heuristic(h);
    }
    gate.release();
    ASSERT_TRUE(job.wait(last, kTimeout));
    const JobCounters c1 = job.counters();
    EXPECT_EQ(c1.requests - c0.requests, 1102u);
    EXPECT_EQ(c1.batches - c0.batches, 1u);  // the held rebuild took everything queued behind it
    EXPECT_EQ(c1.published - c0.published, 1u);
    const auto snap = job.latest();
    EXPECT_EQ(snap->heuristic.heuristic, Heuristic::Forward);
    const SnapshotLight* l = snap->light(s.ids[0]);
    EXPECT_TRUE(same_bytes(l->source.position, src.position));  // the last one wins
    EXPECT_EQ(l->table_builds, 2u);
    EXPECT_EQ(l->heuristic_runs, 2u);
    expect_snapshot_matches(*snap, scene, sync_build(scene, options_at(kRes)), options);

    // Unheld: whatever the worker manages to take at a time, the last request wins.
    for (int i = 0; i < 300; ++i) {
        src.position.z = 1.0 + 0.003 * i;
        last = job.update_light(s.ids[1], src);
    }
    ASSERT_TRUE(job.wait(last, kTimeout));
    const auto end = job.latest();
    EXPECT_TRUE(same_bytes(end->light(s.ids[1])->source.position, src.position));
    EXPECT_LE(end->light(s.ids[1])->table_builds, 302u);
    expect_snapshot_matches(*end, scene, sync_build(scene, options_at(kRes)), options);
}

TEST(SkeletonJob, RenderThreadAlwaysSeesCompleteSnapshots) {
    const std::string spec = "builtin:two-rooms";
    const Scene scene = load(spec);
    SkeletonJob job(options_at(kRes));
    Started s = start(job, scene, test_lights(spec, scene));
    ASSERT_TRUE(s.snap);

    std::atomic<bool> done{false};
    std::atomic<std::uint64_t> frames{0}, swaps{0}, incomplete{0};
    // A render thread: checks the generation lock-free, copies the pointer only when it changed.
    std::thread render([&] {
        std::shared_ptr<const SkeletonSnapshot> drawn = job.latest();
        while (!done.load()) {
            if (job.published_generation() != drawn->generation) {
                auto next = job.latest();
                if (next->generation <= drawn->generation) ++incomplete;  // never goes back
                drawn = std::move(next);
                ++swaps;
            }
            const std::uint32_t n = drawn->skeleton->graph.node_count();
            for (const SnapshotLight& l : drawn->lights)
                if (!l.irradiance || l.irradiance->irradiance.size() != n || l.irradiance->direction.size() != n ||
                    !l.table || l.table->distance.size() != n)
                    ++incomplete;
            ++frames;
        }
    });
    LightSource src = s.snap->light(s.ids[0])->source;
    Ticket last = 0;
    for (int i = 0; i < 60; ++i) {
        src.position.x = -3.5 + 0.05 * i;
        last = job.update_light(s.ids[0], src);
        if (i % 20 == 10) {
            HeuristicChoice h;
            h.heuristic = i % 40 == 10 ? Heuristic::Forward : Heuristic::Backward;
            job.set_heuristic(h);
        }
        if (i == 30) job.set_scene(scene);  // a rebuild in the middle
        std::this_thread::yield();
    }
    EXPECT_TRUE(job.wait(last, kTimeout));
    done = true;
    render.join();
    EXPECT_EQ(incomplete.load(), 0u);
    EXPECT_GT(frames.load(), 0u);
    EXPECT_TRUE(same_bytes(job.latest()->light(s.ids[0])->source.position, src.position));
}

TEST(SkeletonJob, ShutdownWhileBusyIsClean) {
    const std::string spec = "builtin:two-rooms";
    const Scene scene = load(spec);
    // Destroyed during a rebuild with requests queued behind it.
    {
        GateVoxelizer gate(1);
        JobOptions options = options_at(64);
        options.voxelize = gate.fn();
        auto job = std::make_unique<SkeletonJob>(options);
        job->set_scene(scene);
        ASSERT_TRUE(gate.wait_started());
        for (const LightSource& l : test_lights(spec, scene)) job->add_light(l);
        job->set_scene(scene);
        gate.release();  // the voxelization goes on into build_skeleton while the job is being destroyed
        auto destroyed = std::async(std::launch::async, [&] { job.reset(); });
        ASSERT_EQ(destroyed.wait_for(kTimeout), std::future_status::ready);
    }
    // Destroyed while several light threads compute.
    {
        JobOptions options = options_at(kRes);
        options.light_threads = 3;
        auto job = std::make_unique<SkeletonJob>(options);
        Started s = start(*job, scene, test_lights(spec, scene));
        ASSERT_TRUE(s.snap);
        for (int i = 0; i < 5; ++i) {
            for (int k = 0; k < 8; ++k) job->add_light(point_light("extra", {-3.0 + 0.2 * k, 1.0 + 0.1 * i, 0.5}, {1, 1, 1}));
            HeuristicChoice h;
            h.heuristic = i % 2 ? Heuristic::Backward : Heuristic::Reflective;
            job->set_heuristic(h);
        }
        auto destroyed = std::async(std::launch::async, [&] { job.reset(); });
        ASSERT_EQ(destroyed.wait_for(kTimeout), std::future_status::ready);
        // Snapshots the renderer still holds stay valid after the job is gone.
        EXPECT_EQ(s.snap->lights.size(), 4u);
        EXPECT_EQ(s.snap->lights[0].irradiance->irradiance.size(), s.snap->skeleton->graph.node_count());
    }
}

// Closing the walkthrough during a rebuild must not wait for the build: the destructor returns within
// kCloseBound whatever step the res-256 rebuild is in (the skeleton build checks SkeletonOptions::cancel
// between its steps, inside the opening and every 2^16 collapse steps). Destroyed 0 to 3500 ms after the
// voxelizer returned: in the distance map (about 0.3 s at res 256), the opening (0.5 s), the collapse (3.4 s)
// and the mapping. Sanitizers slow every step several times.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
constexpr double kCloseBoundMs = 5000.0;
#else
constexpr double kCloseBoundMs = 500.0;
#endif

TEST(SkeletonJob, DestroyedDuringARes256RebuildReturnsWithinHalfASecond) {
    const Scene scene = load("builtin:two-rooms");
    for (int delay_ms : {0, 150, 500, 800, 2000, 3500}) {
        std::mutex m;
        std::condition_variable cv;
        bool voxelized = false;
        JobOptions options = options_at(256);
        // At the job's default nice 19, a machine busy with other work starves the worker, and how soon it
        // sees the flag is then the scheduler's choice: the test measures the job's own latency.
        options.worker_nice = 0;
        options.voxelize = [&](const Scene& s, int res) {
            Result<VoxelGrid> g = voxelize_scene(s, res);
            std::lock_guard lock(m);
            voxelized = true;
            cv.notify_all();
            return g;
        };
        auto job = std::make_unique<SkeletonJob>(options);
        job->set_scene(scene);
        for (const LightSource& l : light_sources(scene)) job->add_light(l);
        {
            std::unique_lock lock(m);
            ASSERT_TRUE(cv.wait_for(lock, kTimeout, [&] { return voxelized; }));
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
        const bool built = job->latest() != nullptr;  // the build outran the delay: nothing left to cancel
        const auto t0 = std::chrono::steady_clock::now();
        job.reset();
        const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        std::printf("destroyed %d ms into the res-256 skeleton build%s: the destructor took %.1f ms\n", delay_ms,
                    built ? " (already published)" : "", ms);
        EXPECT_LT(ms, kCloseBoundMs) << "destroyed " << delay_ms << " ms after the voxelization";
    }
}

TEST(SkeletonJob, ClosedDoorLeavesTheOtherRoomExactlyDark) {
    const Scene open = load("builtin:two-rooms");
    const Scene closed = load("builtin:two-rooms?door=closed");
    JobOptions options = options_at(64);
    options.incremental_edits = true;
    options.refine_edits = false;  // the edited skeleton is checked, so no whole build may replace it
    SkeletonJob job(options);
    Started s = start(job, open, light_sources(open));  // the lamp, in the room at x < 0
    ASSERT_TRUE(s.snap);
    ASSERT_EQ(s.snap->lights.size(), 1u);
    // Nodes clear of the divider (half thickness 0.05) on the far side.
    auto far_side = [](const SkeletonSnapshot& snap, auto&& fn) {
        const SkeletonGraph& g = snap.skeleton->graph;
        std::size_t count = 0;
        for (std::uint32_t n = 0; n < g.node_count(); ++n)
            if (g.position[n].x > 0.2) {
                fn(n);
                ++count;
            }
        return count;
    };
    std::size_t lit = 0;
    EXPECT_GT(far_side(*s.snap, [&](std::uint32_t n) { lit += s.snap->lights[0].irradiance->irradiance[n].x > 0.f; }), 0u);
    EXPECT_GT(lit, 0u) << "with the door open, light reaches the other room";

    ASSERT_TRUE(job.wait(job.set_scene(closed), kTimeout));
    // With JobOptions::incremental_edits the door's edit replayed the open door's collapse away from the doorway.
    const SkeletonRebuild& edit = job.latest()->skeleton->stats.rebuild;
    EXPECT_TRUE(edit.incremental) << edit.fallback;
    EXPECT_GT(edit.replayed, 0u);
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective}) {
        SCOPED_TRACE(std::string(heuristic_name(h)));
        HeuristicChoice c;
        c.heuristic = h;
        ASSERT_TRUE(job.wait(job.set_heuristic(c), kTimeout));
        const auto snap = job.latest();
        const NodeIrradiance& e = *snap->lights[0].irradiance;
        std::size_t nonzero = 0, near_lit = 0;
        EXPECT_GT(far_side(*snap,
                           [&](std::uint32_t n) {
                               nonzero += e.irradiance[n] != glm::vec3(0.f) || e.direction[n] != glm::vec3(0.f);
                           }),
                  0u);
        EXPECT_EQ(nonzero, 0u);
        for (std::uint32_t n = 0; n < snap->skeleton->graph.node_count(); ++n)
            near_lit += snap->skeleton->graph.position[n].x < -0.2 && e.irradiance[n].x > 0.f;
        EXPECT_GT(near_lit, 0u);
    }
    // Opening it again lights the other room again.
    ASSERT_TRUE(job.wait(job.set_scene(open), kTimeout));
    const auto reopened = job.latest();
    EXPECT_TRUE(reopened->skeleton->stats.rebuild.incremental) << reopened->skeleton->stats.rebuild.fallback;
    lit = 0;
    far_side(*reopened, [&](std::uint32_t n) { lit += reopened->lights[0].irradiance->irradiance[n].x > 0.f; });
    EXPECT_GT(lit, 0u);
}

// Without incremental edits no history is kept and a door edit is a whole build.
TEST(SkeletonJob, WithoutIncrementalEditsADoorIsAWholeBuild) {
    JobOptions options = options_at(kRes);
    SkeletonJob job(options);
    ASSERT_TRUE(job.wait(job.set_scene(load("builtin:two-rooms")), kTimeout));
    EXPECT_FALSE(job.latest()->skeleton->history);
    ASSERT_TRUE(job.wait(job.set_scene(load("builtin:two-rooms?door=closed")), kTimeout));
    EXPECT_FALSE(job.latest()->skeleton->stats.rebuild.incremental);
    EXPECT_FALSE(job.latest()->skeleton->history);
    ASSERT_TRUE(job.wait_settled(kTimeout));
    EXPECT_EQ(job.counters().refinements, 0u);
}

// By default a door edit is replayed, published, and then built whole once the job is idle: a settled job
// shows what a whole build of the current scene gives, whatever edits came before (the replay alone keeps
// earlier runs' tie-breaks far from the edit).
TEST(SkeletonJob, AnEditIsReplayedThenBuiltWholeOnceIdle) {
    const std::string spec = "builtin:two-rooms";
    const Scene open = load(spec), closed = load(spec + "?door=closed");
    const JobOptions options = defaults_at(64);
    EXPECT_TRUE(options.incremental_edits);
    EXPECT_TRUE(options.refine_edits);
    SkeletonJob job(options);
    Started s = start(job, open, test_lights(spec, open));
    ASSERT_TRUE(s.snap);
    ASSERT_TRUE(job.wait_settled(kTimeout));
    EXPECT_TRUE(s.snap->skeleton->history);
    EXPECT_EQ(job.counters().refinements, 0u);  // the first build was whole: nothing owed

    const JobOptions whole = options_at(options.res);
    for (const Scene* scene : {&closed, &open, &closed}) {
        const JobCounters c0 = job.counters();
        const Ticket edit = job.set_scene(*scene);
        ASSERT_TRUE(job.wait(edit, kTimeout));
        ASSERT_TRUE(job.wait_settled(kTimeout));
        const JobCounters c1 = job.counters();
        // Two snapshots: the replayed edit (only an incremental edit owes a whole build), then the whole one.
        EXPECT_EQ(c1.rebuilds - c0.rebuilds, 1u);
        EXPECT_EQ(c1.refinements - c0.refinements, 1u);
        EXPECT_EQ(c1.published - c0.published, 2u);
        const auto snap = job.latest();
        EXPECT_GE(snap->ticket, edit);
        EXPECT_FALSE(snap->skeleton->stats.rebuild.incremental);
        EXPECT_TRUE(snap->skeleton->history);  // the next edit replays this whole build's collapse
        expect_snapshot_matches(*snap, *scene, sync_build(*scene, whole), whole);
    }
}

// Settled means the whole build is latest(): polled while the job works through an edit and its whole
// build (the window where a waiter could see the debt paid before the snapshot is out is the lights'
// recomputation after the whole build's skeleton, so many lights widen it).
TEST(SkeletonJob, ASettledJobShowsTheWholeBuild) {
    const std::string spec = "builtin:two-rooms";
    const Scene open = load(spec), closed = load(spec + "?door=closed");
    SkeletonJob job(defaults_at(48));
    std::vector<LightSource> lights = test_lights(spec, open);
    for (int i = 0; i < 12; ++i) {
        LightSource l = lights[std::size_t(i) % lights.size()];
        l.name += "_" + std::to_string(i);
        l.position.x += 0.01 * i;
        lights.push_back(l);
    }
    ASSERT_TRUE(start(job, open, lights).snap);
    ASSERT_TRUE(job.wait_settled(kTimeout));
    for (int round = 0; round < 6; ++round) {
        job.set_scene(round % 2 == 0 ? closed : open);
        const auto t0 = std::chrono::steady_clock::now();
        while (!job.wait_settled(std::chrono::milliseconds(0))) {
            ASSERT_LT(std::chrono::steady_clock::now() - t0, kTimeout);
            std::this_thread::yield();
        }
        EXPECT_FALSE(job.latest()->skeleton->stats.rebuild.incremental) << "round " << round;
    }
    EXPECT_EQ(job.counters().refinements, 6u);
}

// Requests that arrive while the owed whole build runs cancel it; it is built once the queue is empty again,
// and the requests' results are on it.
TEST(SkeletonJob, RequestsDuringTheWholeBuildOfAnEditWin) {
    const std::string spec = "builtin:two-rooms";
    const Scene open = load(spec), closed = load(spec + "?door=closed");
    SkeletonJob job(defaults_at(64));
    Started s = start(job, open, test_lights(spec, open));
    ASSERT_TRUE(s.snap);
    ASSERT_TRUE(job.wait(job.set_scene(closed), kTimeout));
    LightSource src = s.snap->light(s.ids[0])->source;
    Ticket last = 0;
    for (int i = 0; i < 200; ++i) {  // a light dragged while the whole build is owed or running
        src.position.x = -1.2 + 0.002 * i;
        last = job.update_light(s.ids[0], src);
        if (i % 20 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    ASSERT_TRUE(job.wait(last, kTimeout));
    ASSERT_TRUE(job.wait_settled(kTimeout));
    EXPECT_EQ(job.counters().refinements, 1u);  // cancelled attempts are not counted
    std::printf("whole builds of the edit cancelled by the light's moves: %llu\n",
                (unsigned long long)job.counters().refinements_cancelled);
    const auto snap = job.latest();
    EXPECT_FALSE(snap->skeleton->stats.rebuild.incremental);
    EXPECT_TRUE(same_bytes(snap->light(s.ids[0])->source.position, src.position));
    const JobOptions whole = options_at(64);
    expect_snapshot_matches(*snap, closed, sync_build(closed, whole), whole);
}

TEST(SkeletonJob, ARefusedLightHasNoTableAndOthersAreUnaffected) {
    const std::string spec = "builtin:corridor";
    const Scene scene = load(spec);
    SkeletonJob job(options_at(kRes));
    Started s = start(job, scene, test_lights(spec, scene));
    ASSERT_TRUE(s.snap);
    LightSource bad = s.snap->light(s.ids[1])->source;
    bad.intensity = glm::dvec3(-1.0);
    ASSERT_TRUE(job.wait(job.update_light(s.ids[1], bad), kTimeout));
    const auto snap = job.latest();
    const SnapshotLight* l = snap->light(s.ids[1]);
    EXPECT_FALSE(l->error.empty());
    EXPECT_EQ(l->table, nullptr);
    EXPECT_EQ(l->irradiance, nullptr);
    EXPECT_EQ(changes_between(s.snap.get(), *snap).changed, std::vector<LightId>{s.ids[1]});
    EXPECT_EQ(snap->light(s.ids[0])->irradiance, s.snap->light(s.ids[0])->irradiance);

    // A geometry edit that fails keeps the old geometry and says why.
    GeometryEdit empty;
    empty.scene = std::make_shared<const Scene>();
    ASSERT_TRUE(job.wait(job.set_geometry(empty), kTimeout));
    const auto failed = job.latest();
    EXPECT_FALSE(failed->error.empty());
    EXPECT_EQ(failed->skeleton, snap->skeleton);

    // Fixing the light brings its table back.
    ASSERT_TRUE(job.wait(job.update_light(s.ids[1], s.snap->light(s.ids[1])->source), kTimeout));
    const auto fixed = job.latest();
    EXPECT_TRUE(fixed->light(s.ids[1])->error.empty());
    ASSERT_NE(fixed->light(s.ids[1])->irradiance, nullptr);
    expect_same_irradiance(*fixed->light(s.ids[1])->irradiance, *s.snap->light(s.ids[1])->irradiance);
}

TEST(SkeletonJob, AGridGivenWithTheEditIsUsedAsIs) {
    const Scene closed = load("builtin:two-rooms?door=closed");
    const Scene open = load("builtin:two-rooms");
    // A GPU voxelizer hands its grid over with the edit; here the CPU's grid of the closed door, paired
    // with the open scene, proves the job voxelized nothing itself.
    auto grid = voxelize_scene(closed, kRes);
    ASSERT_TRUE(grid);
    const JobOptions options = options_at(kRes);
    SkeletonJob job(options);
    GeometryEdit edit;
    edit.scene = std::make_shared<const Scene>(open);
    edit.grid = std::make_shared<const VoxelGrid>(*grid);
    job.set_geometry(edit);
    ASSERT_TRUE(job.wait(job.add_light(light_sources(open)[0]).ticket, kTimeout));
    const auto snap = job.latest();
    EXPECT_EQ(snap->grid, edit.grid);
    EXPECT_EQ(snap->timings.voxelize, 0.0);
    expect_snapshot_matches(*snap, closed, sync_build(closed, options), options);
}

}  // namespace
}  // namespace skelgi
