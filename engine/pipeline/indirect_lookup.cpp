#include "engine/pipeline/indirect_lookup.h"
#include "util/config.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace skelgi {
namespace {

constexpr glm::ivec3 kAxisStep[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};

bool inside(glm::ivec3 dims, glm::ivec3 v) {
    return v.x >= 0 && v.y >= 0 && v.z >= 0 && v.x < dims.x && v.y < dims.y && v.z < dims.z;
}
std::size_t index(glm::ivec3 dims, glm::ivec3 v) {
    return std::size_t(v.x) + std::size_t(dims.x) * (std::size_t(v.y) + std::size_t(dims.y) * std::size_t(v.z));
}

}  // namespace

std::vector<gpu::NodeTerm> node_terms(std::uint32_t node_count, std::span<const NodeIrradiance* const> lights) {
    std::vector<gpu::NodeTerm> terms(node_count, gpu::NodeTerm{});
    for (const NodeIrradiance* l : lights) {
        const bool cube = l->faces.size() >= node_count;  // the transport's terms; the shares are isotropic
        for (std::uint32_t k = 0; k < node_count; ++k)
            for (int f = 0; f < 6; ++f) terms[k].face[f] += glm::vec4(cube ? l->faces[k][std::size_t(f)] : l->irradiance[k], 0.0f);
    }
    return terms;
}

std::vector<std::uint8_t> lit_nodes(std::span<const gpu::NodeTerm> terms) {
    std::vector<std::uint8_t> lit(terms.size());
    // The faces are >= 0; a node is lit when one of them is > 0 somewhere.
    for (std::size_t k = 0; k < terms.size(); ++k)
        for (const glm::vec4& f : terms[k].face) lit[k] = lit[k] || f.x > 0.0f || f.y > 0.0f || f.z > 0.0f;
    return lit;
}

std::vector<glm::vec3> node_directions(std::uint32_t node_count, std::span<const NodeIrradiance* const> lights) {
    std::vector<glm::vec3> out(node_count, glm::vec3(0.0f));
    for (const NodeIrradiance* l : lights)
        for (std::uint32_t k = 0; k < node_count && k < l->direction.size(); ++k) {
            const glm::vec3 e = l->irradiance[k];
            out[k] += l->direction[k] * (e.x + e.y + e.z);
        }
    for (glm::vec3& d : out) {
        const float len = glm::length(d);
        d = len > 0.0f && std::isfinite(len) ? d / len : glm::vec3(0.0f);
    }
    return out;
}

std::vector<std::uint8_t> centre_voxels(const VoxelGrid& grid) {
    // Void voxels at the centre of a void cube of 2 r + 1 voxels: three passes, each keeping the voxels whose
    // run along one axis reaches r on both sides (a sliding count over the line).
    const int r = int(std::ceil(config::kLookupThinVoxels));
    const glm::ivec3 dims = grid.dims;
    std::vector<std::uint8_t> open(grid.voxel_count());
    for (std::size_t i = 0; i < open.size(); ++i) open[i] = grid.solid(i) ? 0 : 1;
    std::vector<std::uint8_t> line, kept;
    for (int axis = 0; axis < 3; ++axis) {
        const int len = dims[axis];
        const int u_axis = (axis + 1) % 3, w_axis = (axis + 2) % 3;
        line.resize(std::size_t(len));
        kept.resize(std::size_t(len));
        for (int w = 0; w < dims[w_axis]; ++w)
            for (int u = 0; u < dims[u_axis]; ++u) {
                glm::ivec3 v(0);
                v[u_axis] = u;
                v[w_axis] = w;
                for (int t = 0; t < len; ++t) {
                    v[axis] = t;
                    line[std::size_t(t)] = open[index(dims, v)];
                }
                int count = 0;  // open voxels in [t - r, t + r]
                for (int t = 0; t < std::min(len, r); ++t) count += line[std::size_t(t)];
                for (int t = 0; t < len; ++t) {
                    if (t + r < len) count += line[std::size_t(t + r)];
                    if (t - r - 1 >= 0) count -= line[std::size_t(t - r - 1)];
                    kept[std::size_t(t)] = t - r >= 0 && t + r < len && count == 2 * r + 1 ? 1 : 0;
                }
                for (int t = 0; t < len; ++t) {
                    v[axis] = t;
                    open[index(dims, v)] = kept[std::size_t(t)];
                }
            }
    }
    return open;
}

