#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"
#include "alpha.glsl"

layout(location = 0) in vec3 in_world;
layout(location = 1) in vec2 in_uv;
layout(push_constant) uniform Push { ShadowPush pc; };
layout(set = 0, binding = 0) uniform sampler2D albedo_texture;  // the material's (alpha only)

void main() {
    if (alpha_cut(albedo_texture, in_uv, pc.alpha)) discard;  // a cut-out surface casts no shadow there
    // Distance along the ray from the caster, not projected depth: one comparison works for all six faces.
    // A sun's map (far distance 0) keeps its orthographic depth.
    gl_FragDepth = pc.light_position_far.w > 0.0 ? length(in_world - pc.light_position_far.xyz) / pc.light_position_far.w
                                                 : gl_FragCoord.z;
}
