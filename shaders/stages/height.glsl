// Height fetch stage: a height field h(uv) in [0, 1], 1 = the reference (top) surface, 0 = `depth` below.
// h = sanitize(channel(texture) [inverted] * scale + bias): the lecture's h * HEIGHT_SCALE + HEIGHT_BIAS.
// Fetches use textureGrad with gradients the caller took outside its loops (no implicit derivatives in
// divergent code). Instance macros, set by the generator per node:
//   RELIEF_HEIGHT_FN, RELIEF_HEIGHT_TEXEL_FN  function names
//   RELIEF_HEIGHT_TEX                         the sampler
//   RELIEF_HEIGHT_CHANNEL (0..3), RELIEF_HEIGHT_INVERT (0/1)
//   RELIEF_HEIGHT_SCALE, RELIEF_HEIGHT_BIAS, RELIEF_HEIGHT_TILING, RELIEF_HEIGHT_OFFSET
float RELIEF_HEIGHT_FN(vec2 uv, vec2 dx, vec2 dy) {
    vec2 tiling = RELIEF_HEIGHT_TILING;
    RELIEF_COUNT_FETCH();
    float h = textureGrad(RELIEF_HEIGHT_TEX, uv * tiling + RELIEF_HEIGHT_OFFSET, dx * tiling, dy * tiling)[RELIEF_HEIGHT_CHANNEL];
#if RELIEF_HEIGHT_INVERT
    h = 1.0 - h;
#endif
    return relief_sanitize_height(h * RELIEF_HEIGHT_SCALE + RELIEF_HEIGHT_BIAS);
}

// Size of one texel of level 0 in the caller's uv units (for finite differences).
vec2 RELIEF_HEIGHT_TEXEL_FN() {
    vec2 size = vec2(max(textureSize(RELIEF_HEIGHT_TEX, 0), ivec2(1)));
    vec2 tiling = max(abs(RELIEF_HEIGHT_TILING), vec2(1e-6));
    return 1.0 / (size * tiling);
}
