// Texel access to a height field, for the stages that need more than h(uv): one texel at an integer coordinate
// of a mip level, a level's size, the number of levels, and where a uv falls in a level's texels
// (docs/STAGES.md, "Helpers"). The generator includes this file, per node, only when one of the stage's files
// names one of the helpers (RELIEF_HEIGHT_FETCH, RELIEF_HEIGHT_SIZE, RELIEF_HEIGHT_LEVELS, RELIEF_HEIGHT_COORD).
// Heights come out as the height node's h does (height.glsl): channel, invert, scale and bias, then sanitized.
// Instance macros, set by the generator from the height field behind the stage's input:
//   RELIEF_TEXELS_FETCH_FN, RELIEF_TEXELS_SIZE_FN, RELIEF_TEXELS_LEVELS_FN, RELIEF_TEXELS_COORD_FN,
//   RELIEF_TEXELS_WRAP_FN                                     function names
//   RELIEF_TEXELS_TEX                                         the height texture's sampler
//   RELIEF_TEXELS_CHANNEL (0..3), RELIEF_TEXELS_INVERT (0/1), RELIEF_TEXELS_SCALE, RELIEF_TEXELS_BIAS
//   RELIEF_TEXELS_TILING, RELIEF_TEXELS_OFFSET                the height node's tiling and offset
//   RELIEF_TEXELS_WRAP (0 repeat, 1 clamp, 2 mirror)          the texture's wrap

// The number of mip levels: the full chain from level 0 (what Relief and the export's hosts make), so
// 1 + floor(log2(max(width, height))). Computed, since GLSL ES 3.00 has no textureQueryLevels.
int RELIEF_TEXELS_LEVELS_FN() {
    ivec2 s = max(textureSize(RELIEF_TEXELS_TEX, 0), ivec2(1));
    int m = max(s.x, s.y);
    int levels = 1;
    for (int i = 0; i < 31; ++i) {
        if (m < 2) break;
        m /= 2;
        ++levels;
    }
    return levels;
}

// Level `level`'s size in texels; the level is clamped to the chain.
ivec2 RELIEF_TEXELS_SIZE_FN(int level) {
    return max(textureSize(RELIEF_TEXELS_TEX, clamp(level, 0, RELIEF_TEXELS_LEVELS_FN() - 1)), ivec2(1));
}

// One coordinate into [0, size) by the texture's wrap. GLSL leaves % of negative ints undefined: floor in float,
// then one correction step either way (exact for |t| < 2^24).
int RELIEF_TEXELS_WRAP_FN(int t, int size) {
#if RELIEF_TEXELS_WRAP == 1
    return clamp(t, 0, size - 1);
#else
    int period = RELIEF_TEXELS_WRAP == 2 ? 2 * size : size;
    int r = t - period * int(floor(float(t) / float(period)));
    if (r < 0) r += period;
    if (r >= period) r -= period;
    return r < size ? r : period - 1 - r;
#endif
}

// The height of one texel: integer coordinate `texel` of level `level` (both as for texelFetch), the coordinate
// wrapped by the texture's wrap and the level clamped to the chain. One fetch, counted in trace mode.
float RELIEF_TEXELS_FETCH_FN(ivec2 texel, int level) {
    int l = clamp(level, 0, RELIEF_TEXELS_LEVELS_FN() - 1);
    ivec2 size = max(textureSize(RELIEF_TEXELS_TEX, l), ivec2(1));
    ivec2 at = ivec2(RELIEF_TEXELS_WRAP_FN(texel.x, size.x), RELIEF_TEXELS_WRAP_FN(texel.y, size.y));
    RELIEF_COUNT_FETCH();
    float h = texelFetch(RELIEF_TEXELS_TEX, at, l)[RELIEF_TEXELS_CHANNEL];
#if RELIEF_TEXELS_INVERT
    h = 1.0 - h;
#endif
    return relief_sanitize_height(h * RELIEF_TEXELS_SCALE + RELIEF_TEXELS_BIAS);
}

// Where the stage's uv falls in level `level`, in texels: the texture coordinate (the height node's tiling and
// offset applied) times the level's size, unwrapped. Texel k's centre is at k + 0.5, so ivec2(floor(c)) is the
// texel holding uv and floor(c - 0.5) the first of the four a bilinear fetch there blends.
vec2 RELIEF_TEXELS_COORD_FN(vec2 uv, int level) {
    return (uv * RELIEF_TEXELS_TILING + RELIEF_TEXELS_OFFSET) * vec2(RELIEF_TEXELS_SIZE_FN(level));
}
