// Normal mapping: N' = TBN * (2 * tex - 1), with the green channel flipped for DirectX-convention maps and
// the tangent-space xy scaled by `strength`. Falls back to the frame's N if the result degenerates.
vec3 relief_normal_map(sampler2D tex, vec2 uv, mat3 TBN, float strength, bool directx) {
    vec3 n = texture(tex, uv).xyz * 2.0 - 1.0;
    if (directx) n.y = -n.y;
    n.xy *= strength;
    return relief_safe_normalize(TBN * n, TBN[2]);
}