std::vector<std::uint8_t> thin_components(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                                          const std::vector<std::uint8_t>* centres) {
    const std::uint32_t n = graph.node_count();
    std::vector<std::uint32_t> parent(n);
    for (std::uint32_t k = 0; k < n; ++k) parent[k] = k;
    auto root = [&](std::uint32_t k) {
        while (parent[k] != k) k = parent[k] = parent[parent[k]];
        return k;
    };
    for (const SkeletonGraph::Edge& e : graph.edges)
        if (e.a < n && e.b < n) parent[root(e.a)] = root(e.b);
    std::vector<std::uint8_t> wide(n, 0);
    for (std::uint32_t k = 0; k < n; ++k)
        if (k < graph.maxball.size() && graph.maxball[k] >= config::kLookupThinVoxels * grid.voxel_size) wide[root(k)] = 1;
    const std::vector<std::uint8_t> made = centres ? std::vector<std::uint8_t>{} : centre_voxels(grid);
    const std::vector<std::uint8_t>& open = centres ? *centres : made;
    for (std::size_t i = 0; i < open.size(); ++i)
        if (open[i]) {
            const std::uint32_t k = map.node_of(i);
            if (k < n) wide[root(k)] = 1;
        }
    std::vector<std::uint8_t> thin(n);
    for (std::uint32_t k = 0; k < n; ++k) thin[k] = wide[root(k)] ? 0 : 1;
    return thin;
}

std::vector<std::uint32_t> void_voxel_nodes(const VoxelGrid& grid, const VoxelNodeMap& map, const SkeletonGraph& graph,
                                            const std::vector<std::uint8_t>* centres) {
    const std::uint32_t node_count = graph.node_count();
    const std::vector<std::uint8_t> thin = thin_components(grid, map, graph, centres);
    const std::size_t voxels = grid.voxel_count();
    std::vector<std::uint32_t> out(voxels, SKELGI_NO_NODE);
    const glm::ivec3 dims = grid.dims;
    for (std::size_t i = 0; i < voxels; ++i) {
        if (grid.solid(i)) continue;  // the lookup never reads a node through a wall
        // The grid's outermost layer is its margin (make_grid): no scene there, so nothing a surface should
        // read. A walk out through an exterior wall thinner than a voxel would otherwise find the sky's
        // node there.
        const glm::ivec3 v(int(i % std::size_t(dims.x)), int(i / std::size_t(dims.x) % std::size_t(dims.y)),
                           int(i / (std::size_t(dims.x) * std::size_t(dims.y))));
        if (glm::any(glm::equal(v, glm::ivec3(0))) || glm::any(glm::equal(v, dims - 1))) continue;
        const std::uint32_t n = map.node_of(i);
        out[i] = n < node_count && !thin[n] ? n : SKELGI_NO_NODE;
    }
    return out;
}

std::vector<gpu::LookupCell> lookup_field(const VoxelGrid& grid, std::span<const std::uint32_t> voxel_node) {
    const glm::ivec3 dims = grid.dims;
    std::vector<std::uint8_t> solid(voxel_node.size());
    for (std::size_t i = 0; i < solid.size(); ++i) solid[i] = grid.solid(i) ? 1 : 0;
    const std::size_t voxels = voxel_node.size();
    std::vector<gpu::LookupCell> field(voxels);
    for (std::size_t i = 0; i < voxels; ++i) field[i].node = voxel_node[i];
    auto has_node = [&](glm::ivec3 v) { return inside(dims, v) && field[index(dims, v)].node != SKELGI_NO_NODE; };
    // A surface point the camera sees lies in a voxel next to void (the ray came through it): only voxels
    // with a void voxel among their 26 neighbours get walks, which keeps this linear in practice.
    auto near_void = [&](glm::ivec3 v) {
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const glm::ivec3 u = v + glm::ivec3(dx, dy, dz);
                    if (inside(dims, u) && !solid[index(dims, u)]) return true;
                }
        return false;
    };
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                const glm::ivec3 v(x, y, z);
                std::uint32_t walk = 0;
                if (field[index(dims, v)].node != SKELGI_NO_NODE) continue;  // its own node: every walk 0 steps
                if (!near_void(v)) {
                    field[index(dims, v)].walk = 0x3FFFFu;  // every walk SKELGI_WALK_NONE
                    continue;
                }
                for (int dir = 0; dir < 6; ++dir) {
                    // Through the solid the pixel's voxel may be part of, into the void in front, and no
                    // further than that void: a walk that meets solid again would cross a wall.
                    std::uint32_t k = SKELGI_WALK_NONE;
                    bool in_void = false;
                    for (int s = 0; s <= config::kLookupMaxWalk; ++s) {
                        const glm::ivec3 u = v + s * kAxisStep[dir];
                        if (!inside(dims, u)) break;
                        if (solid[index(dims, u)]) {
                            if (in_void) break;
                            continue;
                        }
                        in_void = true;
                        if (has_node(u)) {
                            k = std::uint32_t(s);
                            break;
                        }
                    }
                    walk |= k << (3 * dir);
                }
                field[index(dims, v)].walk = walk;
            }
    // Smoothing shortcut: those of the 2x2x2 voxels from v to v + (1,1,1) that have a node all have the
    // same one, so the blend (which skips the others) around any point among their centres is that node's
    // value: the shader skips the 8 taps.
    for (int z = 0; z < dims.z; ++z)
        for (int y = 0; y < dims.y; ++y)
            for (int x = 0; x < dims.x; ++x) {
                std::uint32_t first = SKELGI_NO_NODE;
                bool uniform = true;
                for (int c = 0; c < 8 && uniform; ++c) {
                    const glm::ivec3 u(x + (c & 1), y + ((c >> 1) & 1), z + ((c >> 2) & 1));
                    const std::uint32_t n = inside(dims, u) ? field[index(dims, u)].node : SKELGI_NO_NODE;
                    if (n == SKELGI_NO_NODE) continue;  // skipped by the blend
                    if (first == SKELGI_NO_NODE) first = n;
                    uniform = n == first;
                }
                uniform = uniform && first != SKELGI_NO_NODE;
                if (uniform) field[index(dims, {x, y, z})].walk |= SKELGI_BLOCK_UNIFORM;
            }
    return field;
}

