// Parallax occlusion mapping (Tatarchuk 2006).
// Ray (METHODS.md): uv(d) = uv0 - d * depth * V.xy / V.z for d in [0, 1]; the hit is the first d with
// d >= 1 - h(uv(d)). A linear search whose step count goes from max_steps (grazing) to min_steps (head-on)
// with V.z, then the intersection of the segment between the last two samples.
// Cost: n + 1 height fetches, n = round(mix(max_steps, min_steps, V.z)).
// Guards: V.z clamped to RELIEF_MIN_VZ (grazing and back-facing views); n clamped to [1, RELIEF_STEP_CAP]
// with a constant loop bound; the final interpolation's denominator checked; at d = 1 the test always
// succeeds (h >= 0), so every ray ends with a hit.
// Instance macros: RELIEF_HEIGHT (the height-field function), relief_pom (renamed per node).
vec2 relief_pom(vec2 uv0, vec3 V, float depth, int min_steps, int max_steps, out float hit_d) {
    vec2 dx = dFdx(uv0);
    vec2 dy = dFdy(uv0);
    vec2 delta = depth * V.xy / max(V.z, RELIEF_MIN_VZ);
    int lo = clamp(min_steps, 1, RELIEF_STEP_CAP);
    int hi = clamp(max_steps, lo, RELIEF_STEP_CAP);
    int n = int(mix(float(hi), float(lo), clamp(V.z, 0.0, 1.0)) + 0.5);
    float step_d = 1.0 / float(n);

    // f(d) = d - (1 - h(uv(d))): negative above the surface, >= 0 on or below it.
    float d_prev = 0.0;
    float f_prev = -(1.0 - RELIEF_HEIGHT(uv0, dx, dy));
    hit_d = 0.0;
    if (f_prev < 0.0) {
        hit_d = 1.0;
        for (int i = 1; i <= RELIEF_STEP_CAP; ++i) {
            if (i > n) break;
            float d = float(i) * step_d;
            float f = d - (1.0 - RELIEF_HEIGHT(uv0 - d * delta, dx, dy));
            if (f >= 0.0) {
                float denom = f - f_prev;  // > 0 because f_prev < 0 <= f; guarded all the same
                float s = denom > 1e-7 ? -f_prev / denom : 1.0;
                hit_d = mix(d_prev, d, clamp(s, 0.0, 1.0));
                break;
            }
            d_prev = d;
            f_prev = f;
        }
    }
    return uv0 - hit_d * delta;
}
