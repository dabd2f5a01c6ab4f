// Tangent frame per fragment (docs/CONVENTIONS.md): T from the interpolated tangent, orthogonalized
// against N; B = w * (N x T) with the handedness sign w in tangent.w (mirrored UVs flip it).
// A degenerate tangent (zero, NaN, parallel to N) falls back to an arbitrary orthonormal frame around N.
mat3 relief_tangent_frame(vec3 N, vec4 tangent) {
    vec3 T = tangent.xyz - N * dot(N, tangent.xyz);
    float len2 = dot(T, T);
    if (len2 > 1e-12) {
        T *= inversesqrt(len2);
    } else {
        vec3 a = abs(N.z) < 0.999 ? vec3(0.0, 0.0, 1.0) : vec3(1.0, 0.0, 0.0);
        T = normalize(cross(a, N));
    }
    float w = tangent.w < 0.0 ? -1.0 : 1.0;
    return mat3(T, w * cross(N, T), N);
}
