// @stage cone
// @order 110
// @title Cone step mapping (bilinear-safe cones)
// @doc Dummer 2006: step to the boundary of an empty cone with its apex on the surface, with cones baked against
// @doc the bilinear surface (Ban et al. 2024); exact patch intersection near the surface.
// @cost 4 fetches per step; bake: cone map by branch and bound over the max pyramid
// @failure conservative cones take many small steps near the surface; stops short at max_iterations
// @uses stages/cone_step.glsl
// @functions relief_cone
// @param max_iterations int 2048 16 8192 -- bound on steps per pixel
// @bake conemap RELIEF_CONES RELIEF_CONE_WRAP
// @call relief_cone($start, $delta, $tiling, $offset, $max_iterations, $hit_d)
// @bench sweep
// Cone step mapping (Dummer 2006) with cones baked against the bilinear surface (after Ban et al. 2024,
// who show that cones computed on the texel grid are unsafe under bilinear filtering); the cone map and the
// shared steps are in stages/cone_step.glsl. Step: if the ray point lies inside the cone of a corner texel of
// its cell, it may move to that cone's boundary (the cone is empty); the furthest such move among the four
// corners is taken. Where the point is in no corner's cone (near the surface) the ray is intersected exactly
// with the cell's bilinear patch and moves to the next cell. So the trace never passes the first
// intersection; it stops short only at max_iterations (constant bound RELIEF_CONE_ITER_CAP).

vec2 relief_cone(vec2 start, vec2 delta, vec2 tiling, vec2 offset, int max_iterations, out float hit_d) {
    ivec2 size = textureSize(RELIEF_CONES, 0);
    vec2 p0, dp;
    relief_cone_start(start, delta, tiling, offset, size, p0, dp);
    float d = 0.0;
    ivec2 cell = ivec2(floor(p0));
    hit_d = 1.0;
    int cap = clamp(max_iterations, 1, RELIEF_CONE_ITER_CAP);
    for (int it = 0; it < RELIEF_CONE_ITER_CAP; ++it) {
        if (it >= cap) { hit_d = d; break; }
        vec2 p = p0 + d * dp;
        vec3 c[4];
        relief_cone_corners(cell, size, c, false);
        if (it == 0 && relief_cone_enters_on_surface(p, cell, c)) { hit_d = 0.0; break; }
        float best = relief_cone_move(p, 1.0 - d, cell, c, dp);
        if (relief_cone_advance(d, cell, p0, dp, size, c, best, hit_d)) break;
    }
    return start - hit_d * delta;
}
