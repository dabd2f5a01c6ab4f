// @functions relief_hit_depth
// Depth-offset option of the parallax stages (pixel depth offset).
// Window depth of the hit: the hit lies (d - (1 - reference)) * depth / V.z uv units behind the polygon
// along the view ray; world units per uv unit come from the screen-space derivatives (taken in main).
// RELIEF_DEPTH_ZERO_TO_ONE (declared by the generator): the host's clip-space depth is [0, 1], not GL's [-1, 1].
float relief_hit_depth(vec3 pos_ws, vec3 V_ws, float V_z, float d, float depth, float reference,
                       float world_per_uv, mat4 view_proj) {
    float s = (d - (1.0 - reference)) * depth / max(V_z, RELIEF_MIN_VZ) * world_per_uv;
    vec4 clip = view_proj * vec4(pos_ws - V_ws * s, 1.0);
    float ndc_z = clip.z / (abs(clip.w) > 1e-20 ? clip.w : 1e-20);
    return clamp(RELIEF_DEPTH_ZERO_TO_ONE ? ndc_z : ndc_z * 0.5 + 0.5, 0.0, 1.0);
}
