// The editor's lifecycle: the loop, building, hot reload of the material, its shaders and textures, and of
// the stage folders. The panels are in editor/*_panel.cpp, scripted runs in editor/script.cpp.
#include "editor/app.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>
#include <imgui_internal.h>  // ErrorCheckEndFrameRecover

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <cstdio>
#include <set>
#include <sstream>

#include "core/util/atomic_file.hpp"
#include "core/codegen/codegen.hpp"
#include "core/model/material_io.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/model/validate.hpp"
#include "editor/bars.hpp"
#include "editor/input_queue.hpp"
#include "editor/layout.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;
using namespace std::chrono;

namespace relief::editor {

namespace {
std::atomic<uint64_t> g_window_events{0};
void bump() { g_window_events.fetch_add(1, std::memory_order_relaxed); }
}  // namespace

void count_window_events(GLFWwindow* w) {
  glfwSetCursorPosCallback(w, [](GLFWwindow*, double, double) { bump(); });
  glfwSetCursorEnterCallback(w, [](GLFWwindow*, int) { bump(); });
  glfwSetMouseButtonCallback(w, [](GLFWwindow*, int, int, int) { bump(); });
  glfwSetScrollCallback(w, [](GLFWwindow*, double, double) { bump(); });
  glfwSetKeyCallback(w, [](GLFWwindow*, int, int, int, int) { bump(); });
  glfwSetCharCallback(w, [](GLFWwindow*, unsigned) { bump(); });
  glfwSetWindowFocusCallback(w, [](GLFWwindow*, int) { bump(); });
  glfwSetWindowSizeCallback(w, [](GLFWwindow*, int, int) { bump(); });
  glfwSetFramebufferSizeCallback(w, [](GLFWwindow*, int, int) { bump(); });
  glfwSetWindowRefreshCallback(w, [](GLFWwindow*) { bump(); });
  glfwSetWindowIconifyCallback(w, [](GLFWwindow*, int) { bump(); });
  glfwSetWindowCloseCallback(w, [](GLFWwindow*) { bump(); });
}

App::App(GLFWwindow* window, Options opt)
    : window_(window),
      opt_(std::move(opt)),
      canvas_(state_.doc, state_.selected, state_.build, state_.log),
      inspector_(state_.doc, state_.selected, state_.build, state_.log),
      code_(state_.selected, state_.build),
      compare_(state_.doc, state_.selected, state_.build, state_.renderers, state_.view, state_.log),
      preview_(state_.doc, state_.build, state_.renderers, state_.view, state_.requests, compare_, state_.scene, state_.log),
      files_(state_.doc, state_.log, state_.requests, opt_.restore, opt_.autosave_ms,
             {[this] { opened(); }, [this] { saved(); }, [this](const fs::path& p) { open_scene(p); }}),
      fit_(state_.doc, state_.log, state_.scene),
      script_(state_, {files_, canvas_, preview_, compare_, fit_, reload_events_}) {
  state_.log.quiet = opt_.quiet;
  fit_.preview_camera = [this] { return preview_.preview_camera(); };
  state_.requests.screenshot = opt_.screenshot;
  continuous_ = opt_.frames >= 0 || opt_.script || std::getenv("RELIEF_EDITOR_CONTINUOUS");
  trace_idle_ = std::getenv("RELIEF_EDITOR_TRACE_IDLE") != nullptr;
  // A settled file change wakes a sleeping loop at once.
  watcher_.on_ready([] { glfwPostEmptyEvent(); });
  Renderers& r = state_.renderers;
  r.loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  r.main = std::make_unique<gl::Renderer>(r.loader);
  r.compare = std::make_unique<gl::Renderer>(r.loader);
  state_.view.samples = 1;
  state_.view.camera.view_angle_deg = 55.0f;
  state_.view.camera.distance = 2.6f;
  if (opt_.script && !script_.load(*opt_.script)) {
    std::fprintf(stderr, "relief-editor: %s: cannot read the script\n", opt_.script->c_str());
    state_.requests.exit_code = 2;
    state_.requests.quit = true;
  }
}

App::~App() = default;

void App::opened() {
  applied_revision_ = 0;
  state_.build.have_program = false;
  state_.selected.clear();
  canvas_.frame_all();
  state_.build.disk_error.clear();
  compare_.invalidate_b();
}

void App::saved() {
  update_watch_list();
  // The file changed under the watcher: announce the content so it does not reload it.
  watcher_.expect(state_.doc.path(), state_.doc.text());
}

// ---- building and hot reload -------------------------------------------------------------------------

bool App::rebuild(const std::string& why) {
  Document& doc = state_.doc;
  BuildState& b = state_.build;
  std::string label = doc.path().empty() ? "<untitled>" : doc.path().string();
  gl::BuildReport rep;
  std::string err;
  // A bake takes seconds on large maps: say so, and draw that frame (with compare figures marked stale) before
  // the build blocks on it. The build's end replaces the message.
  std::string baking;
  if (CodegenResult probe = generate(doc.graph(), Target::GLSL450, label); probe.shader && !probe.shader->bakes.empty()) {
    std::vector<std::string> pending = state_.renderers.main->prepare_cache().pending_bakes(doc.graph(), *probe.shader);
    if (!pending.empty() && window_ && !in_frame_) {  // (a rebuild asked for while drawing waits for the bake)
      for (const auto& p : pending) baking += (baking.empty() ? "" : ", ") + p;
      state_.log.status("baking " + baking + "...");
      compare_.invalidate_b();
      draw_frame();
      glfwSwapBuffers(window_);
    }
  }
  auto t0 = steady_clock::now();
  bool ok = state_.renderers.main->set_material(doc.graph(), label, &err, {}, &rep);
  double ms = duration<double, std::milli>(steady_clock::now() - t0).count();
  b.report = rep;
  b.issues.clear();
  b.global_issues.clear();
  for (const auto& d : rep.graph) {
    NodeIssue i{d.severity == Diagnostic::Severity::Error, d.message + (d.port.empty() ? "" : " (port " + d.port + ")") +
                                                              (d.field.empty() ? "" : " (" + d.field + ")")};
    if (d.node >= 0) b.issues[d.node].push_back(i);
    else b.global_issues.push_back(format(d));
  }
  for (const auto& d : rep.shader) {
    std::string where = d.stage + ":" + std::to_string(d.line) + (d.file.empty() ? "" : " (" + d.file + ":" + std::to_string(d.file_line) + ")");
    NodeIssue i{d.severity == "error", where + ": " + d.message};
    if (d.node >= 0) b.issues[d.node].push_back(i);
    else b.global_issues.push_back(where + ": " + d.message);
  }
  // Height maps with few levels: a warning on the texture node, as the command line gives (relief validate).
  for (const auto& q : quantised_height_warnings(doc.graph())) b.issues[q.node].push_back({false, q.warning});
  if (!ok && b.issues.empty() && b.global_issues.empty()) {
    // A texture, bake or device error: on the node the build report names, else for the whole material.
    if (rep.error_node >= 0) b.issues[rep.error_node].push_back({true, err});
    else b.global_issues.push_back(err);
  }
  if (rep.generated) b.shown = rep.generated;
  else if (state_.renderers.main->shader()) b.shown = *state_.renderers.main->shader();
  applied_ = doc.graph();
  applied_revision_ = doc.revision();
  if (ok) {
    ++b.builds;
    b.have_program = true;
    b.error.clear();
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%.0f ms)", ms);
    state_.log.print("build ok: " + why + buf);
    // A good build answers the error the status bar showed, and ends the bake it announced.
    if (!baking.empty()) state_.log.status("baked " + baking + buf);
    else if (state_.log.status_is_error()) state_.log.status("build ok (" + why + ")");
  } else {
    b.error = err;
    code_.show_diagnostics();  // show what went wrong
    std::string first_line = err.substr(0, err.find('\n'));
    state_.log.status("build failed (" + why + "); the last good shader keeps drawing: " + first_line, true);
  }
  update_watch_list();
  compare_.invalidate_b();
  return ok;
}

