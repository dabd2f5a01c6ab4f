// @functions relief_cone_texel relief_cone_move relief_cone_cell_exit relief_cone_start relief_cone_corners
// @functions relief_cone_next_cell relief_cone_walk relief_cone_advance relief_cone_enters_on_surface
#define RELIEF_CONE_ITER_CAP 8192

// Shared by `cone` and `relaxed_cone`: the cone map's texels, the furthest move a ray point may make inside
// the (empty, conservative) cone of a corner texel of its cell, and the exact walk of the ray over the cells'
// bilinear patches. RELIEF_CONES (texelFetch): per texel t, .r its height h_t and .g the ratio r_t (texels
// across per unit of height) of the widest upward cone with its apex on the surface at t that holds no point
// of the bilinear surface (see runtime/bake/bake.hpp). Macros: RELIEF_CONES, RELIEF_CONE_WRAP (0 repeat,
// 1 clamp, 2 mirror), the renamed functions. Needs common/patch.glsl.

vec3 relief_cone_texel(ivec2 t, ivec2 size) {
    RELIEF_COUNT_FETCH();
    return texelFetch(RELIEF_CONES, ivec2(relief_wrap_index(t.x, size.x, RELIEF_CONE_WRAP), relief_wrap_index(t.y, size.y, RELIEF_CONE_WRAP)), 0).rgb;
}

