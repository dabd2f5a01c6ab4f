// @stage relaxed_cone
// @order 120
// @title Relaxed cone stepping (exact)
// @doc Policarpo and Oliveira 2007: near the surface, jump to the boundary of a relaxed cone (whose apex rays
// @doc enter the surface at most once) and, if the jump crossed the surface, find the first crossing in it
// @doc exactly; otherwise take the conservative cone move. Cones baked against the bilinear surface.
// @cost 4 fetches per step, 8 when a relaxed jump is tried, 4 per cell of the final jump; bake: cone map plus
// @cost relaxed ratios (8 directions, a sample per texel, up to 16 texels)
// @failure a relaxed jump that lands above the surface is wasted (4 fetches); stops short at max_iterations
// @uses stages/cone_step.glsl
// @functions relief_cone_height relief_relaxed_cone
// @param max_iterations int 2048 16 8192 -- bound on steps per pixel
// @param refine enum exact|binary -- the crossing inside a relaxed jump: exact (patch walk, never a later crossing) or binary (bisections then the patch: cheaper, may settle on a later crossing)
// @param refine_steps int 6 1 32 -- bisections when refine = binary
// @bake relaxedcone RELIEF_CONES RELIEF_CONE_WRAP
// @define RELIEF_RCONE_BINARY $refine
// @define RELIEF_RCONE_REFINE_STEPS $refine_steps if refine=binary
// @call relief_relaxed_cone($start, $delta, $tiling, $offset, $max_iterations, $hit_d)
// @bench sweep
// @bench full refine=binary refine_steps=6
// Relaxed cone stepping (Policarpo and Oliveira, GPU Gems 3 ch. 18) made exact. RELIEF_CONES (RGB32F)
// holds, beside the height and the conservative ratio, in .b the relaxed ratio: the widest cone whose apex
// rays each enter the surface at most once on their way down to the apex, found on the bilinear surface
// (runtime/bake/bake.hpp). Near the surface, where conservative cones only allow small moves, the ray
// tries a relaxed jump: from its point p, straight above the surface point under it, to the boundary of the
// relaxed cone with its apex there. If the surface at the jump's end is above the ray, the surface was
// crossed in the jump, and the first crossing in it is found exactly by walking its cells' bilinear patches
// (refine = exact), or, as the original method does, by RELIEF_RCONE_REFINE_STEPS bisections and then the
// exact patch in the last interval (refine = binary: cheaper, but where a jump crossed the surface more than
// once the bisection can settle on a later crossing). If the jump's end is above the surface, the jump is
// discarded (it may have passed over a thin feature) and the conservative move is taken. With refine = exact
// every move taken is safe, whatever the relaxed cones say: the trace never passes the first intersection,
// and stops short of it only at max_iterations (RELIEF_CONE_ITER_CAP).

// The bilinear surface at p (texel-centre coordinates), from four texels.
float relief_cone_height(vec2 p, ivec2 size) {
    ivec2 c = ivec2(floor(p));
    vec2 g = p - vec2(c);
    float h00 = relief_cone_texel(c, size).x, h10 = relief_cone_texel(c + ivec2(1, 0), size).x;
    float h01 = relief_cone_texel(c + ivec2(0, 1), size).x, h11 = relief_cone_texel(c + ivec2(1, 1), size).x;
    return mix(mix(h00, h10, g.x), mix(h01, h11, g.x), g.y);
}

vec2 relief_relaxed_cone(vec2 start, vec2 delta, vec2 tiling, vec2 offset, int max_iterations, out float hit_d) {
    ivec2 size = textureSize(RELIEF_CONES, 0);
    vec2 p0, dp;
    relief_cone_start(start, delta, tiling, offset, size, p0, dp);
    float len = length(dp);
    float d = 0.0;
    ivec2 cell = ivec2(floor(p0));
    hit_d = 1.0;
    int cap = clamp(max_iterations, 1, RELIEF_CONE_ITER_CAP);
    int next_try = 0;  // after a jump that found no crossing, the next few steps do not try again
    for (int it = 0; it < RELIEF_CONE_ITER_CAP; ++it) {
        if (it >= cap) { hit_d = d; break; }
        vec2 p = p0 + d * dp;
        float z = 1.0 - d;
        vec3 c[4];
        relief_cone_corners(cell, size, c, true);
        if (it == 0 && relief_cone_enters_on_surface(p, cell, c)) { hit_d = 0.0; break; }
        float best = relief_cone_move(p, z, cell, c, dp);
        if (best * max(len, 1.0) < 1.0 && it >= next_try) {
            // Less than a texel of progress: try the relaxed jump.
            vec2 f = clamp(p - vec2(cell), 0.0, 1.0);
            float hp = mix(mix(c[0].x, c[1].x, f.x), mix(c[2].x, c[3].x, f.x), f.y);
            float rr = min(min(c[0].z, c[1].z), min(c[2].z, c[3].z));
            float zeta = z - hp;
            if (zeta > 0.0) {
                float dq = min(d + rr * zeta / (len + rr), 1.0);
                next_try = it + 4;
                if (dq > d + best && 1.0 - dq <= relief_cone_height(p0 + dq * dp, size)) {
#if RELIEF_RCONE_BINARY
                    float a = d, b = dq;
                    int n = clamp(RELIEF_RCONE_REFINE_STEPS, 1, 32);
                    for (int k = 0; k < 32; ++k) {
                        if (k >= n) break;
                        float m = 0.5 * (a + b);
                        if (1.0 - m <= relief_cone_height(p0 + m * dp, size)) b = m;
                        else a = m;
                    }
                    float hit = relief_cone_walk(p0, dp, a, b, ivec2(floor(p0 + a * dp)), size, 4);
                    hit_d = hit >= 0.0 ? hit : b;
                    break;
#else
                    float hit = relief_cone_walk(p0, dp, d, dq, cell, size, cap - it);
                    if (hit >= 0.0) { hit_d = hit; break; }
#endif
                }
            }
        }
        if (relief_cone_advance(d, cell, p0, dp, size, c, best, hit_d)) break;
    }
    return start - hit_d * delta;
}
