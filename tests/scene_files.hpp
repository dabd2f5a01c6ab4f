// glTF files written by another writer (tests/scenes/make_scenes.py, plain Python), made once per test process.
#pragma once
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/mesh.hpp"
#include "core/geometry/scene.hpp"

namespace relief::test {

inline const std::filesystem::path& scene_dir() {
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir{[] {
    auto d = std::filesystem::temp_directory_path() / ("relief-test-scenes-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::string cmd = "python3 '" RELIEF_TEST_DIR "/scenes/make_scenes.py' '" + d.string() + "' --triangles 2000";
    if (std::system(cmd.c_str()) != 0) std::filesystem::remove_all(d);  // the tests then fail on the missing files
    return d;
  }()};
  return dir.path;
}

inline std::string scene_file(const char* name) { return (scene_dir() / name).string(); }

// The built-in plane (2 x 2 world units, uv 0..1 over it, facing +z) as a scene of one draw.
inline Scene plane_scene() {
  Scene s;
  s.meshes.push_back({"plane", make_plane(4, 2.0f), false});
  s.draws.push_back({0, "plane", glm::mat4(1.0f)});
  return s;
}
// A camera at `eye` looking at `target` (up +y), near 0.01, far 100.
inline SceneCamera camera_at(glm::vec3 eye, glm::vec3 target, float yfov) {
  SceneCamera c;
  c.name = "test";
  c.world = glm::inverse(glm::lookAt(eye, target, glm::vec3(0, 1, 0)));
  c.yfov = yfov;
  c.znear = 0.01f;
  c.zfar = 100.0f;
  return c;
}

}  // namespace relief::test