void App::apply_changes() {
  const Document& doc = state_.doc;
  if (doc.revision() == applied_revision_) return;
  std::vector<LiveChange> live;
  ChangeKind k = state_.build.have_program && state_.build.error.empty() ? classify_change(applied_, doc.graph(), &live)
                                                                         : ChangeKind::Structural;
  if (k == ChangeKind::Structural) {
    rebuild("graph edit");
    return;
  }
  for (const auto& c : live) {
    state_.renderers.main->set_param(c.node, c.param, c.value);
    state_.renderers.compare->set_param(c.node, c.param, c.value);
  }
  // A live edit changes no code, but may cross a warning threshold (a depth past the slider's range): the
  // parameter warnings of the edited nodes follow the value.
  BuildState& b = state_.build;
  for (const auto& c : live) {
    auto& list = b.issues[c.node];
    std::erase_if(list, [](const NodeIssue& i) { return !i.error && i.text.rfind("parameter ", 0) == 0; });
  }
  for (const auto& d : validate(doc.graph(), doc.path().string()))
    if (d.severity == Diagnostic::Severity::Warning && d.code == "unusual-value")
      for (const auto& c : live)
        if (c.node == d.node) b.issues[d.node].push_back({false, d.message});
  applied_ = doc.graph();
  applied_revision_ = doc.revision();
}

