#version 460
#extension GL_GOOGLE_include_directive : require
// The skeleton view's overlay: graph edges and node crosses as lines, in world space; the colour rides in
// the vertex's normal slot (the renderer's one vertex layout).
#include "gpu_types.h"

layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_colour;
layout(push_constant) uniform Push { LinePush pc; };
layout(location = 0) out vec3 out_colour;

void main() {
    out_colour = in_colour;
    gl_Position = pc.view_proj * vec4(in_position, 1.0);
}
