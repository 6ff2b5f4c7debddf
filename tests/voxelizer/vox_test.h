// Shared by the voxelizer tests: the engine tests' validating fixture with a GPU voxelizer, triangle
// soups built in code, and the GPU-vs-CPU comparison.
#pragma once
#include <cstdint>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <glm/glm.hpp>

#include "engine/vk/context.h"
#include "engine/vk/voxelizer.h"
#include "skeleton/voxelize_cpu.h"
#include "tests/engine/engine_test.h"

namespace skelgi::vk::test {

// The engine tests' validating context (fails on any validation message), plus a GPU voxelizer.
class VoxelizerTest : public EngineTest {
protected:
    void SetUp() override {
        EngineTest::SetUp();
        if (HasFatalFailure()) return;
        Result<GpuVoxelizer> v = GpuVoxelizer::create(*ctx);
        ASSERT_TRUE(v) << v.error().message;
        gpu = std::make_unique<GpuVoxelizer>(std::move(v).value());
    }
    void TearDown() override {
        gpu.reset();
        EngineTest::TearDown();
    }
    std::unique_ptr<GpuVoxelizer> gpu;
};

struct Soup {
    std::vector<glm::vec3> positions;
    std::vector<std::uint32_t> indices;

    void triangle(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
        const auto i = std::uint32_t(positions.size());
        positions.insert(positions.end(), {a, b, c});
        indices.insert(indices.end(), {i, i + 1, i + 2});
    }
    void quad(glm::vec3 a, glm::vec3 b, glm::vec3 c, glm::vec3 d) {
        triangle(a, b, c);
        triangle(a, c, d);
    }
    TriangleSoup view() const { return {positions, indices}; }
};

// "" when the grids hold the same bits, else how many voxels differ and the first few.
inline std::string grid_difference(const VoxelGrid& gpu, const VoxelGrid& cpu) {
    if (gpu.dims != cpu.dims || gpu.solid_bits.size() != cpu.solid_bits.size()) return "different dimensions";
    std::size_t differ = 0, solid = 0;
    std::ostringstream first;
    for (std::size_t i = 0; i < cpu.voxel_count(); ++i) {
        solid += cpu.solid(i);
        if (gpu.solid(i) == cpu.solid(i)) continue;
        if (differ++ < 5) {
            const std::size_t x = i % std::size_t(cpu.dims.x), y = i / std::size_t(cpu.dims.x) % std::size_t(cpu.dims.y),
                              z = i / (std::size_t(cpu.dims.x) * std::size_t(cpu.dims.y));
            first << " (" << x << "," << y << "," << z << "): gpu " << gpu.solid(i) << " cpu " << cpu.solid(i) << ";";
        }
    }
    // Bits past the last voxel must stay clear too (the skeleton side may read whole words).
    for (std::size_t w = 0; w < cpu.solid_bits.size(); ++w)
        if (gpu.solid_bits[w] != cpu.solid_bits[w] && differ == 0) return "padding bits differ in word " + std::to_string(w);
    if (differ == 0) return "";
    return std::to_string(differ) + " of " + std::to_string(cpu.voxel_count()) + " voxels differ (cpu has " +
           std::to_string(solid) + " solid):" + first.str();
}

}  // namespace skelgi::vk::test
