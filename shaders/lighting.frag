#version 460
#extension GL_GOOGLE_include_directive : require
// Exact direct light at each G-buffer pixel: E = sum over casters of I(w) cos(theta_r) / d^2 times the
// caster's visibility from its cube shadow map; outgoing radiance = emission + albedo / pi * E.
#include "gpu_types.h"

layout(set = 0, binding = 0) uniform sampler2D gbuffer_normal;
layout(set = 0, binding = 1) uniform sampler2D gbuffer_albedo;
layout(set = 0, binding = 2) uniform sampler2D gbuffer_emission;
layout(set = 0, binding = 3) uniform sampler2D gbuffer_depth;
layout(set = 0, binding = 4) uniform samplerCubeArrayShadow shadow_maps;
layout(std430, set = 0, binding = 5) readonly buffer Casters { ShadowCaster casters[]; };

layout(push_constant) uniform Push { LightingPush pc; };

layout(location = 0) out vec4 out_hdr;

const float kPi = 3.14159265358979;

// glTF KHR_lights_punctual spot falloff: smooth in cos between the outer and inner cone.
float spot_falloff(float cos_angle, float cos_outer, float cos_inner) {
    float t = clamp((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-4), 0.0, 1.0);
    return t * t;
}

vec3 direct_irradiance(vec3 p, vec3 n) {
    vec3 e = vec3(0.0);
    uint count = pc.info.y;
    for (uint i = 0u; i < count; ++i) {
        ShadowCaster c = casters[i];
        vec3 to_light = c.position_far.xyz - p;
        float d2 = dot(to_light, to_light);
        float d = sqrt(d2);
        vec3 l = to_light / d;
        float cos_r = dot(n, l);
        if (cos_r <= 0.0) continue;
        float type = c.intensity.w;
        float towards = 1.0;  // direction-dependent part of the caster's intensity
        if (type == SKELGI_CASTER_SPOT) towards = spot_falloff(dot(-l, c.axis.xyz), c.axis.w, c.params.x);
        else if (type == SKELGI_CASTER_AREA_SAMPLE) towards = max(dot(-l, c.axis.xyz), 0.0);
        if (towards <= 0.0) continue;
        // Move the receiver off its surface, along its normal and towards the caster, by a few shadow-map
        // texels: a lit surface then never shadows itself (acne), and at a concave corner the filter taps
        // that land on the neighbouring surface do not darken it.
        vec3 q = p + (n + l) * (c.params.y * d);
        vec3 from_light = q - c.position_far.xyz;
        float ref = length(from_light) / c.position_far.w;
        float visible = texture(shadow_maps, vec4(from_light, float(i)), ref);
        e += c.intensity.rgb * (towards * cos_r / d2 * visible);
    }
    return e;
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    float depth = texelFetch(gbuffer_depth, pixel, 0).r;
    if (depth >= 1.0) {  // nothing drawn: background
        out_hdr = vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec2 uv = gl_FragCoord.xy / vec2(textureSize(gbuffer_depth, 0));
    vec4 world = pc.inverse_view_proj * vec4(uv * 2.0 - 1.0, depth, 1.0);
    vec3 p = world.xyz / world.w;
    vec3 n = normalize(texelFetch(gbuffer_normal, pixel, 0).xyz);
    // Surfaces are shaded on the side the camera sees.
    if (dot(n, pc.eye.xyz - p) < 0.0) n = -n;
    vec3 albedo = texelFetch(gbuffer_albedo, pixel, 0).rgb;
    uint view = pc.info.x;
    vec3 result;
    if (view == SKELGI_VIEW_ALBEDO) {
        result = albedo;
    } else if (view == SKELGI_VIEW_NORMAL) {
        result = n * 0.5 + 0.5;
    } else if (view == SKELGI_VIEW_DEPTH) {
        result = vec3(clamp(length(p - pc.eye.xyz) / pc.eye.w, 0.0, 1.0));
    } else {
        vec3 emission = texelFetch(gbuffer_emission, pixel, 0).rgb;
        result = emission + albedo / kPi * direct_irradiance(p, n);
    }
    out_hdr = vec4(result, 1.0);
}
