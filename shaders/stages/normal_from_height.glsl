// @stage normal_from_height
// @family normal
// @order 30
// @title Normal from height
// @doc Normal from central differences of the height field, one texel apart, at level 0.
// @cost 4 fetches
// @failure aliasing on high-frequency maps (level 0, no filtering of the differences)
// @functions relief_normal_from_height
// @input field heightfield required -- height field
// @param strength float 1 0 8 -- scales the slope
// @call relief_normal_from_height($uv, $tbn, $depth, $strength)
// Normal from height by central differences of one texel, at level 0.
// The surface is z = depth * (h - 1) over uv, so the unnormalized tangent-space normal is
// (-depth * dh/du, -depth * dh/dv, 1), scaled in xy by `strength`. Cost: 4 height fetches.
// Instance macros: RELIEF_HEIGHT, RELIEF_HEIGHT_TEXEL (the field's functions), relief_normal_from_height.
vec3 relief_normal_from_height(vec2 uv, mat3 TBN, float depth, float strength) {
    vec2 e = RELIEF_HEIGHT_TEXEL();
    vec2 g0 = vec2(0.0);
    float hl = RELIEF_HEIGHT(uv - vec2(e.x, 0.0), g0, g0);
    float hr = RELIEF_HEIGHT(uv + vec2(e.x, 0.0), g0, g0);
    float hd = RELIEF_HEIGHT(uv - vec2(0.0, e.y), g0, g0);
    float hu = RELIEF_HEIGHT(uv + vec2(0.0, e.y), g0, g0);
    vec2 slope = vec2((hr - hl) / (2.0 * e.x), (hu - hd) / (2.0 * e.y)) * depth * strength;
    return relief_safe_normalize(TBN * vec3(-slope, 1.0), TBN[2]);
}
