// @stage relief
// @order 80
// @title Relief mapping (linear + binary)
// @doc Policarpo, Oliveira & Comba 2005: a linear search brackets the first crossing, a binary search refines it;
// @doc the hit is the crossing of the line through the last bracket's two ends (no extra fetch).
// @cost n + 1 + refine_steps fetches
// @failure features thinner than a linear step are still missed
// @uses stages/linear.glsl
// @uses stages/binary.glsl
// @functions relief_relief
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @param refine_steps int 6 0 32 -- binary halvings after the linear search
// @call relief_relief($start, $delta, $view.z, $min_steps, $max_steps, $refine_steps, $dx, $dy, $hit_d)
// @bench min_steps=8 max_steps=32 refine_steps=6
// @bench full min_steps=16 max_steps=64 refine_steps=6
// @fit min_steps=4 max_steps=8 refine_steps=6
// @fit min_steps=8 max_steps=16 refine_steps=6
// @fit min_steps=16 max_steps=32 refine_steps=6
// @fit min_steps=32 max_steps=64 refine_steps=6
// @fit min_steps=64 max_steps=128 refine_steps=6
// Relief mapping (Policarpo, Oliveira & Comba 2005): the linear search brackets the first crossing, then a
// binary search refines inside that one step (public code: 15 + 6). Cost: n + 1 + refine_steps fetches.
// The end: the published rule returns the bracket's lower end (error up to one step / 2^refine_steps); Bevy's
// returns its midpoint (half that). Here the hit is where the line through the last bracket's ends, whose f is
// already known, crosses f = 0 (POM's rule on the refined bracket): exact where the surface is planar across
// the bracket, and never outside it. Measured against both at equal fetches in docs/BENCHMARKS.md.
// Fails: features thinner than a linear step are still missed. Needs relief_linear_search (linear.glsl) and
// relief_bisect_bracket (binary.glsl).
vec2 relief_relief(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps, vec2 dx, vec2 dy,
                   out float hit_d) {
    float lo, flo, hi, fhi;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, lo, flo, hi, fhi);
    if (fhi >= 0.0 && hi > lo) {
        relief_bisect_bracket(start, delta, lo, flo, hi, fhi, refine_steps, dx, dy);
        float denom = fhi - flo;
        hit_d = mix(lo, hi, clamp(denom > 1e-7 ? -flo / denom : 1.0, 0.0, 1.0));
    } else {
        hit_d = hi;
    }
    return start - hit_d * delta;
}
