// @stage parallax_iterative
// @order 40
// @title Iterative parallax (Premecz)
// @doc Repeats the slope step k times from the uv the last one reached.
// @cost 2 * iterations fetches with a normal map, 5 * iterations without
// @failure can converge to a wrong layer on steep or thin features; bounded k
// @uses stages/parallax_slope.glsl
// @functions relief_parallax_iterative
// @param iterations int 4 1 32 -- slope steps
// @input normal_map sampler2D -- tangent-space normal map (OpenGL green); unconnected: normals from the height field
// @define RELIEF_SLOPE_FROM_MAP $connected.normal_map
// @define RELIEF_SLOPE_MAP $in.normal_map
// @define RELIEF_SLOPE_DEPTH $depth
// @call relief_parallax_iterative($uv, $view, $depth, $reference_plane, $iterations, $dx, $dy, $hit_d)
// @bench full iterations=2
// @bench iterations=4
// @bench full iterations=8
// Iterative parallax mapping (Premecz 2006): repeat the slope step k times, each from the uv the previous
// one reached. Cost: 2k fetches with a normal map, 5k without. Fails: can converge to a wrong layer on
// steep, thin features; k is bounded by RELIEF_STEP_CAP. Needs relief_slope_step (parallax_slope.glsl).
vec2 relief_parallax_iterative(vec2 uv0, vec3 V, float depth, float reference, int iterations, vec2 dx, vec2 dy,
                               out float hit_d) {
    int k = clamp(iterations, 1, RELIEF_STEP_CAP);
    float t = 0.0;
    for (int i = 0; i < RELIEF_STEP_CAP; ++i) {
        if (i >= k) break;
        t = relief_slope_step(uv0, V, depth, reference, t, dx, dy);
    }
    float vz = max(V.z, RELIEF_MIN_VZ);
    hit_d = depth > 0.0 ? clamp((1.0 - reference) + t * vz / depth, 0.0, 1.0) : 0.0;
    return uv0 - t * V.xy;
}
