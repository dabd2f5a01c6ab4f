// @stage linear
// @order 50
// @title Linear search (steep parallax)
// @doc McGuire & McGuire 2005: fixed steps in d until below the surface; the first sample below is the hit.
// @cost n + 1 fetches, n = round(mix(max_steps, min_steps, V.z))
// @failure stair-stepping; misses features thinner than a step
// @functions relief_step_count relief_linear_search relief_linear
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @call relief_linear($start, $delta, $view.z, $min_steps, $max_steps, $dx, $dy, $hit_d)
// @bench full min_steps=4 max_steps=8
// @bench min_steps=8 max_steps=32
// @bench full min_steps=16 max_steps=64
// @bench min_steps=32 max_steps=128
// Linear search / steep parallax mapping (McGuire & McGuire 2005): march d in n equal steps from the top
// surface and return the first sample on or below it, with no refinement. n goes from max_steps (grazing)
// to min_steps (head-on) with V.z. Cost: n + 1 fetches. Fails: stair-stepping; misses features thinner
// than a step. Guards: n clamped to [1, RELIEF_STEP_CAP], constant loop bound; d = 1 always hits (h >= 0).
int relief_step_count(float V_z, int min_steps, int max_steps) {
    int lo = clamp(min_steps, 1, RELIEF_STEP_CAP);
    int hi = clamp(max_steps, lo, RELIEF_STEP_CAP);
    return int(mix(float(hi), float(lo), clamp(V_z, 0.0, 1.0)) + 0.5);
}

// The linear search itself: on return, [d_above, d_below] brackets the first crossing found, with
// f = d - (1 - h) at both ends (f_above < 0 <= f_below), unless the entry point is already on the surface.
void relief_linear_search(vec2 start, vec2 delta, int n, vec2 dx, vec2 dy,
                          out float d_above, out float f_above, out float d_below, out float f_below) {
    d_above = 0.0;
    f_above = -(1.0 - RELIEF_HEIGHT(start, dx, dy));
    d_below = 0.0;
    f_below = f_above;
    if (f_above >= 0.0) return;
    float step_d = 1.0 / float(n);
    d_below = 1.0;
    f_below = 0.0;
    for (int i = 1; i <= RELIEF_STEP_CAP; ++i) {
        if (i > n) break;
        float d = float(i) * step_d;
        float f = d - (1.0 - RELIEF_HEIGHT(start - d * delta, dx, dy));
        if (f >= 0.0) {
            d_below = d;
            f_below = f;
            break;
        }
        d_above = d;
        f_above = f;
    }
}

vec2 relief_linear(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, vec2 dx, vec2 dy, out float hit_d) {
    float da, fa, db, fb;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, da, fa, db, fb);
    hit_d = db;
    return start - hit_d * delta;
}
