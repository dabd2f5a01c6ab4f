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

// The first d in [d, d_exit] where the ray p(d) = p0 + d dp at height 1 - d meets the bilinear patch with
// corner heights h = (h00, h10, h01, h11) over `cell`; -1 if it does not. In local coordinates q at d the
// patch is c0 + c1 x + c2 y + c3 x y, and g(s) = h(q + s dp) + (d + s) - 1 = A s^2 + B s + C.
float relief_patch_hit(vec4 h, ivec2 cell, vec2 p0, vec2 dp, float d, float d_exit) {
    float c1 = h.y - h.x, c2 = h.z - h.x, c3 = h.x - h.y - h.z + h.w;
    vec2 q = p0 + d * dp - vec2(cell);
    float A = c3 * dp.x * dp.y;
    float B = c1 * dp.x + c2 * dp.y + c3 * (q.x * dp.y + q.y * dp.x) + 1.0;
    float C = h.x + c1 * q.x + c2 * q.y + c3 * q.x * q.y + d - 1.0;
    if (C >= 0.0) return d;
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
    return (s >= 0.0 && s <= d_exit - d) ? d + s : -1.0;
}

// Repeat maps: keep the walked cell in the first period by moving the ray's origin by whole periods.
void relief_fold_period(inout ivec2 cell, inout vec2 p0, ivec2 size) {
    if (cell.x >= size.x) { cell.x -= size.x; p0.x -= float(size.x); }
    if (cell.x < 0) { cell.x += size.x; p0.x += float(size.x); }
    if (cell.y >= size.y) { cell.y -= size.y; p0.y -= float(size.y); }
    if (cell.y < 0) { cell.y += size.y; p0.y += float(size.y); }
}