void App::update_watch_list() {
  std::set<fs::path> files;
  if (!state_.doc.path().empty()) files.insert(state_.doc.path());
  auto add = [&](const GeneratedShader& s) {
    for (const auto& f : s.included_files) files.insert((resource_dirs().shaders / f).lexically_normal());
    for (const auto& smp : s.samplers)
      if (smp.bake < 0 && !smp.resolved.empty()) files.insert(smp.resolved);
  };
  if (state_.build.report.generated) add(*state_.build.report.generated);
  if (state_.renderers.main->shader()) add(*state_.renderers.main->shader());
  // Keep watching what an earlier build included: a deleted include must be seen when it comes back.
  for (const auto& f : watched_) files.insert(f);
  watched_.assign(files.begin(), files.end());
  watcher_.watch(watched_);
}

std::string App::stage_signature() {
  // What the registry reads of each stage file: its name, its declaration (the `// @` lines) and its top-level
  // lines (function definitions, preprocessor lines), which the registry checks against the declaration.
  // A file is read again only when its size or modification time changed. An edit inside a function body
  // changes none of it: the watcher's reload of that file is the only build it needs.
  std::string sig;
  std::vector<fs::path> dirs = {resource_dirs().shaders / "stages"};
  for (const auto& d : Registry::user_dirs()) dirs.push_back(d);
  std::map<fs::path, StageFileState> seen;
  for (const auto& d : dirs)
    for (const auto& f : stage_files_in(d)) {
      std::error_code ec;
      StageFileState st;
      st.size = fs::file_size(f, ec);
      st.mtime = fs::last_write_time(f, ec);
      auto old = stage_files_.find(f);
      if (old != stage_files_.end() && old->second.size == st.size && old->second.mtime == st.mtime) {
        st.declaration = old->second.declaration;
      } else {
        std::string text;
        read_file(f, &text, nullptr);
        st.declaration = declaration_of(text);
      }
      sig += f.string() + "\n" + st.declaration;
      seen[f] = std::move(st);
    }
  stage_files_ = std::move(seen);
  return sig;
}

void App::poll_stage_folders() {
  double now = now_s();
  if (now - last_stage_poll_ < 0.1) return;
  last_stage_poll_ = now;
  // A stages/ folder made (or removed) beside the material after it was opened joins (or leaves) the stage folders.
  if (auto beside = stages_beside(state_.doc.path()); beside != stages_beside_) {
    if (stages_beside_ || beside) Registry::use_stages_beside(state_.doc.path());
    stages_beside_ = beside;
  }
  std::string sig = stage_signature();
  if (stage_signature_.empty()) {
    stage_signature_ = sig;
    return;
  }
  if (sig == stage_signature_) return;
  stage_signature_ = sig;
  Diagnostics ds = Registry::reload();
  size_t user = 0;
  for (const auto& t : Registry::instance().types()) user += t->user;
  state_.log.print("stage folders changed: registry reloaded (" + std::to_string(Registry::instance().types().size()) +
                   " node types, " + std::to_string(user) + " user stages)");
  for (const auto& d : ds) state_.log.print("stage file: " + format(d));
  if (!ds.empty()) state_.log.status("a stage file has a problem (left out): " + format(ds.front()), true);
  else state_.log.status("stages reloaded: " + std::to_string(user) + " user stage" + (user == 1 ? "" : "s"), false);
  rebuild("stage folder change");
  ++reload_events_;
}

