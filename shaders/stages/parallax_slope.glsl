// @stage parallax_slope
// @order 30
// @title Parallax with slope (tangent plane)
// @doc Intersects the view ray with the tangent plane at the entry point: uv' = uv + z * N.z / dot(N, V) * V.xy.
// @cost 2 fetches with a normal map, 5 without
// @failure dot(N, V) -> 0 at silhouettes of the relief (guard: clamped); one plane only
// @functions relief_slope_normal relief_slope_step relief_parallax_slope
// @input normal_map sampler2D -- tangent-space normal map (OpenGL green); unconnected: normals from the height field
// @define RELIEF_SLOPE_FROM_MAP $connected.normal_map
// @define RELIEF_SLOPE_MAP $in.normal_map
// @define RELIEF_SLOPE_DEPTH $depth
// @call relief_parallax_slope($uv, $view, $depth, $reference_plane, $dx, $dy, $hit_d)
// @bench
// Parallax with slope information (the lecture; Premecz): intersect the view ray with the tangent plane of
// the surface at the entry point: uv' = uv + z * N.z / dot(N, V) * V.xy, z = (h - reference) * depth, N the
// tangent-space normal there (from the normal map, or from the height by central differences).
// Cost: 2 fetches with a normal map, 5 without. Fails where dot(N, V) -> 0 (guard: clamped to RELIEF_MIN_VZ);
// the result is clamped to the ray's span [top surface, deepest point].
// Macros: RELIEF_SLOPE_FROM_MAP (1: RELIEF_SLOPE_MAP is a tangent-space normal map, OpenGL green; 0: the
// normal comes from the height field), RELIEF_SLOPE_DEPTH (the stage's depth, for the height normal).
vec3 relief_slope_normal(vec2 uv, vec2 dx, vec2 dy) {
#if RELIEF_SLOPE_FROM_MAP
    RELIEF_COUNT_FETCH();
    vec3 n = textureGrad(RELIEF_SLOPE_MAP, uv, dx, dy).xyz * 2.0 - 1.0;
#else
    vec2 e = RELIEF_HEIGHT_TEXEL();
    float hl = RELIEF_HEIGHT(uv - vec2(e.x, 0.0), dx, dy), hr = RELIEF_HEIGHT(uv + vec2(e.x, 0.0), dx, dy);
    float hd = RELIEF_HEIGHT(uv - vec2(0.0, e.y), dx, dy), hu = RELIEF_HEIGHT(uv + vec2(0.0, e.y), dx, dy);
    vec3 n = vec3(-vec2((hr - hl) / (2.0 * e.x), (hu - hd) / (2.0 * e.y)) * RELIEF_SLOPE_DEPTH, 1.0);
#endif
    return relief_safe_normalize(n, vec3(0.0, 0.0, 1.0));
}

float relief_slope_step(vec2 uv0, vec3 V, float depth, float reference, float t, vec2 dx, vec2 dy) {
    // One step from ray parameter t: sample at the ray's uv, intersect that point's tangent plane.
    vec2 uv = uv0 - t * V.xy;
    float z = (RELIEF_HEIGHT(uv, dx, dy) - reference) * depth;
    vec3 N = relief_slope_normal(uv, dx, dy);
    // Plane through (uv, z) with normal N; ray p(t) = (uv0, 0) - t V.
    float t_new = dot(N, vec3(uv0 - uv, -z)) / max(dot(N, V), RELIEF_MIN_VZ);
    float vz = max(V.z, RELIEF_MIN_VZ);
    return clamp(t_new, -(1.0 - reference) * depth / vz, reference * depth / vz);
}

vec2 relief_parallax_slope(vec2 uv0, vec3 V, float depth, float reference, vec2 dx, vec2 dy, out float hit_d) {
    float t = relief_slope_step(uv0, V, depth, reference, 0.0, dx, dy);
    float vz = max(V.z, RELIEF_MIN_VZ);
    hit_d = depth > 0.0 ? clamp((1.0 - reference) + t * vz / depth, 0.0, 1.0) : 0.0;
    return uv0 - t * V.xy;
}
