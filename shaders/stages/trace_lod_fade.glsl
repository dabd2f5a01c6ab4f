// @functions relief_lod_fade
// LOD-fade option of the parallax stages: the displacement fades out between mip level fade_start and
// fade_start + fade_range of the height map (HDRP's fading mip level start: 5), so distant surfaces pay
// for no trace. Returns the factor for the depth. Macros: RELIEF_HEIGHT_TEXEL, the renamed function name.
float relief_lod_fade(vec2 dx, vec2 dy, float fade_start, float fade_range) {
    vec2 size = 1.0 / RELIEF_HEIGHT_TEXEL();
    float lod = 0.5 * log2(max(max(dot(dx * size, dx * size), dot(dy * size, dy * size)), 1e-20));
    return clamp(1.0 - (lod - fade_start) / max(fade_range, 1e-3), 0.0, 1.0);
}
