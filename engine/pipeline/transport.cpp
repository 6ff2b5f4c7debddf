// The region transport's per-light step (engine/pipeline/transport.h); its build is transport_build.cpp.
#include "engine/pipeline/transport.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/pipeline/indirect_lookup.h"
#include "engine/pipeline/transport_detail.h"
#include "util/timing.h"

namespace skelgi {

using namespace transport_detail;

std::size_t RegionTransport::bytes() const {
    std::size_t b = 0;
    b += field.size() * sizeof(gpu::LookupCell);
    b += (bounce_offset.size() + bounce_region.size()) * sizeof(std::uint32_t) + gather_weight.size() * sizeof(float);
    b += (patch_albedo.size() + patch_centre.size()) * sizeof(glm::vec3) + patch_class.size();
    b += (stand_in.size() + patch_lookup.size() + patch_region.size() + region_component.size()) * sizeof(std::uint32_t) +
         patch_area.size() * sizeof(float);
    b += region_area.size() * sizeof(float);
    b += (coarse_of.size() + coarse_offset.size() + coarse_column.size()) * sizeof(std::uint32_t) +
         coarse_area.size() * sizeof(float) + coarse_value.size() * sizeof(glm::vec3);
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

namespace {

// The least rotation that takes unit vector a to unit vector b (Rodrigues' formula about a x b); a half
// turn about any axis across a when they are opposite.
glm::dmat3 least_rotation(glm::dvec3 a, glm::dvec3 b) {
    a = glm::normalize(a);
    b = glm::normalize(b);
    const glm::dvec3 v = glm::cross(a, b);
    const double c = glm::dot(a, b);
    if (!std::isfinite(c)) return glm::dmat3(1.0);
    if (c < -1.0 + 1e-12) {
        glm::dvec3 t, u;
        basis(a, t, u);
        return glm::dmat3(2.0 * glm::outerProduct(t, t)) - glm::dmat3(1.0);  // half turn about t
    }
    const glm::dmat3 k(glm::dvec3(0.0, v.z, -v.y), glm::dvec3(-v.z, 0.0, v.x), glm::dvec3(v.y, -v.x, 0.0));  // columns
    return glm::dmat3(1.0) + k + k * k * (1.0 / (1.0 + c));
}

// One symmetric Gauss-Seidel sweep over `order`: forward on even sweeps, backward on odd ones (light that must
// travel against the order, down a corridor, then moves as fast as light along it).
template <class Relax>
void sweep(int it, const std::vector<std::uint32_t>& order, Relax&& relax) {
    if (it % 2 == 0)
        for (std::uint32_t j : order) relax(j);
    else
        for (std::size_t i = order.size(); i-- > 0;) relax(order[i]);
}

// The largest change(j) / value(j) over `order`, entries under 1e-9 of the largest value aside.
template <class Value, class Change>
double worst_relative_change(const std::vector<std::uint32_t>& order, Value&& value, Change&& change) {
    double largest = 0.0, worst = 0.0;
    for (std::uint32_t j : order) largest = std::max(largest, value(j));
    for (std::uint32_t j : order) {
        const double v = value(j);
        if (v > 1e-9 * largest) worst = std::max(worst, change(j) / v);
    }
    return worst;
}

// Each light ray's flux on the patch its first hit belongs to, as reflected radiosity rho Phi_p / A_p: the
// rays traced as one batch in tr.light_order (neighbours on the lattice point nearly the same way, so the
// batch travels as coherent packets), the flux added in the rays' own order (the sums do not depend on
// the batching). A ray of zero flux is not traced.
std::vector<glm::dvec3> direct_radiosity(const RegionTransport& tr, const SurfaceRays& rays,
                                         const std::vector<SurfaceRays::Ray>& light_rays,
                                         const std::vector<glm::dvec3>& ray_flux, TransportLightStats& st) {
    std::vector<std::uint32_t> traced;  // the rays that carry flux, in the order they are traced
    traced.reserve(light_rays.size());
    const bool ordered = tr.light_order.size() == light_rays.size();
    for (std::size_t i = 0; i < light_rays.size(); ++i) {
        const std::uint32_t k = ordered ? tr.light_order[i] : std::uint32_t(i);
        if (ray_flux[k] != glm::dvec3(0.0)) traced.push_back(k);
    }
    st.light_rays = traced.size();
    std::vector<SurfaceRays::Ray> batch(traced.size());
    for (std::size_t i = 0; i < traced.size(); ++i) batch[i] = light_rays[traced[i]];
    std::vector<SurfaceRays::Hit> hits(traced.size());
    rays.closest(batch, hits);
    const std::vector<std::uint32_t> got = hit_regions(tr, rays, hits, batch, 1e-4 * tr.grid_diagonal);
    std::vector<std::uint32_t> region(light_rays.size(), SKELGI_NO_NODE), hit_of(light_rays.size(), SKELGI_NO_NODE);
    for (std::size_t i = 0; i < traced.size(); ++i) region[traced[i]] = got[i], hit_of[traced[i]] = std::uint32_t(i);
    std::vector<glm::dvec3> bd(tr.patch_count, glm::dvec3(0.0));
    for (std::size_t k = 0; k < light_rays.size(); ++k) {
        if (region[k] == SKELGI_NO_NODE || region[k] >= tr.region_count) continue;
        const SurfaceRays::Hit& h = hits[hit_of[k]];
        const std::uint32_t p = tr.patch_lookup[6 * region[k] + normal_class(h.normal)];
        if (p == SKELGI_NO_NODE) continue;
        bd[p] += h.albedo * ray_flux[k] / double(tr.patch_area[p]);
    }
    return bd;
}

}  // namespace

NodeIrradiance transport_irradiance(const RegionTransport& tr, const SurfaceRays& rays, const LightTable& table,
                                    const LightSource& light, TransportLightStats* stats,
                                    const NodeIrradiance* previous) {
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
    // Ray k of the lattice below (one per k in every branch) is made first; direct_radiosity traces them.
    std::vector<SurfaceRays::Ray> light_rays;
    std::vector<glm::dvec3> ray_flux;
    light_rays.reserve(std::size_t(N));
    ray_flux.reserve(std::size_t(N));
    auto deposit = [&](glm::dvec3 from, glm::dvec3 dir, glm::dvec3 flux) {
        light_rays.push_back({from, dir});
        ray_flux.push_back(flux);
    };
    // A Fibonacci lattice on the unit square with a fixed shift: well spread directions, deterministic.
    const double shift = light_lattice_shift(tr.options.seed);
    auto lattice = [&](int k, double& u, double& v) { light_lattice(k, N, shift, u, v); };
    if (light.kind == LightKind::Directional) {
        // Parallel rays from a disc across the sun's direction that covers the grid, a grid diagonal
        // before it: each carries E_s times its share of the disc's area (what misses the scene is lost).
        const glm::dvec3 centre = glm::dvec3(tr.origin) + glm::dvec3(tr.dims) * (0.5 * double(tr.voxel));
        const double radius = 0.5 * diag;
        glm::dvec3 t, b;
        basis(light.direction, t, b);
        const glm::dvec3 flux = light.irradiance * (kPi * radius * radius / double(N));
        for (int k = 0; k < N; ++k) {
            double u, v;
            lattice(k, u, v);
            const double r = radius * std::sqrt(u), phi = 2.0 * kPi * v;
            deposit(centre - light.direction * diag + (t * std::cos(phi) + b * std::sin(phi)) * r, light.direction, flux);
        }
    } else if (light.kind != LightKind::Area) {
        // Uniform over the sphere (a spot: over its outer cone), weighted by the intensity that way.
        const glm::dvec3 L = table.light_position;
        const bool spot = light.kind == LightKind::Spot;
        const double cos_max = spot ? std::cos(std::min(light.spot_outer, kPi)) : -1.0;
        const double solid_angle = 2.0 * kPi * (1.0 - cos_max);
        glm::dvec3 axis = spot ? glm::normalize(light.spot_axis) : glm::dvec3(0.0, 0.0, 1.0), t, b;
        basis(axis, t, b);
        const bool made = !spot && tr.point_directions.size() == std::size_t(N);  // the build's, when they fit
        for (int k = 0; k < N; ++k) {
            glm::dvec3 d;
            if (made) {
                d = tr.point_directions[std::size_t(k)];
            } else {
                double u, v;
                lattice(k, u, v);
                d = cap_direction(u, v, cos_max, axis, t, b);
            }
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
            if (e.name == light.name &&
                (match == nullptr || glm::length(e.centre - light.position) < glm::length(match->centre - light.position)))
                match = &e;
        if (match != nullptr) {
            const glm::dmat3 turn = light.flat ? least_rotation(match->facing, light.normal) : glm::dmat3(1.0);
            for (std::size_t i = 0; i < match->position.size(); ++i)
                pts.push_back({light.position + turn * (glm::dvec3(match->position[i]) - match->centre),
                               turn * glm::dvec3(match->normal[i]), glm::dvec3(match->power[i])});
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
                deposit(q.p, cosine_direction(q.n, u, v), q.power * (kPi / double(per_point)));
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
    const std::vector<glm::dvec3> bd = direct_radiosity(tr, rays, light_rays, ray_flux, st);
    st.rays_ms = ms_since(t0);
    const auto t_solve = std::chrono::steady_clock::now();
    // Symmetric Gauss-Seidel sweeps of B = Bd + M B (forward, then backward: light that must travel against
    // the regions' order, down a corridor, moves as fast as light along it), until no region's radiosity
    // changed by more than the tolerance of itself (regions under 1e-9 of the brightest aside). A criterion
    // on the sum would stop while the far end of a corridor, dim and still filling, is far from converged.
    // In single precision: the tolerance is 1 %, a row has a few hundred terms.
    std::vector<glm::vec3> B(patches), Bd(patches), gathered(patches, glm::vec3(0.0f));
    for (std::uint32_t q = 0; q < patches; ++q) Bd[q] = B[q] = glm::vec3(bd[q]);
    // A moved light starts from its last solution's bounced part (B - Bd) on top of its new direct part:
    // the bounced light changes little with a small move, the direct part near the light a lot, and a
    // patch the light left would otherwise take many sweeps to dim.
    const bool warm = previous != nullptr && previous->radiosity.size() == patches;
    if (warm)
        for (std::uint32_t q = 0; q < patches; ++q) B[q] += previous->radiosity[q];
    std::vector<std::uint8_t> lit_part(nodes, 0);  // per component root: some patch of it got flux
    for (std::uint32_t q = 0; q < patches; ++q)
        if (bd[q] != glm::dvec3(0.0)) lit_part[tr.region_component[tr.patch_region[q]]] = 1;
    std::vector<std::uint32_t> active;
    for (std::uint32_t q = 0; q < patches; ++q)
        if (lit_part[tr.region_component[tr.patch_region[q]]]) active.push_back(q);
    // sum over q of G_pq B_q: the patch's mean irradiance by bounced light (M_pq = rho_p G_pq).
    auto gather = [&](std::uint32_t j) {
        glm::vec3 g(0.0f);
        for (std::uint32_t i = tr.bounce_offset[j]; i < tr.bounce_offset[j + 1]; ++i)
            g += tr.gather_weight[i] * B[tr.bounce_region[i]];
        return g;
    };
    // After a sweep that did not converge, a correction on the coarse level (transport_build.cpp,
    // coarse_level): the residual r = Bd + M B - B, its area-weighted mean per group r_c, the groups'
    // corrections e = r_c + Mc e (Mc = R M P: P copies a group's value to its patches, R takes the
    // area-weighted mean) solved by sweeps until no group's e moves by more than a tenth of the tolerance
    // of the group's mean radiosity, and each patch's B raised by its group's e. What the fine sweeps leave
    // slowest is the smooth, room-wide level of the bounced light (with albedo rho a sweep removes little
    // more than a factor rho of its error), which is what a group's constant correction is made of.
    const std::uint32_t coarse = tr.coarse_count;
    std::vector<glm::dvec3> rc(coarse), ec(coarse), level(coarse);
    std::vector<double> moved(coarse, 0.0);
    std::vector<std::uint32_t> coarse_active;  // empty: no corrections
    // A start from the last solution (a moved light) is near the answer already in its smooth part; there
    // the residual pass a correction needs costs more sweeps than it saves (bench: transport_move).
    if (coarse > 0 && !warm) {
        std::vector<std::uint8_t> seen(coarse, 0);
        for (std::uint32_t q : active)
            if (!seen[tr.coarse_of[q]]) {
                seen[tr.coarse_of[q]] = 1;
                coarse_active.push_back(tr.coarse_of[q]);
            }
        std::sort(coarse_active.begin(), coarse_active.end());
    }
    auto correct = [&] {
        for (std::uint32_t P : coarse_active) rc[P] = ec[P] = level[P] = glm::dvec3(0.0);
        for (std::uint32_t j : active) {
            const glm::vec3 r = Bd[j] + tr.patch_albedo[j] * gather(j) - B[j];
            const double w = double(tr.patch_area[j]) / double(tr.coarse_area[tr.coarse_of[j]]);
            rc[tr.coarse_of[j]] += glm::dvec3(r) * w;
            level[tr.coarse_of[j]] += glm::dvec3(B[j]) * w;
        }
        for (int it = 0; it < tr.options.max_iterations; ++it) {
            sweep(it, coarse_active, [&](std::uint32_t P) {
                glm::dvec3 e = rc[P];
                for (std::uint32_t k = tr.coarse_offset[P]; k < tr.coarse_offset[P + 1]; ++k)
                    e += glm::dvec3(tr.coarse_value[k]) * ec[tr.coarse_column[k]];
                const glm::dvec3 d = glm::abs(e - ec[P]);
                moved[P] = d.x + d.y + d.z;
                ec[P] = e;
            });
            const double worst = worst_relative_change(
                coarse_active, [&](std::uint32_t P) { return level[P].x + level[P].y + level[P].z; },
                [&](std::uint32_t P) { return moved[P]; });
            if (worst <= 0.1 * tr.options.tolerance) break;
        }
        for (std::uint32_t j : active) B[j] = glm::max(B[j] + glm::vec3(ec[tr.coarse_of[j]]), glm::vec3(0.0f));
        ++st.coarse_corrections;
    };
    std::vector<float> change(patches, 0.0f);
    for (int it = 0; !active.empty() && it < tr.options.max_iterations; ++it) {
        sweep(it, active, [&](std::uint32_t j) {
            gathered[j] = gather(j);
            const glm::vec3 b = Bd[j] + tr.patch_albedo[j] * gathered[j];
            const glm::vec3 diff = glm::abs(b - B[j]);
            change[j] = diff.x + diff.y + diff.z;
            B[j] = b;
        });
        const double worst = worst_relative_change(
            active, [&](std::uint32_t j) { return double(B[j].x + B[j].y + B[j].z); },
            [&](std::uint32_t j) { return double(change[j]); });
        st.iterations = it + 1;
        if (worst <= tr.options.tolerance) break;
        if (!coarse_active.empty()) correct();
    }

    st.solve_ms = ms_since(t_solve);
    const auto t_terms = std::chrono::steady_clock::now();
    // The terms: each region's ambient cube, a face per normal class, read from the patch that light
    // arriving on that class is counted in (its own, else its stand-in's nearest): that patch's receivers'
    // mean indirect irradiance, sum_q G_pq B_q, as the last sweep gathered it (within the tolerance).
    const std::vector<glm::vec3>& E = gathered;
    NodeIrradiance out;
    out.irradiance.assign(nodes, glm::vec3(0.0f));
    out.direction.assign(nodes, glm::vec3(0.0f));
    out.faces.assign(nodes, {});
    out.radiosity.assign(patches, glm::vec3(0.0f));
    for (std::uint32_t q : active) out.radiosity[q] = glm::max(B[q] - Bd[q], glm::vec3(0.0f));
    for (std::uint32_t k = 0; k < nodes; ++k) {
        if (!lit_part[tr.region_component[k]]) continue;  // no light in this part of the void: exactly 0
        glm::dvec3 mean(0.0), dir(0.0);
        for (std::uint32_t c = 0; c < 6; ++c) {
            const std::uint32_t p = tr.patch_lookup[6 * k + c];
            const glm::dvec3 e = p == SKELGI_NO_NODE ? glm::dvec3(0.0) : glm::dvec3(E[p]);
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
    return [transport = std::move(transport), rays = std::move(rays)](
               const LightTable& table, const LightSource& source, const NodeIrradiance* previous) -> Result<NodeIrradiance> {
        if (!transport || !rays) return make_error("transport: no region transfers built for this geometry");
        return transport_irradiance(*transport, *rays, table, source, nullptr, previous);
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
