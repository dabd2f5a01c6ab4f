// @stage sobel_normal
// @family normal
// @title Normal from height (Sobel)
// @doc The height field's gradient from the 3x3 Sobel filter at level 0: the slope of central differences,
// @doc smoothed across the gradient, so single noisy texels sway the normal less.
// @cost 8 fetches
// @failure blurs one-texel detail; aliases on high-frequency maps (level 0, no filtering)
// @functions relief_sobel_normal
// @input field heightfield required -- height field
// @param strength float 1 0 8 -- scales the slope
// @call relief_sobel_normal($uv, $tbn, $depth, $strength)
// A user normal stage (docs/STAGES.md): the surface is z = depth * (h - 1) over uv, so the tangent-space normal
// is (-depth * dh/du, -depth * dh/dv, 1). The Sobel weights 1 2 1 across and -1 0 1 along each axis give
// 8 * texel * dh/du; the loops have constant bounds.
vec3 relief_sobel_normal(vec2 uv, mat3 TBN, float depth, float strength) {
    vec2 e = RELIEF_HEIGHT_TEXEL();
    vec2 g0 = vec2(0.0);
    vec2 sum = vec2(0.0);
    for (int j = -1; j <= 1; ++j) {
        for (int i = -1; i <= 1; ++i) {
            if (i == 0 && j == 0) continue;
            float h = RELIEF_HEIGHT(uv + vec2(float(i) * e.x, float(j) * e.y), g0, g0);
            sum += h * vec2(float(i) * (j == 0 ? 2.0 : 1.0), float(j) * (i == 0 ? 2.0 : 1.0));
        }
    }
    vec2 slope = sum / (8.0 * e) * depth * strength;
    return relief_safe_normalize(TBN * vec3(-slope, 1.0), TBN[2]);
}
