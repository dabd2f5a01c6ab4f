// relief-editor: the immediate-mode editor. Everything it edits lives in the runtime (Document, the
// registry, codegen, the renderer, the watcher, the ground truth); this is the window, the panels and the
// wiring between them.
#pragma once
#include <chrono>
#include <deque>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/document.hpp"
#include "core/watch.hpp"
#include "bench/bench.hpp"
#include "gl/gl.hpp"
#include "gl/renderer.hpp"

struct GLFWwindow;

// The ImGui platform and renderer backends' frame calls (main.cpp).
void ImGui_NewFrame();
void ImGui_Render();

namespace relief::editor {

struct Options {
  std::optional<std::filesystem::path> material;
  int frames = -1;                         // quit after this many frames (-1: run until closed)
  std::optional<std::filesystem::path> screenshot;  // written after the last frame
  std::optional<std::filesystem::path> script;
  std::string restore = "ask";             // an autosaved graph: ask, yes, no
  int width = 1600, height = 900;
  int autosave_ms = 2000;
  bool quiet = false;
};

// A preview target: colour texture plus depth, resized with the panel.
struct PreviewTarget {
  gl::Framebuffer fbo;
  gl::Texture color;
  gl::Renderbuffer depth;
  int w = 0, h = 0;
  bool resize(int width, int height);
};

struct NodeIssue {
  bool error = false;
  std::string text;
};

class App {
 public:
  App(GLFWwindow* window, Options opt);
  ~App();
  int run();  // the main loop; returns the exit code

 private:
  // Files and the document.
  bool open(const std::filesystem::path& path, std::string* error);
  void open_default();
  void after_open();
  void new_material();
  bool save(bool as, const std::filesystem::path& as_path = {});
  void request(const std::string& action);  // "new", "open", "quit": asks first when there are unsaved changes
  void do_action(const std::string& action);
  void remember_recent(const std::filesystem::path& p);
  void autosave();

  // Building and hot reload.
  void apply_changes();  // the document changed: uniforms only, or a rebuild
  bool rebuild(const std::string& why);
  void update_watch_list();
  // Stage folders (shaders/stages and the user folders): a file added, changed or removed there reloads the
  // registry and rebuilds, so a stage dropped in appears in the palette.
  void poll_stage_folders();
  std::string stage_signature() const;
  void handle_file_changes();
  void reload_material_from_disk();

  // Panels.
  void draw_menu();
  void draw_canvas();
  void draw_inspector();
  void draw_code();
  void draw_preview();
  void draw_compare_panel();
  void draw_status();
  void draw_modals();
  void canvas_palette();

  // Preview, measurement and compare.
  void render_preview(int w, int h);
  int measured_stage() const;  // the parallax node the overlay and compare mode measure
  void update_compare();
  glm::vec3 view_vector() const;

  // Scripted runs (tests): one command per line; see docs/EDITOR.md.
  void script_step();
  bool script_fail(const std::string& why);
  void capture_preview(const std::string& tag);

  void status(const std::string& text, bool error = false);
  void log(const std::string& text);
  bool screenshot(const std::filesystem::path& path);

  GLFWwindow* window_;
  Options opt_;
  Document doc_;
  Graph applied_;              // the graph the current program was built from
  uint64_t applied_revision_ = 0;
  std::unique_ptr<gl::Renderer> renderer_, renderer_b_;
  gl::ImageLoader loader_;
  bool have_program_ = false;
  gl::BuildReport report_;        // of the last build attempt
  std::optional<GeneratedShader> shown_;  // the code shown: the last attempt's, else the last good
  std::string build_error_;
  std::map<int, std::vector<NodeIssue>> issues_;  // per node, from validation and glslang
  std::vector<std::string> global_issues_;
  std::string disk_error_;        // the material file on disk could not be read

