// The heuristics and point queries on real scenes, through the skeleton builder: exact zeros behind a closed
// door, exact direct light, finite values everywhere, every heuristic on every test scene.
#include <cmath>
#include <filesystem>

#include <gtest/gtest.h>

#include "engine/pipeline/estimate_points.h"
#include "engine/pipeline/pipeline.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/scene_grid.h"
#include "engine/scene/geometry.h"
#include "engine/scene/scene.h"
#include "skeleton/bounce.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/reflectivity.h"
#include "util/config.h"
#include "skeleton/skeleton.h"
#include "skeleton/voxelize_cpu.h"
#include "tests/support/box_scenes.h"

namespace skelgi {
namespace {

struct Built {
    Scene scene;
    VoxelGrid grid;
    Skeleton skeleton;
};

// Voxelizes as `skelgi` does (scene bounds, every mesh), without depending on the CLI's helper.
Built build(const std::string& spec, int res) {
    Built b;
    auto scene = load_scene(spec);
    EXPECT_TRUE(scene) << (scene ? "" : scene.error().message);
    if (!scene) return b;
    b.scene = std::move(*scene);
    auto grid = make_grid(b.scene.bounds(), res, std::size_t(2) << 30);
    EXPECT_TRUE(grid) << (grid ? "" : grid.error().message);
    if (!grid) return b;
    b.grid = std::move(*grid);
    for (const Mesh& m : b.scene.meshes) voxelize_triangles(b.grid, m.positions, m.indices);
    auto skeleton = build_skeleton(b.grid);
    EXPECT_TRUE(skeleton) << (skeleton ? "" : skeleton.error().message);
    if (skeleton) b.skeleton = std::move(*skeleton);
    return b;
}

QueryPoint point(std::string name, glm::dvec3 p, glm::dvec3 n) { return {std::move(name), p, n}; }

bool finite(glm::dvec3 v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

TEST(SceneLights, ClosedDoorLeavesTheOtherRoomExactlyDark) {
    Built b = build("builtin:two-rooms?door=closed", 64);
    ASSERT_GT(b.skeleton.graph.node_count(), 0u);
    const std::vector<QueryPoint> pts = {point("lit_floor", {-2, 0, 0}, {0, 1, 0}), point("dark_floor", {2, 0, 0}, {0, 1, 0}),
                                         point("dark_wall", {3.99, 1.5, 0}, {-1, 0, 0})};
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective})
        for (EstimateTerms terms : {EstimateTerms::HeuristicOnly, EstimateTerms::ExactDirectPlusIndirect}) {
            EstimateOptions options;
            options.terms = terms;
            auto r = estimate_points(b.scene, b.grid, b.skeleton, pts, h, options);
            ASSERT_TRUE(r) << r.error().message;
            EXPECT_GT((*r)[0].E.x, 0.0) << heuristic_name(h);
            EXPECT_EQ((*r)[1].E, glm::dvec3(0.0)) << heuristic_name(h);
            EXPECT_EQ((*r)[2].E, glm::dvec3(0.0)) << heuristic_name(h);
            EXPECT_EQ((*r)[1].direction, glm::dvec3(0.0));
            EXPECT_NE((*r)[1].node, kNoNode);  // dark, but it does have a node
        }
}

TEST(SceneLights, OpenDoorLetsLessLightIntoTheSecondRoom) {
    Built b = build("builtin:two-rooms", 64);
    const std::vector<QueryPoint> pts = {point("near", {-2, 0, 1}, {0, 1, 0}), point("far", {2.5, 0, 1}, {0, 1, 0})};
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective}) {
        auto r = estimate_points(b.scene, b.grid, b.skeleton, pts, h);
        ASSERT_TRUE(r) << r.error().message;
        EXPECT_GT((*r)[1].E.x, 0.0) << heuristic_name(h);
        EXPECT_LT((*r)[1].E.x, (*r)[0].E.x) << heuristic_name(h);
        EXPECT_NEAR(glm::length((*r)[1].direction), 1.0, 1e-9);
    }
}