void App::open_scene(const fs::path& path) {
  int before = state_.scene.loads;
  state_.scene.load(path, state_.log);
  if (state_.scene.loads != before) preview_.frame_scene();
  ++reload_events_;
}

void App::reload_material_from_disk() {
  Document& doc = state_.doc;
  std::string& disk_error = state_.build.disk_error;
  LoadResult r = load_material(doc.path());
  if (!r.graph) {
    disk_error.clear();
    for (const auto& d : r.diagnostics) disk_error += format(d) + "\n";
    state_.log.status("the material file on disk cannot be read; keeping the graph you have: " +
                      disk_error.substr(0, disk_error.find('\n')), true);
    ++reload_events_;
    return;
  }
  disk_error.clear();
  if (doc.dirty()) {
    state_.log.status(
        "the material file changed on disk; File > Reload from disk takes it (your unsaved edits are kept until then)", true);
    ++reload_events_;
    return;
  }
  doc.replace(std::move(*r.graph), "reload from disk");
  doc.mark_saved();
  files_.mark_autosaved();
  state_.log.print("material reloaded from disk");
}

void App::handle_file_changes() {
  std::vector<FileChange> changes = watcher_.take();
  if (changes.empty()) return;
  const Document& doc = state_.doc;
  bool need_build = false;
  bool material_changed = false;
  system_clock::time_point earliest = system_clock::now();
  std::string what;
  for (const auto& c : changes) {
    state_.log.print("file changed: " + c.path.string() + (c.exists ? "" : " (deleted)"));
    earliest = std::min(earliest, c.changed_at);
    what += (what.empty() ? "" : ", ") + c.path.filename().string();
    if (!doc.path().empty() && c.path == doc.path()) {
      if (!c.exists) {
        state_.log.status("the material file was deleted on disk; the graph is kept (save writes it back)", true);
        continue;
      }
      material_changed = true;
    } else {
      // A deleted texture stays uploaded: the last good shader keeps drawing with it while the build says what is
      // missing; a texture that changed (or came back) is read again.
      if (c.exists) {
        state_.renderers.main->forget_texture(c.path);
        state_.renderers.compare->forget_texture(c.path);
        compare_.forget_height(c.path.string());
      }
      need_build = true;
    }
  }
  uint64_t before = doc.revision();
  if (material_changed) reload_material_from_disk();
  if (need_build || doc.revision() != before) {
    bool ok = rebuild("reload of " + what);
    ++reload_events_;
    pending_latency_ = earliest;
    pending_latency_what_ = what + (ok ? " (ok)" : " (failed, last good shader kept)");
  }
}

// ---- the window and the loop -------------------------------------------------------------------------

bool App::screenshot(const fs::path& path) {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  std::vector<unsigned char> px(size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, px.data());
  Image img(w, h, 4);
  for (size_t i = 0; i < px.size(); ++i) img.pixels[i] = (i % 4 == 3) ? 1.0f : px[i] / 255.0f;
  std::string err;
  if (!save_png(path, img, &err)) {
    state_.log.status("screenshot failed: " + err, true);
    return false;
  }
  state_.log.print("screenshot " + path.string() + " (" + std::to_string(w) + "x" + std::to_string(h) + ")");
  return true;
}

void App::draw_frame() {
  in_frame_ = true;
  if (window_) feed_queued_input(window_);
  ImGui_NewFrame();
  try {
    Layout layout = Layout::of(ImGui::GetIO().DisplaySize, ImGui::GetFrameHeight());
    draw_main_menu(state_.doc, state_.selected, files_, canvas_, compare_, fit_, state_.view);
    canvas_.draw(layout.canvas);
    code_.draw(layout.code);
    preview_.draw(layout.preview);
    inspector_.draw(layout.inspector);
    fit_.draw();
    draw_status_bar(layout.status, state_.doc, state_.log, last_reload_ms_, watched_.size());
    files_.draw_prompts();
  } catch (const std::exception& e) {
    // No input ends the editor: what threw is reported, the frame's open windows are closed, the document
    // (and its autosave) is kept as it was.
    ImGui::ErrorCheckEndFrameRecover(nullptr);
    state_.log.status(std::string("that did not work (") + e.what() + "); the material is unchanged", true);
  }
  ImGui_Render();
  in_frame_ = false;
}

