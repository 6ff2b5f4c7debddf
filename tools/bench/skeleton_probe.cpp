// skeleton_probe SCENE RES [hash]: one build_skeleton on the CPU grid of a scene, for before/after
// comparisons of the skeleton library (tools/bench/skeleton_ab.sh builds it against two source trees).
// Prints FNV-1a hashes of skeleton.json and of the voxel->node map (and of grid.vti with `hash`, which
// keeps the distance and opening fields), the graph's statistics, the phase timings and the build's
// peak resident set above what was resident before it (VmHWM reset through /proc/self/clear_refs, as
// `skelgi bench` measures it).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <string>

#include "engine/pipeline/scene_grid.h"
#include "engine/scene/scene.h"
#include "skeleton/export.h"
#include "skeleton/skeleton.h"

using namespace skelgi;

namespace {
std::uint64_t fnv(const void* d, std::size_t n, std::uint64_t h = 1469598103934665603ull) {
    const auto* p = static_cast<const unsigned char*>(d);
    for (std::size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
    return h;
}
long status_kib(const char* key) {
    std::ifstream in("/proc/self/status");
    std::string k;
    long v = -1;
    while (in >> k)
        if (k == key && in >> v) break;
    return v;
}
}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: skeleton_probe SCENE RES [hash]\n");
        return 2;
    }
    const std::string spec = argv[1];
    const int res = std::atoi(argv[2]);
    const bool hash = argc > 3 && !std::strcmp(argv[3], "hash");
    LoadOptions lo;
    if (const char* root = std::getenv("SKELGI_SHARED_SCENES")) lo.shared_root = root;
    Result<Scene> scene = load_scene(spec, lo);
    if (!scene) return std::fprintf(stderr, "%s\n", scene.error().message.c_str()), 1;
    const auto v0 = std::chrono::steady_clock::now();
    Result<VoxelGrid> grid = voxelize_scene(*scene, res);
    const double voxelize_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - v0).count();
    if (!grid) return std::fprintf(stderr, "%s\n", grid.error().message.c_str()), 1;
    SkeletonOptions opt;
    opt.keep_fields = hash;
    std::ofstream("/proc/self/clear_refs") << "5";
    const long before = status_kib("VmRSS:");
    Result<Skeleton> sk = build_skeleton(*grid, opt);
    const long peak = status_kib("VmHWM:"), after = status_kib("VmRSS:");
    if (!sk) return std::fprintf(stderr, "%s\n", sk.error().message.c_str()), 1;
    const std::string js = skeleton_json(*grid, *sk);
    std::uint64_t map = 1469598103934665603ull;
    for (std::size_t i = 0; i < grid->voxel_count(); ++i) {
        const std::uint32_t node = sk->map.node_of(i);
        map = fnv(&node, 4, map);
    }
    std::printf("%s res %d dims %dx%dx%d grid %016llx json %016llx map %016llx", spec.c_str(), res, grid->dims.x,
                grid->dims.y, grid->dims.z,
                (unsigned long long)fnv(grid->solid_bits.data(), grid->solid_bits.size() * sizeof(std::uint64_t)),
                (unsigned long long)fnv(js.data(), js.size()), (unsigned long long)map);
    if (hash) {
        const std::vector<unsigned char> vti = grid_vti(*grid, *sk);
        std::printf(" vti %016llx", (unsigned long long)fnv(vti.data(), vti.size()));
    }
    const SkeletonStats& st = sk->stats;
    std::printf("\n  nodes %u edges %zu components %zu cycles %lld endpoints %zu punched %zu void b0 %lld b1 %lld b2 %lld\n",
                sk->graph.node_count(), sk->graph.edges.size(), st.graph_components, (long long)st.graph_cycles,
                st.endpoints, st.punched, (long long)st.void_topology.components, (long long)st.void_topology.tunnels,
                (long long)st.void_topology.cavities);
    const SkeletonTimings& t = sk->timings;
    std::printf("  voxelize %.1f ms (CPU)\n", voxelize_ms);
    std::printf("  ms distance %.0f opening %.0f collapse %.0f graph %.0f mapping %.0f total %.0f | peak %.1f MiB, "
                "resident growth %.1f MiB, result %.2f MiB\n",
                t.distance, t.opening, t.collapse, t.graph, t.mapping, t.total, double(peak - before) / 1024.0,
                double(after - before) / 1024.0, double(sk->memory.grid + sk->memory.skeleton) / 1048576.0);
    return 0;
}
