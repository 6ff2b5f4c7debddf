#include "engine/pipeline/transport.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/scene_lights.h"
#include "util/parallel.h"
#include "util/timing.h"

namespace skelgi {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Deterministic per-index random numbers (splitmix64), so the build does not depend on the thread count.
double hash01(std::uint64_t seed, std::uint64_t index, std::uint64_t k) {
    std::uint64_t z = seed * 0x9E3779B97F4A7C15ULL + index * 0xD1B54A32D192ED03ULL + k * 0x8CB92BA72F3D8DD7ULL;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    z ^= z >> 31;
    return double(z >> 11) * 0x1p-53;
}

// Orthonormal basis around a unit normal (Duff et al., JCGT 2017).
void basis(glm::dvec3 n, glm::dvec3& t, glm::dvec3& b) {
    const double sign = std::copysign(1.0, n.z);
    const double a = -1.0 / (sign + n.z);
    const double c = n.x * n.y * a;
    t = glm::dvec3(1.0 + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = glm::dvec3(c, sign + n.y * n.y * a, -n.y);
}

struct Triangles {
    std::vector<glm::dvec3> a, b, c;
    std::vector<double> cdf;  // cdf[i + 1] - cdf[i] = area of triangle i
    double area() const { return cdf.empty() ? 0.0 : cdf.back(); }
};

glm::dvec3 point_in(const Triangles& t, std::size_t i, double u, double v) {
    const double su = std::sqrt(u);  // uniform over the triangle
    return t.a[i] * (1.0 - su) + t.b[i] * (su * (1.0 - v)) + t.c[i] * (su * v);
}

std::size_t triangle_at(const Triangles& t, double x) {
    const auto it = std::upper_bound(t.cdf.begin() + 1, t.cdf.end(), x);
    return std::min<std::size_t>(std::size_t(it - (t.cdf.begin() + 1)), t.a.size() - 1);
}

void add_mesh(const Mesh& mesh, Triangles& t) {
    if (t.cdf.empty()) t.cdf.push_back(0.0);
    for (std::size_t k = 0; k + 2 < mesh.indices.size(); k += 3) {
        const glm::dvec3 a(mesh.positions[mesh.indices[k]]), b(mesh.positions[mesh.indices[k + 1]]),
            c(mesh.positions[mesh.indices[k + 2]]);
        const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
        if (!(area > 0.0) || !std::isfinite(area)) continue;
        t.a.push_back(a);
        t.b.push_back(b);
        t.c.push_back(c);
        t.cdf.push_back(t.cdf.back() + area);
    }
}

// The axis direction a unit normal is closest to: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z.
std::uint32_t normal_class(glm::dvec3 n) {
    const glm::dvec3 a = glm::abs(n);
    const int axis = a.x >= a.y ? (a.x >= a.z ? 0 : 2) : (a.y >= a.z ? 1 : 2);
    return std::uint32_t(2 * axis + (n[axis] < 0.0 ? 1 : 0));
}
glm::dvec3 class_axis(std::uint32_t c) {
    glm::dvec3 d(0.0);
    d[int(c / 2)] = c % 2 == 0 ? 1.0 : -1.0;
    return d;
}

struct Receiver {
    glm::dvec3 p{0.0}, n{0.0}, albedo{0.0};
    std::uint32_t node = SKELGI_NO_NODE;
};

}  // namespace

std::size_t RegionTransport::bytes() const {
    std::size_t b = 0;
    b += field.size() * sizeof(gpu::LookupCell);
    b += (bounce_offset.size() + bounce_region.size()) * sizeof(std::uint32_t) + bounce_value.size() * sizeof(glm::vec3);
    b += gather_weight.size() * sizeof(float) + patch_class.size();
    b += (stand_in.size() + patch_lookup.size() + patch_region.size() + region_component.size()) * sizeof(std::uint32_t) +
         patch_area.size() * sizeof(float);
    b += region_area.size() * sizeof(float);
    for (const Emitter& e : emitters) b += (e.position.size() + e.normal.size() + e.power.size()) * sizeof(glm::vec3);
    if (partition) {  // the region graph and map the renderer reads
        const SkeletonGraph& g = partition->graph;
        b += g.position.size() * sizeof(glm::dvec3) + g.maxball.size() * sizeof(double) +
             g.edges.size() * sizeof(SkeletonGraph::Edge) +
             (g.adjacency_offset.size() + g.adjacency.size() + g.adjacency_edge.size()) * sizeof(std::uint32_t) +
             partition->map.memory_bytes() + partition->node.size() * sizeof(std::uint32_t);
    }
    return b;
}

Result<RegionTransport> build_region_transport(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                               const SurfaceRays& rays, const TransportOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    if (o.rays_per_receiver < 1 || o.rays_per_receiver > 4096 || o.light_rays < 1 || o.light_rays > (1 << 22) || o.area_light_points < 1 ||
        !(o.tolerance > 0.0) || o.max_iterations < 1 || o.max_receivers < 1 ||
        !(o.receivers_per_region > 0.0) || o.cell_voxels < 1)
        return make_error("transport: options out of range");
    if (skeleton.map.dims != grid.dims || skeleton.map.palette_index.size() != grid.voxel_count())
        return make_error("transport: the skeleton's voxel map does not match the grid");
    RegionTransport out;
    // The regions: the skeleton's node regions cut by cells (skeleton/regions.h), and their lookup.
    auto partition = std::make_shared<RegionPartition>(partition_regions(
        grid, void_voxel_nodes(grid, skeleton.map, skeleton.graph), skeleton.graph, o.cell_voxels, o.split_nodes));
    out.partition = partition;
    const std::uint32_t nodes = partition->count();
    const SkeletonGraph& region_graph = partition->graph;
    out.region_count = nodes;
    out.options = o;
    out.grid_diagonal = glm::length(glm::dvec3(grid.dims) * grid.voxel_size);
    const double eps = 1e-4 * out.grid_diagonal;

    // The renderer's lookup: which node a surface point reads.
    out.field = lookup_field(grid, void_voxel_nodes(grid, partition->map, region_graph));
    out.dims = grid.dims;
    out.origin = glm::vec3(grid.origin);
    out.voxel = float(grid.voxel_size);
    const std::vector<gpu::LookupCell>& field = out.field;
    const glm::vec3 origin = out.origin;
    const float voxel = out.voxel;
    auto node_of = [&](glm::dvec3 p, glm::dvec3 n) {
        return lookup_node(grid.dims, origin, voxel, field, glm::vec3(p), glm::vec3(n)).node;
    };
    // A receiver's node, when the void voxel the lookup reads is in sight of it: a face buried in another
    // solid (the end of a wall box inside its neighbour) reads the room beyond through the voxels, but the
    // triangles hide it, and it must not be a receiver (its rays would start inside the solid).
    auto receiver_node = [&](glm::dvec3 p, glm::dvec3 n) {
        const LookupHit h = lookup_node(grid.dims, origin, voxel, field, glm::vec3(p), glm::vec3(n));
        if (h.node == SKELGI_NO_NODE) return SKELGI_NO_NODE;
        const glm::dvec3 target = grid.voxel_center(grid.voxel_of(glm::dvec3(h.q)));
        return rays.visible(p + n * eps, target) ? h.node : SKELGI_NO_NODE;
    };

    // Receivers: points spread over the non-emitting triangles by area, each side that reads a node.
    Triangles tris;
    for (const Mesh& mesh : scene.meshes)
        if (mesh.material >= scene.materials.size() || !scene.materials[mesh.material].emissive()) add_mesh(mesh, tris);
    const double total_area = tris.area();
    const std::size_t points = tris.a.empty() ? 0
        : std::clamp<std::size_t>(std::size_t(o.receivers_per_region * double(nodes)), o.min_receivers, o.max_receivers);
    // Each triangle gets its share of the points, its expected count carried over from triangle to triangle
    // (so small triangles are not all rounded away), placed within it on a shifted Fibonacci lattice: the
    // count in any part of a large wall is then close to its area times the density, which the regions'
    // areas (and so their radiosity) rest on.
    std::vector<std::size_t> first_point(tris.a.size() + 1, 0);
    {
        double carry = 0.0;
        std::size_t placed = 0;
        for (std::size_t t = 0; t < tris.a.size(); ++t) {
            carry += double(points) * (tris.cdf[t + 1] - tris.cdf[t]) / total_area;
            const std::size_t k = std::min(points - placed, std::size_t(std::max(0.0, std::floor(carry + 1e-9))));
            carry -= double(k);
            placed += k;
            first_point[t + 1] = placed;
        }
    }
    const std::size_t placed = tris.a.empty() ? 0 : first_point.back();
    std::vector<Receiver> candidates(2 * placed);
    std::uint64_t rays_traced = 0;
    parallel_for(placed, o.threads, nullptr, [&](std::size_t i) {
        const std::size_t t =
            std::size_t(std::upper_bound(first_point.begin(), first_point.end(), i) - first_point.begin()) - 1;
        const std::size_t local = i - first_point[t], count = first_point[t + 1] - first_point[t];
        const double u = (double(local) + 0.5) / double(count);
        const double v = std::fmod(double(local) * 0.6180339887498949 + hash01(o.seed, t, 0), 1.0);
        const glm::dvec3 p = point_in(tris, t, u, v);
        const glm::dvec3 ng = glm::normalize(glm::cross(tris.b[t] - tris.a[t], tris.c[t] - tris.a[t]));
        for (int side = 0; side < 2; ++side) {
            const glm::dvec3 n = side == 0 ? ng : -ng;
            const std::uint32_t node = receiver_node(p, n);
            if (node == SKELGI_NO_NODE) continue;
            // The albedo there (texture included), and whether the surface is there at all (a cut-out texel
            // lets the ray through to something farther).
            const SurfaceRays::Hit h = rays.closest(p + n * (4.0 * eps), -n);
            if (!h.hit || h.distance > 8.0 * eps) continue;
            candidates[2 * i + std::size_t(side)] = {p + n * eps, n, h.albedo, node};
        }
    });
    rays_traced += 4 * placed;
    std::vector<Receiver> rec;
    for (const Receiver& r : candidates)
        if (r.node != SKELGI_NO_NODE) rec.push_back(r);
    candidates = {};
    // Patches: a region's receivers by the axis their normal is closest to (+x, -x, +y, -y, +z, -z). The
    // radiosity is solved per patch, so that surfaces in one region that face apart (the two faces of a door,
    // the walls at a corridor's corner) do not share one value: light reaching one of them would otherwise
    // appear on the other without going round the edge between them.
    const std::uint32_t keys = 6 * nodes;
    auto key_of = [](std::uint32_t region, glm::dvec3 n) { return 6 * region + normal_class(n); };
    std::stable_sort(rec.begin(), rec.end(),
                     [&](const Receiver& a, const Receiver& b) { return key_of(a.node, a.n) < key_of(b.node, b.n); });
    const double a_s = placed > 0 ? total_area / double(placed) : 0.0;  // every receiver stands for this area
    out.receivers = rec.size();
    std::vector<std::uint32_t> patch_first;      // receivers of patch p: [patch_first[p], patch_first[p + 1])
    std::vector<std::uint32_t> patch_of_key(keys, SKELGI_NO_NODE), patch_key;
    for (std::uint32_t s = 0; s < rec.size(); ++s) {
        const std::uint32_t key = key_of(rec[s].node, rec[s].n);
        if (patch_key.empty() || patch_key.back() != key) {
            patch_of_key[key] = std::uint32_t(patch_key.size());
            patch_key.push_back(key);
            patch_first.push_back(s);
        }
    }
    patch_first.push_back(std::uint32_t(rec.size()));
    const std::uint32_t patches = std::uint32_t(patch_key.size());
    out.patch_count = patches;
    out.patch_region.resize(patches);
    for (std::uint32_t q = 0; q < patches; ++q) out.patch_region[q] = patch_key[q] / 6;
    // The void's connected parts (over the region graph): light never passes between them, so a light's
    // step solves only the parts its flux lands in (a wall box's sealed inside costs nothing).
    {
        std::vector<std::uint32_t> parent(nodes);
        for (std::uint32_t k = 0; k < nodes; ++k) parent[k] = k;
        auto root = [&](std::uint32_t k) {
            while (parent[k] != k) k = parent[k] = parent[parent[k]];
            return k;
        };
        for (const SkeletonGraph::Edge& e : region_graph.edges) parent[root(e.a)] = root(e.b);
        out.region_component.resize(nodes);
        for (std::uint32_t k = 0; k < nodes; ++k) out.region_component[k] = root(k);
    }

    // A region without receivers (a sliver of a node's void in a corner of a cell) is stood in for by the
    // nearest region that has some (breadth-first over the region graph): light arriving on its surfaces is
    // counted there, and it reads that region's term.
    std::vector<std::uint8_t> has_receivers(nodes, 0);
    for (const Receiver& r : rec) has_receivers[r.node] = 1;
    out.stand_in.assign(nodes, SKELGI_NO_NODE);
    {
        std::vector<std::uint32_t> frontier, next;
        for (std::uint32_t k = 0; k < nodes; ++k)
            if (has_receivers[k]) {
                out.stand_in[k] = k;
                frontier.push_back(k);
            }
        while (!frontier.empty()) {
            next.clear();
            for (std::uint32_t k : frontier)
                for (std::uint32_t e = region_graph.adjacency_offset[k]; e < region_graph.adjacency_offset[k + 1]; ++e) {
                    const std::uint32_t m = region_graph.adjacency[e];
                    if (out.stand_in[m] != SKELGI_NO_NODE) continue;
                    out.stand_in[m] = out.stand_in[k];
                    next.push_back(m);
                }
            frontier.swap(next);
        }
    }
    // Where light arriving on (region, normal class) is counted, and what a surface of that class reading
    // the region shows: the region's patch of that class; else the nearest region (breadth-first over the
    // region graph, up to kClassReach steps) that has one, since a surface of that orientation is most like
    // its neighbours' of the same orientation; else the region's (or its stand-in's) patch of the class
    // closest to it, never an opposite one unless it is all there is (a wall's far side is another room).
    constexpr int kClassReach = 3;
    out.patch_lookup.assign(keys, SKELGI_NO_NODE);
    std::vector<std::uint32_t> seen(nodes, SKELGI_NO_NODE), frontier, next;
    for (std::uint32_t r = 0; r < nodes; ++r) {
        const std::uint32_t host = out.stand_in[r];
        if (host == SKELGI_NO_NODE) continue;
        for (std::uint32_t c = 0; c < 6; ++c) {
            std::uint32_t best = patch_of_key[6 * r + c];
            frontier.assign(1, r);
            seen[r] = 6 * r + c;
            for (int step = 0; best == SKELGI_NO_NODE && step < kClassReach && !frontier.empty(); ++step) {
                next.clear();
                for (std::uint32_t k : frontier)
                    for (std::uint32_t e = region_graph.adjacency_offset[k]; e < region_graph.adjacency_offset[k + 1]; ++e) {
                        const std::uint32_t m = region_graph.adjacency[e];
                        if (seen[m] == 6 * r + c) continue;
                        seen[m] = 6 * r + c;
                        if (best == SKELGI_NO_NODE) best = patch_of_key[6 * m + c];
                        next.push_back(m);
                    }
                frontier.swap(next);
            }
            if (best == SKELGI_NO_NODE) {
                double best_dot = -2.0;
                for (std::uint32_t owner : {r, host})
                    for (std::uint32_t d = 0; d < 6; ++d) {
                        const std::uint32_t p = patch_of_key[6 * owner + d];
                        const double dot = glm::dot(class_axis(c), class_axis(d));
                        if (p != SKELGI_NO_NODE && dot > best_dot) best_dot = dot, best = p;
                    }
            }
            out.patch_lookup[6 * r + c] = best;
        }
    }

    // Gather: per receiver the fraction of its cosine-weighted rays that first hit each patch.
    struct Entry {
        std::uint32_t patch;
        float fraction;
    };
    std::vector<std::vector<Entry>> gather(rec.size());
    const int R = o.rays_per_receiver;
    std::atomic<std::uint64_t> lost{0};  // rays that hit a surface no patch stands for
    parallel_for(rec.size(), o.threads, nullptr, [&](std::size_t s) {
        const Receiver& r = rec[s];
        glm::dvec3 t, b;
        basis(r.n, t, b);
        std::vector<std::uint32_t> hit_patches;
        hit_patches.reserve(std::size_t(R));
        // A Fibonacci lattice on the unit square with a random shift per receiver, mapped to the cosine lobe.
        const double shift_u = hash01(o.seed ^ 0x5bd1e995u, s, 0), shift_v = hash01(o.seed ^ 0x5bd1e995u, s, 1);
        for (int k = 0; k < R; ++k) {
            const double u = std::fmod((double(k) + 0.5) / double(R) + shift_u, 1.0);
            const double v = std::fmod(double(k) * 0.6180339887498949 + shift_v, 1.0);
            const double radius = std::sqrt(u), phi = 2.0 * kPi * v;
            const glm::dvec3 d = glm::normalize(t * (radius * std::cos(phi)) + b * (radius * std::sin(phi)) +
                                                r.n * std::sqrt(std::max(0.0, 1.0 - u)));
            const SurfaceRays::Hit h = rays.closest(r.p, d);
            if (!h.hit) continue;
            const std::uint32_t region = node_of(h.position, h.normal);
            const std::uint32_t p = region == SKELGI_NO_NODE ? SKELGI_NO_NODE : out.patch_lookup[key_of(region, h.normal)];
            if (p == SKELGI_NO_NODE) {
                lost.fetch_add(1, std::memory_order_relaxed);
                continue;
            }
            hit_patches.push_back(p);
        }
        std::sort(hit_patches.begin(), hit_patches.end());
        std::vector<Entry>& g = gather[s];
        for (std::size_t i = 0; i < hit_patches.size();) {
            std::size_t j = i;
            while (j < hit_patches.size() && hit_patches[j] == hit_patches[i]) ++j;
            g.push_back({hit_patches[i], float(double(j - i) / double(R))});
            i = j;
        }
    });
    rays_traced += std::uint64_t(rec.size()) * std::uint64_t(R);
    out.lost_gather_fraction = rec.empty() ? 0.0 : double(lost.load()) / (double(rec.size()) * double(R));

    // Per patch its bounce row M_p (RGB: the receivers' albedos) and its gather row G_p (the receivers'
    // mean form factors: the patch's mean indirect irradiance is sum_q G_pq B_q).
    std::vector<glm::dvec3> m_row(patches, glm::dvec3(0.0));
    std::vector<double> g_row(patches, 0.0);
    std::vector<std::uint8_t> touched(patches, 0);
    std::vector<std::uint32_t> touched_list;
    out.bounce_offset.push_back(0);
    out.patch_area.assign(patches, 0.0f);
    out.patch_class.resize(patches);
    out.region_area.assign(nodes, 0.0f);
    for (std::uint32_t p = 0; p < patches; ++p) {
        const double area_p = a_s * double(patch_first[p + 1] - patch_first[p]);
        out.patch_area[p] = float(area_p);
        out.patch_class[p] = std::uint8_t(patch_key[p] % 6);
        out.region_area[out.patch_region[p]] += float(area_p);
        for (std::uint32_t s = patch_first[p]; s < patch_first[p + 1]; ++s)
            for (const Entry& e : gather[s]) {
                if (!touched[e.patch]) {
                    touched[e.patch] = 1;
                    touched_list.push_back(e.patch);
                }
                m_row[e.patch] += rec[s].albedo * (a_s * double(e.fraction) / area_p);
                g_row[e.patch] += a_s * double(e.fraction) / area_p;
            }
        std::sort(touched_list.begin(), touched_list.end());
        for (std::uint32_t k : touched_list) {
            out.bounce_region.push_back(k);
            out.bounce_value.push_back(glm::vec3(m_row[k]));
            out.gather_weight.push_back(float(g_row[k]));
            m_row[k] = glm::dvec3(0.0);
            g_row[k] = 0.0;
            touched[k] = 0;
        }
        touched_list.clear();
        out.bounce_offset.push_back(std::uint32_t(out.bounce_region.size()));
    }
    for (std::uint32_t k = 0; k < nodes; ++k) out.regions += out.region_area[k] > 0.0f ? 1u : 0u;
    // Area lights of the scene: points on their emitting meshes.
    const std::vector<LightSource> sources = light_sources(scene);
    for (std::size_t l = 0; l < scene.lights.size() && l < sources.size(); ++l) {
        const Light& light = scene.lights[l];
        if (light.type != LightType::Area || light.mesh >= scene.meshes.size()) continue;
        const Mesh& mesh = scene.meshes[light.mesh];
        if (mesh.material >= scene.materials.size()) continue;
        Triangles em;
        add_mesh(mesh, em);
        if (em.a.empty()) continue;
        RegionTransport::Emitter e;
        e.name = sources[l].name;
        e.centre = sources[l].position;
        const int K = o.area_light_points;
        e.point_area = em.area() / double(K);
        for (int i = 0; i < K; ++i) {
            const std::size_t t = triangle_at(em, (double(i) + 0.5) / double(K) * em.area());
            const glm::dvec3 n = glm::normalize(glm::cross(em.b[t] - em.a[t], em.c[t] - em.a[t]));
            const glm::dvec3 p = point_in(em, t, hash01(o.seed, std::uint64_t(i), 7), hash01(o.seed, std::uint64_t(i), 8));
            e.position.push_back(glm::vec3(p + n * eps));
            e.normal.push_back(glm::vec3(n));
            e.power.push_back(scene.materials[mesh.material].emission * float(e.point_area));
        }
        out.emitters.push_back(std::move(e));
    }
    out.build_rays = rays_traced;
    out.build_ms = ms_since(t0);
    return out;
}

NodeIrradiance transport_irradiance(const RegionTransport& tr, const SurfaceRays& rays, const LightTable& table,
                                    const LightSource& light, TransportLightStats* stats) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::uint32_t nodes = tr.region_count;
    TransportLightStats st;

