#include "engine/scene/geometry.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace skelgi {

glm::dvec3 newell_normal(std::span<const glm::dvec3> polygon) {
    glm::dvec3 n{0.0};
    const std::size_t count = polygon.size();
    for (std::size_t i = 0; i < count; ++i) {
        const glm::dvec3& a = polygon[i];
        const glm::dvec3& b = polygon[(i + 1) % count];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

namespace {

double cross2(glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

// Point p inside or on triangle (a, b, c), counter-clockwise.
bool in_triangle(glm::dvec2 p, glm::dvec2 a, glm::dvec2 b, glm::dvec2 c) {
    return cross2(a, b, p) >= 0.0 && cross2(b, c, p) >= 0.0 && cross2(c, a, p) >= 0.0;
}

}  // namespace

std::vector<std::uint32_t> triangulate_polygon(std::span<const glm::dvec3> polygon) {
    const std::size_t count = polygon.size();
    std::vector<std::uint32_t> out;
    if (count < 3) return out;
    out.reserve(3 * (count - 2));
    if (count == 3) return {0, 1, 2};

    // Project onto a basis (u, v) of the best-fit plane with u x v = n, so counter-clockwise around n
    // stays counter-clockwise in 2-D.
    glm::dvec3 n = newell_normal(polygon);
    const double len = glm::length(n);
    std::vector<glm::dvec2> p(count);
    if (len > 0.0 && std::isfinite(len)) {
        n /= len;
        const glm::dvec3 helper = std::abs(n.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
        const glm::dvec3 u = glm::normalize(glm::cross(helper, n));
        const glm::dvec3 v = glm::cross(n, u);
        for (std::size_t i = 0; i < count; ++i) p[i] = {glm::dot(polygon[i], u), glm::dot(polygon[i], v)};
    }
    // (A zero-area polygon leaves every point at the origin: clipping still ends with count - 2 triangles.)

    std::vector<std::uint32_t> ring(count);
    std::iota(ring.begin(), ring.end(), 0u);
    std::size_t i = 0;
    std::size_t misses = 0;  // consecutive vertices that were not ears
    while (ring.size() > 3) {
        const std::size_t m = ring.size();
        const std::uint32_t ia = ring[(i + m - 1) % m], ib = ring[i % m], ic = ring[(i + 1) % m];
        bool ear = cross2(p[ia], p[ib], p[ic]) > 0.0;
        for (std::size_t k = 0; ear && k < m; ++k) {
            const std::uint32_t q = ring[k];
            if (q == ia || q == ib || q == ic) continue;
            // Only a vertex inside the candidate ear spoils it; vertices coinciding with the ear's corners
            // (polygons touching themselves) do not.
            if (p[q] == p[ia] || p[q] == p[ib] || p[q] == p[ic]) continue;
            if (in_triangle(p[q], p[ia], p[ib], p[ic])) ear = false;
        }
        // After a full lap without an ear the polygon is degenerate or self-intersecting: clip anyway so
        // the loop always ends.
        if (ear || misses >= m) {
            out.insert(out.end(), {ia, ib, ic});
            ring.erase(ring.begin() + std::ptrdiff_t(i % m));
            misses = 0;
            i = (i % m) == 0 ? 0 : (i % m) - 1;
        } else {
            ++misses;
            i = (i + 1) % m;
        }
    }
    out.insert(out.end(), {ring[0], ring[1], ring[2]});
    return out;
}

glm::vec3 face_normal(glm::vec3 a, glm::vec3 b, glm::vec3 c) {
    const glm::dvec3 n = glm::cross(glm::dvec3(b) - glm::dvec3(a), glm::dvec3(c) - glm::dvec3(a));
    const double len = glm::length(n);
    if (!(len > 0.0) || !std::isfinite(len)) return glm::vec3(0.0f);
    return glm::vec3(n / len);
}

void make_flat_normals(Mesh& mesh) {
    Mesh flat;
    const bool has_uv = mesh.uvs.size() == mesh.positions.size();
    flat.positions.reserve(mesh.indices.size());
    flat.normals.reserve(mesh.indices.size());
    if (has_uv) flat.uvs.reserve(mesh.indices.size());
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const glm::vec3 n = face_normal(mesh.positions[i0], mesh.positions[i1], mesh.positions[i2]);
        for (std::uint32_t i : {i0, i1, i2}) {
            flat.indices.push_back(std::uint32_t(flat.positions.size()));
            flat.positions.push_back(mesh.positions[i]);
            // A degenerate triangle has no area and is never seen; any unit normal keeps the contract.
            flat.normals.push_back(n == glm::vec3(0.0f) ? glm::vec3(0, 1, 0) : n);
            if (has_uv) flat.uvs.push_back(mesh.uvs[i]);
        }
    }
    mesh.positions = std::move(flat.positions);
    mesh.normals = std::move(flat.normals);
    mesh.uvs = std::move(flat.uvs);
    mesh.indices = std::move(flat.indices);
}

void orient_to_normals(Mesh& mesh) {
    if (mesh.normals.size() != mesh.positions.size()) return;
    for (std::size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
        const std::uint32_t i0 = mesh.indices[t], i1 = mesh.indices[t + 1], i2 = mesh.indices[t + 2];
        const glm::vec3 g = face_normal(mesh.positions[i0], mesh.positions[i1], mesh.positions[i2]);
        const glm::vec3 s = mesh.normals[i0] + mesh.normals[i1] + mesh.normals[i2];
        if (glm::dot(g, s) < 0.0f) std::swap(mesh.indices[t + 1], mesh.indices[t + 2]);
    }
}

void add_box(Mesh& mesh, glm::vec3 center, glm::vec3 half_extent, float yaw_deg) {
    const float yaw = glm::radians(yaw_deg);
    const float c = std::cos(yaw), s = std::sin(yaw);
    const auto rotate = [&](glm::vec3 v) { return glm::vec3(c * v.x + s * v.z, v.y, -s * v.x + c * v.z); };
    // Each face: outward axis, and two in-plane axes with u x v = outward (counter-clockwise from outside).
    struct Face {
        glm::vec3 n, u, v;
    };
    const Face faces[6] = {
        {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
        {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
        {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {0, 1, 0}, {1, 0, 0}},
    };
    for (const Face& f : faces) {
        const std::uint32_t base = std::uint32_t(mesh.positions.size());
        const glm::vec3 corners[4] = {f.n - f.u - f.v, f.n + f.u - f.v, f.n + f.u + f.v, f.n - f.u + f.v};
        for (const glm::vec3& k : corners) {
            mesh.positions.push_back(center + rotate(k * half_extent));
            mesh.normals.push_back(rotate(f.n));
        }
        mesh.uvs.clear();
        mesh.indices.insert(mesh.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
}

void add_box_minmax(Mesh& mesh, glm::vec3 lo, glm::vec3 hi) { add_box(mesh, 0.5f * (lo + hi), 0.5f * (hi - lo)); }

void add_emissive_mesh_lights(Scene& scene) {
    for (std::uint32_t i = 0; i < scene.meshes.size(); ++i) {
        if (!scene.materials[scene.meshes[i].material].emissive()) continue;
        Light l;
        l.name = scene.meshes[i].name;
        l.type = LightType::Area;
        l.mesh = i;
        scene.lights.push_back(l);
    }
}

}  // namespace skelgi
