// Shared helpers and limits for every stage. Included once per shader, only when something uses it.

// Hard cap on every loop in Relief's stages: step counts from the UI are clamped to [1, RELIEF_STEP_CAP],
// and loops run to this constant bound with an early break, so no input can make a loop unbounded.
#define RELIEF_STEP_CAP 256
// Smallest V.z used to project the view ray (grazing and back-facing views): HDRP clamps N.V to 1e-4.
#define RELIEF_MIN_VZ 1e-4

// Normalizes v, or returns `fallback` when v is zero, denormal or NaN (comparisons with NaN are false).
vec3 relief_safe_normalize(vec3 v, vec3 fallback) {
    float len2 = dot(v, v);
    return (len2 > 1e-20) ? v * inversesqrt(len2) : fallback;
}

// A height value forced into [0, 1]; NaN becomes 0 (the deepest point), so no NaN leaves a fetch.
float relief_sanitize_height(float h) {
    return (h >= 0.0) ? min(h, 1.0) : 0.0;
}

// Gradients of the entry uv for textureGrad inside loops, taken once in uniform control flow. A vertex shader
// (vertex displacement) has no derivatives: it fetches level 0.
#if defined(RELIEF_VERTEX_STAGE)
vec2 relief_uv_dx(vec2 uv) { return vec2(0.0); }
vec2 relief_uv_dy(vec2 uv) { return vec2(0.0); }
#elif defined(RELIEF_INCLUDE_MODE) || defined(RELIEF_TRACE_MODE)
// The displacement-only include: the gradients the host passed to relief_displace. Trace mode (relief trace, the
// stability tests) has no neighbouring pixels to difference: a grid of entry points keeps them 0 (level 0), a scene's
// traced pixel sets its own (CodegenOptions::trace_given_rays).
vec2 relief_include_dx = vec2(0.0), relief_include_dy = vec2(0.0);
vec2 relief_uv_dx(vec2 uv) { return relief_include_dx; }
vec2 relief_uv_dy(vec2 uv) { return relief_include_dy; }
#else
vec2 relief_uv_dx(vec2 uv) { return dFdx(uv); }
vec2 relief_uv_dy(vec2 uv) { return dFdy(uv); }
#endif
// The pixel's footprint (uv per pixel) for screen-space rules (footprint branches, a tolerance in pixels): the setup's
// gradients `d`; in trace mode the ray's own, or for a grid a plane's at the trace's texel density (fetches at level 0).
#ifdef RELIEF_TRACE_MODE
vec2 relief_trace_footprint_dx = vec2(0.0), relief_trace_footprint_dy = vec2(0.0);
#define RELIEF_FOOTPRINT_DX(d) relief_trace_footprint_dx
#define RELIEF_FOOTPRINT_DY(d) relief_trace_footprint_dy
#else
#define RELIEF_FOOTPRINT_DX(d) (d)
#define RELIEF_FOOTPRINT_DY(d) (d)
#endif
#ifdef RELIEF_TRACE_MODE
int relief_fetch_count = 0;
#define RELIEF_COUNT_FETCH() (relief_fetch_count++)
#else
#define RELIEF_COUNT_FETCH()
#endif
