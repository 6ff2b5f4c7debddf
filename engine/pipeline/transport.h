// Region transport: radiosity between regions of the skeleton's node regions, traced on the scene's
// triangles (docs/transport.md). The skeleton partitions the void, and so the surfaces around it, into node
// regions; each is cut by cells into pieces (skeleton/regions.h) so that a region never reaches far past
// the light's variation, and the renderer's own lookup rule (indirect_lookup.h) says which region a surface
// point reads. This module gives each region the light its surfaces reflect onto the others, bounce after
// bounce, and turns it into the per-region ambient cube the lighting pass reads. It is cluster radiosity (as
// Enlighten's, on hand-made clusters) on clusters the skeleton makes, rebuilt when the geometry changes.
//
// Built once per geometry (build_region_transport):
//   receivers  points spread over the triangles by area, each side of a surface that reads a region through
//              the lookup and sees the void voxel it reads (so a wall's back side in solid, outside the
//              scene, or buried in a neighbouring box is none); each stands for an area a_s, with the albedo
//              rho_s of its material and texture there;
//   patches    a region's receivers grouped by the axis direction (+-x, +-y, +-z) their normal is closest
//              to: the radiosity is solved per patch, so that the two faces of a door, or the two walls of
//              a corridor's corner, do not share one value because their void is one region;
//   gather     from each receiver, cosine-weighted rays traced with Embree: F_sq, the fraction that first
//              hits a surface of patch q (the form factor from the receiver to patch q);
//   bounce     M_pq = sum_{s in p} a_s rho_s F_sq / A_p: the radiosity patch p reflects per unit
//              radiosity of patch q (A_p = the area of p's receivers), stored as rho_p G_pq (G below, rho_p
//              the patch's albedo: exact where its receivers share one albedo, and for every row's sum);
//   terms      per region an ambient cube (shaders/gpu_types.h), a face per axis direction: the mean
//              indirect irradiance of its patch of that class, E_p = sum_q G_pq B_q with G_pq = sum_{s in p}
//              a_s F_sq / A_p (a face without receivers reads the nearest class's, or a neighbouring
//              region's).
//   coarse     patches grouped by cells of 32 voxels (and class and part of the void), with Mc = R M P over
//              the groups: where the later bounces' smooth level is corrected.
// Per light (transport_irradiance): rays from the light carry its flux to the first surface they hit, so
// each patch gets the flux Phi_p it receives directly and reflects Bd_p = rho Phi_p / A_p; symmetric
// Gauss-Seidel sweeps of B = Bd + M B until no patch's radiosity changes by more than the tolerance of
// itself, each followed (from no previous solution) by a correction solved on the coarse level; then the
// terms. Regions the light never reaches (a sealed room) stay exactly 0.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "engine/scene/scene.h"
#include "engine/scene/surface_rays.h"
#include "shaders/gpu_types.h"
#include "skeleton/grid.h"
#include "skeleton/heuristics.h"
#include "skeleton/heuristics_lights.h"
#include "skeleton/light_table.h"
#include "skeleton/regions.h"
#include "skeleton/skeleton.h"
#include "util/result.h"

namespace skelgi {

struct TransportOptions {
    // Regions: node regions cut by cells of this many voxels a side (skeleton/regions.h).
    int cell_voxels = 8;
    // Receivers per region, over the whole scene (spread by area, so big regions get more), within the bounds.
    double receivers_per_region = 32.0;
    std::size_t min_receivers = 4096, max_receivers = 262144;
    int rays_per_receiver = 16;
    // Rays from the light per light change: its flux, deposited where they first hit (the direct light of
    // each region).
    int light_rays = 4096;
    // Points on an area light (its emitting mesh when it comes from the scene, else a disc of its area).
    int area_light_points = 1024;
    // The coarse level the later bounces are corrected on: patches grouped by cells of this many voxels a
    // side (and by normal class and part of the void); 0: none, plain sweeps.
    int coarse_cell_voxels = 32;
    // Stop the bounces when no region's radiosity changed by more than this fraction of itself in a sweep.
    double tolerance = 0.01;
    int max_iterations = 200;
    int threads = 1;  // for the build; a light's step runs on the calling thread
    std::uint64_t seed = 1;
};

struct RegionTransport {
    // The regions everything below is indexed by, and what the renderer looks them up with in place of
    // the skeleton's graph and map (their terms are per region).
    std::shared_ptr<const RegionPartition> partition;
    std::uint32_t region_count = 0;
    // The lookup the regions are made of (indirect_lookup.h): where a light ray's hit belongs.
    std::vector<gpu::LookupCell> field;
    glm::ivec3 dims{0};
    glm::vec3 origin{0.0f};
    float voxel = 0.0f;
    // Patches: a region's receivers grouped by the axis direction their normal is closest to, each with its
    // own radiosity (the solve's unknowns). patch_lookup[6 region + class]: where light arriving on that
    // region's surfaces of that normal class is counted (SKELGI_NO_NODE: nowhere).
    std::uint32_t patch_count = 0;
    std::vector<float> patch_area;
    std::vector<std::uint32_t> patch_lookup;
    std::vector<std::uint32_t> patch_region;      // per patch
    std::vector<std::uint32_t> region_component;  // per region: a representative of its part of the void
    std::vector<std::uint8_t> patch_class;        // per patch: 0 +x, 1 -x, 2 +y, 3 -y, 4 +z, 5 -z
    std::vector<glm::vec3> patch_centre;          // per patch: its receivers' centroid
    // G (CSR over patches): entries (patch q, G_pq); M_pq = rho_p G_pq with rho_p the patch's albedo (the
    // mean of its receivers' albedos weighted by what they gather, so that M's row sums are exact).
    std::vector<std::uint32_t> bounce_offset, bounce_region;
    std::vector<float> gather_weight;
    std::vector<glm::vec3> patch_albedo;
    // The coarse level: per patch its coarse patch (coarse_of), per coarse patch its area, and the coarse
    // bounce matrix Mc = R M P (P copies a coarse value to each of its patches, R takes the area-weighted
    // mean over them), CSR, RGB.
    std::uint32_t coarse_count = 0;
    std::vector<std::uint32_t> coarse_of;
    std::vector<float> coarse_area;
    std::vector<std::uint32_t> coarse_offset, coarse_column;
    std::vector<glm::vec3> coarse_value;
    // Per region: its receivers' area (0: none).
    std::vector<float> region_area;
    // Per region the region that stands in for it: itself when it has receivers, else the nearest one that
    // has (over the region graph), SKELGI_NO_NODE when its component has none.
    std::vector<std::uint32_t> stand_in;
    // Area lights of the scene: the points their emitting meshes are traced with, found by name (the one
    // nearest the light's centre among equal names). A light moved or turned since the build (the
    // walkthrough's drag, before its geometry rebuild; sweep --light-move) carries them along rigidly: moved
    // by its centre's offset and turned by the least rotation from `facing` to its normal.
    struct Emitter {
        std::string name;
        glm::dvec3 centre{0.0};
        glm::dvec3 facing{0.0, -1.0, 0.0};  // the light's normal at the build
        std::vector<glm::vec3> position, normal;
        std::vector<glm::vec3> power;  // radiance times the area the point stands for, W/sr
        double point_area = 0.0;
    };
    std::vector<Emitter> emitters;
    // A point light's options.light_rays directions (uniform over the sphere), the same for every step.
    std::vector<glm::dvec3> point_directions;
    // Every light step's options.light_rays lattice indices in the order they are traced (coherent packets).
    std::vector<std::uint32_t> light_order;
    double grid_diagonal = 0.0;
    TransportOptions options;

