// @stage pyramidal
// @order 90
// @title Pyramidal displacement tracing (maximum pyramid)
// @doc Oh 2006 / Tevs 2008 / Drobot 2009: descend a max pyramid of the bilinear cells, skipping nodes the ray
// @doc passes over, and intersect the bilinear patch exactly at the finest level.
// @cost O(log N) node fetches in open space, + 4 per finest cell visited; bake: max pyramid, O(N^2)
// @failure rays skimming the surface at grazing angles visit many cells (slow); stops short at max_iterations
// @functions relief_pyr_texel relief_pyr_patch relief_pyr_stretch relief_pyramidal
// @param max_iterations int 2048 16 8192 -- bound on node visits per pixel
// @param tolerance_px float 0 0 4 literal_at=0 -- screen pixels the hit may be off by (0: exact, compiled in without the bound's code): a node the ray is shown to cross within twice this many pixels ends the walk
// @bake maxpyramid RELIEF_PYRAMID RELIEF_PYR_WRAP
// @call relief_pyramidal($start, $delta, $tiling, $offset, $max_iterations, $tolerance_px, $dx, $dy, $hit_d)
// @bench sweep
// @fit
// @fit tolerance_px=0.25
// @fit tolerance_px=0.5
// Pyramidal displacement tracing over a maximum pyramid (Oh et al. 2006; Tevs et al. 2008 "maximum
// mipmaps"; Drobot 2009 quadtree displacement mapping), exact against the bilinear surface the sampler
// returns: at the finest level the ray is intersected with the bilinear patch of the cell in closed form.
//
// RELIEF_PYRAMID (RG32F, read with texelFetch; baked by runtime/bake): row 0 = (W, H, levels); rows 1..H
// the mapped texel heights; then level L: ceil(W / 2^L) x ceil(H / 2^L) nodes, each the maximum (R) and the
// minimum (G) of the bilinear cells it covers (cell (i, j) spans the texel centres i..i+1, j..j+1). Levels halve with ceil,
// so a node never straddles the map's edge: non-power-of-two sizes need no padding.
// Coordinates: p = st * size - 0.5 (texel centres at integers), st = uv * tiling + offset.
// The walk carries integer cell coordinates and steps them (never re-derives the cell of a position on a
// boundary); repeat maps fold every cell into the map's period, the first one included, so their walk never
// leaves the map and its outside walk is not compiled; clamp and mirror maps walk cell by cell outside the map.
// Cost: O(log N) node visits in open space, more for rays skimming the surface; the loop stops at
// max_iterations (constant bound RELIEF_PYR_ITER_CAP) and then returns the depth reached, which is never
// past the first intersection.
// Footprint bound (tolerance_px > 0; docs/CONVENTIONS.md, "The footprint bound"): where the ray meets a coarse
// node whose stretch of ray spans at most 2 tolerance_px screen pixels (through the entry uv's derivatives, the
// pixel's uv Jacobian J) and the ray goes below the node's minimum before it leaves it, the first crossing lies in
// that stretch: the walk returns its midpoint's uv, within tolerance_px pixels of the exact hit, with hit_d the
// surface's depth there (on the surface, for a shadow ray or a depth offset), and saves the descent. Otherwise it descends as the exact trace does; tolerance_px = 0, or a pixel without derivatives
// (a vertex stage, det J = 0), traces exactly. Trace mode's grid gives its rays a plane's footprint (math.glsl).
// Macros: RELIEF_PYRAMID, RELIEF_PYR_WRAP (0 repeat, 1 clamp, 2 mirror), the renamed functions. Needs
// common/patch.glsl.
#define RELIEF_PYR_MAX_LEVELS 16
#define RELIEF_PYR_ITER_CAP 8192
// textureGather (one instruction for a patch's four corners) needs GLSL 4.00 or GLSL ES 3.10.
#if !defined(GL_ES) || __VERSION__ >= 310
#define RELIEF_PYR_GATHER 1
#endif


float relief_pyr_texel(ivec2 t, ivec2 size) {
    RELIEF_COUNT_FETCH();
    return texelFetch(RELIEF_PYRAMID, ivec2(relief_wrap_index(t.x, size.x, RELIEF_PYR_WRAP), 1 + relief_wrap_index(t.y, size.y, RELIEF_PYR_WRAP)), 0).r;
}