TEST(SceneLights, ExactDirectTermIsTheInverseSquareLaw) {
    Built b = build("builtin:cornell", 64);
    // Floor centre, straight below the 10 W/sr light at height 1.9, and the same point facing down.
    const std::vector<QueryPoint> pts = {point("floor", {0.0, 0.0, 0.0}, {0, 1, 0}), point("under", {0.0, 0.0, 0.0}, {0, -1, 0})};
    EstimateOptions exact;
    exact.terms = EstimateTerms::ExactDirectPlusIndirect;
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward}) {
        auto with_direct = estimate_points(b.scene, b.grid, b.skeleton, pts, h, exact);
        HeuristicSettings settings;
        settings.heuristic = h;
        auto lighting = light_scene(b.scene, b.grid, b.skeleton, settings);
        ASSERT_TRUE(with_direct && lighting);
        ASSERT_NE((*with_direct)[0].node, kNoNode);
        ASSERT_NE((*with_direct)[1].node, kNoNode);
        const double share0 = lighting->lights[0].indirect.irradiance[(*with_direct)[0].node].x;
        const double share1 = lighting->lights[0].indirect.irradiance[(*with_direct)[1].node].x;
        // Exact direct light (I / d^2 facing the light, 0 facing away) plus the node's indirect share.
        EXPECT_NEAR((*with_direct)[0].E.x - share0, 10.0 / (double(1.9f) * double(1.9f)), 1e-6);  // the scene stores floats
        EXPECT_EQ((*with_direct)[1].E.x, share1);  // facing away (into the floor slab): no direct light
        // The direct light comes from straight above.
        EXPECT_GT((*with_direct)[0].direction.y, 0.5);
    }
}

TEST(SceneLights, EveryHeuristicIsFiniteOnEveryTestScene) {
    std::vector<std::string> specs = {"builtin:cornell", "builtin:two-rooms", "builtin:corridor"};
    const std::filesystem::path shared = SKELGI_SHARED_SCENES;
    const std::filesystem::path scenes = std::filesystem::path(SKELGI_SOURCE_DIR) / "tests/scenes";
    if (std::filesystem::exists(shared / "corridor")) {
        specs.push_back((scenes / "corridor.json").string());
        specs.push_back((scenes / "veach-door.json").string());
    } else {
        std::printf("note: %s absent: the shared corridor and Veach door are not checked here\n", shared.c_str());
    }
    for (const std::string& spec : specs) {
        Built b = build(spec, 64);
        if (b.skeleton.graph.node_count() == 0) {
            ADD_FAILURE() << spec << ": no skeleton";
            continue;
        }
        const NodeReflectivity refl = scene_reflectivity(b.scene, b.grid, b.skeleton.map, b.skeleton.graph.node_count());
        HeuristicSettings settings;
        settings.reflectivity = &refl;
        for (const LightSource& light : light_sources(b.scene))
            for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective}) {
                settings.heuristic = h;
                auto lit = light_skeleton(b.skeleton.graph, b.grid, b.skeleton.map, light, settings);
                ASSERT_TRUE(lit) << spec << ": " << lit.error().message;
                std::size_t lit_nodes = 0;
                for (std::size_t n = 0; n < lit->irradiance.irradiance.size(); ++n) {
                    const glm::dvec3 e(lit->irradiance.irradiance[n]);
                    ASSERT_TRUE(finite(e) && e.x >= 0.0) << spec << " node " << n;
                    lit_nodes += e.x > 0.0;
                }
                EXPECT_GT(lit_nodes, 0u) << spec << " " << heuristic_name(h) << " " << light.name;
            }
    }
}

