// The region transport against what must hold whatever its discretisation: energy balance in a closed
// box of one albedo, exact darkness where no light can go, and the same terms through the job as through
// the pipeline.
#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/skeleton_job.h"
#include "engine/pipeline/transport.h"
#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"
#include "reference/surface_rays.h"
#include "tests/support/box_scenes.h"

namespace skelgi::test {
namespace {

constexpr double kPi = 3.14159265358979323846;

struct Built {
    Scene scene;
    SceneGeometry geometry;
    SceneTransport transport;
};

Built build(Scene scene, int res, double albedo = -1.0, const TransportOptions& options = {}) {
    Built b;
    b.scene = std::move(scene);
    if (albedo >= 0.0)
        for (Material& m : b.scene.materials) m.albedo = glm::vec3(float(albedo));
    GeometryOptions g;
    g.res = res;
    Result<SceneGeometry> geo = build_geometry(b.scene, g);
    EXPECT_TRUE(geo) << geo.error().message;
    b.geometry = std::move(*geo);
    TransportSetup setup;
    setup.rays = reference::make_surface_rays;
    setup.options = options;
    Result<SceneTransport> t = build_scene_transport(b.scene, b.geometry.grid, b.geometry.skeleton, setup);
    EXPECT_TRUE(t) << t.error().message;
    b.transport = std::move(*t);
    return b;
}

Built build(const std::string& spec, int res, double albedo = -1.0, const TransportOptions& options = {}) {
    Result<Scene> s = load_scene(spec);
    EXPECT_TRUE(s) << s.error().message;
    return build(s ? std::move(*s) : Scene{}, res, albedo, options);
}

// In a closed enclosure of one albedo rho, all of a light's flux Phi lands on the walls, and what they
// reflect lands on them again: the area-weighted mean indirect irradiance is rho / (1 - rho) Phi / A_total,
// whatever the shape (energy balance of the infinite bounce series). The Cornell box is closed on every side.
TEST(Transport, ClosedBoxKeepsEnergy) {
    const double rho = 0.5;
    Built b = build("builtin:cornell", 48, rho);
    const RegionTransport& tr = *b.transport.transport;
    ASSERT_GT(tr.receivers, 1000u);
    const std::vector<LightSource> lights = light_sources(b.scene);
    ASSERT_EQ(lights.size(), 1u);
    Result<LightTable> table = build_light_table(b.geometry.skeleton, b.geometry.grid, lights[0]);
    ASSERT_TRUE(table) << table.error().message;
    TransportLightStats stats;
    const NodeIrradiance e = transport_irradiance(tr, *b.transport.rays, *table, lights[0], &stats);
    // The area-weighted mean over the room's patches: each patch's mean is its region's face of its class.
    double area = 0.0, sum = 0.0;
    for (std::uint32_t p = 0; p < tr.patch_count; ++p) {
        const std::uint32_t k = tr.patch_region[p];
        // The room only: the blocks' closed insides are void too (the voxelizer marks surfaces), and get
        // receivers of their own that no light reaches.
        if (table->distance[tr.partition->node[k]] >= kUnreachable) continue;
        area += tr.patch_area[p];
        sum += double(tr.patch_area[p]) * double(e.faces[k][tr.patch_class[p]].x);
    }
    const double flux = 4.0 * kPi * lights[0].intensity.x;
    const double expected = rho / (1.0 - rho) * flux / area;
    std::printf("closed box: mean indirect %.3f W/m^2, energy balance %.3f, %zu receivers, %u regions, %d sweeps, "
                "%d coarse corrections\n",
                sum / area, expected, tr.receivers, tr.region_count, stats.iterations, stats.coarse_corrections);
    EXPECT_NEAR(sum / area, expected, 0.05 * expected) << "receiver area " << area << " m^2, " << stats.iterations
                                                        << " sweeps";
    // What the receivers cover: the box's 6 walls of 2 x 2 m and the blocks' faces in the room (1.8 and
    // 3.24 m^2, less their 2 x 0.36 m^2 footprints on the floor): 28.3 m^2.
    EXPECT_NEAR(area, 28.3, 0.6);
    EXPECT_GT(stats.iterations, 1);
    // Every region of the lit box gets light, the ceiling's too (it faces away from nothing but the lamp).
    for (std::uint32_t k = 0; k < tr.region_count; ++k)
        if (tr.region_area[k] > 0.0f && table->distance[tr.partition->node[k]] < kUnreachable) {
            EXPECT_GT(e.irradiance[k].x, 0.0f) << "region " << k;
        }
}

// A 4 x 4 x 2 m box open at the top under a sun straight down (E_s = 6 W/m^2, albedo 0.5): E_s 16 m^2
// enters. The floor sends rho of it on, of which the walls catch 1 - F = 0.585 (F = 0.415, the view factor
// between parallel 4 m squares 2 m apart; Howell's catalogue C-11) before any of it can escape, and no more
// than rho / (1 - rho) of what entered is ever reflected. So the mean indirect irradiance over the box's
// 48 m^2 lies between 0.585 rho E_s 16 / 48 and rho / (1 - rho) E_s 16 / 48. With a lid nothing enters.
TEST(Transport, SunlightThroughAnOpenRoof) {
    for (bool lid : {false, true}) {
        SCOPED_TRACE(lid ? "closed" : "open");
        Scene s = box_under_sun(lid);
        // A small block 2 m above a corner of the rim, whose shadow falls on the rim: the grid then holds
        // the sky over the box (else the void above it is the grid's thin margin, which has no regions).
        add_box_minmax(s.meshes[0], {2.0f, 3.9f, 2.0f}, {2.1f, 4.0f, 2.1f});
        Built b = build(std::move(s), 48);
        const RegionTransport& tr = *b.transport.transport;
        const LightSource light = light_sources(b.scene)[0];
        Result<LightTable> table = build_light_table(b.geometry.skeleton, b.geometry.grid, light);
        ASSERT_TRUE(table) << table.error().message;
        const NodeIrradiance e = transport_irradiance(tr, *b.transport.rays, *table, light);
        // The inside's patches: those whose receivers lie within the walls, below the rim.
        double area = 0.0, sum = 0.0;
        for (std::uint32_t p = 0; p < tr.patch_count; ++p) {
            const std::uint32_t k = tr.patch_region[p];
            const glm::dvec3 c = tr.partition->graph.position[k];
            if (std::abs(c.x) > 2.0 || std::abs(c.z) > 2.0 || c.y < 0.0 || c.y > 2.0) continue;
            area += tr.patch_area[p];
            sum += double(tr.patch_area[p]) * double(e.faces[k][tr.patch_class[p]].x);
        }
        ASSERT_GT(area, 0.0) << tr.patch_count << " patches, " << tr.region_count << " regions";
        const double mean = sum / area, rho = 0.5, in = 6.0 * 16.0 / 48.0;
        std::printf("sun through %s roof: mean indirect %.3f W/m^2 over %.1f m^2 (bounds %.3f .. %.3f)\n",
                    lid ? "a closed" : "an open", mean, area, 0.585 * rho * in, rho / (1.0 - rho) * in);
        if (lid) {
            EXPECT_EQ(mean, 0.0);
        } else {
            EXPECT_GT(mean, 0.585 * rho * in);
            EXPECT_LT(mean, rho / (1.0 - rho) * in);
        }
    }
}

// Behind a closed door no light arrives: every node there reads exactly 0, while the lamp's room is lit.
TEST(Transport, SealedRoomIsExactlyZero) {
    Built b = build("builtin:two-rooms?door=closed", 48);
    const RegionTransport& tr = *b.transport.transport;
    const std::vector<LightSource> lights = light_sources(b.scene);
    ASSERT_FALSE(lights.empty());
    Result<LightTable> table = build_light_table(b.geometry.skeleton, b.geometry.grid, lights[0]);
    ASSERT_TRUE(table) << table.error().message;
    const NodeIrradiance e = transport_irradiance(tr, *b.transport.rays, *table, lights[0]);
    std::size_t dark = 0, lit = 0;
    for (std::uint32_t k = 0; k < tr.region_count; ++k) {
        const bool unreachable = table->distance[tr.partition->node[k]] >= kUnreachable;
        if (unreachable) {
            ++dark;
            EXPECT_EQ(e.irradiance[k], glm::vec3(0.0f)) << "region " << k;
            for (const glm::vec3& face : e.faces[k]) EXPECT_EQ(face, glm::vec3(0.0f)) << "region " << k;
        } else if (e.irradiance[k].x > 0.0f) {
            ++lit;
        }
    }
    EXPECT_GT(dark, 0u);
    EXPECT_GT(lit, 0u);
}

// A moved light's solve starts from its last solution's bounced part: fewer sweeps, the same answer to
// within the tolerance (each sweep stops once no patch changes by more than 1 %).
TEST(Transport, AMovedLightStartsFromItsLastSolution) {
    Built b = build("builtin:two-rooms", 48);
    const RegionTransport& tr = *b.transport.transport;
    const LightSource light = light_sources(b.scene)[0];
    LightSource moved = light;
    moved.position += glm::dvec3(0.1, 0.0, 0.0);
    Result<LightTable> table = build_light_table(b.geometry.skeleton, b.geometry.grid, light);
    Result<LightTable> moved_table = build_light_table(b.geometry.skeleton, b.geometry.grid, moved);
    ASSERT_TRUE(table && moved_table);
    const NodeIrradiance before = transport_irradiance(tr, *b.transport.rays, *table, light);
    ASSERT_EQ(before.radiosity.size(), tr.patch_count);
    TransportLightStats cold_stats, warm_stats;
    const NodeIrradiance cold = transport_irradiance(tr, *b.transport.rays, *moved_table, moved, &cold_stats);
    const NodeIrradiance warm = transport_irradiance(tr, *b.transport.rays, *moved_table, moved, &warm_stats, &before);
    EXPECT_LT(warm_stats.iterations, cold_stats.iterations);
    double diff = 0.0, sum = 0.0;
    for (std::uint32_t k = 0; k < tr.region_count; ++k)
        for (int f = 0; f < 6; ++f) {
            diff += std::abs(double(warm.faces[k][std::size_t(f)].y) - double(cold.faces[k][std::size_t(f)].y));
            sum += double(cold.faces[k][std::size_t(f)].y);
        }
    ASSERT_GT(sum, 0.0);
    EXPECT_LT(diff / sum, 0.03) << cold_stats.iterations << " sweeps cold, " << warm_stats.iterations << " warm";
    // Another transport's solution (a different patch count) is not used.
    NodeIrradiance foreign = before;
    foreign.radiosity.pop_back();
    TransportLightStats foreign_stats;
    transport_irradiance(tr, *b.transport.rays, *moved_table, moved, &foreign_stats, &foreign);
    EXPECT_EQ(foreign_stats.iterations, cold_stats.iterations);
}

// The coarse level changes how the bounces are solved, not what they solve: the same patches and transfers
// (same seed) give the same terms to within the tolerance, with fewer passes over the transfers (sweeps plus
// the corrections' residual passes) in a closed room of high albedo, where plain sweeps are slowest.
TEST(Transport, TheCoarseLevelSolvesTheSameBouncesInFewerPasses) {
    TransportOptions plain;
    plain.coarse_cell_voxels = 0;
    Built fine = build("builtin:cornell", 64, 0.8, plain);
    Built coarse = build("builtin:cornell", 64, 0.8);
    const RegionTransport& a = *fine.transport.transport;
    const RegionTransport& c = *coarse.transport.transport;
    ASSERT_EQ(a.patch_count, c.patch_count);
    ASSERT_EQ(a.coarse_count, 0u);
    ASSERT_GT(c.coarse_count, 1u);
    ASSERT_LT(c.coarse_count, c.patch_count / 4);
    const LightSource light = light_sources(fine.scene)[0];
    Result<LightTable> table = build_light_table(fine.geometry.skeleton, fine.geometry.grid, light);
    ASSERT_TRUE(table) << table.error().message;
    TransportLightStats plain_stats, coarse_stats;
    const NodeIrradiance x = transport_irradiance(a, *fine.transport.rays, *table, light, &plain_stats);
    const NodeIrradiance y = transport_irradiance(c, *coarse.transport.rays, *table, light, &coarse_stats);
    double diff = 0.0, sum = 0.0, worst = 0.0;
    for (std::uint32_t k = 0; k < a.region_count; ++k)
        for (std::size_t f = 0; f < 6; ++f) {
            const double u = double(x.faces[k][f].y), v = double(y.faces[k][f].y);
            diff += std::abs(u - v);
            sum += u;
            if (u > 0.0) worst = std::max(worst, std::abs(u - v) / u);
        }
    ASSERT_GT(sum, 0.0);
    std::printf("coarse level: %u groups of %u patches; %d sweeps plain, %d sweeps + %d corrections; mean "
                "difference %.4f, largest %.4f\n",
                c.coarse_count, c.patch_count, plain_stats.iterations, coarse_stats.iterations,
                coarse_stats.coarse_corrections, diff / sum, worst);
    EXPECT_EQ(plain_stats.coarse_corrections, 0);
    EXPECT_GT(coarse_stats.coarse_corrections, 0);
    EXPECT_LT(coarse_stats.iterations + coarse_stats.coarse_corrections, plain_stats.iterations);
    EXPECT_LT(diff / sum, 0.02);
    EXPECT_LT(worst, 0.1);
}

// A closed 4 x 4 x 2 m box lit by a 3.6 x 0.1 m strip under its lid, along x, at depth z.
Scene strip_room(float z) {
    Scene s = box_open_to_sky(true);
    s.source = "test:strip-room";
    Material lamp{"lamp", glm::vec3(0.0f), -1, {}};
    lamp.emission = glm::vec3(20.0f);
    s.materials.push_back(lamp);
    Mesh m;
    m.name = "strip";
    m.material = 1;
    const float y = 1.9f;  // facing down (counter-clockwise seen from below)
    m.positions = {{-1.8f, y, z - 0.05f}, {1.8f, y, z - 0.05f}, {1.8f, y, z + 0.05f}, {-1.8f, y, z + 0.05f}};
    m.normals.assign(4, glm::vec3(0.0f, -1.0f, 0.0f));
    m.indices = {0, 1, 2, 0, 2, 3};
    s.meshes.push_back(m);
    add_emissive_mesh_lights(s);
    return s;
}

// The indirect light on the lid's underside (faces of class -y), area-weighted, over its ends (|x| > 1.3 m)
// and over its middle (|x| < 0.7 m). The floor under a strip is lit along its length and lights the lid
// above the ends; a disc of its area at its centre lights the floor, and so the lid, mostly in the middle.
std::array<double, 2> lid_ends_and_middle(const RegionTransport& tr, const NodeIrradiance& e) {
    std::array<double, 2> sum{0.0, 0.0}, area{0.0, 0.0};
    for (std::uint32_t p = 0; p < tr.patch_count; ++p) {
        const std::uint32_t k = tr.patch_region[p], c = tr.patch_class[p];
        const glm::dvec3 x = tr.partition->graph.position[k];
        if (c != 3 || x.y < 1.0) continue;
        const double ax = std::abs(x.x);
        if (ax > 0.7 && ax < 1.3) continue;
        const std::size_t i = ax >= 1.3 ? 0 : 1;
        sum[i] += double(tr.patch_area[p]) * double(e.faces[k][c].y);
        area[i] += double(tr.patch_area[p]);
    }
    return {area[0] > 0.0 ? sum[0] / area[0] : 0.0, area[1] > 0.0 ? sum[1] / area[1] : 0.0};
}

// A moved area light, before its geometry is rebuilt (the walkthrough's drag; sweep --light-move), is lit
// from its own emitter's points carried to its new centre: what a transport built with the strip there
// gives, to within the sampling of two builds, and not what a disc of its area gives.
TEST(Transport, AMovedAreaLightCarriesItsEmitterAlong) {
    Built at_back = build(strip_room(-1.5f), 48);
    Built at_front = build(strip_room(1.5f), 48);
    const LightSource before = light_sources(at_back.scene)[0], after = light_sources(at_front.scene)[0];
    ASSERT_EQ(before.name, after.name);
    ASSERT_GT(glm::length(after.position - before.position), 2.9);
    const RegionTransport& tr = *at_back.transport.transport;
    const RegionTransport& ref = *at_front.transport.transport;
    Result<LightTable> table = build_light_table(at_back.geometry.skeleton, at_back.geometry.grid, after);
    Result<LightTable> ref_table = build_light_table(at_front.geometry.skeleton, at_front.geometry.grid, after);
    ASSERT_TRUE(table && ref_table);
    const std::array<double, 2> moved = lid_ends_and_middle(tr, transport_irradiance(tr, *at_back.transport.rays, *table, after));
    const std::array<double, 2> built = lid_ends_and_middle(ref, transport_irradiance(ref, *at_front.transport.rays, *ref_table, after));
    LightSource unknown = after;  // no emitter of this name: a disc of its area
    unknown.name = "not-in-the-scene";
    const std::array<double, 2> disc = lid_ends_and_middle(tr, transport_irradiance(tr, *at_back.transport.rays, *table, unknown));
    std::printf("moved strip, lid's ends and middle: %.4f, %.4f W/m^2; built there %.4f, %.4f; as a disc %.4f, %.4f\n",
                moved[0], moved[1], built[0], built[1], disc[0], disc[1]);
    ASSERT_GT(built[0], 0.0);
    ASSERT_GT(built[1], 0.0);
    EXPECT_NEAR(moved[0] / built[0], 1.0, 0.08);
    EXPECT_NEAR(moved[1] / built[1], 1.0, 0.08);
    // The test can tell the two apart: the disc sends less of the light to the lid's ends.
    EXPECT_LT((disc[0] / disc[1]) / (built[0] / built[1]), 0.85);
}

// A job in transport mode at res 32, with the reference's rays or none.
JobOptions transport_job(bool with_rays) {
    JobOptions o;
    o.res = 32;
    o.heuristic.heuristic = Heuristic::Transport;
    if (with_rays) o.surface_rays = reference::make_surface_rays;
    o.worker_nice = 0;
    return o;
}

// The job's transport mode publishes the terms the pipeline computes (same build, same light).
TEST(Transport, JobMatchesPipeline) {
    Result<Scene> s = load_scene("builtin:cornell");
    ASSERT_TRUE(s);
    auto scene = std::make_shared<const Scene>(std::move(*s));
    SkeletonJob job(transport_job(true));
    job.set_geometry({scene, nullptr});
    const std::vector<LightSource> lights = light_sources(*scene);
    const SkeletonJob::Added a = job.add_light(lights[0]);
    ASSERT_TRUE(job.wait(a.ticket, std::chrono::minutes(5)));
    std::shared_ptr<const SkeletonSnapshot> snap = job.latest();
    ASSERT_TRUE(snap);
    const SnapshotLight* l = snap->light(a.id);
    ASSERT_NE(l, nullptr);
    ASSERT_TRUE(l->error.empty()) << l->error;
    ASSERT_TRUE(l->indirect);
    EXPECT_GT(snap->timings.transport, 0.0);

    GeometryOptions g;
    g.res = 32;
    HeuristicSettings hs;
    hs.heuristic = Heuristic::Transport;
    TransportSetup setup;
    setup.rays = reference::make_surface_rays;
    Result<std::unique_ptr<SceneSkeleton>> direct = build_scene_skeleton(*scene, g, hs, &setup);
    ASSERT_TRUE(direct) << direct.error().message;
    const NodeIrradiance& want = (*direct)->lighting.lights[0].indirect;
    ASSERT_EQ(l->indirect->irradiance.size(), want.irradiance.size());
    ASSERT_EQ(l->indirect->faces.size(), want.faces.size());
    for (std::size_t k = 0; k < want.irradiance.size(); ++k) {
        EXPECT_EQ(l->indirect->irradiance[k], want.irradiance[k]) << "region " << k;
        EXPECT_EQ(l->indirect->faces[k], want.faces[k]) << "region " << k;
    }
}

// Without a ray tracer the mode cannot run: the light says so, the job keeps going.
TEST(Transport, JobWithoutRaysReportsIt) {
    Result<Scene> s = load_scene("builtin:cornell");
    ASSERT_TRUE(s);
    auto scene = std::make_shared<const Scene>(std::move(*s));
    SkeletonJob job(transport_job(false));
    job.set_geometry({scene, nullptr});
    const SkeletonJob::Added a = job.add_light(light_sources(*scene)[0]);
    ASSERT_TRUE(job.wait(a.ticket, std::chrono::minutes(5)));
    const SnapshotLight* l = job.latest()->light(a.id);
    ASSERT_NE(l, nullptr);
    EXPECT_NE(l->error.find("no ray tracer"), std::string::npos) << l->error;
    EXPECT_FALSE(l->indirect);
}

}  // namespace
}  // namespace skelgi::test
