// Shared by the engine tests: a fixture that owns a validating Vulkan context and fails the test on any
// validation error or warning, and small scenes built in code.
#pragma once
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "engine/scene/scene.h"
#include "engine/vk/context.h"

namespace skelgi::vk::test {

class EngineTest : public ::testing::Test {
protected:
    void SetUp() override {
        Result<std::unique_ptr<Context>> c = Context::create({.validation = true});
        ASSERT_TRUE(c) << c.error().message;
        ctx = std::move(c).value();
        ASSERT_TRUE(ctx->validation);
    }
    void TearDown() override {
        if (!ctx) return;
        const ValidationCounts counts = ctx->validation_counts();
        std::string messages;
        for (const std::string& m : ctx->validation_messages()) messages += "\n  " + m;
        EXPECT_EQ(counts.errors, 0u) << "validation errors:" << messages;
        EXPECT_EQ(counts.warnings, 0u) << "validation warnings:" << messages;
    }
    std::unique_ptr<Context> ctx;
};

inline std::uint32_t add_material(Scene& s, glm::vec3 albedo, glm::vec3 emission = glm::vec3(0.0f)) {
    Material m;
    m.name = "material" + std::to_string(s.materials.size());
    m.albedo = albedo;
    m.emission = emission;
    s.materials.push_back(m);
    return std::uint32_t(s.materials.size() - 1);
}

// A parallelogram corner, corner + e1, corner + e1 + e2, corner + e2: counter-clockwise seen from the side
// cross(e1, e2) points to, which is its normal.
inline std::uint32_t add_quad(Scene& s, glm::vec3 corner, glm::vec3 e1, glm::vec3 e2, std::uint32_t material) {
    Mesh m;
    m.name = "quad" + std::to_string(s.meshes.size());
    const glm::vec3 n = glm::normalize(glm::cross(e1, e2));
    m.positions = {corner, corner + e1, corner + e1 + e2, corner + e2};
    m.normals = {n, n, n, n};
    m.indices = {0, 1, 2, 0, 2, 3};
    m.material = material;
    s.meshes.push_back(m);
    return std::uint32_t(s.meshes.size() - 1);
}

// A 10 x 10 floor at y = 0 facing up, albedo 0.5.
inline Scene floor_scene() {
    Scene s;
    s.source = "test:floor";
    add_quad(s, {-5, 0, -5}, {0, 0, 10}, {10, 0, 0}, add_material(s, glm::vec3(0.5f)));
    return s;
}

inline Light point_light(glm::vec3 position, glm::vec3 intensity) {
    Light l;
    l.name = "point";
    l.type = LightType::Point;
    l.position = position;
    l.intensity = intensity;
    return l;
}

}  // namespace skelgi::vk::test
