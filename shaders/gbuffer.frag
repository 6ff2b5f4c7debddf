#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"
#include "alpha.glsl"

layout(location = 0) in vec3 in_normal;
layout(location = 1) in vec2 in_uv;

layout(push_constant) uniform Push { GBufferPush pc; };
layout(set = 0, binding = 0) uniform sampler2D albedo_texture;  // sRGB format: reads return linear values

layout(location = 0) out vec4 out_normal;
layout(location = 1) out vec4 out_albedo;
layout(location = 2) out vec4 out_emission;

void main() {
    if (alpha_cut(albedo_texture, in_uv, pc.alpha)) discard;  // cut-out (alpha-masked) surface
    out_normal = vec4(normalize(in_normal), 0.0);
    vec3 albedo = pc.albedo.rgb;
    if (pc.albedo.w > 0.5) albedo *= texture(albedo_texture, in_uv).rgb;
    out_albedo = vec4(albedo, 1.0);
    // Emitters are one-sided: only the counter-clockwise (front) side emits.
    out_emission = vec4(gl_FrontFacing ? pc.emission.rgb : vec3(0.0), 1.0);
}
