// @stage sphere
// @order 100
// @title Sphere tracing (3D distance texture)
// @doc Donnelly 2005: jump through empty space by the distance stored in a 3D texture of cells x height slices
// @doc (Chebyshev distance in voxels, so the texture space's anisotropy is the metric), intersecting the bilinear
// @doc patch exactly in voxels the relief reaches into.
// @cost 1 3D fetch per jump + 4 per voxel the relief reaches into; bake: W x H x slices voxels
// @failure memory W*H*slices; many small jumps where the ray skims the surface; stops short at max_iterations
// @functions relief_sph_texel relief_sph_distance relief_sphere
// @param slices int 32 4 256 structural -- height slices of the distance texture (its depth resolution)
// @param max_iterations int 2048 16 8192 -- bound on jumps per pixel
// @bake distance3d RELIEF_DISTANCE RELIEF_SPH_WRAP
// @define RELIEF_SPH_SLICES $slices
// @call relief_sphere($start, $delta, $tiling, $offset, $max_iterations, $hit_d)
// @bench full sweep slices=16
// @bench quick
// @bench full slices=64
// Sphere tracing through a 3D distance texture (Donnelly, GPU Gems 2 ch. 8), safe against the bilinear
// surface. RELIEF_DISTANCE (sampler3D, read with texelFetch; baked by runtime/bake) holds, for each voxel of
// W x H cells (between texel centres) x S height slices, the distance in voxels to the nearest voxel that the
// relief reaches into (a cell whose bilinear maximum is at or above the slice's bottom): Chebyshev distance
// in voxel indices, so the texture space's anisotropy (texels across, slices up) is part of the metric.
// From a free voxel at distance D the ray may cross the box of voxels within D - 1 of it; in a voxel the
// relief reaches into, the ray is intersected exactly with the cell's bilinear patch and, if it misses, moves
// one voxel on. So the trace never passes the first intersection; it stops short only at max_iterations.
// Two forms of the texture (RELIEF_DISTANCE_PACKED): R32F, W x H x (S + 1) texels, the last layer the texel
// heights (the export, and the renderer); or 8 bits per voxel (the renderer past 512 MiB), RGBA8 W x H x (S/4 + 1),
// slice k's distance in channel k % 4 of layer k / 4 and in the last layer the bytes of each texel height's
// float, so that the heights stay exact.
// Macros: RELIEF_DISTANCE, RELIEF_DISTANCE_PACKED (0 or 1), RELIEF_SPH_WRAP (0 repeat, 1 clamp, 2 mirror),
// RELIEF_SPH_SLICES (S), the renamed functions. Needs common/patch.glsl.
#define RELIEF_SPH_ITER_CAP 8192


// Mapped height of texel t (wrapped), from the distance texture's texel layer.
float relief_sph_texel(ivec2 t, ivec3 size) {
    RELIEF_COUNT_FETCH();
    ivec2 w = ivec2(relief_wrap_index(t.x, size.x, RELIEF_SPH_WRAP), relief_wrap_index(t.y, size.y, RELIEF_SPH_WRAP));
#if RELIEF_DISTANCE_PACKED
    uvec4 b = uvec4(texelFetch(RELIEF_DISTANCE, ivec3(w, (size.z + 3) / 4), 0) * 255.0 + 0.5);
    return uintBitsToFloat(b.x | (b.y << 8) | (b.z << 16) | (b.w << 24));
#else
    return texelFetch(RELIEF_DISTANCE, ivec3(w, size.z), 0).r;
#endif
}

// The distance stored for voxel v (inside the map, 0 <= v.z < S).
int relief_sph_distance(ivec3 v) {
    RELIEF_COUNT_FETCH();
#if RELIEF_DISTANCE_PACKED
    return int(texelFetch(RELIEF_DISTANCE, ivec3(v.xy, v.z >> 2), 0)[v.z & 3] * 255.0 + 0.5);
#else
    return int(texelFetch(RELIEF_DISTANCE, v, 0).r + 0.5);
#endif
}

vec2 relief_sphere(vec2 start, vec2 delta, vec2 tiling, vec2 offset, int max_iterations, out float hit_d) {
    ivec3 size = ivec3(textureSize(RELIEF_DISTANCE, 0).xy, max(RELIEF_SPH_SLICES, 1));
    vec2 fsize = vec2(size.xy);
    float S = float(size.z);
    vec2 p0 = (start * tiling + offset) * fsize - 0.5;
    vec2 dp = -(delta * tiling) * fsize;
#if RELIEF_SPH_WRAP == 0
    p0 -= floor(p0 / fsize) * fsize;
#endif
    // Voxel coordinates: (x, y) = p, z = (1 - d) * S; the ray goes down in z as d grows.
    ivec3 v = ivec3(ivec2(floor(p0)), size.z - 1);
    float d = 0.0;
    hit_d = 1.0;
    int cap = clamp(max_iterations, 1, RELIEF_SPH_ITER_CAP);
    for (int it = 0; it < RELIEF_SPH_ITER_CAP; ++it) {
        if (it >= cap) { hit_d = d; break; }
        bool inside = all(greaterThanEqual(v.xy, ivec2(0))) && all(lessThan(v.xy, size.xy));
        int D = 0;  // outside the map (clamp, mirror): test every voxel's patch, one voxel at a time
        if (inside) D = relief_sph_distance(ivec3(v.xy, clamp(v.z, 0, size.z - 1)));
        int r = max(D, 1) - 1;  // the free box: voxels within r of v
        ivec3 lo = v - ivec3(r), hi = v + ivec3(r + 1);
        float tx = dp.x > 0.0 ? (float(hi.x) - p0.x) / dp.x : (dp.x < 0.0 ? (float(lo.x) - p0.x) / dp.x : 1e30);
        float ty = dp.y > 0.0 ? (float(hi.y) - p0.y) / dp.y : (dp.y < 0.0 ? (float(lo.y) - p0.y) / dp.y : 1e30);
        float tz = 1.0 - float(lo.z) / S;  // z(d) = (1 - d) S reaches the box's floor
        float d_exit = clamp(min(min(tx, ty), tz), d, 1.0);
        if (D == 0) {
            // The relief reaches into this voxel: intersect the cell's bilinear patch inside it.
            vec4 h = vec4(relief_sph_texel(v.xy, size), relief_sph_texel(v.xy + ivec2(1, 0), size),
                          relief_sph_texel(v.xy + ivec2(0, 1), size), relief_sph_texel(v.xy + ivec2(1, 1), size));
            float hit = relief_patch_hit(h, v.xy, p0, dp, d, d_exit);
            if (hit >= 0.0) { hit_d = hit; break; }
        }
        if (d_exit >= 1.0) { hit_d = 1.0; break; }
        // Leave the box across its exit face; the other coordinates come from the position, kept in the box.
        d = d_exit;
        vec3 P = vec3(p0 + d * dp, (1.0 - d) * S);
        ivec3 nv = clamp(ivec3(floor(P)), lo, hi - 1);
        if (tz <= tx && tz <= ty) nv.z = lo.z - 1;
        else if (tx <= ty) nv.x = dp.x > 0.0 ? hi.x : lo.x - 1;
        else nv.y = dp.y > 0.0 ? hi.y : lo.y - 1;
        v = nv;
        if (v.z < 0) { hit_d = 1.0; break; }  // below the floor: h >= 0 everywhere, so d = 1 is the hit
#if RELIEF_SPH_WRAP == 0
        ivec2 folded = v.xy;
        relief_fold_period(folded, p0, size.xy);
        v.xy = folded;
#endif
    }
    return start - hit_d * delta;
}
