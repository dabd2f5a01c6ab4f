// @stage normal_map
// @family normal
// @order 10
// @title Normal map
// @doc Tangent-space normal map: N' = TBN * (2 * tex - 1); OpenGL (+Y up) or DirectX (-Y) green channel.
// @cost 1 fetch
// @failure wrong tangent handedness or green convention flips the lighting
// @functions relief_normal_map
// @input map sampler2D required -- normal texture
// @param strength float 1 0 8 -- scales the tangent-space xy
// @param convention enum opengl|directx -- green channel convention
// @call relief_normal_map($in.map, $uv, $tbn, $strength, $convention==directx)
// Normal mapping: N' = TBN * (2 * tex - 1), with the green channel flipped for DirectX-convention maps and
// the tangent-space xy scaled by `strength`. Falls back to the frame's N if the result degenerates.
vec3 relief_normal_map(sampler2D tex, vec2 uv, mat3 TBN, float strength, bool directx) {
    vec3 n = texture(tex, uv).xyz * 2.0 - 1.0;
    if (directx) n.y = -n.y;
    n.xy *= strength;
    return relief_safe_normalize(TBN * n, TBN[2]);
}