// An open-topped 4 x 2 x 4 m box lit by a point light 20 m above it: the light grows neither the bounds nor
// the grid, it is not moved (no warning), its table keeps it 20 m up, and the heuristic's floor value follows
// the inverse-square law from there (moved onto the grid's margin it would read ~40 times too bright).
TEST(SceneLights, LightOutsideTheGeometryStaysOutsideTheGrid) {
    Scene s = test::box_open_to_sky();
    const Aabb geometry = s.bounds();
    Light sun;
    sun.name = "high";
    sun.position = {0.0f, 20.0f, 0.0f};
    sun.intensity = glm::vec3(400.0f);
    s.lights.push_back(sun);
    EXPECT_EQ(s.bounds().max, geometry.max);
    EXPECT_EQ(s.bounds().min, geometry.min);
    auto grid = voxelize_scene(s, 64);
    ASSERT_TRUE(grid) << grid.error().message;
    EXPECT_FALSE(grid->inside(grid->voxel_of(glm::dvec3(sun.position))));
    EXPECT_NEAR(grid->voxel_size, 4.2 / 61.0, 1e-6);  // the longest side (4.2 m) over res - 3

    auto built = build_scene_skeleton(s, 64, Heuristic::Backward);
    ASSERT_TRUE(built) << built.error().message;
    const SceneSkeleton& sk = **built;
    EXPECT_TRUE(sk.lighting.warnings.empty()) << sk.lighting.warnings.front();
    ASSERT_EQ(sk.lighting.lights.size(), 1u);
    const LightTable& t = sk.lighting.lights[0].table;
    EXPECT_EQ(t.light_position, glm::dvec3(sun.position));
    EXPECT_GT(t.light_to_node, 17.0);
    const std::vector<QueryPoint> pts = {point("floor", {0.0, 0.0, 0.0}, {0, 1, 0})};
    for (Heuristic h : {Heuristic::Backward, Heuristic::Forward}) {
        auto r = estimate_points(s, sk.grid, sk.skeleton, pts, h);
        ASSERT_TRUE(r) << r.error().message;
        const double exact = 400.0 / (20.0 * 20.0);
        EXPECT_GT((*r)[0].E.x, 0.25 * exact) << heuristic_name(h);
        EXPECT_LT((*r)[0].E.x, 4.0 * exact) << heuristic_name(h);
    }
}