namespace {

// The fallback's offsets within SKELGI_LOOKUP_FALLBACK_REACH, by squared length, ties in the shader's scan
// order (z, then y, then x, each from -reach up).
const std::vector<glm::ivec3>& fallback_offsets() {
    static const std::vector<glm::ivec3> offsets = [] {
        std::vector<glm::ivec3> o;
        const int r = SKELGI_LOOKUP_FALLBACK_REACH;
        for (int dz = -r; dz <= r; ++dz)
            for (int dy = -r; dy <= r; ++dy)
                for (int dx = -r; dx <= r; ++dx) o.emplace_back(dx, dy, dz);
        auto d2 = [](glm::ivec3 a) { return a.x * a.x + a.y * a.y + a.z * a.z; };
        std::stable_sort(o.begin(), o.end(), [&](glm::ivec3 a, glm::ivec3 b) { return d2(a) < d2(b); });
        return o;
    }();
    return offsets;
}

// The walk and the fallback (lookup_node without the thin-wall check).
LookupHit lookup_by_normal(glm::ivec3 dims, glm::vec3 origin, float voxel, std::span<const gpu::LookupCell> field,
                           glm::vec3 p, glm::vec3 n) {
    LookupHit hit;
    const glm::ivec3 v(glm::floor((p - origin) / voxel));
    if (!inside(dims, v) || field.size() != std::size_t(dims.x) * dims.y * dims.z) return hit;
    const gpu::LookupCell& cell = field[index(dims, v)];
    // Axes by decreasing |n| (ties: x, y, z), as the shader orders them (an insertion sort: stable).
    std::array<int, 3> axes = {0, 1, 2};
    const glm::vec3 a = glm::abs(n);
    for (int i = 1; i < 3; ++i)
        for (int j = i; j > 0 && a[axes[j]] > a[axes[j - 1]]; --j) std::swap(axes[j], axes[j - 1]);
    for (int axis : axes) {
        if (!(a[axis] >= kLookupAxisMin)) continue;
        const int dir = 2 * axis + (n[axis] < 0.0f ? 1 : 0);
        const std::uint32_t k = (cell.walk >> (3 * dir)) & 7u;
        if (k == SKELGI_WALK_NONE) continue;
        const glm::ivec3 offset = int(k) * kAxisStep[dir];
        hit.node = field[index(dims, v + offset)].node;
        hit.q = p + glm::vec3(offset) * voxel;
        hit.through_solid = k >= 2;
        return hit;
    }
    // Fallback, as the shader: within SKELGI_LOOKUP_FALLBACK_REACH voxels, the nearest voxel with a node whose
    // offset o lies in front of the surface (o . n > 0; ties: the scan order z, y, x). The offsets are visited
    // by distance, ties in that scan order, so the first match is the shader's answer.
    for (const glm::ivec3& o : fallback_offsets()) {
        if (!(glm::dot(glm::vec3(o), n) > 0.0f) || !inside(dims, v + o)) continue;
        const std::uint32_t node = field[index(dims, v + o)].node;
        if (node == SKELGI_NO_NODE) continue;
        hit.node = node;
        hit.q = p + glm::vec3(o) * voxel;
        hit.through_solid = true;
        return hit;
    }
    return hit;
}

}  // namespace

