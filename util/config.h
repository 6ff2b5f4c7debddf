// The tunables: every number that sets a trade-off of the product (memory, accuracy, cost), each with the
// reason for its value. Included by C++ and by GLSL (shaders/gpu_types.h): the #defines are what shaders
// read; the C++ constants below them are for the CPU side only. Changing a value changes outputs: the golden
// images and determinism fingerprints say by how much.
#ifndef SKELGI_CONFIG_H
#define SKELGI_CONFIG_H

// --- Shared with GLSL --------------------------------------------------------------------------------------
// Indirect lookup (engine/pipeline/indirect_lookup.h, shaders/lighting.frag): a surface pixel walks from its voxel
// along the axes its normal leans on by at least this much; flatter axes point along the surface, where a
// walk would leave the pixel's own side of the wall.
#define SKELGI_LOOKUP_AXIS_MIN 0.3
// When no walk finds a node (a pixel in the solid corner where two walls meet), the lookup takes the
// nearest voxel with a node in front of the surface within this many voxels per axis: two covers the
// conservative voxelization's corner fillets at the resolutions used; the search costs only those pixels.
#define SKELGI_LOOKUP_FALLBACK_REACH 2
// The lookup's check against thin walls: half-voxel steps from a surface point toward its viewer (the
// camera, a ray's origin) in search of the void it is seen from (engine/pipeline/indirect_lookup.h): 16
// voxels, so that a wall seen at a grazing 4 degrees is still left behind (1 / sin 4 deg = 14 voxels along
// the ray to one voxel off it); the steps cost a cell read each, most pixels one to three.
#define SKELGI_LOOKUP_VIEW_STEPS 32

#ifdef __cplusplus
#include <cstddef>
#include <cstdint>

namespace skelgi::config {

// Voxel grid memory limit: room for a 512^3 build (about 820 MiB); 1024^3 is refused with the bytes it needs.
inline constexpr std::size_t kGridMemoryBudget = std::size_t(1) << 30;
// Albedo of a material a file names but does not define: the mid-grey of a painted interior.
inline constexpr float kDefaultAlbedo = 0.75f;
// An area emitter whose area-weighted mean normal is shorter than this is curved or closed (a lamp bulb),
// and emits evenly in all directions; above it, it is a panel with one emitting side.
inline constexpr double kFlatEmitter = 0.9;
// Exact direct light at a point: shadow rays start this many voxels in front of the surface, since
// surfaces are voxelized solid and a ray from inside the wall voxel would always be blocked.
inline constexpr double kShadowOffsetVoxels = 1.5;
// Emitter samples per area light for the exact direct term: about one per voxel face, capped here;
// denser only costs time, the remaining error is near-field.
inline constexpr int kMaxEmitterSamples = 1024;
// Indirect lookup: how far (voxels) a pixel walks along its normal for a voxel with a node, as far as
// node_for_surface_point marches.
inline constexpr int kLookupMaxWalk = 4;
// Cut-out (alpha-masked) triangles are voxelized as n x n sub-triangles (engine/scene/alpha.h); n is capped
// here so that one huge masked triangle costs at most 65536 sub-triangles, at the price of a coarser cut.
inline constexpr int kAlphaMaxSubdivision = 256;
// And a cut-out mesh yields at most about this many sub-triangles (all its n scaled down alike beyond it):
// 4M of them take about 80 MB while voxelized, whatever foliage a scene brings.
inline constexpr double kAlphaMaxSubtriangles = 4.0 * 1024 * 1024;
// A skeleton component whose widest maximal ball is under this many voxels is left out of the lookup: the
// one-voxel margin of void around the scene (at most sqrt(3) voxels) and slits the grid cannot resolve.
inline constexpr double kLookupThinVoxels = 2.0;
// A scene without cameras (engine/scene/defaults.h): the default camera looks from the front, a little above
// and to the right, like a first glance at a model; its field of view is a normal lens's.
inline constexpr float kDefaultCameraDirection[3] = {0.35f, 0.45f, 1.0f};
inline constexpr float kDefaultCameraFovDeg = 45.0f;
// A scene without lights, as render and view light it: this irradiance (W/m^2) at the bounds' centre, so a
// white surface there has a radiance near 1 whatever the scene's size.
inline constexpr double kDefaultLightIrradiance = 3.14159265358979323846;
// The largest sun disc a scene may give (radians; the real sun's is 0.00465): a wider one is a sky, not a sun.
inline constexpr float kMaxSunAngularRadius = 0.25f;
// Skeleton resolution (voxels along the longest side) when a command is given no --res. Commands that
// measure or export the skeleton (skeleton, estimate, compare, bench) use the one the accuracy tables are
// measured at (docs/accuracy.md); commands that draw it (render, view, icache) use half, because the
// walkthrough rebuilds the skeleton on every geometry edit and must stay interactive, and render must draw
// what view shows.
inline constexpr int kDefaultSkeletonRes = 128;
inline constexpr int kDefaultDrawSkeletonRes = 64;
// Render targets of one renderer: refused above this (a window resized to absurd sizes, --width 100000).
inline constexpr std::uint64_t kRenderTargetBudget = std::uint64_t(2) << 30;
// The indirect share (skeleton/bounce.h) sums the bounces of an enclosure as rho / (1 - rho): the
// enclosure's mean albedo is capped here, since real enclosures leak through their openings and a white
// room would otherwise get 1 / (1 - rho) -> infinity; 0.9 still allows the tenfold gain of a near-closed one.
inline constexpr double kMaxEnclosureAlbedo = 0.9;
// Path tracer: Russian roulette only after this many reflections (the first ones carry most of the energy,
// cutting them only adds variance), and a survival probability capped so a white closed room terminates.
inline constexpr int kRouletteAfter = 2;
inline constexpr float kMaxSurvival = 0.95f;

}  // namespace skelgi::config
#endif  // __cplusplus

#endif  // SKELGI_CONFIG_H
