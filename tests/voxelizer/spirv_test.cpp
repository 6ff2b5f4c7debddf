// The compiled shader forbids fused multiply-add on every floating-point add, subtract and multiply, and
// divides nothing. lavapipe does not fuse even without `precise`, so the bit-exact tests cannot catch a
// lost `precise` there; this test reads the SPIR-V itself and would.
#include <cstdint>
#include <fstream>
#include <set>
#include <vector>

#include <gtest/gtest.h>

#include "engine/vk/context.h"

namespace skelgi::vk::test {
namespace {

constexpr std::uint32_t kMagic = 0x07230203;
constexpr std::uint32_t kOpExtInst = 12, kOpDecorate = 71, kOpFAdd = 129, kOpFSub = 131, kOpFMul = 133,
                        kOpFDiv = 136, kOpFMod = 141, kOpFRem = 140;
constexpr std::uint32_t kNoContraction = 42;
constexpr std::uint32_t kGlslFma = 50;  // GLSL.std.450 Fma

TEST(VoxelizeShader, EveryFloatOpIsNoContraction) {
    std::ifstream f(Context::shader_folder() / "voxelize.comp.spv", std::ios::binary);
    ASSERT_TRUE(f) << "missing " << (Context::shader_folder() / "voxelize.comp.spv");
    std::vector<std::uint32_t> words;
    std::uint32_t w = 0;
    while (f.read(reinterpret_cast<char*>(&w), sizeof w)) words.push_back(w);
    ASSERT_GT(words.size(), 5u);
    ASSERT_EQ(words[0], kMagic);
    std::set<std::uint32_t> no_contraction, float_ops;
    std::size_t divisions = 0, fmas = 0;
    for (std::size_t i = 5; i < words.size();) {
        const std::uint32_t count = words[i] >> 16, op = words[i] & 0xffffu;
        ASSERT_GT(count, 0u);
        ASSERT_LE(i + count, words.size());
        if (op == kOpDecorate && count >= 3 && words[i + 2] == kNoContraction) no_contraction.insert(words[i + 1]);
        if (op == kOpFAdd || op == kOpFSub || op == kOpFMul) float_ops.insert(words[i + 2]);
        if (op == kOpFDiv || op == kOpFMod || op == kOpFRem) ++divisions;
        if (op == kOpExtInst && count >= 5 && words[i + 4] == kGlslFma) ++fmas;
        i += count;
    }
    EXPECT_GT(float_ops.size(), 50u);  // the 13 axis tests are all there
    for (std::uint32_t id : float_ops) EXPECT_TRUE(no_contraction.count(id)) << "%" << id << " may be fused";
    EXPECT_EQ(divisions, 0u);
    EXPECT_EQ(fmas, 0u);
}

}  // namespace
}  // namespace skelgi::vk::test
