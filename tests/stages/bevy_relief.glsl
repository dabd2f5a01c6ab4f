// @stage bevy_relief
// @title Relief mapping, Bevy's rule (test stage)
// @doc The shape of Bevy's relief mapping (parallax_mapping.wgsl), written here as a Relief user stage: the same
// @doc linear search as Relief's own stages, then refine_steps fetches that each halve the step and move toward
// @doc the crossing, starting half a step back; the hit is where the last move ends: the midpoint of the last
// @doc bracket. tests/test_user_stages.cpp and docs/BENCHMARKS.md compare it with the `relief` stage at equal fetches.
// @cost n + 1 + refine_steps fetches, n = round(mix(max_steps, min_steps, V.z))
// @failure features thinner than a linear step are missed
// @uses stages/linear.glsl
// @functions relief_bevy_relief
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @param refine_steps int 6 0 32 -- halvings after the linear search
// @call relief_bevy_relief($start, $delta, $view.z, $min_steps, $max_steps, $refine_steps, $dx, $dy, $hit_d)
// @bench min_steps=8 max_steps=32 refine_steps=6
vec2 relief_bevy_relief(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps, vec2 dx,
                        vec2 dy, out float hit_d) {
    int n = relief_step_count(V_z, min_steps, max_steps);
    float layer = 1.0 / float(n);
    float d = 0.0;
    float depth_here = 1.0 - RELIEF_HEIGHT(start, dx, dy);  // how deep the surface lies below the top here
    for (int i = 0; i < 256; ++i) {
        if (i >= n || d >= depth_here) break;
        d += layer;
        depth_here = 1.0 - RELIEF_HEIGHT(start - d * delta, dx, dy);
    }
    if (d > 0.0) {
        float move = 0.5 * layer;
        d -= move;
        for (int i = 0; i < 32; ++i) {
            if (i >= refine_steps) break;
            depth_here = 1.0 - RELIEF_HEIGHT(start - d * delta, dx, dy);
            move *= 0.5;
            if (d >= depth_here) d -= move;
            else d += move;
        }
    }
    hit_d = d;
    return start - hit_d * delta;
}
