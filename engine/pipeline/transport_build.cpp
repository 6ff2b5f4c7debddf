// The region transport's build, once per geometry (engine/pipeline/transport.h has the method): regions,
// receivers, patches and their stand-ins, form factors, the sparse rows, the emitters' points.
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/scene_lights.h"
#include "engine/pipeline/transport.h"
#include "engine/pipeline/transport_detail.h"
#include "util/parallel.h"
#include "util/timing.h"

namespace skelgi {
namespace {

using namespace transport_detail;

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

struct Receiver {
    glm::dvec3 p{0.0}, n{0.0}, albedo{0.0};
    std::uint32_t region = SKELGI_NO_NODE;
};

// What every step reads, and the transport it fills.
struct Build {
    const Scene& scene;
    const VoxelGrid& grid;
    const SurfaceRays& rays;
    const TransportOptions& o;
    RegionTransport& out;
    double eps = 0.0;  // ray offsets off a surface

    static std::uint32_t key_of(std::uint32_t region, glm::dvec3 n) { return 6 * region + normal_class(n); }
};

// Points spread over the non-emitting triangles by area, each side that reads a region a receiver. Each
// triangle gets its share of the points, its expected count carried over from triangle to triangle (so
// small triangles are not all rounded away), placed within it on a shifted Fibonacci lattice: the count in
// any part of a large wall is then close to its area times the density, which the regions' areas (and so
// their radiosity) rest on. *area_each: the area every receiver stands for.
std::vector<Receiver> place_receivers(const Build& c, double* area_each) {
    Triangles tris;
    for (const Mesh& mesh : c.scene.meshes)
        if (mesh.material >= c.scene.materials.size() || !c.scene.materials[mesh.material].emissive()) add_mesh(mesh, tris);
    const double total_area = tris.area();
    const std::size_t points =
        tris.a.empty() ? 0
                       : std::clamp<std::size_t>(std::size_t(c.o.receivers_per_region * double(c.out.region_count)),
                                                 c.o.min_receivers, c.o.max_receivers);
    std::vector<std::size_t> first_point(tris.a.size() + 1, 0);
    double carry = 0.0;
    std::size_t placed = 0;
    for (std::size_t t = 0; t < tris.a.size(); ++t) {
        carry += double(points) * (tris.cdf[t + 1] - tris.cdf[t]) / total_area;
        const std::size_t k = std::min(points - placed, std::size_t(std::max(0.0, std::floor(carry + 1e-9))));
        carry -= double(k);
        placed += k;
        first_point[t + 1] = placed;
    }
    std::vector<Receiver> sides(2 * placed);
    // In blocks of points, each block's queries batched: the lookups (prefetched), the visibility of the
    // voxels they read, then the rays that find the albedo.
    constexpr std::size_t kBlock = 512;
    parallel_for((placed + kBlock - 1) / kBlock, c.o.threads, nullptr, [&](std::size_t block) {
        const std::size_t first = block * kBlock, last = std::min(placed, first + kBlock);
        const std::size_t n = 2 * (last - first);  // both sides of each point
        std::vector<glm::dvec3> pos(n), nrm(n);
        std::vector<glm::vec3> at(n), facing(n);
        for (std::size_t i = first; i < last; ++i) {
            const std::size_t t =
                std::size_t(std::upper_bound(first_point.begin(), first_point.end(), i) - first_point.begin()) - 1;
            const std::size_t local = i - first_point[t], count = first_point[t + 1] - first_point[t];
            const double u = (double(local) + 0.5) / double(count);
            const double v = std::fmod(double(local) * kGoldenFraction + hash01(c.o.seed, t, 0), 1.0);
            const glm::dvec3 p = point_in(tris, t, u, v);
            const glm::dvec3 ng = glm::normalize(glm::cross(tris.b[t] - tris.a[t], tris.c[t] - tris.a[t]));
            for (int side = 0; side < 2; ++side) {
                const std::size_t j = 2 * (i - first) + std::size_t(side);
                pos[j] = p;
                nrm[j] = side == 0 ? ng : -ng;
                at[j] = glm::vec3(p);
                facing[j] = glm::vec3(nrm[j]);
            }
        }
        // A receiver's region: the lookup's node, when the void voxel it reads is in sight of the point. A
        // face buried in another solid (the end of a wall box inside its neighbour) reads the room beyond
        // through the voxels, but the triangles hide it, and it must not be a receiver (its rays would start
        // inside the solid).
        std::vector<LookupHit> looked(n);
        lookup_nodes(c.grid.dims, c.out.origin, c.out.voxel, c.out.field, at, facing, looked);
        std::vector<SurfaceRays::Segment> checks;
        std::vector<std::uint32_t> checked;
        for (std::size_t j = 0; j < n; ++j) {
            if (looked[j].node == SKELGI_NO_NODE) continue;
            checks.push_back({pos[j] + nrm[j] * c.eps, c.grid.voxel_center(c.grid.voxel_of(glm::dvec3(looked[j].q)))});
            checked.push_back(std::uint32_t(j));
        }
        std::vector<std::uint8_t> clear(checks.size());
        c.rays.visible(checks, clear);
        // The albedo there (texture included), and whether the surface is there at all (a cut-out texel
        // lets the ray through to something farther).
        std::vector<SurfaceRays::Ray> probes;
        std::vector<std::uint32_t> probed;
        for (std::size_t k = 0; k < checked.size(); ++k)
            if (clear[k]) {
                const std::uint32_t j = checked[k];
                probes.push_back({pos[j] + nrm[j] * (4.0 * c.eps), -nrm[j]});
                probed.push_back(j);
            }
        std::vector<SurfaceRays::Hit> hits(probes.size());
        c.rays.closest(probes, hits);
        for (std::size_t k = 0; k < probed.size(); ++k) {
            const SurfaceRays::Hit& h = hits[k];
            if (!h.hit || h.distance > 8.0 * c.eps) continue;
            const std::uint32_t j = probed[k];
            sides[2 * first + j] = {pos[j] + nrm[j] * c.eps, nrm[j], h.albedo, looked[j].node};
        }
    });
    c.out.build_rays += 4 * placed;
    std::vector<Receiver> rec;
    for (const Receiver& r : sides)
        if (r.region != SKELGI_NO_NODE) rec.push_back(r);
    *area_each = placed > 0 ? total_area / double(placed) : 0.0;
    return rec;
}

// Patches: a region's receivers by the axis their normal is closest to. The radiosity is solved per patch,
// so that surfaces in one region that face apart (the two faces of a door, the walls at a corridor's
// corner) do not share one value: light reaching one of them would otherwise appear on the other without
// going round the edge between them. Sorts the receivers by patch.
struct Patches {
    std::vector<std::uint32_t> first;   // receivers of patch p: [first[p], first[p + 1])
    std::vector<std::uint32_t> key;     // per patch, 6 region + class
    std::vector<std::uint32_t> of_key;  // per key, its patch or SKELGI_NO_NODE
};

Patches group_patches(const Build& c, std::vector<Receiver>& rec) {
    std::stable_sort(rec.begin(), rec.end(), [](const Receiver& a, const Receiver& b) {
        return Build::key_of(a.region, a.n) < Build::key_of(b.region, b.n);
    });
    Patches p;
    p.of_key.assign(6 * std::size_t(c.out.region_count), SKELGI_NO_NODE);
    for (std::uint32_t s = 0; s < rec.size(); ++s) {
        const std::uint32_t key = Build::key_of(rec[s].region, rec[s].n);
        if (p.key.empty() || p.key.back() != key) {
            p.of_key[key] = std::uint32_t(p.key.size());
            p.key.push_back(key);
            p.first.push_back(s);
        }
    }
    p.first.push_back(std::uint32_t(rec.size()));
    c.out.patch_count = std::uint32_t(p.key.size());
    c.out.patch_region.resize(p.key.size());
    c.out.patch_class.resize(p.key.size());
    c.out.patch_centre.resize(p.key.size());
    for (std::size_t q = 0; q < p.key.size(); ++q) {
        c.out.patch_region[q] = p.key[q] / 6;
        c.out.patch_class[q] = std::uint8_t(p.key[q] % 6);
        glm::dvec3 centre(0.0);
        for (std::uint32_t s = p.first[q]; s < p.first[q + 1]; ++s) centre += rec[s].p;
        c.out.patch_centre[q] = glm::vec3(centre / double(p.first[q + 1] - p.first[q]));
    }
    return p;
}

// The void's connected parts (over the region graph): light never passes between them, so a light's step
// solves only the parts its flux lands in (a wall box's sealed inside costs nothing).
void find_components(const Build& c) {
    const SkeletonGraph& g = c.out.partition->graph;
    const std::uint32_t n = c.out.region_count;
    std::vector<std::uint32_t> parent(n);
    for (std::uint32_t k = 0; k < n; ++k) parent[k] = k;
    auto root = [&](std::uint32_t k) {
        while (parent[k] != k) k = parent[k] = parent[parent[k]];
        return k;
    };
    for (const SkeletonGraph::Edge& e : g.edges) parent[root(e.a)] = root(e.b);
    c.out.region_component.resize(n);
    for (std::uint32_t k = 0; k < n; ++k) c.out.region_component[k] = root(k);
}

// A region without receivers (a sliver of a node's void in a corner of a cell) is stood in for by the
// nearest region that has some (breadth-first over the region graph): light arriving on its surfaces is
// counted there, and it reads that region's terms. Then, per (region, normal class), where light arriving
// on such surfaces is counted and what a surface of that class reading the region shows: the region's
// patch of that class; else the nearest region (up to kClassReach steps) that has one, since a surface of
// that orientation is most like its neighbours' of the same orientation; else the region's (or its
// stand-in's) patch of the class closest to it, never an opposite one unless it is all there is (a wall's
// far side is another room).
void choose_stand_ins(const Build& c, const std::vector<Receiver>& rec, const Patches& patches) {
    constexpr int kClassReach = 3;
    const SkeletonGraph& g = c.out.partition->graph;
    const std::uint32_t n = c.out.region_count;
    std::vector<std::uint32_t>& stand_in = c.out.stand_in;
    stand_in.assign(n, SKELGI_NO_NODE);
    std::vector<std::uint32_t> frontier, next;
    for (const Receiver& r : rec) stand_in[r.region] = r.region;
    for (std::uint32_t k = 0; k < n; ++k)
        if (stand_in[k] == k) frontier.push_back(k);
    while (!frontier.empty()) {
        next.clear();
        for (std::uint32_t k : frontier)
            for (std::uint32_t e = g.adjacency_offset[k]; e < g.adjacency_offset[k + 1]; ++e) {
                const std::uint32_t m = g.adjacency[e];
                if (stand_in[m] != SKELGI_NO_NODE) continue;
                stand_in[m] = stand_in[k];
                next.push_back(m);
            }
        frontier.swap(next);
    }
    c.out.patch_lookup.assign(6 * std::size_t(n), SKELGI_NO_NODE);
    std::vector<std::uint32_t> seen(n, SKELGI_NO_NODE);
    for (std::uint32_t r = 0; r < n; ++r) {
        const std::uint32_t host = stand_in[r];
        if (host == SKELGI_NO_NODE) continue;
        for (std::uint32_t cls = 0; cls < 6; ++cls) {
            const std::uint32_t mark = 6 * r + cls;
            std::uint32_t best = patches.of_key[mark];
            frontier.assign(1, r);
            seen[r] = mark;
            for (int step = 0; best == SKELGI_NO_NODE && step < kClassReach && !frontier.empty(); ++step) {
                next.clear();
                for (std::uint32_t k : frontier)
                    for (std::uint32_t e = g.adjacency_offset[k]; e < g.adjacency_offset[k + 1]; ++e) {
                        const std::uint32_t m = g.adjacency[e];
                        if (seen[m] == mark) continue;
                        seen[m] = mark;
                        if (best == SKELGI_NO_NODE) best = patches.of_key[6 * m + cls];
                        next.push_back(m);
                    }
                frontier.swap(next);
            }
            double best_dot = -2.0;
            if (best == SKELGI_NO_NODE)
                for (std::uint32_t owner : {r, host})
                    for (std::uint32_t d = 0; d < 6; ++d) {
                        const std::uint32_t p = patches.of_key[6 * owner + d];
                        const double dot = glm::dot(class_axis(cls), class_axis(d));
                        if (p != SKELGI_NO_NODE && dot > best_dot) best_dot = dot, best = p;
                    }
            c.out.patch_lookup[mark] = best;
        }
    }
}

// Per receiver the fraction of its cosine-weighted rays that first hit each patch (a Fibonacci lattice on
// the unit square with a random shift per receiver, mapped to the cosine lobe).
struct Entry {
    std::uint32_t patch;
    float fraction;
};

std::vector<std::vector<Entry>> trace_form_factors(const Build& c, const std::vector<Receiver>& rec) {
    std::vector<std::vector<Entry>> gather(rec.size());
    const int R = c.o.rays_per_receiver;
    std::atomic<std::uint64_t> lost{0};  // rays that hit a surface no patch stands for
    // Receivers in blocks (consecutive ones: mostly one triangle's, one normal), each block's rays traced
    // as one batch ordered by 16 x 16 cells of their (u, v), rows in snake order: rays from nearby points
    // in nearby directions travel as packets, and their regions' lookups are prefetched (lookup_nodes).
    constexpr std::size_t kBlock = 64;
    constexpr int kCells = 16;
    const std::size_t blocks = (rec.size() + kBlock - 1) / kBlock;
    parallel_for(blocks, c.o.threads, nullptr, [&](std::size_t b) {
        const std::size_t first = b * kBlock, last = std::min(rec.size(), first + kBlock);
        const std::size_t n = (last - first) * std::size_t(R);
        std::vector<SurfaceRays::Ray> made(n);
        std::vector<std::uint32_t> cell(n), start(kCells * kCells + 1, 0), order(n);
        for (std::size_t s = first; s < last; ++s) {
            const Receiver& r = rec[s];
            const double shift_u = hash01(c.o.seed ^ 0x5bd1e995u, s, 0), shift_v = hash01(c.o.seed ^ 0x5bd1e995u, s, 1);
            for (int k = 0; k < R; ++k) {
                const double u = std::fmod((double(k) + 0.5) / double(R) + shift_u, 1.0);
                const double v = std::fmod(double(k) * kGoldenFraction + shift_v, 1.0);
                const std::size_t i = (s - first) * std::size_t(R) + std::size_t(k);
                made[i] = {r.p, cosine_direction(r.n, u, v)};
                const int cu = std::min(kCells - 1, int(u * kCells)), cv = std::min(kCells - 1, int(v * kCells));
                cell[i] = std::uint32_t(cu * kCells + (cu % 2 == 0 ? cv : kCells - 1 - cv));
                ++start[cell[i] + 1];
            }
        }
        for (int k = 0; k < kCells * kCells; ++k) start[std::size_t(k) + 1] += start[std::size_t(k)];
        for (std::size_t i = 0; i < n; ++i) order[start[cell[i]]++] = std::uint32_t(i);  // counting sort
        std::vector<SurfaceRays::Ray> batch(n);
        for (std::size_t i = 0; i < n; ++i) batch[i] = made[order[i]];
        std::vector<SurfaceRays::Hit> hits(n);
        c.rays.closest(batch, hits);
        const std::vector<std::uint32_t> region = hit_regions(c.out, c.rays, hits, batch, c.eps);
        std::vector<std::vector<std::uint32_t>> hit_patches(last - first);
        std::uint64_t lost_here = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (!hits[i].hit) continue;
            const std::uint32_t p =
                region[i] == SKELGI_NO_NODE ? SKELGI_NO_NODE : c.out.patch_lookup[Build::key_of(region[i], hits[i].normal)];
            if (p == SKELGI_NO_NODE) {
                ++lost_here;
                continue;
            }
            hit_patches[order[i] / std::uint32_t(R)].push_back(p);
        }
        lost.fetch_add(lost_here, std::memory_order_relaxed);
        for (std::size_t s = first; s < last; ++s) {
            std::vector<std::uint32_t>& hp = hit_patches[s - first];
            std::sort(hp.begin(), hp.end());
            std::vector<Entry>& g = gather[s];
            for (std::size_t i = 0; i < hp.size();) {
                std::size_t j = i;
                while (j < hp.size() && hp[j] == hp[i]) ++j;
                g.push_back({hp[i], float(double(j - i) / double(R))});
                i = j;
            }
        }
    });
    c.out.build_rays += std::uint64_t(rec.size()) * std::uint64_t(R);
    c.out.lost_gather_fraction = rec.empty() ? 0.0 : double(lost.load()) / (double(rec.size()) * double(R));
    return gather;
}

// Per patch its gather row G_p (the receivers' mean form factors: the patch's mean indirect irradiance is
// sum_q G_pq B_q) and its albedo rho_p = sum_q M_pq / sum_q G_pq, M_pq = sum_{s in p} a_s rho_s F_sq / A_p
// (the receivers' albedos weighted by what each gathers; a patch that gathers nothing: their mean).
void transfer_rows(const Build& c, const std::vector<Receiver>& rec, const Patches& patches,
                   const std::vector<std::vector<Entry>>& gather, double area_each) {
    RegionTransport& out = c.out;
    const std::uint32_t count = out.patch_count;
    std::vector<double> g_row(count, 0.0);
    std::vector<std::uint8_t> touched(count, 0);
    std::vector<std::uint32_t> touched_list;
    out.bounce_offset.push_back(0);
    out.patch_area.assign(count, 0.0f);
    out.patch_albedo.assign(count, glm::vec3(0.0f));
    out.region_area.assign(out.region_count, 0.0f);
    for (std::uint32_t p = 0; p < count; ++p) {
        const double area_p = area_each * double(patches.first[p + 1] - patches.first[p]);
        out.patch_area[p] = float(area_p);
        out.region_area[out.patch_region[p]] += float(area_p);
        glm::dvec3 reflected(0.0), mean_albedo(0.0);
        double gathered = 0.0;
        for (std::uint32_t s = patches.first[p]; s < patches.first[p + 1]; ++s) {
            mean_albedo += rec[s].albedo;
            for (const Entry& e : gather[s]) {
                if (!touched[e.patch]) {
                    touched[e.patch] = 1;
                    touched_list.push_back(e.patch);
                }
                g_row[e.patch] += area_each * double(e.fraction) / area_p;
                reflected += rec[s].albedo * double(e.fraction);
                gathered += double(e.fraction);
            }
        }
        out.patch_albedo[p] = glm::vec3(gathered > 0.0 ? reflected / gathered
                                                       : mean_albedo / double(patches.first[p + 1] - patches.first[p]));
        std::sort(touched_list.begin(), touched_list.end());
        for (std::uint32_t k : touched_list) {
            out.bounce_region.push_back(k);
            out.gather_weight.push_back(float(g_row[k]));
            g_row[k] = 0.0;
            touched[k] = 0;
        }
        touched_list.clear();
        out.bounce_offset.push_back(std::uint32_t(out.bounce_region.size()));
    }
    for (std::uint32_t k = 0; k < out.region_count; ++k) out.regions += out.region_area[k] > 0.0f ? 1u : 0u;
}

// The coarse level: patches grouped by their receivers' centroid in cells of coarse_cell_voxels, by normal
// class and by part of the void (light never crosses between parts, so a group must not either), and the
// coarse bounce matrix over the groups.
void coarse_level(const Build& c) {
    RegionTransport& out = c.out;
    const std::uint32_t count = out.patch_count;
    if (c.o.coarse_cell_voxels <= 0 || count == 0) return;
    const double cell = double(c.o.coarse_cell_voxels) * c.grid.voxel_size;
    using Key = std::array<std::int64_t, 5>;  // part of the void, class, cell x, y, z
    std::vector<std::pair<Key, std::uint32_t>> keys(count);
    for (std::uint32_t p = 0; p < count; ++p) {
        const glm::dvec3 at = glm::floor((glm::dvec3(out.patch_centre[p]) - c.grid.origin) / cell);
        keys[p] = {{out.region_component[out.patch_region[p]], out.patch_class[p], std::int64_t(at.x), std::int64_t(at.y),
                    std::int64_t(at.z)},
                   p};
    }
    std::stable_sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    out.coarse_of.assign(count, 0);
    out.coarse_count = 0;
    for (std::size_t i = 0; i < keys.size(); ++i) {
        if (i > 0 && keys[i - 1].first < keys[i].first) ++out.coarse_count;
        out.coarse_of[keys[i].second] = out.coarse_count;
    }
    ++out.coarse_count;
    out.coarse_area.assign(out.coarse_count, 0.0f);
    std::vector<std::vector<std::uint32_t>> members(out.coarse_count);
    for (std::uint32_t p = 0; p < count; ++p) {
        out.coarse_area[out.coarse_of[p]] += out.patch_area[p];
        members[out.coarse_of[p]].push_back(p);
    }
    // Rows of Mc: sum over p in P of (A_p / A_P) rho_p sum over q in Q of G_pq.
    std::vector<glm::dvec3> row(out.coarse_count, glm::dvec3(0.0));
    std::vector<std::uint8_t> touched(out.coarse_count, 0);
    std::vector<std::uint32_t> touched_list;
    out.coarse_offset.assign(1, 0);
    for (std::uint32_t P = 0; P < out.coarse_count; ++P) {
        const double area_P = double(out.coarse_area[P]);
        for (std::uint32_t p : members[P]) {
            const glm::dvec3 w = glm::dvec3(out.patch_albedo[p]) * (area_P > 0.0 ? double(out.patch_area[p]) / area_P : 0.0);
            for (std::uint32_t i = out.bounce_offset[p]; i < out.bounce_offset[p + 1]; ++i) {
                const std::uint32_t Q = out.coarse_of[out.bounce_region[i]];
                if (!touched[Q]) {
                    touched[Q] = 1;
                    touched_list.push_back(Q);
                }
                row[Q] += w * double(out.gather_weight[i]);
            }
        }
        std::sort(touched_list.begin(), touched_list.end());
        for (std::uint32_t Q : touched_list) {
            out.coarse_column.push_back(Q);
            out.coarse_value.push_back(glm::vec3(row[Q]));
            row[Q] = glm::dvec3(0.0);
            touched[Q] = 0;
        }
        touched_list.clear();
        out.coarse_offset.push_back(std::uint32_t(out.coarse_column.size()));
    }
}

// The scene's area lights: points on their emitting meshes, stratified by area, found again by name and
// centre when a light's step asks for them.
void sample_emitters(const Build& c) {
    const std::vector<LightSource> sources = light_sources(c.scene);
    for (std::size_t l = 0; l < c.scene.lights.size() && l < sources.size(); ++l) {
        const Light& light = c.scene.lights[l];
        if (light.type != LightType::Area || light.mesh >= c.scene.meshes.size()) continue;
        const Mesh& mesh = c.scene.meshes[light.mesh];
        if (mesh.material >= c.scene.materials.size()) continue;
        Triangles em;
        add_mesh(mesh, em);
        if (em.a.empty()) continue;
        RegionTransport::Emitter e;
        e.name = sources[l].name;
        e.centre = sources[l].position;
        e.facing = sources[l].normal;
        const int K = c.o.area_light_points;
        e.point_area = em.area() / double(K);
        for (int i = 0; i < K; ++i) {
            const std::size_t t = triangle_at(em, (double(i) + 0.5) / double(K) * em.area());
            const glm::dvec3 n = glm::normalize(glm::cross(em.b[t] - em.a[t], em.c[t] - em.a[t]));
            const glm::dvec3 p = point_in(em, t, hash01(c.o.seed, std::uint64_t(i), 7), hash01(c.o.seed, std::uint64_t(i), 8));
            e.position.push_back(glm::vec3(p + n * c.eps));
            e.normal.push_back(glm::vec3(n));
            e.power.push_back(c.scene.materials[mesh.material].emission * float(e.point_area));
        }
        c.out.emitters.push_back(std::move(e));
    }
}

}  // namespace

