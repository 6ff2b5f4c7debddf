#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"

layout(location = 0) in vec3 in_position;
layout(push_constant) uniform Push { ShadowPush pc; };
layout(location = 0) out vec3 out_world;

void main() {
    out_world = in_position;
    gl_Position = pc.view_proj * vec4(in_position, 1.0);
}
