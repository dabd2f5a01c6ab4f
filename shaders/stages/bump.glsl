// @stage bump
// @family normal
// @order 40
// @title Bump mapping
// @doc Blinn 1978: N' = N - d_u T - d_v B from the height's gradient, by screen-space derivatives or by
// @doc forward differences one texel apart.
// @cost 1 fetch + derivatives (screen_space) or 3 fetches (finite_difference)
// @failure screen-space derivatives are blocky at 2x2-quad granularity; no parallax
// @functions relief_bump
// @input field heightfield required -- height field
// @param strength float 1 0 8 -- scales the gradient
// @param gradient enum screen_space|finite_difference -- how the height gradient is taken
// @define RELIEF_BUMP_SCREEN 1 if gradient=screen_space
// @define RELIEF_BUMP_SCREEN 0 if gradient=finite_difference
// @call relief_bump($uv, $tbn, $depth, $strength)
// Bump mapping (Blinn 1978): perturb N by the height's gradient, N' = N - d_u T - d_v B for a height
// d = depth * h along N (the lecture writes N + d_u T + d_v B with d as depth). The gradient (dh/du, dh/dv)
// comes either from screen-space derivatives of h, mapped to uv through the uv derivatives (1 fetch; noisy
// at 2x2-quad granularity), or from forward differences one texel apart (3 fetches).
// Macros: RELIEF_HEIGHT, RELIEF_HEIGHT_TEXEL, RELIEF_BUMP_SCREEN (1: derivatives, 0: differences), relief_bump.
vec3 relief_bump(vec2 uv, mat3 TBN, float depth, float strength) {
    vec2 dx = relief_uv_dx(uv), dy = relief_uv_dy(uv);
    float h = RELIEF_HEIGHT(uv, dx, dy);
#if RELIEF_BUMP_SCREEN
    // [dh/dx, dh/dy] = J^T [dh/du, dh/dv] with J the uv derivatives; solve the 2x2 system.
    float hx = dFdx(h), hy = dFdy(h);
    float det = dx.x * dy.y - dx.y * dy.x;
    vec2 grad = abs(det) > 1e-20 ? vec2(hx * dy.y - hy * dx.y, hy * dx.x - hx * dy.x) / det : vec2(0.0);
#else
    vec2 e = RELIEF_HEIGHT_TEXEL();
    vec2 grad = vec2(RELIEF_HEIGHT(uv + vec2(e.x, 0.0), dx, dy) - h, RELIEF_HEIGHT(uv + vec2(0.0, e.y), dx, dy) - h) / e;
#endif
    vec3 n = vec3(-grad * depth * strength, 1.0);
    return relief_safe_normalize(TBN * n, TBN[2]);
}