// The corner heights (h00, h10, h01, h11) of cell c's bilinear patch.
vec4 relief_pyr_patch(ivec2 c, ivec2 size) {
#ifdef RELIEF_PYR_GATHER
#if RELIEF_PYR_WRAP == 0
    if (all(lessThan(c + 1, size))) {  // the walk keeps c in the period: c >= 0
#else
    if (all(greaterThanEqual(c, ivec2(0))) && all(lessThan(c + 1, size))) {
#endif
        // No wrap needed: the four texels are rows 1 + c.y, 2 + c.y, columns c.x, c.x + 1 of the image, and
        // the gather at their shared corner returns them as (01, 11, 10, 00).
        RELIEF_COUNT_FETCH();
        vec4 g = textureGather(RELIEF_PYRAMID, vec2(float(c.x + 1), float(c.y + 2)) / vec2(textureSize(RELIEF_PYRAMID, 0)), 0);
        return g.wzxy;
    }
#endif
    return vec4(relief_pyr_texel(c, size), relief_pyr_texel(c + ivec2(1, 0), size),
                relief_pyr_texel(c + ivec2(0, 1), size), relief_pyr_texel(c + ivec2(1, 1), size));
}

// The ray's stretch in depth fraction d that spans 2 tolerance_px screen pixels: |J^-1 delta| pixels per unit of d,
// with J = [dx dy] the entry uv's derivatives; 0 (no early end) for tolerance 0 or a singular J.
float relief_pyr_stretch(vec2 delta, float tolerance_px, vec2 dx, vec2 dy) {
    float det = dx.x * dy.y - dx.y * dy.x;
    if (!(tolerance_px > 0.0) || !(abs(det) > 0.0)) return 0.0;
    float w = length(vec2(dy.y * delta.x - dy.x * delta.y, dx.x * delta.y - dx.y * delta.x));  // |adj(J) delta|
    return w > 0.0 ? 2.0 * tolerance_px * abs(det) / w : 1e30;  // a ray seen end-on spans no pixels
}

vec2 relief_pyramidal(vec2 start, vec2 delta, vec2 tiling, vec2 offset, int max_iterations, float tolerance_px, vec2 dx, vec2 dy,
                      out float hit_d) {
    ivec2 size = max(ivec2(int(texelFetch(RELIEF_PYRAMID, ivec2(0, 0), 0).r), int(texelFetch(RELIEF_PYRAMID, ivec2(1, 0), 0).r)), ivec2(1));
    int levels = clamp(int(texelFetch(RELIEF_PYRAMID, ivec2(2, 0), 0).r), 1, RELIEF_PYR_MAX_LEVELS);
    vec2 fsize = vec2(size);
    vec2 p0 = (start * tiling + offset) * fsize - 0.5;
    vec2 dp = -(delta * tiling) * fsize;
#if RELIEF_PYR_WRAP == 0
    p0 -= floor(p0 / fsize) * fsize;  // the period holding the entry point
#endif
    // The ray's whole path spans |dp| cells: a node of 2^top cells or more holds it with at most one
    // neighbour, so the walk never needs a coarser level (any level bounds the surface: this only saves
    // the descent from the pyramid's top for steep rays).
    float span = max(abs(dp.x), abs(dp.y));
    int top = clamp(span < 1.0 ? 0 : int(ceil(log2(span + 1.0))), 0, levels - 1);
    ivec2 cell = ivec2(floor(p0));
#if RELIEF_PYR_WRAP == 0
    relief_fold_period(cell, p0, size);  // float can round the folded p0 onto the period's edge: one cell off
#endif
    int L = top;
    // Level L's first image row: 1 + H + the rows of levels 0 .. L-1 (ceil-halved heights), kept as L moves.
    int rowL = 1 + size.y;
    for (int l = 0; l < RELIEF_PYR_MAX_LEVELS; ++l) {
        if (l >= L) break;
        rowL += (size.y + (1 << l) - 1) >> l;
    }
    float d = 0.0;
    hit_d = 1.0;
    // The node test's float margin (docs/CONVENTIONS.md section 8): the height margin, and the across margin for
    // the largest coordinate on the ray's path at a slope of one per texel. One value per ray.
    float node_margin = RELIEF_PATCH_EPS + RELIEF_RAY_EPS * (1.0 + max(abs(p0.x) + abs(dp.x), abs(p0.y) + abs(dp.y)));
    int cap = clamp(max_iterations, 1, RELIEF_PYR_ITER_CAP);
    float d_uv = -1.0;  // where an early end took the hit's uv (hit_d is then the surface's depth there)
    float stretch = relief_pyr_stretch(delta, tolerance_px, RELIEF_FOOTPRINT_DX(dx), RELIEF_FOOTPRINT_DY(dy));
    for (int it = 0; it < RELIEF_PYR_ITER_CAP; ++it) {
        if (it >= cap) { hit_d = d; break; }  // the bound: stop short, never past the first hit
#if RELIEF_PYR_WRAP == 0
        const bool inside = true;  // every step folds the cell back into the period: no outside walk compiled
#else
        bool inside = all(greaterThanEqual(cell, ivec2(0))) && all(lessThan(cell, size));
        if (!inside) { L = 0; rowL = 1 + size.y; }
#endif
        ivec2 node = cell >> L;
        ivec2 lo = node << L;
        ivec2 hi = inside ? min((node + 1) << L, size) : cell + 1;
        // Where the ray leaves [lo, hi) (texel-centre coordinates), as a depth fraction.
        float tx = dp.x > 0.0 ? (float(hi.x) - p0.x) / dp.x : (dp.x < 0.0 ? (float(lo.x) - p0.x) / dp.x : 1e30);
        float ty = dp.y > 0.0 ? (float(hi.y) - p0.y) / dp.y : (dp.y < 0.0 ? (float(lo.y) - p0.y) / dp.y : 1e30);
        float d_exit = clamp(min(tx, ty), d, 1.0);
        if (inside && L > 0) {
            RELIEF_COUNT_FETCH();
            vec2 extremes = texelFetch(RELIEF_PYRAMID, ivec2(node.x, rowL + node.y), 0).rg;
            float bound = extremes.x;
            // The ray is at the node's maximum height here; the node is passed over only where the ray stays
            // above it by node_margin (watertight in float: a rounded exit never skips a node it touches).
            float d_b = 1.0 - bound;
            if (!(d_b >= d_exit + node_margin && d_exit < 1.0)) {
                // The footprint bound: the ray has not crossed the surface where it meets the node (d_in), and from
                // d_lo on it is below the node's minimum (G), so below the surface while still over the node: if
                // that is before it leaves (d_exit), the first crossing is in [d_in, d_lo]. Free: the same fetch
                // holds both extremes.
                float d_in = max(d, min(d_b, d_exit));
                float d_lo = max(d_in, 1.0 - extremes.y + node_margin);
                if (stretch > 0.0 && d_lo <= d_exit && d_lo - d_in <= stretch) {
                    // The hit: the stretch's middle, and the surface's depth under it (one patch read), so that
                    // what follows the trace (a shadow ray from the hit, a depth offset) starts on the surface.
                    d_uv = 0.5 * (d_in + d_lo);
                    vec2 pm = p0 + d_uv * dp;
                    ivec2 cm = clamp(ivec2(floor(pm)), lo, hi - 1);
                    vec4 hm = relief_pyr_patch(cm, size);
                    vec2 fm = clamp(pm - vec2(cm), 0.0, 1.0);
                    hit_d = clamp(1.0 - mix(mix(hm.x, hm.y, fm.x), mix(hm.z, hm.w, fm.x), fm.y), 0.0, 1.0);
                    break;
                }
                // Descend to the child holding p(d). If the ray is already below the bound where it entered,
                // the carried cell is the right one (re-deriving it from a boundary point could pick the cell
                // just left and stall); otherwise move down to where the ray meets the bound, at most to the
                // node's exit (with the margin the bound can lie just past it).
                if (d_b > d) {
                    d = min(d_b, d_exit);
                    cell = clamp(ivec2(floor(p0 + d * dp)), lo, hi - 1);
                }
                L -= 1;
                rowL -= (size.y + (1 << L) - 1) >> L;
                continue;
            }
        } else {
            // The bilinear patch of `cell`, exactly.
            float hit = relief_patch_hit(relief_pyr_patch(cell, size), cell, p0, dp, d, d_exit);
            if (hit >= 0.0) { hit_d = hit; break; }
            if (d_exit >= 1.0) { hit_d = 1.0; break; }
        }
        // Step to the neighbouring node across the exit face, and look one level up only if that leaves the
        // parent. Staying at a level is always safe (every level bounds the surface); within the parent,
        // going up could only skip what this level skips too, or descend again.
        ivec2 parent = cell >> (L + 1);
        d = d_exit;
        if (tx <= ty) {
            cell.x = dp.x > 0.0 ? hi.x : lo.x - 1;
            cell.y = clamp(int(floor(p0.y + d * dp.y)), lo.y, hi.y - 1);
        } else {
            cell.y = dp.y > 0.0 ? hi.y : lo.y - 1;
            cell.x = clamp(int(floor(p0.x + d * dp.x)), lo.x, hi.x - 1);
        }
#if RELIEF_PYR_WRAP == 0
        relief_fold_period(cell, p0, size);
#endif
        if (L < top && (cell >> (L + 1)) != parent) {
            rowL += (size.y + (1 << L) - 1) >> L;
            L += 1;
        }
    }
    return start - (d_uv >= 0.0 ? d_uv : hit_d) * delta;
}
