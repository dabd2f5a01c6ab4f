// @stage binary
// @order 60
// @title Binary search
// @doc Bisects d in [0, 1] for refine_steps halvings, with no linear bracket.
// @cost refine_steps + 1 fetches
// @failure converges to a non-first (hidden) intersection where the ray crosses the surface several times
// @functions relief_bisect_bracket relief_bisect relief_binary
// @param refine_steps int 8 1 32 -- halvings
// @call relief_binary($start, $delta, $refine_steps, $dx, $dy, $hit_d)
// @bench refine_steps=8
// @bench full refine_steps=16
// Binary search: bisect d in [0, 1] (f(0) < 0 unless the entry is on the surface; f(1) = h >= 0) for
// `refine_steps` halvings. Cost: refine_steps + 1 fetches. Fails: with no bracketing linear search it can
// converge to a non-first (hidden) intersection. Guard: steps clamped to [1, 32], constant loop bound.
// Halves the bracket [lo, hi] (lo above the surface, f_lo = f(lo) < 0; hi on or below it, f_hi = f(hi) >= 0)
// `steps` times, keeping f at both ends, where f(d) = d - (1 - h(uv(d))).
void relief_bisect_bracket(vec2 start, vec2 delta, inout float lo, inout float f_lo, inout float hi, inout float f_hi,
                           int steps, vec2 dx, vec2 dy) {
    int m = clamp(steps, 0, 32);
    for (int i = 0; i < 32; ++i) {
        if (i >= m) break;
        float mid = 0.5 * (lo + hi);
        float f = mid - (1.0 - RELIEF_HEIGHT(start - mid * delta, dx, dy));
        if (f >= 0.0) {
            hi = mid;
            f_hi = f;
        } else {
            lo = mid;
            f_lo = f;
        }
    }
}

// Halves [lo, hi] `steps` times; returns the end below (binary's rule: f is not known at its start).
float relief_bisect(vec2 start, vec2 delta, float lo, float hi, int steps, vec2 dx, vec2 dy) {
    float f_lo = -1.0, f_hi = 0.0;
    relief_bisect_bracket(start, delta, lo, f_lo, hi, f_hi, steps, dx, dy);
    return hi;
}

vec2 relief_binary(vec2 start, vec2 delta, int refine_steps, vec2 dx, vec2 dy, out float hit_d) {
    bool on_surface = RELIEF_HEIGHT(start, dx, dy) >= 1.0;
    hit_d = on_surface ? 0.0 : relief_bisect(start, delta, 0.0, 1.0, max(refine_steps, 1), dx, dy);
    return start - hit_d * delta;
}
