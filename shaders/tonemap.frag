#version 460
#extension GL_GOOGLE_include_directive : require
#include "gpu_types.h"

layout(set = 0, binding = 0) uniform sampler2D hdr;
layout(push_constant) uniform Push { TonemapPush pc; };
layout(location = 0) out vec4 out_ldr;  // UNORM target holding sRGB-encoded values

// Filmic curve fitted to ACES by K. Narkowicz ("ACES Filmic Tone Mapping Curve", 2015).
vec3 filmic(vec3 x) {
    return clamp((x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14), 0.0, 1.0);
}

// IEC 61966-2-1 sRGB transfer function.
vec3 srgb_encode(vec3 c) {
    c = clamp(c, 0.0, 1.0);
    return mix(c * 12.92, 1.055 * pow(c, vec3(1.0 / 2.4)) - 0.055, step(vec3(0.0031308), c));
}

void main() {
    vec3 c = texelFetch(hdr, ivec2(gl_FragCoord.xy), 0).rgb;
    float mode = pc.exposure_mode.y;
    if (mode == SKELGI_TONEMAP_RADIANCE) c = srgb_encode(filmic(c * pc.exposure_mode.x));
    else if (mode == SKELGI_TONEMAP_COLOUR) c = srgb_encode(c);
    else c = clamp(c, 0.0, 1.0);
    out_ldr = vec4(c, 1.0);
}
