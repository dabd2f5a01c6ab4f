// @stage relief_lower_end
// @title Relief mapping, the published end (test stage)
// @doc Relief's `relief` stage as it was until 2026-12-22, and the rule of Policarpo, Oliveira & Comba 2005: the
// @doc same linear search and bisection, the hit at the last bracket's lower end. docs/BENCHMARKS.md compares it.
// @cost n + 1 + refine_steps fetches, n = round(mix(max_steps, min_steps, V.z))
// @failure features thinner than a linear step are missed
// @uses stages/linear.glsl
// @uses stages/binary.glsl
// @functions relief_relief_lower_end
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @param refine_steps int 6 0 32 -- binary halvings after the linear search
// @call relief_relief_lower_end($start, $delta, $view.z, $min_steps, $max_steps, $refine_steps, $dx, $dy, $hit_d)
// @bench min_steps=8 max_steps=32 refine_steps=6
vec2 relief_relief_lower_end(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps,
                             vec2 dx, vec2 dy, out float hit_d) {
    float lo, flo, hi, fhi;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, lo, flo, hi, fhi);
    hit_d = (fhi >= 0.0 && hi > lo) ? relief_bisect(start, delta, lo, hi, refine_steps, dx, dy) : hi;
    return start - hit_d * delta;
}
