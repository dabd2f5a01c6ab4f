// @stage pom
// @order 85
// @title Parallax occlusion mapping
// @doc Tatarchuk 2006: linear search with a step count interpolated between max_steps (grazing) and min_steps
// @doc (head-on) by V.z, then the intersection of the last segment.
// @cost n + 1 fetches, n = round(mix(max_steps, min_steps, V.z))
// @failure misses features thinner than a step (stair-stepping at grazing angles); LOD pops
// @uses stages/linear.glsl
// @functions relief_pom
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @call relief_pom($start, $delta, $view.z, $min_steps, $max_steps, $dx, $dy, $hit_d)
// @bench full min_steps=4 max_steps=8
// @bench sweep min_steps=8 max_steps=32
// @bench full sweep min_steps=16 max_steps=64
// @bench min_steps=32 max_steps=128
// @fit min_steps=4 max_steps=4
// @fit min_steps=8 max_steps=8
// @fit min_steps=8 max_steps=16
// @fit min_steps=16 max_steps=16
// @fit min_steps=16 max_steps=32
// @fit min_steps=32 max_steps=32
// @fit min_steps=32 max_steps=64
// @fit min_steps=64 max_steps=64
// @fit min_steps=64 max_steps=128
// @fit min_steps=128 max_steps=128
// @fit min_steps=128 max_steps=256
// @fit min_steps=256 max_steps=256
// Parallax occlusion mapping (Tatarchuk 2006): the linear search with a step count interpolated between
// max_steps (grazing) and min_steps (head-on) by V.z, then the intersection of the segment between the last
// two samples. Cost: n + 1 fetches. Fails: misses features thinner than a step; LOD pops. Guards: the final
// interpolation's denominator is checked (f_above < 0 <= f_below makes it positive; guarded all the same).
// Needs relief_linear_search and relief_step_count (linear.glsl).
vec2 relief_pom(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, vec2 dx, vec2 dy, out float hit_d) {
    float da, fa, db, fb;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, da, fa, db, fb);
    float denom = fb - fa;
    float s = denom > 1e-7 ? -fa / denom : 1.0;
    hit_d = db > da ? mix(da, db, clamp(s, 0.0, 1.0)) : db;
    return start - hit_d * delta;
}
