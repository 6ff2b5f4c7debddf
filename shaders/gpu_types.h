// GPU struct layouts shared by GLSL and C++ (C++ checks the sizes with static_asserts in engine/vk).
// Only vec4/mat4/uvec4 members, so std430 and push-constant layouts equal the C++ layout.
#ifndef SKELGI_GPU_TYPES_H
#define SKELGI_GPU_TYPES_H

#include "util/config.h"

#ifdef __cplusplus
#include <cstdint>
#include <glm/glm.hpp>
namespace skelgi::gpu {
using vec4 = glm::vec4;
using mat4 = glm::mat4;
using uvec4 = glm::uvec4;
using uint = std::uint32_t;
using vec3 = glm::vec3;
#define SKELGI_SHARED inline
#else
#define SKELGI_SHARED
#endif

// What the lighting pass writes into the HDR target (the --view names).
#define SKELGI_VIEW_FINAL 0
#define SKELGI_VIEW_DIRECT 1
#define SKELGI_VIEW_ALBEDO 2
#define SKELGI_VIEW_NORMAL 3
#define SKELGI_VIEW_DEPTH 4
#define SKELGI_VIEW_INDIRECT 5    // the skeleton's share only: albedo / pi * E_indirect
#define SKELGI_VIEW_IRRADIANCE 6  // false colour of log10(E_direct + E_indirect), with a legend strip
#define SKELGI_VIEW_NODES 7       // each node region a colour from a hash of its id
#define SKELGI_VIEW_SKELETON 8    // final, with the graph's edges and nodes drawn over it as lines
#define SKELGI_VIEW_DIRECTION 9   // final, with an arrow per lit node along its light direction

// Voxel -> node map value of solid voxels and void voxels that reach no node (skeleton/graph.h kNoNode).
#define SKELGI_NO_NODE 0xFFFFFFFFu
// LightingPush.info.z bits.
#define SKELGI_LIGHTING_SMOOTH 1u  // blend the nodes of the 8 voxels around the lookup point
// final, direct and indirect write the irradiance E (W/m^2) on the surface instead of the radiance it
// reflects, and SKELGI_NOT_SURFACE where the pixel is background or an emitter (the per-pixel report).
#define SKELGI_LIGHTING_IRRADIANCE 2u
#define SKELGI_NOT_SURFACE -1.0

// How the tone-map pass turns the HDR target into 8-bit output.
#define SKELGI_TONEMAP_RADIANCE 0  // exposure, filmic curve, sRGB encoding
#define SKELGI_TONEMAP_COLOUR 1    // a reflectance in [0,1]: sRGB encoding only
#define SKELGI_TONEMAP_RAW 2       // data (normals, depth): stored as is

// A light as the lighting pass sees it: one point with a cube shadow map. Point and spot lights are one
// caster each; an area light is split into several casters (samples on its emitter).
#define SKELGI_CASTER_POINT 0
#define SKELGI_CASTER_SPOT 1
#define SKELGI_CASTER_AREA_SAMPLE 2
// A sun (directional light): no cube map but an orthographic shadow map along its direction in the sun maps
// (binding 8), which covers the ball of radius R around the scene bounds' centre.
#define SKELGI_CASTER_SUN 3

struct ShadowCaster {
    vec4 position_far;  // xyz: world position; w: far distance of its shadow map
    vec4 intensity;     // rgb: W/sr (point, spot) or L * A_k, the intensity along the emitter normal (area); w: type
    vec4 axis;          // xyz: spot axis or emitter normal (unit); w: cos(outer cone) for spots
    vec4 params;        // x: cos(inner cone) for spots; y: receiver offset per unit distance (shadow bias)
    // A sun: position_far = (bounds centre, R); intensity.rgb = its irradiance E (W/m^2); axis.xyz = the
    // direction it travels; params.y = the receiver offset in world units; params.z = its sun-map layer.
};

// A sun map's texel axes across the sun's direction `axis` (unit): sun_map_right(axis) and
// cross(sun_map_right(axis), axis). The map spans [-R, R] / SKELGI_SUN_MAP_FILL on both, so the scene's
// ball stays off the map's border, and depth (dot(p - centre, axis) + R) / 2R. One formula for the shadow
// pass (C++) and the lighting pass (GLSL).
#define SKELGI_SUN_MAP_FILL 0.9
SKELGI_SHARED vec3 sun_map_right(vec3 axis) {
    return normalize(cross(axis, axis.y * axis.y < 0.98 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
}

// Header of the skeleton storage buffer (binding 6), followed by one NodeTerm per node. Binding 7 holds
// one LookupCell per voxel (x + dims.x * (y + dims.y * z)); engine/pipeline/indirect_lookup.h defines both.
struct SkeletonHeader {
    vec4 origin_voxel;  // xyz: grid origin (world); w: voxel size
    uvec4 dims;         // xyz: voxels per axis; w: node count
    uvec4 counts;       // x: light count
};
// A node's indirect irradiance on a surface with unit normal n, all lights summed, as an ambient cube: one
// value per axis direction (+x, -x, +y, -y, +z, -z; rgb), E(n) = sum over axes of n_i^2 times the face n
// points to on that axis. A value the same in every direction has six equal faces.
struct NodeTerm {
    vec4 face[6];
};
// Bits of LookupCell.walk: 3 per axis direction (+x, -x, +y, -y, +z, -z), then the nearest-node offset.
#define SKELGI_WALK_NONE 7u           // no voxel with a node within 4 steps
#define SKELGI_BLOCK_UNIFORM (1u << 28)  // those of the 2x2x2 voxels from here to +(1,1,1) with a node share one
struct LookupCell {
    uint node;  // the voxel's node if void, mapped and lit; SKELGI_NO_NODE otherwise
    uint walk;
};

struct GBufferPush {
    mat4 view_proj;
    vec4 albedo;             // rgb linear albedo; w: 1 when the material's texture multiplies it
    vec4 emission;           // rgb radiance W/(sr m^2), front faces only
    vec4 alpha;              // the alpha test (shaders/alpha.glsl): x cutoff (0: opaque), y alpha factor,
                             // z: 1 when the texture's alpha multiplies it (textured mesh with uvs)
};

struct ShadowPush {
    mat4 view_proj;          // one cube face
    vec4 light_position_far; // xyz: caster position; w: far distance (depth = distance / far)
    vec4 alpha;              // as GBufferPush::alpha: cut-out surfaces cast no shadow where they are cut
};

struct LightingPush {
    mat4 inverse_view_proj;
    vec4 eye;                // xyz: camera position; w: farthest scene distance (depth view scale)
    uvec4 info;              // x: view (SKELGI_VIEW_*); y: caster count; z: SKELGI_LIGHTING_* bits
    vec4 params;             // x, y: log10 of the irradiance view's range (W/m^2); z: legend strip height (px)
};

struct LinePush {
    mat4 view_proj;
};

struct TonemapPush {
    vec4 exposure_mode;      // x: exposure scale 2^EV; y: mode (SKELGI_TONEMAP_*)
};

#ifdef __cplusplus
}  // namespace skelgi::gpu
#endif
#endif
