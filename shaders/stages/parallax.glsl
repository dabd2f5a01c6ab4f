// @stage parallax
// @order 10
// @title Parallax mapping (Kaneko)
// @doc Kaneko 2001: one height sample, uv' = uv + (h - reference) * depth * V.xy / V.z.
// @cost 1 fetch
// @failure 1/V.z blows up at grazing angles (texture swims); no occlusion. Guard: V.z clamped to 1e-4
// @functions relief_parallax
// @call relief_parallax($uv, $start, $delta, $dx, $dy, $hit_d)
// @bench
// Parallax mapping (Kaneko et al. 2001): one height sample at the entry point, then the uv shift of a flat
// surface at that height: uv' = uv + (h - reference) * depth * V.xy / V.z (the lecture's uv + h * V.xy / V.z
// with h = h * HEIGHT_SCALE + HEIGHT_BIAS, HEIGHT_SCALE = depth, HEIGHT_BIAS = -reference * depth).
// Cost: 1 fetch. Fails at grazing angles: 1 / V.z blows up and the texture swims (guard: V.z clamped in
// delta by the setup).
vec2 relief_parallax(vec2 uv0, vec2 start, vec2 delta, vec2 dx, vec2 dy, out float hit_d) {
    float h = RELIEF_HEIGHT(uv0, dx, dy);
    hit_d = 1.0 - h;
    return start - hit_d * delta;
}
