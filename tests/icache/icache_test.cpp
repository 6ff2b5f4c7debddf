// The irradiance cache: placements spend exactly their budget on distinct pixels, Ward's error behaves as
// the 1988 paper defines it, the skeleton density rises where the estimate changes, and the cached image
// converges to the reference as the number of records grows.
#include <array>
#include <cmath>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "icache/icache.h"

namespace skelgi::icache {
namespace {

// A flat strip of w x h pixels on the plane z = 0, one unit per pixel, facing +z, seen head-on.
ViewSurfaces flat_view(int w, int h, int missing_every = 0) {
    ViewSurfaces v;
    v.width = w;
    v.height = h;
    v.pixels.resize(std::size_t(w) * std::size_t(h));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(w) + std::size_t(x);
            PixelSurface& s = v.pixels[i];
            s.hit = missing_every == 0 || i % std::size_t(missing_every) != 0;
            s.p = glm::dvec3(x, y, 0);
            s.n = glm::dvec3(0, 0, 1);
            s.footprint = 1.0;
            s.harmonic = 4.0;
        }
    return v;
}

std::size_t hit_count(const ViewSurfaces& v) {
    std::size_t n = 0;
    for (const PixelSurface& s : v.pixels) n += s.hit ? 1 : 0;
    return n;
}

void expect_distinct_hits(const ViewSurfaces& v, const std::vector<std::uint32_t>& pixels, std::size_t n) {
    EXPECT_EQ(pixels.size(), n);
    std::set<std::uint32_t> unique(pixels.begin(), pixels.end());
    EXPECT_EQ(unique.size(), pixels.size());
    for (std::uint32_t p : pixels) {
        ASSERT_LT(p, v.pixels.size());
        EXPECT_TRUE(v.pixels[p].hit);
    }
}

TEST(IcachePlacement, HilbertOrderVisitsEveryHitPixelOnce) {
    const ViewSurfaces v = flat_view(13, 7, 5);
    const std::vector<std::uint32_t> order = hilbert_order(v);
    EXPECT_EQ(order.size(), hit_count(v));
    expect_distinct_hits(v, order, hit_count(v));
}

TEST(IcachePlacement, EveryPlacementSpendsExactlyTheBudget) {
    const ViewSurfaces v = flat_view(20, 15, 7);
    std::vector<double> peaked(v.pixels.size(), 1.0);
    peaked[100] = 1e9;  // one pixel asks for nearly every record: the extra ones move to free neighbours
    for (std::size_t n : {std::size_t(1), std::size_t(37), std::size_t(200)}) {
        expect_distinct_hits(v, place_by_density(v, std::vector<double>(v.pixels.size(), 1.0), n, 3), n);
        expect_distinct_hits(v, place_by_density(v, peaked, n, 3), n);
        expect_distinct_hits(v, place_ward(v, n, {}), n);
    }
    // A budget over the hit pixels gives every hit pixel one record.
    expect_distinct_hits(v, place_ward(v, 10000, {}), hit_count(v));
    expect_distinct_hits(v, place_by_density(v, peaked, 10000, 3), hit_count(v));
}

TEST(IcachePlacement, UniformPlacementIsStratified) {
    // 64 records on a 32 x 32 image: each stratum is a run of 16 pixels along the Hilbert curve, which is
    // an aligned 4 x 4 block, so every such block gets exactly one record.
    const ViewSurfaces v = flat_view(32, 32);
    const std::vector<std::uint32_t> p = place_by_density(v, std::vector<double>(v.pixels.size(), 1.0), 64, 11);
    std::vector<int> per_block(64, 0);
    for (std::uint32_t i : p) ++per_block[std::size_t((i / 32) / 4 * 8 + (i % 32) / 4)];
    for (int c : per_block) EXPECT_EQ(c, 1);
}

TEST(IcacheWard, ErrorFollowsTheCriterion) {
    const glm::dvec3 n(0, 0, 1);
    EXPECT_DOUBLE_EQ(ward_error({0, 0, 0}, n, {0, 0, 0}, n, 2.0), 0.0);
    EXPECT_DOUBLE_EQ(ward_error({1, 0, 0}, n, {0, 0, 0}, n, 2.0), 0.5);
    EXPECT_NEAR(ward_error({0, 0, 0}, glm::normalize(glm::dvec3(1, 0, 1)), {0, 0, 0}, n, 2.0),
                std::sqrt(1.0 - std::sqrt(0.5)), 1e-12);
    EXPECT_TRUE(std::isinf(ward_error({0, 0, 0}, -n, {0, 0, 0}, n, 2.0)));
    // A point below the record's tangent plane (in front of the record) is not served.
    EXPECT_TRUE(std::isinf(ward_error({0, 0, -1}, n, {0, 0, 0}, n, 2.0)));
}

TEST(IcacheWard, RecordsGoWhereTheRadiusIsSmall) {
    // The left half of the strip sees surfaces 8x closer: Ward's criterion puts more records there.
    ViewSurfaces v = flat_view(40, 10);
    for (PixelSurface& s : v.pixels) s.harmonic = s.p.x < 20 ? 1.0 : 8.0;
    const std::vector<std::uint32_t> p = place_ward(v, 60, {0.1, 1000.0});
    int left = 0;
    for (std::uint32_t i : p) left += (i % 40) < 20 ? 1 : 0;
    EXPECT_GT(left, 45);
}

TEST(IcacheSkeleton, DensityRisesAtBordersAndWhereTheEstimateChanges) {
    // Three nodes along x: regions of 10 columns each; the estimate jumps between nodes 0 and 1 only.
    const ViewSurfaces v = flat_view(30, 4);
    std::vector<std::uint32_t> node(v.pixels.size());
    for (std::size_t i = 0; i < node.size(); ++i) node[i] = std::uint32_t((i % 30) / 10);
    const std::vector<glm::dvec3> pos = {{5, 2, 1}, {15, 2, 1}, {25, 2, 1}};
    const std::vector<std::pair<std::uint32_t, std::uint32_t>> edges = {{0, 1}, {1, 2}};
    const std::vector<double> E = {1.0, 10.0, 10.0};
    const std::vector<double> d = skeleton_density(v, node, {pos, E, edges}, {0.25, 30});
    auto at = [&](int x) { return d[std::size_t(30 + x)]; };
    EXPECT_GT(at(9), at(2));    // next to the 0|1 border
    EXPECT_GT(at(10), at(25));  // the 0|1 border against the flat far end
    EXPECT_GT(at(15), at(25));  // node 1 changes toward node 0; node 2 changes toward nobody
    EXPECT_GT(at(25), 0.0);     // the floor keeps records in uniform regions
    // An estimate with no change anywhere gives a constant density.
    const std::vector<double> flat = {3.0, 3.0, 3.0};
    const std::vector<double> c = skeleton_density(v, node, {pos, flat, edges}, {0.25, 30});
    for (double x : c) EXPECT_DOUBLE_EQ(x, c.front());
}

// The Cornell box seen through its default camera, 32 x 24.
struct CornellView {
    Scene scene;
    reference::Tracer tracer;
    ViewSurfaces view;
    reference::Image ref;
};

CornellView& cornell() {
    static CornellView* c = [] {
        auto scene = load_scene("builtin:cornell");
        EXPECT_TRUE(scene.ok());
        auto tracer = reference::Tracer::create(*scene);
        EXPECT_TRUE(tracer.ok());
        ViewOptions o;
        o.width = 32;
        o.height = 24;
        auto view = view_surfaces(*tracer, scene->cameras.front(), o);
        EXPECT_TRUE(view.ok());
        reference::Image ref = reference_image(*tracer, *view, 4096, 99, 0);
        return new CornellView{std::move(*scene), std::move(*tracer), std::move(*view), std::move(ref)};
    }();
    return *c;
}

double cache_error(Placement placement, std::size_t n, std::uint64_t spp) {
    CornellView& c = cornell();
    std::vector<std::uint32_t> pixels;
    if (placement == Placement::Ward) pixels = place_ward(c.view, n, {});
    else pixels = place_by_density(c.view, std::vector<double>(c.view.pixels.size(), 1.0), n, 5);
    RecordOptions ro;
    ro.spp = spp;
    const std::vector<Record> records = compute_records(c.tracer, c.view, pixels, ro);
    const reference::Image img = interpolate(c.view, records, {});
    auto e = image_error(c.view, img, c.ref);
    EXPECT_TRUE(e.ok());
    return e->relative_l2;
}

TEST(IcacheConvergence, ErrorFallsAsRecordsGrow) {
    const std::size_t pixels = hit_count(cornell().view);
    ASSERT_GT(pixels, 600u);
    for (Placement p : {Placement::Ward, Placement::Uniform}) {
        SCOPED_TRACE(std::string(placement_name(p)));
        // Interpolation error falls as records get denser...
        const double e12 = cache_error(p, 12, 256);
        const double e48 = cache_error(p, 48, 256);
        const double e192 = cache_error(p, 192, 256);
        EXPECT_LT(e48, e12);
        EXPECT_LT(e192, e48);
        // ...down to the gathers' own noise once every pixel is a record, which falls with their paths
        // (from 256 to 1024 paths per record the noise against a 4096-path reference drops to ~0.54x).
        const double e_all_256 = cache_error(p, pixels, 256);
        const double e_all_1024 = cache_error(p, pixels, 1024);
        EXPECT_LT(e_all_1024, 0.75 * e_all_256);
        EXPECT_LT(e_all_1024, 0.5 * e12);
        EXPECT_LT(e_all_1024, 0.12);
    }
}

TEST(IcacheImage, ErrorOfTheReferenceItselfIsZero) {
    CornellView& c = cornell();
    auto e = image_error(c.view, c.ref, c.ref);
    ASSERT_TRUE(e.ok());
    EXPECT_DOUBLE_EQ(e->relative_l2, 0.0);
    EXPECT_DOUBLE_EQ(e->mean_relative, 0.0);
    EXPECT_NEAR(e->ssim, 1.0, 1e-12);
    reference::Image wrong = c.ref;
    wrong.width = 3;
    EXPECT_FALSE(image_error(c.view, wrong, c.ref).ok());
}

TEST(IcacheImage, ErrorMapShowsTheErrorAndTheRecords) {
    CornellView& c = cornell();
    std::size_t hit = 0, lit = 0;
    while (hit < c.view.pixels.size() && !c.view.pixels[hit].hit) ++hit;
    ASSERT_LT(hit, c.view.pixels.size());
    for (lit = hit + 1; lit < c.view.pixels.size(); ++lit)
        if (c.view.pixels[lit].hit && reference::luminance(glm::dvec3(c.ref.pixels[lit])) > 0.0) break;
    ASSERT_LT(lit, c.view.pixels.size());
    auto at = [](const std::vector<std::uint8_t>& m, std::size_t i) {
        return std::array<int, 3>{m[4 * i], m[4 * i + 1], m[4 * i + 2]};
    };
    // The reference against itself: white wherever it is lit; a record's pixel black.
    const Record record{std::uint32_t(hit), {}, {}, {}, 0.0};
    const std::vector<std::uint8_t> exact = error_map(c.view, c.ref, c.ref, std::span(&record, 1));
    ASSERT_EQ(exact.size(), 4 * c.view.pixels.size());
    EXPECT_EQ(at(exact, lit), (std::array<int, 3>{255, 255, 255}));
    EXPECT_EQ(at(exact, hit), (std::array<int, 3>{0, 0, 0}));
    // Twice too bright is red-leaning, half as bright blue-leaning, zero under light magenta.
    reference::Image brighter = c.ref, darker = c.ref, zero = c.ref;
    for (std::size_t i = 0; i < c.ref.pixels.size(); ++i) {
        brighter.pixels[i] *= 2.0f;
        darker.pixels[i] *= 0.5f;
        zero.pixels[i] = glm::vec3(0.0f);
    }
    const auto red = at(error_map(c.view, brighter, c.ref, {}), lit);
    const auto blue = at(error_map(c.view, darker, c.ref, {}), lit);
    EXPECT_GT(red[0], red[2]);
    EXPECT_GT(blue[2], blue[0]);
    EXPECT_EQ(at(error_map(c.view, zero, c.ref, {}), lit), (std::array<int, 3>{255, 0, 255}));
}

}  // namespace
}  // namespace skelgi::icache
