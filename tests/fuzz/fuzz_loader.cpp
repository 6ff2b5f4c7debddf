// libFuzzer target for one scene loader: the input becomes a file with extension SKELGI_FUZZ_EXT in a
// private folder that also holds the corpus seeds' side files (an MTL, a texture, a mesh for JSON scenes),
// then load_scene reads it. Any crash, sanitizer report, leak or timeout is a bug; errors are expected.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "engine/scene/scene.h"

namespace {

std::filesystem::path fuzz_folder() {
    return std::filesystem::temp_directory_path() / ("skelgi_fuzz_" + std::to_string(::getpid()));
}

std::filesystem::path prepare_folder() {
    namespace fs = std::filesystem;
    const fs::path dir = fuzz_folder();
    fs::create_directories(dir);
    for (const char* side : {"quad.obj", "quad.mtl", "tex.png", "quad.bin"})
        fs::copy_file(fs::path(SKELGI_FUZZ_SEEDS) / side, dir / side, fs::copy_options::overwrite_existing);
    // Removed on a normal exit (the end of -max_total_time or -runs); after a crash it stays for inspection.
    std::atexit([] {
        std::error_code ignored;
        std::filesystem::remove_all(fuzz_folder(), ignored);
    });
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const std::filesystem::path dir = prepare_folder();
    static const std::filesystem::path file = dir / (std::string("input") + SKELGI_FUZZ_EXT);
    {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    skelgi::LoadOptions options;
    options.shared_root = dir;
    // Small limits keep each run fast; the limits themselves are exercised by the corpus and unit tests.
    options.max_triangles = 1'000'000;
    options.max_texture_size = 1024;
    skelgi::Result<skelgi::Scene> scene = skelgi::load_scene(file.string(), options);
    if (scene) {
        // Touch what a consumer reads, so use of uninitialised or freed data shows up here.
        volatile double sum = 0.0;
        for (const skelgi::Mesh& m : scene->meshes)
            for (std::uint32_t i : m.indices) sum = sum + m.positions[i].x + m.normals[i].y;
    }
    return 0;
}
