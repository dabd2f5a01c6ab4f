// @functions relief_trace_setup
// The frame around every parallax stage (docs/CONVENTIONS.md), included per node.
//   setup: where the ray enters the top surface (h = 1) for a polygon at `reference` (h units; 1 = the polygon
//          is the top surface, as the search methods assume), the uv shift `delta` per unit of depth fraction
//          d, so that uv(d) = start - d * delta, and the uv gradients for fetches inside loops.
// The options around the trace live in their own files, included only when switched on
// (trace_lod_fade.glsl, trace_shadow.glsl, trace_depth_offset.glsl).
// Guard: V.z clamped to RELIEF_MIN_VZ (grazing and back-facing views).
void relief_trace_setup(vec2 uv0, vec3 V, float depth, float reference, out vec2 start, out vec2 delta,
                        out vec2 dx, out vec2 dy) {
    dx = relief_uv_dx(uv0);
    dy = relief_uv_dy(uv0);
    delta = depth * V.xy / max(V.z, RELIEF_MIN_VZ);
    start = uv0 + (1.0 - reference) * delta;
}
