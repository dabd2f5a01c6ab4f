// The scene `relief render` draws with its defaults: the renderer's camera and options (gl/renderer.hpp) start from
// these numbers, and the export writes them into every package's manifest as the reference scene a host reproduces
// (docs/EXPORT.md). One place, so the two cannot drift apart.
#pragma once
#include <glm/glm.hpp>
#include <glm/gtc/matrix_transform.hpp>

#include "core/model/conventions.hpp"

namespace relief {

struct ReferenceScene {
  static constexpr int kWidth = 1024, kHeight = 768, kSamples = 4;
  static constexpr float kViewAngle = 60.0f, kAzimuth = -90.0f;  // azimuth -90: looking along +v, textures upright
  static constexpr float kDistance = 2.3f, kFov = 45.0f, kNear = 0.05f, kFar = 50.0f;
  static glm::vec3 light_dir() { return glm::normalize(glm::vec3(-0.55f, -0.45f, 0.7f)); }  // toward the light, world space
  static glm::vec3 background_color() { return {0.09f, 0.09f, 0.11f}; }
  // A camera orbiting `target` at `distance`, from its view angle and azimuth (view_vector), and its projection.
  static glm::vec3 orbit_eye(float view_angle, float azimuth, float distance, glm::vec3 target = glm::vec3(0.0f)) {
    return target + distance * glm::vec3(view_vector(view_angle, azimuth));
  }
  static glm::mat4 perspective(float fov_deg, float aspect) { return glm::perspective(glm::radians(fov_deg), aspect, kNear, kFar); }

  // The scene as numbers (what the export's manifest states).
  int width = kWidth, height = kHeight, samples = kSamples;
  float view_angle = kViewAngle, azimuth = kAzimuth, distance = kDistance, fov = kFov, near = kNear, far = kFar;
  glm::vec3 light = light_dir();
  glm::vec3 background = background_color();
  glm::vec3 eye() const { return orbit_eye(view_angle, azimuth, distance); }
  glm::mat4 view() const { return glm::lookAt(eye(), glm::vec3(0.0f), glm::vec3(0, 0, 1)); }
  glm::mat4 projection() const { return glm::perspective(glm::radians(fov), float(width) / float(height), near, far); }
};

}  // namespace relief
