// Shared by the stages that trace baked structures (pyramidal, sphere, cone): texel wrapping and the exact
// intersection of the ray with one bilinear patch. Coordinates: p = st * size - 0.5, texel centres at
// integers; cell c spans the centres c .. c + 1. Included once per shader.

// Wrapped texel index; mode 0 repeat, 1 clamp, 2 mirror. GLSL leaves the remainder of a negative operand
// undefined, so negative indices are folded first.
int relief_wrap_index(int i, int n, int mode) {
    if (mode == 1) return clamp(i, 0, n - 1);
    if (mode == 2) {
        int m = (i >= 0 ? i : -1 - i) % (2 * n);  // mirrored repeat is symmetric about -0.5
        return m < n ? m : 2 * n - 1 - m;
    }
    return i >= 0 ? i % n : (n - 1) - ((-1 - i) % n);
}

// Float's resolution of a trace, for the conservative tests (docs/CONVENTIONS.md, "Watertight in float").
// The double-precision ground truth also finds a ray that only touches a crease or a spike's corner (it is
// inside the surface over an interval far shorter than float resolves), while the float ray a stage traces lies
// a little to the side of the exact one: its start and direction are rounded, and its points p0 + d dp are
// rounded to the size of the coordinates. A surface that comes within RELIEF_PATCH_EPS of the ray in height
// (times the patch's height range), or within RELIEF_RAY_EPS of it across (per texel of coordinate magnitude,
// times the patch's slope), counts as met. A stage so stops at most that much early, in height, at a near miss.
#define RELIEF_PATCH_EPS 4.76837158e-7
#define RELIEF_RAY_EPS 5.96046448e-8

// The first d in [d, d_exit] where the ray p(d) = p0 + d dp at height 1 - d meets the bilinear patch with
// corner heights h = (h00, h10, h01, h11) over `cell`; -1 if it does not. In local coordinates q at d the
// patch is c0 + c1 x + c2 y + c3 x y, and g(s) = h(q + s dp) + (d + s) - 1 = A s^2 + B s + C (g >= 0: the ray is
// at or below the surface). Conservative in float: the ray meets the patch where g comes within eps of 0 on the
// segment (at its entry, its exit or the top of a downward parabola; eps from the two margins above), so a
// contact the exact intersection has is never rounded away.
float relief_patch_hit(vec4 h, ivec2 cell, vec2 p0, vec2 dp, float d, float d_exit) {
    float c1 = h.y - h.x, c2 = h.z - h.x, c3 = h.x - h.y - h.z + h.w;
    vec2 q = p0 + d * dp - vec2(cell);
    float A = c3 * dp.x * dp.y;
    float B = c1 * dp.x + c2 * dp.y + c3 * (q.x * dp.y + q.y * dp.x) + 1.0;
    float C = h.x + c1 * q.x + c2 * q.y + c3 * q.x * q.y + d - 1.0;
    vec2 far = abs(p0) + d_exit * abs(dp);
    float slope = max(abs(c1), abs(c2)) + abs(c3);
    float eps = RELIEF_PATCH_EPS * (1.0 + max(max(abs(h.x), abs(h.y)), max(abs(h.z), abs(h.w)))) +
                RELIEF_RAY_EPS * slope * (1.0 + max(far.x, far.y));
    if (C >= -eps) return d;
    float S = max(d_exit - d, 0.0);
    // A clear miss, without solving or dividing: a bound on g's largest value on [0, S] (its larger end, plus
    // |A| S^2 / 4 for a downward parabola, which bulges at most that far above its chord) is below -eps by more
    // than the rounding of A, B and C (eps again: C cancels to a few ulps of 1) and of the expanded quadratic.
    // Most cells a ray crosses end here.
    float gS = (A * S + B) * S + C;
    if (max(C, gS) + max(-A, 0.0) * S * S * 0.25 < -2.0 * eps - 9.5367432e-7 * (abs(C) + abs(B) * S + abs(A) * S * S))
        return -1.0;
    float s = -1.0;
    if (abs(A) < 1e-12 * max(abs(B), 1e-30)) {
        if (B > 0.0) s = -C / B;
    } else {
        float disc = B * B - 4.0 * A * C;
        if (disc >= 0.0) {
            float sq = sqrt(disc);
            float qq = -0.5 * (B + (B >= 0.0 ? sq : -sq));
            float r1 = qq / A, r2 = qq != 0.0 ? C / qq : -1.0;
            s = min(r1, r2) >= 0.0 ? min(r1, r2) : max(r1, r2);
        }
    }
    if (s >= 0.0 && s <= S) return min(d + s, d_exit);
    // No root on the segment in float: a near miss at a downward parabola's top (the earlier point), then at the
    // exit, there from the corner heights (not from the expanded quadratic, whose terms cancel).
    if (A < 0.0) {
        float sv = -B / (2.0 * A);
        if (sv > 0.0 && sv < S && C - B * B / (4.0 * A) >= -eps) return min(d + sv, d_exit);
    }
    vec2 qe = p0 + d_exit * dp - vec2(cell);
    float ge = mix(mix(h.x, h.y, qe.x), mix(h.z, h.w, qe.x), qe.y) + d_exit - 1.0;
    return ge >= -eps ? d_exit : -1.0;
}

// Repeat maps: keep the walked cell in the first period by moving the ray's origin by whole periods.
void relief_fold_period(inout ivec2 cell, inout vec2 p0, ivec2 size) {
    if (cell.x >= size.x) { cell.x -= size.x; p0.x -= float(size.x); }
    if (cell.x < 0) { cell.x += size.x; p0.x += float(size.x); }
    if (cell.y >= size.y) { cell.y -= size.y; p0.y -= float(size.y); }
    if (cell.y < 0) { cell.y += size.y; p0.y += float(size.y); }
}