// The sun enters the void where a node sees the sky against its direction: the open box's floor node does,
// and gets the sun's irradiance from every heuristic; the exact direct term is E_s cos(theta). A lid seals
// the box: every heuristic and the direct term give exactly 0 inside.
TEST(SceneLights, TheSunEntersWhereTheSkyIsSeen) {
    for (bool lid : {false, true}) {
        SCOPED_TRACE(lid ? "closed" : "open");
        const Scene s = test::box_under_sun(lid);
        auto built = build_scene_skeleton(s, 48, Heuristic::Backward);
        ASSERT_TRUE(built) << built.error().message;
        const SceneSkeleton& sk = **built;
        ASSERT_EQ(sk.lighting.lights.size(), 1u);
        const LightTable& t = sk.lighting.lights[0].table;
        EXPECT_EQ(t.travel, glm::dvec3(0.0, -1.0, 0.0));
        ASSERT_EQ(t.entry_share.size(), sk.skeleton.graph.node_count());
        std::size_t entries = 0;
        for (std::uint32_t c = 0; c < t.entry_share.size(); ++c) {
            const bool entry = t.entry_share[c] > 0.0;
            entries += entry;
            if (entry) {
                EXPECT_EQ(t.distance[c], 0.0);
                EXPECT_TRUE(sees_light(t, sk.grid, sk.skeleton.graph.position[c]));
            }
        }
        EXPECT_GT(entries, 0u) << "the void around the box sees the sky";
        // The rule (skeleton/heuristics.h): E_s times the entry share at an entry node, E_s share R^2 /
        // (R^2 + d^2) of its path's entry node beyond.
        const NodeIrradiance& v = sk.lighting.lights[0].irradiance;
        for (std::uint32_t c = 0; c < t.entry_share.size(); ++c) {
            if (t.entry_share[c] > 0.0) {
                EXPECT_LE(t.entry_share[c], 1.0);
                EXPECT_FLOAT_EQ(v.irradiance[c].x, float(6.0 * t.entry_share[c])) << "entry node " << c;
            } else {
                EXPECT_FALSE(sees_light(t, sk.grid, sk.skeleton.graph.position[c])) << "node " << c;
                if (t.distance[c] >= kUnreachable) {
                    EXPECT_EQ(v.irradiance[c], glm::vec3(0.0f)) << "node " << c;
                }
            }
        }
        const std::vector<QueryPoint> pts = {point("floor", {0.3, 0.0, -0.4}, {0, 1, 0}),
                                             point("wall", {-2.0, 1.0, 0.5}, {1, 0, 0})};
        for (Heuristic h : {Heuristic::Backward, Heuristic::Forward, Heuristic::Reflective}) {
            auto r = estimate_points(s, sk.grid, sk.skeleton, pts, h);
            ASSERT_TRUE(r) << r.error().message;
            EstimateOptions exact;
            exact.terms = EstimateTerms::ExactDirectPlusIndirect;
            auto d = estimate_points(s, sk.grid, sk.skeleton, pts, h, exact);
            ASSERT_TRUE(d) << d.error().message;
            if (lid) {
                for (std::size_t i = 0; i < pts.size(); ++i) {
                    EXPECT_EQ((*r)[i].E, glm::dvec3(0.0)) << heuristic_name(h) << " " << pts[i].name;
                    EXPECT_EQ((*d)[i].E, glm::dvec3(0.0)) << heuristic_name(h) << " " << pts[i].name;
                }
            } else {
                EXPECT_GT((*r)[0].E.x, 0.0) << heuristic_name(h) << ": the floor's node sees the sky";
                EXPECT_LE((*r)[0].E.x, 6.0 + 1e-5) << heuristic_name(h) << ": no more than the sun's own irradiance";
                EXPECT_GT((*d)[0].E.x, 6.0) << heuristic_name(h) << ": exact direct 6 W/m^2 plus an indirect share";
                EXPECT_GT((*d)[1].E.x, 0.0) << heuristic_name(h) << ": the wall gets its indirect share";
            }
        }
    }
}

