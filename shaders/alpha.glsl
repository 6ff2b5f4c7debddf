// The alpha test of engine/scene/alpha.h (surface_alpha, alpha_test): the material's alpha factor times the
// alpha of the texture's nearest texel at uv with repeat wrapping, kept when >= the cutoff. The texel is
// chosen as on the CPU (not by the sampler's filter), so raster, voxelizers and tracer cut the same texels.
// alpha: GBufferPush::alpha / ShadowPush::alpha.
bool alpha_cut(sampler2D tex, vec2 uv, vec4 alpha) {
    if (alpha.x <= 0.0) return false;  // opaque
    float a = alpha.y;
    if (alpha.z > 0.5) {
        const ivec2 size = textureSize(tex, 0);
        const vec2 f = uv - floor(uv);
        const ivec2 t = clamp(ivec2(f * vec2(size)), ivec2(0), size - 1);
        a *= texelFetch(tex, t, 0).a;
    }
    return a < alpha.x;
}
