// glTF files written by another writer (tests/scenes/make_scenes.py, plain Python), made once per test process.
#pragma once
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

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

}  // namespace relief::test
