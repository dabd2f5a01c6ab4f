// Cone step mapping (Dummer 2006) with cones baked against the bilinear surface (after Ban et al. 2024,
// who show that cones computed on the texel grid are unsafe under bilinear filtering). RELIEF_CONES
// (RG32F, texelFetch): per texel t, its height h_t and the ratio r_t (texels across per unit of height)
// of the widest upward cone with its apex on the surface at t that holds no point of the bilinear surface.
// Step: if the ray point lies inside the cone of a corner texel of its cell, it may move to that cone's
// boundary (the cone is empty); the furthest such move among the four corners is taken. Where the point is
// in no corner's cone (near the surface) the ray is intersected exactly with the cell's bilinear patch and
// moves to the next cell. So the trace never passes the first intersection; it stops short only at
// max_iterations (constant bound RELIEF_CONE_ITER_CAP).
// Macros: RELIEF_CONES, RELIEF_CONE_WRAP (0 repeat, 1 clamp, 2 mirror), the renamed functions. Needs
// common/patch.glsl.
#define RELIEF_CONE_ITER_CAP 8192


vec2 relief_cone_texel(ivec2 t, ivec2 size) {
    RELIEF_COUNT_FETCH();
    return texelFetch(RELIEF_CONES, ivec2(relief_wrap_index(t.x, size.x, RELIEF_CONE_WRAP), relief_wrap_index(t.y, size.y, RELIEF_CONE_WRAP)), 0).rg;
}

vec2 relief_cone(vec2 start, vec2 delta, vec2 tiling, vec2 offset, int max_iterations, out float hit_d) {
    ivec2 size = textureSize(RELIEF_CONES, 0);
    vec2 fsize = vec2(size);
    vec2 p0 = (start * tiling + offset) * fsize - 0.5;
    vec2 dp = -(delta * tiling) * fsize;
#if RELIEF_CONE_WRAP == 0
    p0 -= floor(p0 / fsize) * fsize;
#endif
    float d = 0.0;
    ivec2 cell = ivec2(floor(p0));
    hit_d = 1.0;
    int cap = clamp(max_iterations, 1, RELIEF_CONE_ITER_CAP);
    float dp2 = dot(dp, dp);
    for (int it = 0; it < RELIEF_CONE_ITER_CAP; ++it) {
        if (it >= cap) { hit_d = d; break; }
        vec2 p = p0 + d * dp;
        float z = 1.0 - d;
        vec2 c[4];
        c[0] = relief_cone_texel(cell, size);
        c[1] = relief_cone_texel(cell + ivec2(1, 0), size);
        c[2] = relief_cone_texel(cell + ivec2(0, 1), size);
        c[3] = relief_cone_texel(cell + ivec2(1, 1), size);
        // The furthest move that stays inside a corner's cone: |w + s dp| = r (zc - s), w = p - t, zc = z - h_t.
        float best = 0.0;
        for (int k = 0; k < 4; ++k) {
            vec2 t = vec2(cell + ivec2(k & 1, k >> 1));
            float zc = z - c[k].x, r = c[k].y;
            vec2 w = p - t;
            if (zc <= 0.0 || dot(w, w) > r * r * zc * zc) continue;  // not inside this cone
            // f(s) = A s^2 + B s + C <= 0 inside; the move ends at the first s > 0 where f turns positive.
            float A = dp2 - r * r, B = 2.0 * (dot(w, dp) + r * r * zc), C = dot(w, w) - r * r * zc * zc;
            if (C >= 0.0 && B >= 0.0) continue;  // on the boundary and leaving: no move from this cone
            float s = zc;  // at most down to the apex's height
            if (abs(A) < 1e-12) {
                if (B > 0.0) s = min(s, -C / B);
            } else {
                float disc = max(B * B - 4.0 * A * C, 0.0);
                float sq = sqrt(disc);
                float qq = -0.5 * (B + (B >= 0.0 ? sq : -sq));
                float r1 = qq / A, r2 = qq != 0.0 ? C / qq : 1e30;
                float lo = min(r1, r2), hi = max(r1, r2);
                float root = lo > 0.0 ? lo : hi;
                if (root > 0.0) s = min(s, root);
                else if (A > 0.0) s = 0.0;  // an upward parabola with no positive root has left already
            }
            best = max(best, s);
        }
        if (best > 1e-5) {
            d = min(d + best, 1.0);
            if (d >= 1.0) { hit_d = 1.0; break; }
            cell = ivec2(floor(p0 + d * dp));
#if RELIEF_CONE_WRAP == 0
            ivec2 wrapped = ivec2(relief_wrap_index(cell.x, size.x, 0), relief_wrap_index(cell.y, size.y, 0));
            p0 += vec2(wrapped - cell);
            cell = wrapped;
#endif
            continue;
        }
        // No cone holds the point: the cell's bilinear patch, exactly, then the next cell.
        float tx = dp.x > 0.0 ? (float(cell.x + 1) - p0.x) / dp.x : (dp.x < 0.0 ? (float(cell.x) - p0.x) / dp.x : 1e30);
        float ty = dp.y > 0.0 ? (float(cell.y + 1) - p0.y) / dp.y : (dp.y < 0.0 ? (float(cell.y) - p0.y) / dp.y : 1e30);
        float d_exit = clamp(min(tx, ty), d, 1.0);
        float hit = relief_patch_hit(vec4(c[0].x, c[1].x, c[2].x, c[3].x), cell, p0, dp, d, d_exit);
        if (hit >= 0.0) { hit_d = hit; break; }
        if (d_exit >= 1.0) { hit_d = 1.0; break; }
        d = d_exit;
        if (tx <= ty) cell.x += dp.x > 0.0 ? 1 : -1;
        else cell.y += dp.y > 0.0 ? 1 : -1;
#if RELIEF_CONE_WRAP == 0
        relief_fold_period(cell, p0, size);
#endif
    }
    return start - hit_d * delta;
}
