// @functions relief_self_shadow
// Self-shadowing option of the parallax stages. RELIEF_SELF_SHADOW: 1 hard, 2 soft. Loops bounded by RELIEF_STEP_CAP.
// Macros: RELIEF_HEIGHT (the height field), the renamed function name.
// March from the hit (height 1 - d at uv) toward the light L (tangent space) up to the top surface.
// Hard: 0 at the first sample under the surface. Soft (Tatarchuk 2006): the largest penetration,
// weighted toward the hit, scaled by `softness`. Cost: `steps` fetches.
float relief_self_shadow(vec2 uv, float d, vec3 L, float depth, int steps, float softness, vec2 dx, vec2 dy) {
    if (!(L.z > 0.0)) return 0.0;  // light below the surface (or NaN)
    float h0 = 1.0 - d;
    vec2 dir = depth * L.xy / max(L.z, RELIEF_MIN_VZ);  // uv shift per unit of height gained
    int n = clamp(steps, 1, RELIEF_STEP_CAP);
    float lit = 1.0;
    for (int i = 1; i <= RELIEF_STEP_CAP; ++i) {
        if (i > n) break;
        float t = float(i) / float(n);
        float h_ray = h0 + t * (1.0 - h0);
        float h = RELIEF_HEIGHT(uv + (h_ray - h0) * dir, dx, dy);
#if RELIEF_SELF_SHADOW == 1
        if (h > h_ray + 1e-4) { lit = 0.0; break; }
#else
        lit = min(lit, 1.0 - clamp((h - h_ray) * softness * (1.0 - t), 0.0, 1.0));
#endif
    }
    return lit;
}