Result<RegionTransport> build_region_transport(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                               const SurfaceRays& rays, const TransportOptions& o) {
    const auto t0 = std::chrono::steady_clock::now();
    if (o.rays_per_receiver < 1 || o.rays_per_receiver > 4096 || o.light_rays < 1 || o.light_rays > (1 << 22) ||
        o.area_light_points < 1 || !(o.tolerance > 0.0) || o.max_iterations < 1 || o.max_receivers < 1 ||
        !(o.receivers_per_region > 0.0) || o.cell_voxels < 1 || o.coarse_cell_voxels < 0 ||
        o.coarse_cell_voxels > 4096)
        return make_error("transport: options out of range");
    if (skeleton.map.dims != grid.dims || skeleton.map.palette_index.size() != grid.voxel_count())
        return make_error("transport: the skeleton's voxel map does not match the grid");
    RegionTransport out;
    out.options = o;
    RegionTransport::BuildPhases& ph = out.phases;
    auto t = std::chrono::steady_clock::now();
    auto lap = [&t](double& phase) {
        const auto now = std::chrono::steady_clock::now();
        phase = std::chrono::duration<double, std::milli>(now - t).count();
        t = now;
    };
    // The regions (skeleton/regions.h) and the renderer's lookup on them.
    const std::vector<std::uint8_t> centres = centre_voxels(grid);  // read by both mappings below
    out.partition = std::make_shared<RegionPartition>(partition_regions(
        grid, void_voxel_nodes(grid, skeleton.map, skeleton.graph, &centres), skeleton.graph, o.cell_voxels));
    out.region_count = out.partition->count();
    out.field = lookup_field(grid, void_voxel_nodes(grid, out.partition->map, out.partition->graph, &centres));
    out.dims = grid.dims;
    out.origin = glm::vec3(grid.origin);
    out.voxel = float(grid.voxel_size);
    out.grid_diagonal = glm::length(glm::dvec3(grid.dims) * grid.voxel_size);
    const Build c{scene, grid, rays, o, out, 1e-4 * out.grid_diagonal};
    lap(ph.regions);

    double area_each = 0.0;
    std::vector<Receiver> rec = place_receivers(c, &area_each);
    out.receivers = rec.size();
    lap(ph.receivers);
    const Patches patches = group_patches(c, rec);
    find_components(c);
    choose_stand_ins(c, rec, patches);
    lap(ph.patches);
    const std::vector<std::vector<Entry>> gather = trace_form_factors(c, rec);
    lap(ph.form_factors);
    transfer_rows(c, rec, patches, gather, area_each);
    lap(ph.rows);
    coarse_level(c);
    lap(ph.coarse);
    sample_emitters(c);
    out.point_directions = point_light_directions(o.light_rays, o.seed);
    out.light_order = light_lattice_order(o.light_rays, o.seed);
    lap(ph.emitters);
    out.build_ms = ms_since(t0);
    return out;
}

}  // namespace skelgi
