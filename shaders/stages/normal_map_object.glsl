// @stage normal_map_object
// @family normal
// @order 20
// @title Object-space normal map
// @doc Object-space (model-space) normal map: N' = normalize(normal_matrix * (2 * tex - 1)); no tangent frame.
// @doc Breaks on repeated or mirrored uvs and on deforming meshes (docs/FRAMES.md).
// @cost 1 fetch
// @failure repeated, mirrored or overlapping uvs and deforming meshes: the stored normal belongs elsewhere
// @functions relief_normal_map_object
// @input map sampler2D required -- object-space normal texture
// @param strength float 1 0 1 -- blends from the geometric normal (0) to the map's (1)
// @call relief_normal_map_object($in.map, $uv, $normal_matrix, $geometric_normal, $strength)
// Object-space normal mapping: the texel is the normal in the mesh's model space, N_os = 2 * tex - 1, taken to
// world space by the normal matrix. No tangent frame: valid only where every texel belongs to one place on the
// mesh (no repeated or mirrored uvs) and the mesh does not deform (docs/FRAMES.md). `strength` blends from the
// geometric normal N (0) to the map's (1). Falls back to N if the result degenerates.
vec3 relief_normal_map_object(sampler2D tex, vec2 uv, mat3 normal_matrix, vec3 N, float strength) {
    vec3 n = relief_safe_normalize(normal_matrix * (texture(tex, uv).xyz * 2.0 - 1.0), N);
    return relief_safe_normalize(mix(N, n, clamp(strength, 0.0, 1.0)), N);
}
