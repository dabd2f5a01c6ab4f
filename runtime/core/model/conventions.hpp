// The conventions every part of Relief shares (docs/CONVENTIONS.md), in one place: the stages' GLSL
// (shaders/common/math.glsl), the CPU references and the ground truth (truth/), the renderer's camera, the bench,
// the fit, the editor's compare mode and the export's reference scene all read them from here. A test ties the
// GLSL #defines to these constants (ConventionsTest in tests/test_ground_truth.cpp).
#pragma once
#include <cmath>
#include <glm/glm.hpp>

namespace relief {

// Hard cap on every loop of a built-in stage: step counts are clamped to [1, kStepCap] (RELIEF_STEP_CAP).
constexpr int kStepCap = 256;
// The smallest |V.z| a ray is traced with: grazing rays are clamped to it, so their length stays finite
// (RELIEF_MIN_VZ).
constexpr double kMinVz = 1e-4;

// The unit vector toward the eye at `theta_deg` from the surface normal (+z) and azimuth `phi_deg` from +x
// toward +y: the tangent-space view vector V of a plane seen from that direction, and the direction from the
// camera's target to its eye (gl::Camera, the export's reference scene).
inline glm::dvec3 view_vector(double theta_deg, double phi_deg) {
  double t = theta_deg * M_PI / 180.0, p = phi_deg * M_PI / 180.0;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

// Where a polygon at `reference` (height units; 1 = the top surface) has its rays enter the top surface,
// relative to the polygon's uv: (1 - reference) * depth * V.xy / V.z, as the stages' setup (stages/trace.glsl)
// computes it.
inline glm::dvec2 entry_shift(glm::dvec3 V, double depth, double reference) {
  return (1.0 - reference) * depth * glm::dvec2(V.x, V.y) / std::max(V.z, kMinVz);
}

}  // namespace relief
