#include "core/geometry/scene.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace relief {

glm::mat4 SceneCamera::view() const { return glm::inverse(world); }

glm::mat4 SceneCamera::projection(float aspect_ratio) const {
  float a = aspect_ratio > 0.0f && std::isfinite(aspect_ratio) ? aspect_ratio : 1.0f;
  float n = znear > 0.0f ? znear : 0.01f;
  if (zfar && *zfar > n) return glm::perspective(yfov, a, n, *zfar);
  return glm::infinitePerspective(yfov, a, n);
}

long Scene::triangles() const {
  long t = 0;
  for (const auto& d : draws)
    if (d.mesh >= 0 && d.mesh < static_cast<int>(meshes.size())) t += static_cast<long>(meshes[d.mesh].mesh.indices.size() / 3);
  return t;
}

void Scene::bounds(glm::vec3* lo, glm::vec3* hi) const {
  glm::vec3 a(INFINITY), b(-INFINITY);
  for (const auto& d : draws) {
    if (d.mesh < 0 || d.mesh >= static_cast<int>(meshes.size())) continue;
    for (const auto& v : meshes[d.mesh].mesh.vertices) {
      glm::vec3 p = glm::vec3(d.model * glm::vec4(v.position, 1.0f));
      a = glm::min(a, p);
      b = glm::max(b, p);
    }
  }
  if (!(a.x <= b.x)) {
    a = glm::vec3(-1.0f);
    b = glm::vec3(1.0f);
  }
  *lo = a;
  *hi = b;
}

SceneCamera Scene::framing_camera() const {
  glm::vec3 lo, hi;
  bounds(&lo, &hi);
  glm::vec3 centre = (lo + hi) * 0.5f;
  float radius = std::max(glm::length(hi - lo) * 0.5f, 1e-3f);
  SceneCamera c;
  c.name = "(framing)";
  c.yfov = glm::radians(45.0f);
  // From the front (-y) and above, 30 degrees up: the whole bounding sphere fits the vertical field of view.
  float dist = radius / std::sin(c.yfov * 0.5f);
  glm::vec3 dir = glm::normalize(glm::vec3(0.35f, -1.0f, 0.6f));
  glm::vec3 eye = centre + dir * dist;
  c.world = glm::inverse(glm::lookAt(eye, centre, glm::vec3(0, 0, 1)));
  c.znear = std::max(dist - radius * 1.5f, dist * 1e-3f);
  c.zfar = dist + radius * 1.5f;
  return c;
}

std::optional<SceneCamera> Scene::camera(const std::string& name) const {
  if (name.empty()) return cameras.empty() ? framing_camera() : cameras.front();
  for (const auto& c : cameras)
    if (c.name == name) return c;
  return std::nullopt;
}

std::string Scene::camera_names() const {
  std::string names;
  for (const auto& c : cameras) names += (names.empty() ? "\"" : ", \"") + c.name + "\"";
  return names.empty() ? "none" : names;
}

}  // namespace relief
