#version 460
#extension GL_GOOGLE_include_directive : require
// Exact direct light at each G-buffer pixel: E = sum over casters of I(w) cos(theta_r) / d^2 times the
// caster's visibility from its cube shadow map; plus the skeleton's coarse indirect light, read from the
// node of the void voxel in front of the surface (docs/rendering.md, "Indirect light");
// outgoing radiance = emission + albedo / pi * (E_direct + E_indirect).
#include "gpu_types.h"

layout(set = 0, binding = 0) uniform sampler2D gbuffer_normal;
layout(set = 0, binding = 1) uniform sampler2D gbuffer_albedo;
layout(set = 0, binding = 2) uniform sampler2D gbuffer_emission;
layout(set = 0, binding = 3) uniform sampler2D gbuffer_depth;
layout(set = 0, binding = 4) uniform samplerCubeArrayShadow shadow_maps;
layout(std430, set = 0, binding = 5) readonly buffer Casters { ShadowCaster casters[]; };

layout(std430, set = 0, binding = 6) readonly buffer Skeleton {
    SkeletonHeader skel;
    NodeTerm node_terms[];
};
layout(std430, set = 0, binding = 7) readonly buffer Lookup { LookupCell cells[]; };
layout(set = 0, binding = 8) uniform sampler2DArrayShadow sun_maps;

layout(push_constant) uniform Push { LightingPush pc; };
// The view (SKELGI_VIEW_*), fixed per pipeline (Renderer::Impl::lighting_pipeline): the compiler keeps only
// that view's code. pc.info.x carries the same value.
layout(constant_id = 0) const uint kView = SKELGI_VIEW_FINAL;

layout(location = 0) out vec4 out_hdr;

const float kPi = 3.14159265358979;

// glTF KHR_lights_punctual spot falloff: smooth in cos between the outer and inner cone.
float spot_falloff(float cos_angle, float cos_outer, float cos_inner) {
    float t = clamp((cos_angle - cos_outer) / max(cos_inner - cos_outer, 1e-4), 0.0, 1.0);
    return t * t;
}

// A sun: E cos(theta) where its orthographic shadow map (gpu_types.h, sun_map_right) sees the receiver,
// moved off its surface as for the other casters.
vec3 sun_irradiance(ShadowCaster c, vec3 p, vec3 n) {
    vec3 axis = c.axis.xyz;
    float cos_r = -dot(n, axis);
    if (cos_r <= 0.0) return vec3(0.0);
    vec3 r = p + (n - axis) * c.params.y - c.position_far.xyz;
    vec3 right = sun_map_right(axis);
    vec3 up = cross(right, axis);
    float radius = c.position_far.w;
    vec2 st = vec2(dot(r, right), dot(r, up)) * (SKELGI_SUN_MAP_FILL * 0.5 / radius) + 0.5;
    float ref = min((dot(r, axis) + radius) / (2.0 * radius), 1.0);
    return c.intensity.rgb * (cos_r * texture(sun_maps, vec4(st, c.params.z, ref)));
}

