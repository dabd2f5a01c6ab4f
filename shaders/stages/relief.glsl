// @stage relief
// @order 80
// @title Relief mapping (linear + binary)
// @doc Policarpo, Oliveira & Comba 2005: a linear search brackets the first crossing, a binary search refines it.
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
// Fails: features thinner than a linear step are still missed. Needs relief_linear_search (linear.glsl) and relief_bisect (binary.glsl).
vec2 relief_relief(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps, vec2 dx, vec2 dy,
                   out float hit_d) {
    float lo, flo, hi, fhi;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, lo, flo, hi, fhi);
    hit_d = (fhi >= 0.0 && hi > lo) ? relief_bisect(start, delta, lo, hi, refine_steps, dx, dy) : hi;
    return start - hit_d * delta;
}
