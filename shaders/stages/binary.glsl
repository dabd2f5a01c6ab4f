// Binary search: bisect d in [0, 1] (f(0) < 0 unless the entry is on the surface; f(1) = h >= 0) for
// `refine_steps` halvings. Cost: refine_steps + 1 fetches. Fails: with no bracketing linear search it can
// converge to a non-first (hidden) intersection. Guard: steps clamped to [1, 32], constant loop bound.
vec2 relief_binary(vec2 start, vec2 delta, int refine_steps, vec2 dx, vec2 dy, out float hit_d) {
    float lo = 0.0, hi = 1.0;
    if (RELIEF_HEIGHT(start, dx, dy) >= 1.0) {
        hi = 0.0;
    } else {
        int m = clamp(refine_steps, 1, 32);
        for (int i = 0; i < 32; ++i) {
            if (i >= m) break;
            float mid = 0.5 * (lo + hi);
            if (mid - (1.0 - RELIEF_HEIGHT(start - mid * delta, dx, dy)) >= 0.0) hi = mid;
            else lo = mid;
        }
    }
    hit_d = hi;
    return start - hit_d * delta;
}
