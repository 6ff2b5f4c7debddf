// Helpers for the scene tests: a fresh temporary folder per test and small file writers.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include <gtest/gtest.h>

#include "engine/scene/scene.h"

namespace skelgi::test {

inline std::filesystem::path fresh_dir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
        (std::string("skelgi_scene_") + info->test_suite_name() + "_" + info->name() + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    return dir;
}

inline std::filesystem::path write_text(const std::filesystem::path& file, const std::string& text) {
    std::filesystem::create_directories(file.parent_path());
    std::ofstream(file, std::ios::binary) << text;
    return file;
}

inline double mesh_area(const Mesh& m) {
    double a = 0.0;
    for (std::size_t t = 0; t + 2 < m.indices.size(); t += 3) {
        const glm::dvec3 p0 = m.positions[m.indices[t]], p1 = m.positions[m.indices[t + 1]], p2 = m.positions[m.indices[t + 2]];
        a += 0.5 * glm::length(glm::cross(p1 - p0, p2 - p0));
    }
    return a;
}

inline double scene_area(const Scene& s) {
    double a = 0.0;
    for (const Mesh& m : s.meshes) a += mesh_area(m);
    return a;
}

inline bool shared_scenes_present() { return std::filesystem::exists(SKELGI_SHARED_SCENES "/corridor/corridor.obj"); }

}  // namespace skelgi::test