// The furthest move s (in d) from ray point p at height z that stays inside the cone of one of the cell's
// corner texels c[k] (.x height, .y ratio); 0 when the point is inside none of them.
float relief_cone_move(vec2 p, float z, ivec2 cell, vec3 c[4], vec2 dp) {
    float dp2 = dot(dp, dp);
    float best = 0.0;
    for (int k = 0; k < 4; ++k) {
        vec2 t = vec2(cell + ivec2(k & 1, k >> 1));
        float zc = z - c[k].x, r = c[k].y;
        vec2 w = p - t;
        if (zc <= 0.0 || dot(w, w) > r * r * zc * zc) continue;  // not inside this cone
        // |w + s dp| = r (zc - s): f(s) = A s^2 + B s + C <= 0 inside; the move ends at the first s > 0 where
        // f turns positive.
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
    // Watertight in float: the move ends a little short of the cone's boundary (where the surface may be), by a
    // relative 2^-16 and RELIEF_PATCH_EPS in depth, so that rounding never carries the ray past it.
    return max(best * (1.0 - 1.0 / 65536.0) - RELIEF_PATCH_EPS, 0.0);
}

// Whether the ray enters on the surface: the cell's bilinear patch at the entry point p (d = 0) reaches the top
// plane. Such a ray's first intersection is its entry, but a corner's cone may still hold p on its boundary (a cone
// as wide as the slope beside a plateau touches the plateau's edge) and move the ray away over the slope; so the
// entry is tested before the first move, from the corners already read.
bool relief_cone_enters_on_surface(vec2 p, ivec2 cell, vec3 c[4]) {
    vec2 f = clamp(p - vec2(cell), 0.0, 1.0);
    return mix(mix(c[0].x, c[1].x, f.x), mix(c[2].x, c[3].x, f.x), f.y) >= 1.0 - RELIEF_PATCH_EPS;
}
// Where the ray leaves `cell` (in d), and which side: x when tx <= ty.
float relief_cone_cell_exit(vec2 p0, vec2 dp, ivec2 cell, out bool along_x) {
    float tx = dp.x > 0.0 ? (float(cell.x + 1) - p0.x) / dp.x : (dp.x < 0.0 ? (float(cell.x) - p0.x) / dp.x : 1e30);
    float ty = dp.y > 0.0 ? (float(cell.y + 1) - p0.y) / dp.y : (dp.y < 0.0 ? (float(cell.y) - p0.y) / dp.y : 1e30);
    along_x = tx <= ty;
    return min(tx, ty);
}

// The ray in texel-centre coordinates: p(d) = p0 + d dp (p0 folded into the first period when repeating).
void relief_cone_start(vec2 start, vec2 delta, vec2 tiling, vec2 offset, ivec2 size, out vec2 p0, out vec2 dp) {
    vec2 fsize = vec2(size);
    p0 = (start * tiling + offset) * fsize - 0.5;
    dp = -(delta * tiling) * fsize;
#if RELIEF_CONE_WRAP == 0
    p0 -= floor(p0 / fsize) * fsize;
#endif
}

// The cell's four corner texels: .x and .y, and .z too when `relaxed`. Away from the map's edge (no wrap) a
// textureGather per channel reads all four corners at once (GLSL 4.00, GLSL ES 3.10); it returns them as
// (i0 j1, i1 j1, i1 j0, i0 j0).
void relief_cone_corners(ivec2 cell, ivec2 size, out vec3 c[4], bool relaxed) {
#if !defined(GL_ES) || __VERSION__ >= 310
    if (all(greaterThanEqual(cell, ivec2(0))) && all(lessThan(cell + 1, size))) {
        vec2 at = vec2(cell + 1) / vec2(size);
        RELIEF_COUNT_FETCH();
        RELIEF_COUNT_FETCH();
        vec4 h = textureGather(RELIEF_CONES, at, 0), r = textureGather(RELIEF_CONES, at, 1), q = vec4(0.0);
        if (relaxed) {
            RELIEF_COUNT_FETCH();
            q = textureGather(RELIEF_CONES, at, 2);
        }
        c[0] = vec3(h.w, r.w, q.w);
        c[1] = vec3(h.z, r.z, q.z);
        c[2] = vec3(h.x, r.x, q.x);
        c[3] = vec3(h.y, r.y, q.y);
        return;
    }
#endif
    c[0] = relief_cone_texel(cell, size);
    c[1] = relief_cone_texel(cell + ivec2(1, 0), size);
    c[2] = relief_cone_texel(cell + ivec2(0, 1), size);
    c[3] = relief_cone_texel(cell + ivec2(1, 1), size);
}

// Into the neighbouring cell the ray enters (repeating maps fold the period back).
void relief_cone_next_cell(inout ivec2 cell, inout vec2 p0, vec2 dp, ivec2 size, bool along_x) {
    if (along_x) cell.x += dp.x > 0.0 ? 1 : -1;
    else cell.y += dp.y > 0.0 ? 1 : -1;
#if RELIEF_CONE_WRAP == 0
    relief_fold_period(cell, p0, size);
#endif
}

// The first intersection of the ray with the bilinear patches on [d, d_end], walking cell by cell from `cell`
// (at most `budget` cells); -1 if there is none.
float relief_cone_walk(vec2 p0, vec2 dp, float d, float d_end, ivec2 cell, ivec2 size, int budget) {
    for (int k = 0; k < RELIEF_CONE_ITER_CAP; ++k) {
        if (k >= budget) break;
        vec3 c[4];
        relief_cone_corners(cell, size, c, false);
        bool along_x;
        float d_exit = clamp(relief_cone_cell_exit(p0, dp, cell, along_x), d, d_end);
        float hit = relief_patch_hit(vec4(c[0].x, c[1].x, c[2].x, c[3].x), cell, p0, dp, d, d_exit);
        if (hit >= 0.0) return hit;
        if (d_exit >= d_end) return -1.0;
        d = d_exit;
        relief_cone_next_cell(cell, p0, dp, size, along_x);
    }
    return -1.0;
}

// One step of the conservative trace from d: the move `best` inside a corner's cone, or where no cone holds
// the point, the cell's bilinear patch exactly and then the next cell. True when the trace is over (hit_d set).
bool relief_cone_advance(inout float d, inout ivec2 cell, inout vec2 p0, vec2 dp, ivec2 size, vec3 c[4], float best,
                         inout float hit_d) {
    if (best > 1e-5) {
        d = min(d + best, 1.0);
        if (d >= 1.0) { hit_d = 1.0; return true; }
        cell = ivec2(floor(p0 + d * dp));
#if RELIEF_CONE_WRAP == 0
        ivec2 wrapped = ivec2(relief_wrap_index(cell.x, size.x, 0), relief_wrap_index(cell.y, size.y, 0));
        p0 += vec2(wrapped - cell);
        cell = wrapped;
#endif
        return false;
    }
    bool along_x;
    float d_exit = clamp(relief_cone_cell_exit(p0, dp, cell, along_x), d, 1.0);
    float hit = relief_patch_hit(vec4(c[0].x, c[1].x, c[2].x, c[3].x), cell, p0, dp, d, d_exit);
    if (hit >= 0.0) { hit_d = hit; return true; }
    if (d_exit >= 1.0) { hit_d = 1.0; return true; }
    d = d_exit;
    relief_cone_next_cell(cell, p0, dp, size, along_x);
    return false;
}