    // What the build made and cost.
    std::size_t receivers = 0;       // receivers kept (sides that read a region)
    std::uint32_t regions = 0;       // regions with receivers
    std::uint64_t build_rays = 0;
    double lost_gather_fraction = 0.0;  // gather rays that hit a surface belonging to no region
    double build_ms = 0.0;           // wall
    struct BuildPhases {             // wall ms of build_ms's parts
        double regions = 0, receivers = 0, patches = 0, form_factors = 0, rows = 0, coarse = 0, emitters = 0;
    } phases;
    std::size_t bytes() const;       // resident size of the arrays above
    std::size_t transfer_entries() const { return bounce_region.size(); }
};

// Errors: a skeleton that does not match the grid, options out of range.
Result<RegionTransport> build_region_transport(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                               const SurfaceRays& rays, const TransportOptions& options = {});

struct TransportLightStats {
    double ms = 0.0;               // wall, the whole step
    double rays_ms = 0.0, solve_ms = 0.0, terms_ms = 0.0;  // its parts: light rays, bounces, terms
    int iterations = 0;            // Gauss-Seidel sweeps
    int coarse_corrections = 0;    // of them, followed by a correction on the coarse level
    std::uint64_t light_rays = 0;
};

// One light's indirect term per region (partition->count() of them): `faces` its ambient cube, `irradiance`
// the faces' mean, `direction` the faces' mean axis weighted by their values (for display). `table`
// supplies where a point or spot light is placed (moved out of solid); area lights use their emitter points.
// `previous`: this light's last result on this transport (its `radiosity`), to start the bounces from; a
// result of another transport (other patch count) or null starts from the direct light alone. Either way
// the sweeps run to the same tolerance.
NodeIrradiance transport_irradiance(const RegionTransport& transport, const SurfaceRays& rays, const LightTable& table,
                                    const LightSource& light, TransportLightStats* stats = nullptr,
                                    const NodeIrradiance* previous = nullptr);

// HeuristicSettings::transport for this geometry (both kept alive by the function).
TransportFn transport_step(std::shared_ptr<const RegionTransport> transport, std::shared_ptr<const SurfaceRays> rays);

// Makes the ray queries a region transport traces (reference::make_surface_rays): the pipeline has no
// tracer of its own, so whoever asks for Heuristic::Transport brings one.
using SurfaceRaysFn = std::function<Result<std::shared_ptr<const SurfaceRays>>(const Scene& scene)>;

struct TransportSetup {
    SurfaceRaysFn rays;
    TransportOptions options;
};

// One geometry's rays and transfers.
struct SceneTransport {
    std::shared_ptr<const SurfaceRays> rays;
    std::shared_ptr<const RegionTransport> transport;
    double rays_ms = 0.0;  // wall: the ray scene (Embree BVH); transport->build_ms is the rest
    TransportFn step() const { return transport_step(transport, rays); }
};
// Errors: no rays function, its errors, build_region_transport's.
Result<SceneTransport> build_scene_transport(const Scene& scene, const VoxelGrid& grid, const Skeleton& skeleton,
                                             const TransportSetup& setup);

}  // namespace skelgi
