// @stage parallax_offset_limited
// @order 20
// @title Parallax mapping with offset limiting (Welsh)
// @doc Welsh 2004: uv' = uv + (h - reference) * depth * V.xy, the shift bounded by depth.
// @cost 1 fetch
// @failure less apparent depth at steep views; no occlusion
// @functions relief_parallax_offset_limited
// @call relief_parallax_offset_limited($uv, $view, $depth, $reference_plane, $dx, $dy, $hit_d)
// @bench
// Parallax mapping with offset limiting (Welsh 2004): uv' = uv + (h - reference) * depth * V.xy, without the
// division by V.z, so the shift never exceeds `depth` however grazing the view. Cost: 1 fetch.
// Fails: less apparent depth at steep views; no occlusion.
vec2 relief_parallax_offset_limited(vec2 uv0, vec3 V, float depth, float reference, vec2 dx, vec2 dy, out float hit_d) {
    float h = RELIEF_HEIGHT(uv0, dx, dy);
    hit_d = 1.0 - h;
    return uv0 + (h - reference) * depth * V.xy;
}
