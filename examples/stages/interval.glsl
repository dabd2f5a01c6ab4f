// @stage interval
// @title Interval mapping (Risser, Shah and Pattanaik 2005)
// @doc A linear search brackets the first crossing; secant steps inside the bracket, each keeping the half that
// @doc still brackets it, then refine the hit. An example of a user stage: this one file is all it takes
// @doc (relief --stages examples/stages methods).
// @cost n + 1 + refine_steps fetches, n = round(mix(max_steps, min_steps, V.z))
// @failure features thinner than a linear step are missed, as with POM
// @uses stages/linear.glsl
// @functions relief_interval
// @param min_steps int 8 1 256 -- linear steps looking straight at the surface
// @param max_steps int 32 1 256 -- linear steps at grazing angles
// @param refine_steps int 4 0 16 -- secant steps inside the bracket
// @call relief_interval($start, $delta, $view.z, $min_steps, $max_steps, $refine_steps, $dx, $dy, $hit_d)
// @bench min_steps=8 max_steps=32 refine_steps=4
//
// The frame (trace.glsl) gives start, delta and the uv gradients; linear.glsl gives the bracket
// [d_above, d_below] with f = d - (1 - h) < 0 above and >= 0 below. The loop is bounded by a constant (16)
// with an early break, like every loop in Relief's stages.
vec2 relief_interval(vec2 start, vec2 delta, float V_z, int min_steps, int max_steps, int refine_steps, vec2 dx,
                     vec2 dy, out float hit_d) {
    float da, fa, db, fb;
    relief_linear_search(start, delta, relief_step_count(V_z, min_steps, max_steps), dx, dy, da, fa, db, fb);
    if (!(db > da && fb >= 0.0)) {
        hit_d = db;  // on the surface at the entry point, or no crossing before the floor
        return start - hit_d * delta;
    }
    for (int i = 0; i < 16; ++i) {
        if (i >= refine_steps) break;
        float denom = fb - fa;
        float d = clamp(denom > 1e-7 ? da - fa * (db - da) / denom : 0.5 * (da + db), da, db);
        float f = d - (1.0 - RELIEF_HEIGHT(start - d * delta, dx, dy));
        if (f >= 0.0) {
            db = d;
            fb = f;
        } else {
            da = d;
            fa = f;
        }
    }
    float denom = fb - fa;
    hit_d = mix(da, db, clamp(denom > 1e-7 ? -fa / denom : 1.0, 0.0, 1.0));
    return start - hit_d * delta;
}
