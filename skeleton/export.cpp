#include "skeleton/export.h"

#include <cstring>
#include <sstream>

#include <nlohmann/json.hpp>

namespace skelgi {

namespace {
nlohmann::json vec3(glm::dvec3 v) { return {v.x, v.y, v.z}; }
nlohmann::json topology_json(const Topology& t) {
    return {{"euler", t.euler}, {"components", t.components}, {"tunnels", t.tunnels}, {"cavities", t.cavities}};
}
}  // namespace

std::string skeleton_stats_json(const VoxelGrid& grid, const Skeleton& s) {
    nlohmann::json j;
    j["resolution"] = {grid.dims.x, grid.dims.y, grid.dims.z};
    j["voxel_size"] = grid.voxel_size;
    j["void_voxels"] = s.stats.void_voxels;
    j["void_components"] = s.stats.void_topology.components;
    j["void_tunnels"] = s.stats.void_topology.tunnels;
    j["void_cavities"] = s.stats.void_topology.cavities;
    j["void_euler"] = s.stats.void_topology.euler;
    j["complex_topology"] = topology_json(s.stats.complex_topology);
    j["punched"] = s.stats.punched;
    j["remaining_squares"] = s.stats.remaining_squares;
    j["protected_edges"] = s.stats.protected_edges;
    j["lattice_nodes"] = s.stats.lattice_nodes;
    j["graph_nodes"] = s.graph.node_count();
    j["graph_edges"] = s.graph.edges.size();
    j["graph_components"] = s.stats.graph_components;
    j["graph_cycles"] = s.stats.graph_cycles;
    j["endpoints"] = s.stats.endpoints;
    j["unmapped_void_voxels"] = s.stats.unmapped_void_voxels;
    j["timings_ms"] = {{"distance", s.timings.distance}, {"opening", s.timings.opening},
                       {"collapse", s.timings.collapse}, {"graph", s.timings.graph},
                       {"mapping", s.timings.mapping},   {"total", s.timings.total}};
    j["memory_bytes"] = {{"grid", s.memory.grid}, {"skeleton", s.memory.skeleton}, {"build_peak_estimate", s.memory.peak_estimate}};
    return j.dump();
}

std::string skeleton_json(const VoxelGrid& grid, const Skeleton& s) {
    nlohmann::json j;
    j["origin"] = vec3(grid.origin);
    j["voxel_size"] = grid.voxel_size;
    j["resolution"] = {grid.dims.x, grid.dims.y, grid.dims.z};
    nlohmann::json pos = nlohmann::json::array(), ball = nlohmann::json::array(), edges = nlohmann::json::array();
    for (std::uint32_t i = 0; i < s.graph.node_count(); ++i) {
        pos.push_back(vec3(s.graph.position[i]));
        ball.push_back(s.graph.maxball[i]);
    }
    for (const auto& e : s.graph.edges) edges.push_back({e.a, e.b, e.length});
    j["positions"] = std::move(pos);
    j["maxball"] = std::move(ball);
    j["edges"] = std::move(edges);
    return j.dump();
}

std::string skeleton_ply(const Skeleton& s) {
    std::ostringstream o;
    o.precision(9);
    o << "ply\nformat ascii 1.0\ncomment skelgi curvilinear skeleton (radius = maximal ball)\n";
    o << "element vertex " << s.graph.node_count() << "\nproperty float x\nproperty float y\nproperty float z\n"
      << "property float radius\n";
    o << "element edge " << s.graph.edges.size() << "\nproperty int vertex1\nproperty int vertex2\nend_header\n";
    for (std::uint32_t i = 0; i < s.graph.node_count(); ++i) {
        const glm::dvec3 p = s.graph.position[i];
        o << p.x << ' ' << p.y << ' ' << p.z << ' ' << s.graph.maxball[i] << '\n';
    }
    for (const auto& e : s.graph.edges) o << e.a << ' ' << e.b << '\n';
    return o.str();
}

std::vector<unsigned char> grid_vti(const VoxelGrid& grid, const Skeleton& s) {
    const std::size_t n = grid.voxel_count();
    const bool fields = s.distance.size() == n && s.opening.size() == n;
    struct Array {
        const char* type;
        const char* name;
        std::size_t bytes;
    };
    std::vector<Array> arrays{{"UInt8", "solid", n}};
    if (fields) arrays.push_back({"Float32", "distance", 4 * n}), arrays.push_back({"Float32", "opening", 4 * n});
    arrays.push_back({"Int32", "node", 4 * n});
    std::ostringstream h;
    h.precision(17);
    h << "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" "
         "header_type=\"UInt64\">\n";
    h << "  <ImageData WholeExtent=\"0 " << grid.dims.x << " 0 " << grid.dims.y << " 0 " << grid.dims.z << "\" Origin=\""
      << grid.origin.x << ' ' << grid.origin.y << ' ' << grid.origin.z << "\" Spacing=\"" << grid.voxel_size << ' '
      << grid.voxel_size << ' ' << grid.voxel_size << "\">\n";
    h << "    <Piece Extent=\"0 " << grid.dims.x << " 0 " << grid.dims.y << " 0 " << grid.dims.z << "\">\n";
    h << "      <CellData Scalars=\"solid\">\n";
    std::size_t offset = 0;
    for (const Array& a : arrays) {
        h << "        <DataArray type=\"" << a.type << "\" Name=\"" << a.name << "\" format=\"appended\" offset=\"" << offset
          << "\"/>\n";
        offset += 8 + a.bytes;
    }
    h << "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
    const std::string head = h.str();
    const std::string tail = "\n  </AppendedData>\n</VTKFile>\n";
    std::vector<unsigned char> out;
    out.reserve(head.size() + offset + tail.size());
    out.insert(out.end(), head.begin(), head.end());
    auto put = [&](const void* p, std::size_t bytes) {
        const auto* c = static_cast<const unsigned char*>(p);
        out.insert(out.end(), c, c + bytes);
    };
    auto header = [&](std::size_t bytes) {
        const std::uint64_t b = bytes;
        put(&b, 8);
    };
    header(n);
    for (std::size_t i = 0; i < n; ++i) out.push_back(grid.solid(i) ? 1 : 0);
    if (fields) {
        for (const std::vector<float>* f : {&s.distance, &s.opening}) {
            header(4 * n);
            for (std::size_t i = 0; i < n; ++i) {
                const float v = float(double((*f)[i]) * grid.voxel_size);
                put(&v, 4);
            }
        }
    }
    header(4 * n);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t node = s.map.palette_index.empty() ? kNoNode : s.map.node_of(i);
        const std::int32_t v = node == kNoNode ? -1 : std::int32_t(node);
        put(&v, 4);
    }
    out.insert(out.end(), tail.begin(), tail.end());
    return out;
}

}  // namespace skelgi