// The steps of a frame outside drawing, each guarded like the drawing: an exception is reported, not fatal.
template <class F>
void App::guarded(const char* what, F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    state_.log.status(std::string(what) + " failed (" + e.what() + "); the material is unchanged", true);
  }
}

// The editor draws only while what it shows can change: input, a file, build or document change, anything
// logged, a fit or script running, a measurement due, a timed message, a text field or a held button, and for
// half a second after the last of these while ImGui settles (hover, popups, a click's result). Otherwise it
// sleeps: an idle editor costs no CPU, and a saved file is reloaded at once instead of after a frame in
// progress (tens of milliseconds on llvmpipe).
bool App::wants_frame() {
  double now = now_s();
  // A compare measurement counts as activity: its new heatmaps and figures change the layout, and ImGui needs a
  // few frames to settle it (drawing only the one frame left old text behind the right heatmap).
  std::array<uint64_t, 6> seen = {g_window_events.load(std::memory_order_relaxed), state_.doc.revision(),
                                  uint64_t(state_.build.builds), uint64_t(reload_events_), state_.log.lines(),
                                  compare_.measurements()};
  if (seen != seen_) {
    seen_ = seen;
    last_activity_ = now;
  }
  if (continuous_ || pending_latency_ || fit_.running() || compare_.measure_due() || canvas_.animating() || input_pending())
    return true;
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantTextInput || ImGui::IsAnyMouseDown()) return true;
  for (bool k : io.KeysDown)
    if (k) return true;  // ImGui's key repeat counts frames
  return now - last_activity_ < 0.5;
}

int App::run() {
  Requests& req = state_.requests;
  if (req.quit) return req.exit_code;
  if (opt_.material) {
    std::string err;
    if (!files_.open(*opt_.material, &err)) {
      std::fprintf(stderr, "relief-editor: %s", err.c_str());
      if (err.back() != '\n') std::fputc('\n', stderr);
      return 1;
    }
  } else {
    files_.open_default();
  }
  // A scene that cannot be read leaves the editor on the built-in meshes, with the reason in the status bar.
  if (opt_.scene) open_scene(*opt_.scene);
  bool idle = false;
  while (!req.quit) {
    // Asleep, the loop wakes for input, for the watcher, and every 100 ms for the stage folders and autosave.
    if (idle) glfwWaitEventsTimeout(0.1);
    else glfwPollEvents();
    if (glfwWindowShouldClose(window_)) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      files_.request("quit");
    }
    guarded("reloading a changed file", [&] { handle_file_changes(); });
    guarded("reloading the stage folders", [&] { poll_stage_folders(); });
    guarded("reloading the scene", [&] {
      if (state_.scene.poll(state_.log)) ++reload_events_;
    });
    guarded("a script command", [&] { script_.step(); });
    guarded("fitting", [&] { fit_.update(); });
    guarded("applying the edit", [&] { apply_changes(); });
    guarded("autosaving", [&] { files_.autosave(); });
    bool was_idle = idle;
    idle = !wants_frame();
    if (idle && !was_idle && trace_idle_) {
      // RELIEF_EDITOR_TRACE_IDLE: when the editor goes to sleep, and how long after the last compare measurement
      // (the input test checks that it keeps drawing while ImGui settles the new figures).
      state_.log.print("idle after frame " + std::to_string(state_.log.frame) + "; the last compare measurement at frame " +
                       std::to_string(measured_frame_));
      seen_[4] = state_.log.lines();  // this line is not activity
    }
    if (idle) continue;
    draw_frame();

    int& frame = state_.log.frame;
    ++frame;
    if (compare_.measurements() != measurements_seen_) measurements_seen_ = compare_.measurements(), measured_frame_ = frame;
    bool last = opt_.frames >= 0 && frame >= opt_.frames;
    if ((last && req.screenshot) || req.screenshot_now) {
      screenshot(*req.screenshot);
      req.screenshot_now = false;
    }
    glfwSwapBuffers(window_);
    if (pending_latency_) {
      glFinish();
      double ms = duration<double, std::milli>(system_clock::now() - *pending_latency_).count();
      last_reload_ms_ = ms;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.1f ms", ms);
      state_.log.print("reload latency: " + pending_latency_what_ + ": " + buf + " from the file's change to the first frame drawn");
      pending_latency_.reset();
    }
    if (last) req.quit = true;
  }
  return req.exit_code;
}

}  // namespace relief::editor
