#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"

layout(location = 0) in vec3 in_position;
layout(location = 2) in vec2 in_uv;
layout(push_constant) uniform Push { ShadowPush pc; };
layout(location = 0) out vec3 out_world;
layout(location = 1) out vec2 out_uv;

void main() {
    out_world = in_position;
    out_uv = in_uv;
    gl_Position = pc.view_proj * vec4(in_position, 1.0);
}
