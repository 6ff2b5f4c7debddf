// Determinism: the same scene and options give bit-identical skeletons (graph, voxel->node
// map) and light tables / irradiance across runs, across light-thread counts, and with jobs running in
// parallel (which would expose any state the builders share between threads).
#include <future>
#include <memory>

#include <gtest/gtest.h>

#include "tests/job/job_test_util.h"

namespace skelgi {
namespace {

using namespace jobtest;

struct Case {
    std::string spec;
    int res;
};

class Determinism : public ::testing::TestWithParam<Case> {};

// Every light of the test scene under one heuristic, in a job with `threads` light threads.
std::shared_ptr<const SkeletonSnapshot> run_job(const Scene& scene, const std::vector<LightSource>& lights, int res,
                                                int threads, Heuristic h) {
    JobOptions o;
    o.res = res;
    o.light_threads = threads;
    o.heuristic.heuristic = h;
    SkeletonJob job(o);
    job.set_scene(scene);
    Ticket last = 0;
    for (const LightSource& l : lights) last = job.add_light(l).ticket;
    EXPECT_TRUE(job.wait(last, kTimeout));
    return job.latest();
}

void expect_same_snapshot(const SkeletonSnapshot& a, const SkeletonSnapshot& b) {
    ASSERT_TRUE(a.skeleton && b.skeleton);
    expect_same_grid(*a.grid, *b.grid);
    expect_same_skeleton(*a.skeleton, *b.skeleton);
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (std::size_t i = 0; i < a.lights.size(); ++i) {
        SCOPED_TRACE(a.lights[i].source.name);
        ASSERT_TRUE(a.lights[i].irradiance && b.lights[i].irradiance);
        expect_same_table(*a.lights[i].table, *b.lights[i].table);
        expect_same_irradiance(*a.lights[i].irradiance, *b.lights[i].irradiance);
    }
}

TEST_P(Determinism, SynchronousBuildsAreBitIdenticalAcrossRuns) {
    const Scene scene = load(GetParam().spec);
    JobOptions o;
    o.res = GetParam().res;
    const SyncBuild a = sync_build(scene, o), b = sync_build(scene, o);
    ASSERT_GT(a.skeleton.graph.node_count(), 0u);
    expect_same_grid(a.grid, b.grid);
    expect_same_skeleton(a.skeleton, b.skeleton);
    HeuristicSettings settings;
    for (const LightSource& l : test_lights(GetParam().spec, scene)) {
        auto la = light_skeleton(a.skeleton.graph, a.grid, a.skeleton.map, l, settings);
        auto lb = light_skeleton(b.skeleton.graph, b.grid, b.skeleton.map, l, settings);
        ASSERT_TRUE(la && lb);
        expect_same_table(la->table, lb->table);
        expect_same_irradiance(la->irradiance, lb->irradiance);
    }
}

TEST_P(Determinism, JobsAgreeAcrossThreadCountsAndWithTheSynchronousBuild) {
    const Scene scene = load(GetParam().spec);
    std::vector<LightSource> lights = test_lights(GetParam().spec, scene);
    // More lights than threads, so several threads really share the work.
    const std::size_t n = lights.size();
    for (std::size_t i = 0; i < n; ++i) {
        LightSource l = lights[i];
        l.name += "_dim";
        l.intensity *= 0.5;
        l.radiance *= 0.5;
        lights.push_back(l);
    }
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective}) {
        SCOPED_TRACE(std::string(heuristic_name(h)));
        const auto one = run_job(scene, lights, GetParam().res, 1, h);
        const auto two = run_job(scene, lights, GetParam().res, 2, h);
        const auto four = run_job(scene, lights, GetParam().res, 4, h);
        ASSERT_TRUE(one && two && four);
        expect_same_snapshot(*one, *two);
        expect_same_snapshot(*one, *four);
        JobOptions o;
        o.res = GetParam().res;
        expect_snapshot_matches(*one, scene, sync_build(scene, o), o);
    }
}

TEST_P(Determinism, ParallelJobsAgreeWithASequentialOne) {
    const Scene scene = load(GetParam().spec);
    const std::vector<LightSource> lights = test_lights(GetParam().spec, scene);
    const auto sequential = run_job(scene, lights, GetParam().res, 1, Heuristic::Backward);
    auto a = std::async(std::launch::async, [&] { return run_job(scene, lights, GetParam().res, 2, Heuristic::Backward); });
    auto b = std::async(std::launch::async, [&] { return run_job(scene, lights, GetParam().res, 1, Heuristic::Backward); });
    const auto pa = a.get(), pb = b.get();
    ASSERT_TRUE(sequential && pa && pb);
    expect_same_snapshot(*sequential, *pa);
    expect_same_snapshot(*sequential, *pb);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Determinism,
                         ::testing::Values(Case{"builtin:two-rooms", 48}, Case{"builtin:corridor", 48},
                                           Case{"builtin:two-rooms?door=closed", 40}),
                         [](const ::testing::TestParamInfo<Case>& param) {
                             std::string name = param.param.spec.substr(8) + "_" + std::to_string(param.param.res);
                             for (char& c : name)
                                 if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                             return name;
                         });

}  // namespace
}  // namespace skelgi
