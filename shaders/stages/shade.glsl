// Blinn-Phong shading of the perturbed normal in world space, with an ambient term scaled by occlusion and
// the direct light scaled by `shadow` (a parallax stage's self-shadowing).
vec4 relief_shade(vec3 albedo, vec3 N, vec3 L, vec3 V, float ambient, float specular, float shininess, float occlusion,
                  float shadow) {
    float ndl = max(dot(N, L), 0.0) * clamp(shadow, 0.0, 1.0);
    vec3 H = relief_safe_normalize(L + V, N);
    float spec = ndl > 0.0 ? specular * pow(max(dot(N, H), 0.0), shininess) : 0.0;
    vec3 c = albedo * (ambient * occlusion + ndl) + vec3(spec);
    return vec4(c, 1.0);
}
