// @stage secant
// @order 70
// @title Secant search
// @doc Regula falsi on [0, 1]: the zero of the line through the bracket's ends, iterated until the step is below
// @doc tolerance.
// @cost refine_steps + 2 fetches at most
// @failure like binary search: a non-first intersection without a linear bracket
// @functions relief_secant_refine relief_secant
// @param refine_steps int 5 1 32 -- secant iterations
// @param tolerance float 0.01 0 1 -- stop when the step in d is below this (HDRP: 0.01)
// @call relief_secant($start, $delta, $refine_steps, $tolerance, $dx, $dy, $hit_d)
// @bench refine_steps=5
// @bench full refine_steps=10
// Secant search (regula falsi): keep a bracket [a, b] with f(a) < 0 <= f(b), f = d - (1 - h), starting from
// [0, 1]; replace an end by the zero of the line through the two ends; stop after refine_steps or when the
// step is below `tolerance` (HDRP: 3 steps, 0.01). Cost: refine_steps + 1 fetches. Fails like binary search
// without a linear bracket: a non-first intersection. Guards: zero denominators, steps clamped to [1, 32].
float relief_secant_refine(vec2 start, vec2 delta, float a, float fa, float b, float fb, int steps, float tolerance,
                           vec2 dx, vec2 dy) {
    int m = clamp(steps, 1, 32);
    float d = b;
    for (int i = 0; i < 32; ++i) {
        if (i >= m) break;
        float denom = fb - fa;
        float x = denom > 1e-7 ? a - fa * (b - a) / denom : 0.5 * (a + b);
        x = clamp(x, a, b);
        float fx = x - (1.0 - RELIEF_HEIGHT(start - x * delta, dx, dy));
        float moved = abs(x - d);
        d = x;
        if (fx >= 0.0) { b = x; fb = fx; } else { a = x; fa = fx; }
        if (moved <= tolerance) break;
    }
    return b;  // on or below the surface
}

vec2 relief_secant(vec2 start, vec2 delta, int refine_steps, float tolerance, vec2 dx, vec2 dy, out float hit_d) {
    float f0 = -(1.0 - RELIEF_HEIGHT(start, dx, dy));
    float f1 = RELIEF_HEIGHT(start - delta, dx, dy);  // f(1) = 1 - (1 - h) = h >= 0
    hit_d = f0 >= 0.0 ? 0.0 : relief_secant_refine(start, delta, 0.0, f0, 1.0, f1, refine_steps, tolerance, dx, dy);
    return start - hit_d * delta;
}