    // The light's flux as rays: each carries its share of the flux to the first surface it meets, whose
    // region gets it as direct light (Phi_j), reflected as rho Phi_j / A_j. Rays from the light sample its
    // flux in proportion to where it goes, so a lamp just under a ceiling (most of its flux on a small
    // patch) costs no more variance than one in the middle of a room.
    const int N = tr.options.light_rays;
    const double diag = tr.grid_diagonal;
    const std::uint32_t patches = tr.patch_count;
    std::vector<glm::dvec3> bd(patches, glm::dvec3(0.0)), B(patches, glm::dvec3(0.0));
    auto deposit = [&](glm::dvec3 from, glm::dvec3 dir, glm::dvec3 flux) {
        if (flux == glm::dvec3(0.0)) return;
        ++st.light_rays;
        const SurfaceRays::Hit h = rays.closest(from, dir);
        if (!h.hit) return;
        const std::uint32_t region =
            lookup_node(tr.dims, tr.origin, tr.voxel, tr.field, glm::vec3(h.position), glm::vec3(h.normal)).node;
        if (region == SKELGI_NO_NODE || region >= nodes) return;
        const std::uint32_t p = tr.patch_lookup[6 * region + normal_class(h.normal)];
        if (p == SKELGI_NO_NODE) return;
        bd[p] += h.albedo * flux / double(tr.patch_area[p]);
    };
    // A Fibonacci lattice on the unit square with a fixed shift: well spread directions, deterministic.
    auto lattice = [&](int k, double& u, double& v) {
        u = (double(k) + 0.5) / double(N);
        v = std::fmod(double(k) * 0.6180339887498949 + 0.5 * hash01(tr.options.seed, 3, 0), 1.0);
    };
    if (light.kind != LightKind::Area) {
        // Uniform over the sphere (a spot: over its outer cone), weighted by the intensity that way.
        const glm::dvec3 L = table.light_position;
        const bool spot = light.kind == LightKind::Spot;
        const double cos_max = spot ? std::cos(std::min(light.spot_outer, kPi)) : -1.0;
        const double solid_angle = 2.0 * kPi * (1.0 - cos_max);
        glm::dvec3 axis = spot ? glm::normalize(light.spot_axis) : glm::dvec3(0.0, 0.0, 1.0), t, b;
        basis(axis, t, b);
        for (int k = 0; k < N; ++k) {
            double u, v;
            lattice(k, u, v);
            const double z = 1.0 - u * (1.0 - cos_max), r = std::sqrt(std::max(0.0, 1.0 - z * z));
            const double phi = 2.0 * kPi * v;
            const glm::dvec3 d = glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) + axis * z);
            deposit(L, d, intensity_toward(light, d) * (solid_angle / double(N)));
        }
    } else {
        // Points on the emitter (its scene mesh when found, else a disc of its area), each sending
        // pi L a into the cosine lobe of its normal; a closed lamp (not flat): isotropic from its centre.
        struct Point {
            glm::dvec3 p, n, power;  // power: L a (W/sr at normal incidence)
        };
        std::vector<Point> pts;
        const RegionTransport::Emitter* match = nullptr;
        for (const RegionTransport::Emitter& e : tr.emitters)
            if (e.name == light.name && glm::length(e.centre - light.position) <= 1e-6 * diag) match = &e;
        if (match != nullptr) {
            for (std::size_t i = 0; i < match->position.size(); ++i)
                pts.push_back({glm::dvec3(match->position[i]), glm::dvec3(match->normal[i]), glm::dvec3(match->power[i])});
        } else if (light.flat) {
            const int K = tr.options.area_light_points;
            glm::dvec3 t, b;
            basis(light.normal, t, b);
            const double radius = std::sqrt(light.area / kPi);
            for (int i = 0; i < K; ++i) {
                const double rr = radius * std::sqrt((double(i) + 0.5) / double(K)), phi = double(i) * 2.399963229728653;
                pts.push_back({light.position + (t * std::cos(phi) + b * std::sin(phi)) * rr + light.normal * (1e-4 * diag),
                               light.normal, light.radiance * (light.area / double(K))});
            }
        }
        if (!pts.empty()) {
            for (int k = 0; k < N; ++k) {
                const int P = int(pts.size()), i = k % P;
                const Point& q = pts[std::size_t(i)];
                const int per_point = (N - i + P - 1) / P;  // the rays this point sends
                double u, v;
                lattice(k, u, v);
                glm::dvec3 t, b;
                basis(q.n, t, b);
                const double r = std::sqrt(u), phi = 2.0 * kPi * v;
                const glm::dvec3 d = glm::normalize(t * (r * std::cos(phi)) + b * (r * std::sin(phi)) +
                                                    q.n * std::sqrt(std::max(0.0, 1.0 - u)));
                deposit(q.p, d, q.power * (kPi / double(per_point)));
            }
        } else {  // closed lamp: its flux pi L A evenly, from just outside a sphere of its area
            const double radius = std::sqrt(light.area / (4.0 * kPi));
            for (int k = 0; k < N; ++k) {
                double u, v;
                lattice(k, u, v);
                const double z = 1.0 - 2.0 * u, r = std::sqrt(std::max(0.0, 1.0 - z * z)), phi = 2.0 * kPi * v;
                const glm::dvec3 d(r * std::cos(phi), r * std::sin(phi), z);
                deposit(light.position + d * (radius * 1.01), d, light.radiance * (kPi * light.area / double(N)));
            }
        }
    }
    bool any = false;
    for (const glm::dvec3& b : bd) any = any || b != glm::dvec3(0.0);
    st.rays_ms = ms_since(t0);
    const auto t_solve = std::chrono::steady_clock::now();
    // Symmetric Gauss-Seidel sweeps of B = Bd + M B (forward, then backward: light that must travel against
    // the regions' order, down a corridor, moves as fast as light along it), until no region's radiosity
    // changed by more than the tolerance of itself (regions under 1e-9 of the brightest aside). A criterion
    // on the sum would stop while the far end of a corridor, dim and still filling, is far from converged.
    B = bd;
    std::vector<std::uint8_t> lit_part(nodes, 0);  // per component root: some patch of it got flux
    for (std::uint32_t q = 0; q < patches; ++q)
        if (bd[q] != glm::dvec3(0.0)) lit_part[tr.region_component[tr.patch_region[q]]] = 1;
    std::vector<std::uint32_t> active;
    for (std::uint32_t q = 0; q < patches; ++q)
        if (lit_part[tr.region_component[tr.patch_region[q]]]) active.push_back(q);
    std::vector<double> change(patches, 0.0);
    for (int it = 0; any && it < tr.options.max_iterations; ++it) {
        double worst = 0.0, brightest = 0.0;
        auto relax = [&](std::uint32_t j) {
            glm::dvec3 b = bd[j];
            for (std::uint32_t i = tr.bounce_offset[j]; i < tr.bounce_offset[j + 1]; ++i)
                b += glm::dvec3(tr.bounce_value[i]) * B[tr.bounce_region[i]];
            const glm::dvec3 diff = glm::abs(b - B[j]);
            change[j] = diff.x + diff.y + diff.z;
            B[j] = b;
        };
        if (it % 2 == 0)
            for (std::uint32_t j : active) relax(j);
        else
            for (std::size_t i = active.size(); i-- > 0;) relax(active[i]);
        for (std::uint32_t j : active) brightest = std::max(brightest, B[j].x + B[j].y + B[j].z);
        for (std::uint32_t j : active) {
            const double b = B[j].x + B[j].y + B[j].z;
            if (b > 1e-9 * brightest) worst = std::max(worst, change[j] / b);
        }
        st.iterations = it + 1;
        if (worst <= tr.options.tolerance) break;
    }

    st.solve_ms = ms_since(t_solve);
    const auto t_terms = std::chrono::steady_clock::now();
    // The terms: each region's ambient cube, a face per normal class, read from the patch that light
    // arriving on that class is counted in (its own, else its stand-in's nearest): that patch's receivers'
    // mean indirect irradiance.
    std::vector<glm::dvec3> E(patches, glm::dvec3(0.0));
    for (std::uint32_t p : active)
        for (std::uint32_t i = tr.bounce_offset[p]; i < tr.bounce_offset[p + 1]; ++i)
            E[p] += double(tr.gather_weight[i]) * B[tr.bounce_region[i]];
    NodeIrradiance out;
    out.irradiance.assign(nodes, glm::vec3(0.0f));
    out.direction.assign(nodes, glm::vec3(0.0f));
    out.faces.assign(nodes, {});
    for (std::uint32_t k = 0; k < nodes; ++k) {
        if (!lit_part[tr.region_component[k]]) continue;  // no light in this part of the void: exactly 0
        glm::dvec3 mean(0.0), dir(0.0);
        for (std::uint32_t c = 0; c < 6; ++c) {
            const std::uint32_t p = tr.patch_lookup[6 * k + c];
            const glm::dvec3 e = p == SKELGI_NO_NODE ? glm::dvec3(0.0) : E[p];
            out.faces[k][c] = glm::vec3(e);
            mean += e / 6.0;
            dir += class_axis(c) * (e.x + e.y + e.z);
        }
        out.irradiance[k] = glm::vec3(mean);
        const double len = glm::length(dir);
        if (len > 0.0 && std::isfinite(len)) out.direction[k] = glm::vec3(dir / len);
    }
    st.terms_ms = ms_since(t_terms);
    st.ms = ms_since(t0);
    if (stats) *stats = st;
    return out;
}

TransportFn transport_step(std::shared_ptr<const RegionTransport> transport, std::shared_ptr<const SurfaceRays> rays) {
    return [transport = std::move(transport), rays = std::move(rays)](const LightTable& table,
                                                                      const LightSource& source) -> Result<NodeIrradiance> {
        if (!transport || !rays) return make_error("transport: no region transfers built for this geometry");
        return transport_irradiance(*transport, *rays, table, source);
    };
}

Result<SceneTransport> build_scene_transport(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                             const TransportSetup& setup) {
    if (!setup.rays) return make_error("transport: no ray tracer given to build the region transfers with");
    SceneTransport out;
    const auto t0 = std::chrono::steady_clock::now();
    Result<std::shared_ptr<const SurfaceRays>> rays = setup.rays(scene);
    if (!rays) return rays.error();
    out.rays = std::move(*rays);
    out.rays_ms = ms_since(t0);
    Result<RegionTransport> t = build_region_transport(scene, grid, skeleton, *out.rays, setup.options);
    if (!t) return t.error();
    out.transport = std::make_shared<const RegionTransport>(std::move(*t));
    return out;
}

}  // namespace skelgi
