// @stage relief_phase
// @title Relief mapping with its linear samples shifted (bench stage)
// @doc The `relief` stage's search with the linear samples moved by a fraction of a step, to show what sets the p95
// @doc where rays miss their first surface (docs/BENCHMARKS.md, "Relief mapping's end"): samples at d = (i - 1 + phase) / n,
// @doc i = 1..n, then d = 1; binary halvings; the end is the line through the last bracket (0) or its midpoint,
// @doc Bevy's rule (1). At phase 1 it is the `relief` stage (midpoint 0) or bevy_relief (midpoint 1).
// @cost up to n + 2 + refine_steps fetches (n + 1 + refine_steps at phase 1)
// @failure features thinner than a linear step are missed
// @uses stages/linear.glsl
// @uses stages/binary.glsl
// @functions relief_relief_phase
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @param refine_steps int 6 0 32 -- binary halvings after the linear search
// @param phase float 1 0.01 1 -- where in each linear step its sample lies (1: at its end, as `relief` has it)
// @param midpoint int 0 0 1 -- 0: the line's crossing (`relief`); 1: the last bracket's midpoint (Bevy's rule)
// @call relief_relief_phase($start, $delta, $view.z, $min_steps, $max_steps, $refine_steps, $phase, $midpoint, $dx, $dy, $hit_d)
// @bench min_steps=8 max_steps=32 refine_steps=6
vec2 relief_relief_phase(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps, float phase,
                         int midpoint, vec2 dx, vec2 dy, out float hit_d) {
    int n = relief_step_count(V_z, min_steps, max_steps);
    float lo = 0.0, flo = -(1.0 - RELIEF_HEIGHT(start, dx, dy)), hi = 0.0, fhi = flo;
    if (flo < 0.0) {
        hi = 1.0;
        fhi = 0.0;
        for (int i = 1; i <= 257; ++i) {
            if (i > n + 1) break;
            float d = min(1.0, (float(i) - 1.0 + clamp(phase, 0.01, 1.0)) / float(n));
            float f = d - (1.0 - RELIEF_HEIGHT(start - d * delta, dx, dy));
            if (f >= 0.0) {
                hi = d;
                fhi = f;
                break;
            }
            lo = d;
            flo = f;
            if (d >= 1.0) break;
        }
    }
    if (fhi >= 0.0 && hi > lo) {
        relief_bisect_bracket(start, delta, lo, flo, hi, fhi, refine_steps, dx, dy);
        float denom = fhi - flo;
        hit_d = midpoint != 0 ? 0.5 * (lo + hi) : mix(lo, hi, clamp(denom > 1e-7 ? -flo / denom : 1.0, 0.0, 1.0));
    } else {
        hit_d = hi;
    }
    return start - hit_d * delta;
}
