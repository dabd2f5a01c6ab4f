// The frame around every parallax stage (METHODS.md conventions), included per node:
//   setup: where the ray enters the top surface (h = 1) for a polygon at `reference` (h units; 1 = the polygon
//          is the top surface, as the search methods assume), the uv shift `delta` per unit of depth fraction
//          d, so that uv(d) = start - d * delta, and the uv gradients for fetches inside loops.
//   options, each compiled in only when on: fading to no displacement beyond a mip level (RELIEF_LOD_FADE),
//          self-shadowing toward the light (RELIEF_SELF_SHADOW 1 hard, 2 soft), the hit's depth for
//          gl_FragDepth (RELIEF_DEPTH_OFFSET).
// Guards: V.z clamped to RELIEF_MIN_VZ (grazing and back-facing views), loops bounded by RELIEF_STEP_CAP.
// Macros: RELIEF_HEIGHT, RELIEF_HEIGHT_TEXEL (the height field), and the renamed function names.
void relief_trace_setup(vec2 uv0, vec3 V, float depth, float reference, float fade_start, float fade_range,
                        out vec2 start, out vec2 delta, out vec2 dx, out vec2 dy) {
    dx = relief_uv_dx(uv0);
    dy = relief_uv_dy(uv0);
#if RELIEF_LOD_FADE
    vec2 size = 1.0 / RELIEF_HEIGHT_TEXEL();
    float lod = 0.5 * log2(max(max(dot(dx * size, dx * size), dot(dy * size, dy * size)), 1e-20));
    depth *= clamp(1.0 - (lod - fade_start) / max(fade_range, 1e-3), 0.0, 1.0);
#endif
    delta = depth * V.xy / max(V.z, RELIEF_MIN_VZ);
    start = uv0 + (1.0 - reference) * delta;
}

#if RELIEF_SELF_SHADOW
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
#endif

#if RELIEF_DEPTH_OFFSET
// Window depth of the hit: the hit lies (d - (1 - reference)) * depth / V.z uv units behind the polygon
// along the view ray; world units per uv unit come from the screen-space derivatives (taken in main).
float relief_hit_depth(vec3 pos_ws, vec3 V_ws, float V_z, float d, float depth, float reference,
                       float world_per_uv, mat4 view_proj) {
    float s = (d - (1.0 - reference)) * depth / max(V_z, RELIEF_MIN_VZ) * world_per_uv;
    vec4 clip = view_proj * vec4(pos_ws - V_ws * s, 1.0);
    float ndc_z = clip.z / (abs(clip.w) > 1e-20 ? clip.w : 1e-20);
    return clamp(ndc_z * 0.5 + 0.5, 0.0, 1.0);
}
#endif