// An enclosure open to the sky keeps only part of each bounce (skeleton/bounce.h): the box without its lid
// has nodes that see the sky and a smaller gain, rho (1 - s) / (1 - rho (1 - s)) with s its enclosure's sky
// fraction; with the lid every sky fraction is exactly 0 and the gain is rho / (1 - rho) as before.
TEST(SceneLights, AnEnclosureOpenToTheSkyKeepsLessOfEachBounce) {
    for (bool lid : {false, true}) {
        SCOPED_TRACE(lid ? "closed" : "open");
        const Scene s = test::box_under_sun(lid);
        auto built = build_scene_skeleton(s, 48, Heuristic::Backward);
        ASSERT_TRUE(built) << built.error().message;
        const SceneSkeleton& sk = **built;
        const SkeletonGraph& graph = sk.skeleton.graph;
        const NodeReflectivity& refl = sk.lighting.reflectivity;  // what the lighting sampled and gathered
        const BounceGather& g = sk.lighting.bounce;
        ASSERT_EQ(g.sky.size(), graph.node_count());
        double most = 0.0;
        for (std::uint32_t k = 0; k < graph.node_count(); ++k) {
            const double own = sky_fraction(sk.grid, graph.position[k]);
            EXPECT_GE(own, 0.0);
            EXPECT_LE(own, 1.0);
            // The grid's margin around the box is void too: its nodes are outdoors whatever the lid.
            const glm::dvec3 p = graph.position[k];
            const bool inside = std::abs(p.x) < 2.0 && std::abs(p.z) < 2.0 && p.y > 0.0 && p.y < 2.0;
            if (lid && inside) {
                EXPECT_EQ(own, 0.0) << "node " << k << " sees the sky through a lid";
                EXPECT_EQ(g.sky[k], 0.0) << "node " << k;
            }
            most = std::max(most, g.sky[k]);
            // The enclosure's rho from the gain of the closed box's rule, then the open one's.
            double rho = 0.0, sum = 0.0;
            for (std::uint32_t i = g.offset[k]; i < g.offset[k + 1]; ++i) {
                rho += g.weight[i] * mean_reflectivity(refl, g.node[i]).x;
                sum += g.weight[i];
            }
            EXPECT_NEAR(sum, 1.0, 1e-9);
            const double kept = std::min(rho, config::kMaxEnclosureAlbedo) * (1.0 - g.sky[k]);
            EXPECT_NEAR(g.gain[k].x, kept / (1.0 - kept), 1e-9) << "node " << k;
        }
        if (!lid) {
            // Open on top, the box and the margin around it are one void that collapses to a node or two
            // outside a top corner, where most of the sky is open.
            EXPECT_GT(most, 0.5) << "no node of the open box sees the sky";
            EXPECT_LT(most, 1.0);
            // From the box's centre the sky is the open top, a 4 x 4 m rectangle 1 m above: its solid angle
            // is 4 asin(a b / sqrt((a^2 + 4 d^2)(b^2 + 4 d^2))) = 3.71 sr, 0.295 of the sphere.
            const double a = 4.0, d = 1.0;
            const double exact = 4.0 * std::asin(a * a / (a * a + 4.0 * d * d)) / (4.0 * 3.14159265358979);
            const double centre = sky_fraction(sk.grid, {0.0, 1.0, 0.0});
            EXPECT_NEAR(centre, exact, 0.05) << "the opening's solid angle over 4 pi is " << exact;
        }
    }
}

// A light the user adds gets its power from the scene: as the first point light, else as much flux as the
// brightest area light, else what the scene's size asks for.
TEST(AddedLight, PowerComesFromTheScene) {
    auto two_rooms = load_scene("builtin:two-rooms");
    ASSERT_TRUE(two_rooms) << two_rooms.error().message;
    const AddedLightPower copied = added_light_power(*two_rooms, light_sources(*two_rooms));
    EXPECT_EQ(copied.intensity, two_rooms->lights[0].intensity);
    EXPECT_EQ(copied.rule, "as lamp");

    LightSource panel;
    panel.name = "panel";
    panel.kind = LightKind::Area;
    panel.area = 4.0;
    panel.radiance = glm::dvec3(10.0, 10.0, 10.0);
    LightSource dim = panel;
    dim.name = "dim";
    dim.radiance = glm::dvec3(1.0);
    const AddedLightPower flux = added_light_power(*two_rooms, {dim, panel});
    // pi L A of flux, sent evenly: L A / 4 W/sr.
    EXPECT_NEAR(flux.intensity.x, 10.0 * 4.0 / 4.0, 1e-4);
    EXPECT_EQ(flux.rule, "the flux of panel");

    const AddedLightPower sized = added_light_power(*two_rooms, {});
    const Aabb b = two_rooms->bounds();
    const double half = 0.5 * glm::length(glm::dvec3(b.max) - glm::dvec3(b.min));
    EXPECT_NEAR(sized.intensity.y, config::kDefaultLightIrradiance * half * half, 1e-3 * half * half);
    EXPECT_EQ(sized.rule, "the scene's size");

    LightSource sun;
    sun.name = "sun";
    sun.kind = LightKind::Directional;
    sun.irradiance = glm::dvec3(2.0);
    const AddedLightPower sunlit = added_light_power(*two_rooms, {sun});
    EXPECT_NEAR(sunlit.intensity.z, 2.0 * half * half, 1e-3 * half * half);
    EXPECT_EQ(sunlit.rule, "the irradiance of sun at half the scene's diagonal");
}

}  // namespace
}  // namespace skelgi
