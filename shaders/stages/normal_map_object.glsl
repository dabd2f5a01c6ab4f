// Object-space normal mapping: the texel is the normal in the mesh's model space, N_os = 2 * tex - 1, taken to
// world space by the normal matrix. No tangent frame: valid only where every texel belongs to one place on the
// mesh (no repeated or mirrored uvs) and the mesh does not deform (docs/FRAMES.md). `strength` blends from the
// geometric normal N (0) to the map's (1). Falls back to N if the result degenerates.
vec3 relief_normal_map_object(sampler2D tex, vec2 uv, mat3 normal_matrix, vec3 N, float strength) {
    vec3 n = relief_safe_normalize(normal_matrix * (texture(tex, uv).xyz * 2.0 - 1.0), N);
    return relief_safe_normalize(mix(N, n, clamp(strength, 0.0, 1.0)), N);
}