LookupHit lookup_node(glm::ivec3 dims, glm::vec3 origin, float voxel, std::span<const gpu::LookupCell> field,
                      glm::vec3 p, glm::vec3 n, glm::vec3 toward_viewer) {
    const LookupHit hit = lookup_by_normal(dims, origin, voxel, field, p, n);
    if (hit.node == SKELGI_NO_NODE || !hit.through_solid || toward_viewer == glm::vec3(0.0f)) return hit;
    // The thin-wall check (indirect_lookup.h), step for step as the shader's.
    const glm::ivec3 v(glm::floor((p - origin) / voxel));
    glm::ivec3 w(0);
    std::uint32_t seen = SKELGI_NO_NODE;
    for (int i = 1; i <= SKELGI_LOOKUP_VIEW_STEPS && seen == SKELGI_NO_NODE; ++i) {
        w = glm::ivec3(glm::floor((p + toward_viewer * (0.5f * float(i) * voxel) - origin) / voxel));
        if (!inside(dims, w)) break;
        seen = field[index(dims, w)].node;
    }
    if (seen == SKELGI_NO_NODE || seen == hit.node) return hit;
    const glm::ivec3 c(glm::floor((hit.q - origin) / voxel));
    const glm::ivec3 d = c - w;
    const int steps = std::max({std::abs(d.x), std::abs(d.y), std::abs(d.z)});
    bool open = true;
    for (int k = 1; k < steps && open; ++k) {
        const glm::ivec3 u = w + glm::ivec3(glm::floor(glm::vec3(d) * (float(k) / float(steps)) + 0.5f));
        open = inside(dims, u) && field[index(dims, u)].node != SKELGI_NO_NODE;
    }
    if (open) return hit;
    return {seen, p + glm::vec3(w - v) * voxel, true};
}

void lookup_nodes(glm::ivec3 dims, glm::vec3 origin, float voxel, std::span<const gpu::LookupCell> field,
                  std::span<const glm::vec3> p, std::span<const glm::vec3> n, std::span<LookupHit> out) {
    // Three stages over the points: 2D ahead the voxel's cell is prefetched, D ahead (its cell now in
    // cache) the cell its first walk reads, and then the lookup itself, all of whose reads are in cache.
    constexpr std::size_t D = 8;
    const std::size_t count = p.size();
    const bool whole = field.size() == std::size_t(dims.x) * dims.y * dims.z;
    auto voxel_of = [&](std::size_t i, glm::ivec3& v) {
        v = glm::ivec3(glm::floor((p[i] - origin) / voxel));
        return whole && inside(dims, v);
    };
    auto prefetch_cell = [&](std::size_t i) {
        glm::ivec3 v;
        if (voxel_of(i, v)) __builtin_prefetch(&field[index(dims, v)]);
    };
    auto prefetch_walk = [&](std::size_t i) {
        glm::ivec3 v;
        if (!voxel_of(i, v)) return;
        const std::uint32_t walk = field[index(dims, v)].walk;
        const glm::vec3 a = glm::abs(n[i]);
        const int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);  // the first axis tried
        const int dir = 2 * axis + (n[i][axis] < 0.0f ? 1 : 0);
        const std::uint32_t k = (walk >> (3 * dir)) & 7u;
        if (k == SKELGI_WALK_NONE) return;
        const glm::ivec3 u = v + int(k) * kAxisStep[dir];
        if (inside(dims, u)) __builtin_prefetch(&field[index(dims, u)]);
    };
    for (std::size_t i = 0; i < std::min(count, 2 * D); ++i) prefetch_cell(i);
    for (std::size_t i = 0; i < std::min(count, D); ++i) prefetch_walk(i);
    for (std::size_t i = 0; i < count; ++i) {
        if (i + 2 * D < count) prefetch_cell(i + 2 * D);
        if (i + D < count) prefetch_walk(i + D);
        out[i] = lookup_by_normal(dims, origin, voxel, field, p[i], n[i]);
    }
}

glm::vec3 node_term_value(const gpu::NodeTerm& t, glm::vec3 n) {
    const glm::vec3 w = n * n;
    return w.x * glm::vec3(t.face[n.x < 0.0f ? 1 : 0]) + w.y * glm::vec3(t.face[n.y < 0.0f ? 3 : 2]) +
           w.z * glm::vec3(t.face[n.z < 0.0f ? 5 : 4]);
}

}  // namespace skelgi
