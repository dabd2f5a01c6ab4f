// relief-editor: the immediate-mode editor. Everything it edits lives in the runtime (Document, the
// registry, codegen, the renderer, the watcher, the ground truth); this is the window, the loop, hot reload
// and the wiring between the panels, which own the rest (editor/*_panel.hpp).
#pragma once
#include <array>
#include <chrono>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/edit/watch.hpp"
#include "editor/canvas_panel.hpp"
#include "editor/code_panel.hpp"
#include "editor/compare_panel.hpp"
#include "editor/files_panel.hpp"
#include "editor/fit_panel.hpp"
#include "editor/inspector_panel.hpp"
#include "editor/preview_panel.hpp"
#include "editor/script.hpp"
#include "editor/state.hpp"

struct GLFWwindow;

// The ImGui platform and renderer backends' frame calls (main.cpp).
void ImGui_NewFrame();
void ImGui_Render();

namespace relief::editor {

// Counts the window's input and window events, so that the loop can sleep while nothing happens. Installed
// before ImGui's GLFW backend, which calls these for the callbacks it installs itself.
void count_window_events(GLFWwindow* window);

struct Options {
  std::optional<std::filesystem::path> material;
  std::optional<std::filesystem::path> scene;  // --scene: the preview's scene
  int frames = -1;                         // quit after this many frames (-1: run until closed)
  std::optional<std::filesystem::path> screenshot;  // written after the last frame
  std::optional<std::filesystem::path> script;
  std::string restore = "ask";             // an autosaved graph: ask, yes, no
  int width = 1600, height = 900;
  int autosave_ms = 2000;
  bool quiet = false;
};

class App {
 public:
  App(GLFWwindow* window, Options opt);
  ~App();
  int run();  // the main loop; returns the exit code

 private:
  // What the files panel's opening and saving mean for the build and the watcher.
  void opened();
  void saved();
  void open_scene(const std::filesystem::path& path);  // --scene, File > Open scene...

  // Building and hot reload.
  void apply_changes();  // the document changed: uniforms only, or a rebuild
  bool rebuild(const std::string& why);
  void update_watch_list();
  // Stage folders (shaders/stages and the user folders): a file added, changed or removed there reloads the
  // registry and rebuilds, so a stage dropped in appears in the palette.
  void poll_stage_folders();
  template <class F>
  void guarded(const char* what, F&& f);
  std::string stage_signature();
  void handle_file_changes();
  void reload_material_from_disk();

  void draw_frame();
  bool screenshot(const std::filesystem::path& path);
  // Whether the next frame can show something new; false lets the loop sleep until an event.
  bool wants_frame();

  GLFWwindow* window_;
  bool in_frame_ = false;  // between ImGui's NewFrame and Render (no nested frame may be drawn)
  Options opt_;
  EditorState state_;
  Graph applied_;              // the graph the current program was built from
  uint64_t applied_revision_ = 0;

  FileWatcher watcher_;
  std::vector<std::filesystem::path> watched_;
  std::string stage_signature_;
  struct StageFileState {
    uintmax_t size = 0;
    std::filesystem::file_time_type mtime{};
    std::string declaration;
  };
  std::map<std::filesystem::path, StageFileState> stage_files_;  // what stage_signature() last read
  double last_stage_poll_ = 0;
  std::optional<std::filesystem::path> stages_beside_;  // the material's stages/ folder as last seen
  std::optional<std::chrono::system_clock::time_point> pending_latency_;  // a reload waiting for its frame
  std::string pending_latency_what_;
  double last_reload_ms_ = -1;
  int reload_events_ = 0;  // completed reloads (ok or failed), for scripts
  bool continuous_ = false;  // draw every frame (--frames, scripts, RELIEF_EDITOR_CONTINUOUS=1)
  bool trace_idle_ = false;            // RELIEF_EDITOR_TRACE_IDLE: log when the editor goes to sleep
  uint64_t measurements_seen_ = 0;     // compare measurements made, as of the last frame drawn
  int measured_frame_ = -1;            // the frame in which the last one was made
  std::array<uint64_t, 6> seen_{};  // what the last activity check saw: events, revision, builds, reloads, log, compare measurements
  double last_activity_ = 0;

  CanvasPanel canvas_;
  InspectorPanel inspector_;
  CodePanel code_;
  ComparePanel compare_;
  PreviewPanel preview_;
  FilesPanel files_;
  FitPanel fit_;
  Script script_;
};

}  // namespace relief::editor
