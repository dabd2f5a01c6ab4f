// The state the editor's panels share: the document, the selection, the last build, the renderers and the
// view, the status line and log, and what the loop is asked to do at the end of a frame. Each panel owns
// the rest of what it draws, and takes by reference only the parts of this it uses.
#pragma once
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/edit/document.hpp"
#include "gl/gl.hpp"
#include "gl/renderer.hpp"
#include "core/geometry/scene.hpp"

namespace relief::editor {

double now_s();  // the steady clock, in seconds

// The selected nodes (ids): set by the canvas, the code panel and scripts, read by the inspector, the Edit
// menu and compare mode (which measures the selected parallax stage).
using Selection = std::set<int>;

struct NodeIssue {
  bool error = false;
  std::string text;
};

// The last build attempt, as the panels show it.
struct BuildState {
  bool have_program = false;
  gl::BuildReport report;                 // of the last build attempt
  std::optional<GeneratedShader> shown;   // the code shown: the last attempt's, else the last good
  std::string error;                      // why the last attempt failed; empty when it succeeded
  std::map<int, std::vector<NodeIssue>> issues;  // per node, from validation and glslang
  std::vector<std::string> global_issues;
  std::string disk_error;                 // the material file on disk could not be read
  int builds = 0;                         // successful builds, so that measurements follow shader reloads
};

// The material's renderer and compare mode's (the same material with its parallax stage swapped).
struct Renderers {
  gl::ImageLoader loader;
  std::unique_ptr<gl::Renderer> main, compare;
};

// The status bar's line and the log on stdout.
class Log {
 public:
  bool quiet = false;  // no log on stdout
  int frame = 0;       // frames drawn, which the log's lines carry; the loop counts them
  void print(const std::string& text) const;
  void status(const std::string& text, bool error = false);
  const std::string& status_text() const { return status_; }
  // What the one-line status bar shows: the first line, and how many more there are (the whole text is its tooltip).
  std::string status_line() const;
  bool status_is_error() const { return status_error_; }
  uint64_t lines() const { return lines_; }  // lines printed so far: something happened that a frame may show

 private:
  mutable uint64_t lines_ = 0;
  std::string status_;
  bool status_error_ = false;
};

// What the panels and scripts ask of the loop.
struct Requests {
  bool quit = false;
  int exit_code = 0;
  std::optional<std::filesystem::path> screenshot;  // the window's PNG: --screenshot's, or the last one asked for
  bool screenshot_now = false;                       // written at the end of this frame
  bool ask_screenshot = false;                       // the preview's button: ask for the file name first
  void take_screenshot(const std::filesystem::path& path) {
    screenshot = path;
    screenshot_now = true;
  }
};

// The user's scene in the preview (File > Open scene..., --scene): the last good load, watched for changes.
struct SceneView {
  std::filesystem::path path;
  std::optional<Scene> scene;  // the last scene that loaded; a failed reload keeps it
  std::string error;           // why the last load failed (empty when it loaded)
  bool on = false;             // the preview draws the scene (else the built-in mesh)
  int camera = 0;              // -1: the orbit camera; else one of scene->cameras (the framing camera when it has none)
  int loads = 0;               // loads of a new file (the preview frames the orbit camera on each)
  SceneCamera framing;         // the scene's framing camera and world bounds (computed once per load, not per frame)
  glm::vec3 lo{-1.0f}, hi{1.0f};
  // Loads `p`; on failure the scene shown stays and the status line says why (naming the file and the mesh). A reload
  // keeps the camera by name and the preview's mesh choice.
  bool load(const std::filesystem::path& p, Log& log);
  // Reloads when the file or one of its external buffers changed size or time (at most every 0.25 s); true when
  // something changed.
  bool poll(Log& log);

 private:
  static std::pair<uintmax_t, long long> stamp(const std::filesystem::path& p, const std::vector<std::string>& files);
  std::pair<uintmax_t, long long> stamp_{0, 0};
  double last_poll_ = 0;
};

struct EditorState {
  Document doc;
  Selection selected;
  BuildState build;
  Renderers renderers;
  gl::RenderOptions view;  // the preview's camera, mesh, tiling, light and wireframe; compare mode's view angle
  Log log;
  Requests requests;
  SceneView scene;
};

}  // namespace relief::editor
