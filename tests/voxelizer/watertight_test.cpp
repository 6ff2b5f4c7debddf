// Watertightness: a closed box, voxelized on the GPU at resolutions from 8 to 256 and under a fixed set
// of rotations, never lets the void inside it connect to the void outside (6-connected flood fill from the
// grid border).
#include <cstdint>
#include <string>
#include <vector>

#include <glm/gtc/quaternion.hpp>

#include "tests/voxelizer/vox_test.h"

namespace skelgi::vk::test {
namespace {

// Half-sizes of the box: unequal, so no rotation maps it onto itself.
constexpr glm::dvec3 kHalf(1.0, 0.7, 0.45);

glm::dmat3 rotation(int which) {
    const double deg = 3.14159265358979323846 / 180.0;
    switch (which) {
        case 0: return glm::dmat3(1.0);
        case 1: return glm::mat3_cast(glm::angleAxis(45.0 * deg, glm::dvec3(0, 0, 1)));
        case 2: return glm::mat3_cast(glm::angleAxis(30.0 * deg, glm::dvec3(1, 0, 0)));
        case 3: return glm::mat3_cast(glm::angleAxis(37.0 * deg, glm::normalize(glm::dvec3(1, 1, 1))));
        case 4: return glm::mat3_cast(glm::angleAxis(71.0 * deg, glm::normalize(glm::dvec3(1, 2, 3))));
        default: return glm::mat3_cast(glm::angleAxis(0.5 * deg, glm::normalize(glm::dvec3(-2, 1, 0.3))));
    }
}
constexpr int kRotations = 6;

Soup closed_box(const glm::dmat3& r) {
    glm::vec3 c[8];
    for (int k = 0; k < 8; ++k) {
        const glm::dvec3 p((k & 1) ? kHalf.x : -kHalf.x, (k & 2) ? kHalf.y : -kHalf.y, (k & 4) ? kHalf.z : -kHalf.z);
        c[k] = glm::vec3(r * p);
    }
    Soup s;
    s.quad(c[0], c[1], c[3], c[2]);
    s.quad(c[4], c[6], c[7], c[5]);
    s.quad(c[0], c[4], c[5], c[1]);
    s.quad(c[2], c[3], c[7], c[6]);
    s.quad(c[0], c[2], c[6], c[4]);
    s.quad(c[1], c[5], c[7], c[3]);
    return s;
}

// Void voxels 6-connected to the grid border.
std::vector<bool> outside_void(const VoxelGrid& g) {
    std::vector<bool> reached(g.voxel_count(), false);
    std::vector<glm::ivec3> stack;
    auto push = [&](glm::ivec3 v) {
        if (!g.inside(v)) return;
        const std::size_t i = g.index(v.x, v.y, v.z);
        if (reached[i] || g.solid(i)) return;
        reached[i] = true;
        stack.push_back(v);
    };
    for (int z = 0; z < g.dims.z; ++z)
        for (int y = 0; y < g.dims.y; ++y)
            for (int x = 0; x < g.dims.x; ++x)
                if (x == 0 || y == 0 || z == 0 || x == g.dims.x - 1 || y == g.dims.y - 1 || z == g.dims.z - 1)
                    push({x, y, z});
    const glm::ivec3 steps[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    while (!stack.empty()) {
        const glm::ivec3 v = stack.back();
        stack.pop_back();
        for (const glm::ivec3& s : steps) push(v + s);
    }
    return reached;
}

void expect_watertight(const GpuVoxelizer& gpu, int rot, int res) {
    SCOPED_TRACE("rotation " + std::to_string(rot) + ", res " + std::to_string(res));
    const glm::dmat3 r = rotation(rot);
    const Soup box = closed_box(r);
    Aabb bounds{glm::dvec3(1e300), glm::dvec3(-1e300)};
    for (const glm::vec3& p : box.positions) {
        bounds.min = glm::min(bounds.min, glm::dvec3(p));
        bounds.max = glm::max(bounds.max, glm::dvec3(p));
    }
    Result<VoxelGrid> empty = make_grid(bounds, res, std::size_t(1) << 34);
    ASSERT_TRUE(empty) << empty.error().message;
    const TriangleSoup view = box.view();
    Result<VoxelGrid> g = gpu.voxelize(*empty, {&view, 1});
    ASSERT_TRUE(g) << g.error().message;
    const std::vector<bool> reached = outside_void(*g);
    // A void voxel misses the surface, so it lies wholly inside or wholly outside the box: its centre says
    // which. No voxel reached from the border may be inside.
    const glm::dmat3 to_box = glm::transpose(r);
    std::size_t leaks = 0, inside_void = 0;
    for (int z = 0; z < g->dims.z; ++z)
        for (int y = 0; y < g->dims.y; ++y)
            for (int x = 0; x < g->dims.x; ++x) {
                const std::size_t i = g->index(x, y, z);
                if (g->solid(i)) continue;
                const glm::dvec3 local = to_box * g->voxel_center({x, y, z});
                const bool inside = std::abs(local.x) < kHalf.x && std::abs(local.y) < kHalf.y && std::abs(local.z) < kHalf.z;
                if (!inside) continue;
                ++inside_void;
                if (reached[i]) ++leaks;
            }
    EXPECT_EQ(leaks, 0u) << "of " << inside_void << " void voxels inside the box";
    // From res 16 on the box encloses void, so the check above has something to protect.
    if (res >= 16) {
        EXPECT_GT(inside_void, 0u);
    }
}

TEST_F(VoxelizerTest, ClosedBoxIsWatertightAtLowAndMidResolutions) {
    for (int rot = 0; rot < kRotations; ++rot)
        for (int res : {8, 9, 10, 13, 16, 21, 32, 47, 64, 97})
            expect_watertight(*gpu, rot, res);
}

TEST_F(VoxelizerTest, ClosedBoxIsWatertightAtHighResolutions) {
    for (int rot : {0, 3, 4})
        for (int res : {128, 181}) expect_watertight(*gpu, rot, res);
    for (int rot : {1, 4}) expect_watertight(*gpu, rot, 256);
}

}  // namespace
}  // namespace skelgi::vk::test