vec3 direct_irradiance(vec3 p, vec3 n) {
    vec3 e = vec3(0.0);
    uint count = pc.info.y;
    for (uint i = 0u; i < count; ++i) {
        ShadowCaster c = casters[i];
        if (c.intensity.w == SKELGI_CASTER_SUN) {
            e += sun_irradiance(c, p, n);
            continue;
        }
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

bool inside_grid(ivec3 v) { return all(greaterThanEqual(v, ivec3(0))) && all(lessThan(v, ivec3(skel.dims.xyz))); }
uint cell_index(ivec3 v) { return uint(v.x) + skel.dims.x * (uint(v.y) + skel.dims.y * uint(v.z)); }

// The node of voxel v: set for void, mapped voxels (a node no light reaches has a zero term).
uint node_at(ivec3 v) { return inside_grid(v) ? cells[cell_index(v)].node : SKELGI_NO_NODE; }

ivec3 voxel_of(vec3 q) { return ivec3(floor((q - skel.origin_voxel.xyz) / skel.origin_voxel.w)); }

// A node's indirect irradiance at normal n, all lights summed: its ambient cube (shaders/gpu_types.h,
// engine/pipeline/indirect_lookup.h) read at n.
vec3 node_indirect(uint node, vec3 n) {
    vec3 w = n * n;
    return w.x * node_terms[node].face[n.x < 0.0 ? 1 : 0].rgb + w.y * node_terms[node].face[n.y < 0.0 ? 3 : 2].rgb +
           w.z * node_terms[node].face[n.z < 0.0 ? 5 : 4].rgb;
}

// The node a surface point (p, n) reads, by the precomputed walks of its voxel (engine/pipeline/indirect_lookup.h):
// along the axes in order of decreasing |n| (those with |n_axis| >= SKELGI_LOOKUP_AXIS_MIN), in the
// normal's sign, the first voxel with a node within 4 steps (never past the void it entered); else the
// nearest voxel with a node in front of the surface.
// q: p moved by the same whole-voxel offset (the smoothing's centre).
uint surface_node(vec3 p, vec3 n, out vec3 q, out bool through_solid) {
    q = p;
    through_solid = false;
    ivec3 v = voxel_of(p);
    if (!inside_grid(v)) return SKELGI_NO_NODE;
    uint walk = cells[cell_index(v)].walk;
    vec3 a = abs(n);
    // Axes by decreasing |n| (ties: x before y before z), as lookup_node on the CPU.
    ivec3 order = a.x >= a.y ? (a.y >= a.z ? ivec3(0, 1, 2) : (a.x >= a.z ? ivec3(0, 2, 1) : ivec3(2, 0, 1)))
                             : (a.x >= a.z ? ivec3(1, 0, 2) : (a.y >= a.z ? ivec3(1, 2, 0) : ivec3(2, 1, 0)));
    for (int i = 0; i < 3; ++i) {
        int axis = order[i];
        if (!(a[axis] >= SKELGI_LOOKUP_AXIS_MIN)) continue;
        int dir = 2 * axis + (n[axis] < 0.0 ? 1 : 0);
        uint k = (walk >> uint(3 * dir)) & 7u;
        if (k == SKELGI_WALK_NONE) continue;
        ivec3 offset = ivec3(0);
        offset[axis] = (n[axis] < 0.0 ? -1 : 1) * int(k);
        q = p + vec3(offset) * skel.origin_voxel.w;
        through_solid = k >= 2u;
        return cells[cell_index(v + offset)].node;
    }
    // No walk found one (a pixel in the solid corner of two walls): the nearest voxel with a node in front of
    // the surface (o . n > 0, never the wall's other side) within SKELGI_LOOKUP_FALLBACK_REACH; ties: scan order.
    uint found = SKELGI_NO_NODE;
    int best = 1 << 30;
    through_solid = true;
    for (int dz = -SKELGI_LOOKUP_FALLBACK_REACH; dz <= SKELGI_LOOKUP_FALLBACK_REACH; ++dz)
        for (int dy = -SKELGI_LOOKUP_FALLBACK_REACH; dy <= SKELGI_LOOKUP_FALLBACK_REACH; ++dy)
            for (int dx = -SKELGI_LOOKUP_FALLBACK_REACH; dx <= SKELGI_LOOKUP_FALLBACK_REACH; ++dx) {
                ivec3 o = ivec3(dx, dy, dz);
                int d2 = dx * dx + dy * dy + dz * dz;
                if (d2 >= best || !(dot(vec3(o), n) > 0.0) || !inside_grid(v + o)) continue;
                uint m = cells[cell_index(v + o)].node;
                if (m == SKELGI_NO_NODE) continue;
                best = d2;
                found = m;
                q = p + vec3(o) * skel.origin_voxel.w;
            }
    return found;
}

// The thin-wall check (engine/pipeline/indirect_lookup.h), for an answer found past solid voxels: w, the
// first voxel with a node at half-voxel steps from p toward the camera, is on p's side of every wall; the
// answer of surface_node stands when it
// is w's node or when the lattice line from w to its voxel runs through voxels with nodes only (26-adjacent
// void voxels share their piece of free space); else w's node is read.
uint checked_node(vec3 p, vec3 toward_eye, uint node, inout vec3 q) {
    float voxel = skel.origin_voxel.w;
    ivec3 v = voxel_of(p), w = ivec3(0);
    uint seen = SKELGI_NO_NODE;
    for (int i = 1; i <= SKELGI_LOOKUP_VIEW_STEPS && seen == SKELGI_NO_NODE; ++i) {
        w = voxel_of(p + toward_eye * (0.5 * float(i) * voxel));
        if (!inside_grid(w)) break;
        seen = cells[cell_index(w)].node;
    }
    if (seen == SKELGI_NO_NODE || seen == node) return node;
    ivec3 d = voxel_of(q) - w;
    int steps = max(abs(d.x), max(abs(d.y), abs(d.z)));
    bool open = true;
    for (int k = 1; k < steps && open; ++k) {
        ivec3 u = w + ivec3(floor(vec3(d) * (float(k) / float(steps)) + 0.5));
        open = node_at(u) != SKELGI_NO_NODE;
    }
    if (open) return node;
    q = p + vec3(w - v) * voxel;
    return seen;
}
vec3 indirect_irradiance(vec3 p, vec3 n, out uint node) {
    vec3 q;
    bool through_solid;
    node = skel.dims.w == 0u ? SKELGI_NO_NODE : surface_node(p, n, q, through_solid);
    if (node == SKELGI_NO_NODE) return vec3(0.0);
    if (through_solid) node = checked_node(p, normalize(pc.eye.xyz - p), node, q);
    if ((pc.info.z & SKELGI_LIGHTING_SMOOTH) == 0u) return node_indirect(node, n);
    // Trilinear blend over the 8 voxel centres around q, skipping voxels without a node (weights
    // renormalised). They are all within one voxel of q's void voxel: those with a node share at least a
    // corner with it, so they are in its piece of free space (closed boxes that meet no triangle, the
    // conservative voxelization), and no node from a wall's other side comes in, however thin the wall.
    vec3 g = (q - skel.origin_voxel.xyz) / skel.origin_voxel.w - 0.5;
    ivec3 base = ivec3(floor(g));
    // Away from region borders the 8 voxels share q's node: the blend is that node's value.
    if (inside_grid(base) && (cells[cell_index(base)].walk & SKELGI_BLOCK_UNIFORM) != 0u) return node_indirect(node, n);
    vec3 f = g - vec3(base);
    // Taps on q's own node share one weight and one term read; of the others, the last node read is kept
    // (a border usually joins two regions), so most taps cost one 8-byte cell read.
    vec3 own = node_indirect(node, n), other = vec3(0.0), sum = vec3(0.0);
    uint other_node = SKELGI_NO_NODE;
    float own_weight = 0.0, weight = 0.0;
    for (int c = 0; c < 8; ++c) {
        ivec3 o = ivec3(c & 1, (c >> 1) & 1, (c >> 2) & 1);
        uint m = node_at(base + o);
        if (m == SKELGI_NO_NODE) continue;
        vec3 t = mix(1.0 - f, f, vec3(o));
        float w = t.x * t.y * t.z;
        weight += w;
        if (m == node) {
            own_weight += w;
            continue;
        }
        if (m != other_node) {
            other_node = m;
            other = node_indirect(m, n);
        }
        sum += w * other;
    }
    return weight > 1e-6 ? (own_weight * own + sum) / weight : own;
}

// A colour per node id (integer hash, then bright enough to read): the nodes view.
vec3 node_colour(uint id) {
    uint h = id * 0x9E3779B1u;
    h ^= h >> 15;
    h *= 0x85EBCA77u;
    h ^= h >> 13;
    return vec3(float(h & 255u), float((h >> 8) & 255u), float((h >> 16) & 255u)) / 255.0 * 0.8 + 0.2;
}

// False colour for t in [0, 1]: blue -> cyan -> green -> yellow -> red.
vec3 false_colour(float t) {
    t = clamp(t, 0.0, 1.0) * 4.0;
    return clamp(vec3(t - 2.0, t < 2.0 ? t : 4.0 - t, 2.0 - t), 0.0, 1.0);
}

void main() {
    ivec2 pixel = ivec2(gl_FragCoord.xy);
    vec2 size = vec2(textureSize(gbuffer_depth, 0));
    if (kView == SKELGI_VIEW_IRRADIANCE && gl_FragCoord.y > size.y - pc.params.z) {
        // Legend strip: left to right log10 E from params.x to params.y, a dark tick at every whole decade.
        float t = gl_FragCoord.x / size.x;
        float decade = mix(pc.params.x, pc.params.y, t);
        float px_per_decade = size.x / (pc.params.y - pc.params.x);
        bool tick = abs(fract(decade + 0.5) - 0.5) * px_per_decade < 1.0;
        out_hdr = vec4(tick ? vec3(0.0) : false_colour(t), 1.0);
        return;
    }
    float depth = texelFetch(gbuffer_depth, pixel, 0).r;
    bool irradiance_out = (pc.info.z & SKELGI_LIGHTING_IRRADIANCE) != 0u &&
                          (kView == SKELGI_VIEW_FINAL || kView == SKELGI_VIEW_DIRECT ||
                           kView == SKELGI_VIEW_INDIRECT);
    if (depth >= 1.0) {  // nothing drawn: background
        out_hdr = irradiance_out ? vec4(vec3(SKELGI_NOT_SURFACE), 1.0) : vec4(0.0, 0.0, 0.0, 1.0);
        return;
    }
    vec2 uv = gl_FragCoord.xy / size;
    vec4 world = pc.inverse_view_proj * vec4(uv * 2.0 - 1.0, depth, 1.0);
    vec3 p = world.xyz / world.w;
    vec3 n = normalize(texelFetch(gbuffer_normal, pixel, 0).xyz);
    // Surfaces are shaded on the side the camera sees.
    if (dot(n, pc.eye.xyz - p) < 0.0) n = -n;
    vec3 albedo = texelFetch(gbuffer_albedo, pixel, 0).rgb;
    uint view = kView;
    if (irradiance_out) {
        vec3 emission = texelFetch(gbuffer_emission, pixel, 0).rgb;
        if (max(emission.r, max(emission.g, emission.b)) > 0.0) {
            out_hdr = vec4(vec3(SKELGI_NOT_SURFACE), 1.0);
            return;
        }
        uint node;
        vec3 e = vec3(0.0);
        if (view != SKELGI_VIEW_INDIRECT) e += direct_irradiance(p, n);
        if (view != SKELGI_VIEW_DIRECT) e += indirect_irradiance(p, n, node);
        out_hdr = vec4(e, 1.0);
        return;
    }
    vec3 result;
    if (view == SKELGI_VIEW_ALBEDO) {
        result = albedo;
    } else if (view == SKELGI_VIEW_NORMAL) {
        result = n * 0.5 + 0.5;
    } else if (view == SKELGI_VIEW_DEPTH) {
        result = vec3(clamp(length(p - pc.eye.xyz) / pc.eye.w, 0.0, 1.0));
    } else if (view == SKELGI_VIEW_DIRECT) {
        vec3 emission = texelFetch(gbuffer_emission, pixel, 0).rgb;
        result = emission + albedo / kPi * direct_irradiance(p, n);
    } else {
        uint node;
        vec3 e_indirect = indirect_irradiance(p, n, node);
        if (view == SKELGI_VIEW_INDIRECT) {
            result = albedo / kPi * e_indirect;
        } else if (view == SKELGI_VIEW_NODES) {
            result = node == SKELGI_NO_NODE ? vec3(0.0) : node_colour(node);
        } else if (view == SKELGI_VIEW_IRRADIANCE) {
            vec3 e = direct_irradiance(p, n) + e_indirect;
            float mean = (e.r + e.g + e.b) / 3.0;
            result = mean > 0.0 ? false_colour((log(mean) / log(10.0) - pc.params.x) / (pc.params.y - pc.params.x))
                                : vec3(0.0);
        } else {  // final: the skeleton adds the indirect share only; direct light stays exact
            vec3 emission = texelFetch(gbuffer_emission, pixel, 0).rgb;
            result = emission + albedo / kPi * (direct_irradiance(p, n) + e_indirect);
        }
    }
    out_hdr = vec4(result, 1.0);
}