  FileWatcher watcher_;
  std::string stage_signature_;
  double last_stage_poll_ = 0;
  int stage_reloads_ = 0;
  std::vector<std::filesystem::path> watched_;
  std::filesystem::path watched_material_;
  std::optional<std::chrono::system_clock::time_point> pending_latency_;  // a reload waiting for its frame
  std::string pending_latency_what_;
  double last_reload_ms_ = -1;
  int reload_events_ = 0;  // completed reloads (ok or failed), for scripts

  // Canvas state.
  glm::vec2 pan_{40.0f, 40.0f};
  float zoom_ = 1.0f;
  std::set<int> selected_;
  int dragging_node_ = -1;
  bool dragging_link_ = false;
  Endpoint link_from_{};
  bool link_from_output_ = true;
  bool box_selecting_ = false;
  glm::vec2 box_start_{0.0f};
  std::string clipboard_;
  bool open_palette_ = false;
  glm::vec2 palette_pos_{0.0f};
  char palette_filter_[64] = "";
  std::string palette_prefill_;  // scripted runs: the palette's search text
  bool frame_all_ = true;
  std::string refusal_;
  double refusal_until_ = 0;
  int scroll_code_to_ = -1;
  std::string scroll_stage_;
  int code_follow_node_ = -1;
  int code_tab_request_ = -1;  // 0 fragment, 1 vertex, 2 diagnostics: selected on the next frame

  // Preview state.
  PreviewTarget preview_;
  gl::RenderOptions view_;
  float light_azimuth_ = -140.0f, light_elevation_ = 45.0f;
  bool compare_ = false;
  std::string method_b_;  // compare mode's other method; empty: the first other parallax stage
  std::string built_b_for_;
  glm::vec2 preview_pos_{0.0f}, preview_size_{0.0f};
  gl::Query timer_queries_[4];
  bool timer_pending_[4] = {false, false, false, false};
  int timer_frame_ = 0;
  double gpu_ms_ = 0;
  bool software_ = false;
  std::string gl_renderer_;

  // Fetch counter and compare heatmaps.
  struct Measure {
    uint64_t revision = 0;
    glm::vec3 view{0.0f};
    std::string method;
    int stage = -1;
    double fetches = -1;
    bench::Metrics metrics;
    gl::Texture heat;
    bool ok = false;
    std::string error;
  };
  Measure fetch_measure_, heat_a_, heat_b_;
  double last_measure_time_ = 0;
  std::string measure_state_seen_, measure_state_done_;
  int builds_ = 0;  // successful builds, so that measurements follow shader reloads
  bool measure(Measure& m, const Graph& g, int stage, bool with_error, int n);
  std::map<std::string, Image> height_images_;

  // Files UI.
  std::vector<std::filesystem::path> recent_;
  std::string pending_action_;   // waiting on the unsaved-changes prompt
  bool ask_unsaved_ = false;
  bool ask_path_ = false;
  std::string path_action_;      // "open", "save_as", "export"
  char path_buf_[1024] = "";
  int export_target_ = 0;
  std::optional<Document::Recovery> recovery_;
  bool ask_recovery_ = false;
  uint64_t autosaved_revision_ = 0;
  double last_autosave_ = 0;
  int autosaves_ = 0;

  // Status.
  std::string status_;
  bool status_error_ = false;
  bool quit_ = false;
  bool screenshot_now_ = false;
  int exit_code_ = 0;
  int frame_ = 0;

  // Script.
  std::vector<std::string> script_;
  size_t script_pc_ = 0;
  int script_wait_frames_ = 0;
  int script_wait_reload_ = -1;   // reload_events_ to wait past
  int script_wait_autosave_ = -1;
  int script_timeout_ = 0;
  int script_stage_frames_ = 0;  // frames waited by wait_stage
  int script_noted_reloads_ = 0;
  bool script_hang_ = false;
  double script_wait_until_ = 0;
  std::map<std::string, std::vector<unsigned char>> captures_;
  int capture_w_ = 0, capture_h_ = 0;
};

}  // namespace relief::editor
