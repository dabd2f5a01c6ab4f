// A user's scene: meshes placed by their nodes' transforms, and the cameras that look at them (docs/SCENES.md).
// Loaded from glTF 2.0 by io/scene_io.hpp; pure math here: no GL, no files.
//
// World space is Relief's, +z up: a glTF scene (+y up) is turned by +90 degrees about x as it loads, so the
// preview's light, orbit camera and plane conventions read the same on a scene as on the built-in meshes.
#pragma once
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/geometry/mesh.hpp"

namespace relief {

struct SceneMesh {
  std::string name;          // "mesh NAME, primitive K" as the file names it (for messages)
  Mesh mesh;                 // model space, uv in Relief's convention (v up)
  bool generated_tangents = false;  // the file had none: generate_tangents made them
};

// Whether a model-to-world transform mirrors (negative determinant): it turns the triangles' winding and cross(N, T)
// over, which the renderer (front face) and the loader (the tangents' w) undo.
inline bool mirrors(const glm::mat4& model) { return glm::determinant(glm::mat3(model)) < 0.0f; }

struct SceneDraw {
  int mesh = 0;               // into Scene::meshes
  std::string node;           // the node that places it
  glm::mat4 model{1.0f};      // model to world
};

struct SceneCamera {
  std::string name;
  glm::mat4 world{1.0f};      // camera to world, rigid (scale removed): the camera looks along its -z, up its +y
  float yfov = 0.8f;          // radians
  std::optional<float> aspect;  // width / height, when the file gives one
  float znear = 0.01f;
  std::optional<float> zfar;  // none: an infinite far plane
  glm::vec3 eye() const { return glm::vec3(world[3]); }
  glm::mat4 view() const;
  glm::mat4 projection(float aspect_ratio) const;  // OpenGL clip space
};

struct Scene {
  std::string file;
  uint64_t id = 0;  // unique per load (a renderer uploads a scene once per id)
  std::vector<SceneMesh> meshes;
  std::vector<SceneDraw> draws;
  std::vector<SceneCamera> cameras;
  std::vector<std::string> warnings;  // what was read past (orthographic cameras)
  std::vector<std::string> files;     // the external files it read besides `file` (buffers)
  long triangles() const;     // over every draw
  // World-space bounds of every draw (a unit box at the origin when empty).
  void bounds(glm::vec3* lo, glm::vec3* hi) const;
  // A camera that frames the whole scene, from above and in front (the one used when the file has none).
  SceneCamera framing_camera() const;
  // The camera named `name`, or the first when empty; nullptr when none has that name (the framing camera when the
  // scene has no camera and `name` is empty).
  std::optional<SceneCamera> camera(const std::string& name) const;
  std::string camera_names() const;  // "\"eye\", \"overview\"", or "none" (for messages)
};

}  // namespace relief
