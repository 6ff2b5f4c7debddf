#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"

layout(location = 0) in vec3 in_world;
layout(push_constant) uniform Push { ShadowPush pc; };

void main() {
    // Distance along the ray from the caster, not projected depth: one comparison works for all six faces.
    gl_FragDepth = length(in_world - pc.light_position_far.xyz) / pc.light_position_far.w;
}
