// The editor's lifecycle: files, building, hot reload, autosave and scripted runs. The panels are in
// panels.cpp.
#include "editor/app.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <regex>
#include <sstream>
#include <thread>

#include "core/atomic_file.hpp"
#include "core/material_io.hpp"
#include "core/paths.hpp"
#include "core/stage_decl.hpp"
#include "core/registry.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;
using namespace std::chrono;

namespace relief::editor {

namespace {
double now_s() { return duration<double>(steady_clock::now().time_since_epoch()).count(); }

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

fs::path recent_file() { return Document::recovery_dir().parent_path() / "recent.txt"; }
}  // namespace

bool PreviewTarget::resize(int width, int height) {
  width = std::max(1, width);
  height = std::max(1, height);
  if (width == w && height == h && fbo) return true;
  w = width;
  h = height;
  fbo = gl::make_framebuffer();
  color = gl::make_texture(GL_TEXTURE_2D);
  depth = gl::make_renderbuffer();
  glTextureStorage2D(color.id(), 1, GL_RGBA8, w, h);
  glTextureParameteri(color.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(color.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glNamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT24, w, h);
  glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
  glNamedFramebufferRenderbuffer(fbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
  return glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

App::App(GLFWwindow* window, Options opt) : window_(window), opt_(std::move(opt)) {
  loader_ = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  renderer_ = std::make_unique<gl::Renderer>(loader_);
  renderer_b_ = std::make_unique<gl::Renderer>(loader_);
  if (const GLubyte* r = glGetString(GL_RENDERER)) gl_renderer_ = reinterpret_cast<const char*>(r);
  software_ = gl_renderer_.find("llvmpipe") != std::string::npos || gl_renderer_.find("softpipe") != std::string::npos;
  for (auto& q : timer_queries_) q = gl::make_query(GL_TIME_ELAPSED);
  view_.samples = 1;
  view_.camera.view_angle_deg = 55.0f;
  view_.camera.distance = 2.6f;
  {
    std::ifstream in(recent_file());
    for (std::string line; std::getline(in, line);)
      if (!line.empty() && recent_.size() < 10) recent_.push_back(line);
  }
  if (opt_.script) {
    std::ifstream in(*opt_.script);
    if (!in) {
      std::fprintf(stderr, "relief-editor: %s: cannot read the script\n", opt_.script->c_str());
      exit_code_ = 2;
      quit_ = true;
    }
    for (std::string line; std::getline(in, line);) script_.push_back(line);
  }
}

App::~App() = default;

void App::log(const std::string& text) {
  if (!opt_.quiet) std::printf("[frame %d] %s\n", frame_, text.c_str());
  std::fflush(stdout);
}

void App::status(const std::string& text, bool error) {
  status_ = text;
  status_error_ = error;
  log((error ? "error: " : "") + text);
}

// ---- files -------------------------------------------------------------------------------------------

bool App::open(const fs::path& path, std::string* error) {
  LoadResult r = load_material(path);
  if (!r.graph) {
    std::string msg;
    for (const auto& d : r.diagnostics) msg += format(d) + "\n";
    if (error) *error = msg.empty() ? path.string() + ": cannot be read as a material" : msg;
    return false;
  }
  doc_.reset(std::move(*r.graph), fs::absolute(path).lexically_normal());
  after_open();
  remember_recent(doc_.path());
  status("opened " + doc_.path().string());
  return true;
}

void App::open_default() {
  LoadResult r = load_default_material();
  Graph g = r.graph ? *r.graph : Graph{};
  doc_.reset(std::move(g), {});
  after_open();
  status("the embedded default material (untitled: save as to keep it)");
}

void App::new_material() {
  open_default();
  status("new material from the default template");
}

void App::after_open() {
  applied_revision_ = 0;
  have_program_ = false;
  selected_.clear();
  frame_all_ = true;
  disk_error_.clear();
  watched_material_ = doc_.path();
  built_b_for_.clear();
  autosaved_revision_ = doc_.revision();
  recovery_ = Document::find_recovery(doc_.path());
  if (recovery_) {
    log("recovery: found " + recovery_->file.string());
    if (opt_.restore == "yes") {
      LoadResult r = parse_material(recovery_->text, recovery_->file.string(), doc_.graph().base_dir);
      if (r.graph) {
        doc_.replace(*r.graph, "restore autosaved graph");
        log("recovery: restored the autosaved graph");
      }
      recovery_.reset();
    } else if (opt_.restore == "no") {
      doc_.discard_recovery();
      log("recovery: discarded");
      recovery_.reset();
    } else {
      ask_recovery_ = true;
      log("recovery: asking whether to restore");
    }
  }
}

void App::remember_recent(const fs::path& p) {
  if (p.empty()) return;
  std::erase(recent_, p);
  recent_.insert(recent_.begin(), p);
  if (recent_.size() > 10) recent_.resize(10);
  std::string text;
  for (const auto& r : recent_) text += r.string() + "\n";
  std::error_code ec;
  fs::create_directories(recent_file().parent_path(), ec);
  write_file_atomic(recent_file(), text, nullptr);
}

bool App::save(bool as, const fs::path& as_path) {
  std::string err;
  if (!as && doc_.path().empty()) {
    path_action_ = "save_as";
    std::snprintf(path_buf_, sizeof path_buf_, "%s", (fs::current_path() / "material.json").c_str());
    ask_path_ = true;
    return false;
  }
  fs::path target = as ? as_path : doc_.path();
  // The file is about to change under the watcher: announce the content so it does not reload it.
  Graph copy = doc_.graph();
  bool ok = as ? doc_.save_as(target, &err) : doc_.save(&err);
  if (!ok) {
    status("save failed: " + err, true);
    return false;
  }
  watched_material_ = doc_.path();
  update_watch_list();
  watcher_.expect(doc_.path(), doc_.text());
  remember_recent(doc_.path());
  status("saved " + doc_.path().string());
  return true;
}

void App::request(const std::string& action) {
  if (doc_.dirty()) {
    pending_action_ = action;
    ask_unsaved_ = true;
    return;
  }
  do_action(action);
}

void App::do_action(const std::string& action) {
  if (action == "quit") {
    doc_.discard_recovery();
    quit_ = true;
  } else if (action == "new") {
    doc_.discard_recovery();
    new_material();
  } else if (action == "open") {
    path_action_ = "open";
    std::snprintf(path_buf_, sizeof path_buf_, "%s",
                  (doc_.path().empty() ? resource_dirs().assets / "materials" : doc_.path().parent_path()).c_str());
    ask_path_ = true;
  } else if (action.rfind("open:", 0) == 0) {
    doc_.discard_recovery();
    std::string err;
    if (!open(action.substr(5), &err)) status(err, true);
  }
}

void App::autosave() {
  double t = now_s();
  if (!doc_.dirty()) {
    if (autosaved_revision_ != doc_.revision()) {
      doc_.discard_recovery();  // back to what the file says: nothing to recover
      autosaved_revision_ = doc_.revision();
    }
    return;
  }
  if (doc_.revision() == autosaved_revision_ || (t - last_autosave_) * 1000.0 < opt_.autosave_ms) return;
  std::string err;
  if (doc_.write_recovery(&err)) {
    autosaved_revision_ = doc_.revision();
    last_autosave_ = t;
    ++autosaves_;
    log("autosaved to " + Document::recovery_path(doc_.path()).string());
  } else {
    status("autosave failed: " + err, true);
    last_autosave_ = t;
  }
}

// ---- building and hot reload -------------------------------------------------------------------------

bool App::rebuild(const std::string& why) {
  std::string label = doc_.path().empty() ? "<untitled>" : doc_.path().string();
  gl::BuildReport rep;
  std::string err;
  auto t0 = steady_clock::now();
  bool ok = renderer_->set_material(doc_.graph(), label, &err, {}, &rep);
  double ms = duration<double, std::milli>(steady_clock::now() - t0).count();
  report_ = rep;
  issues_.clear();
  global_issues_.clear();
  for (const auto& d : rep.graph) {
    NodeIssue i{d.severity == Diagnostic::Severity::Error, d.message + (d.port.empty() ? "" : " (port " + d.port + ")") +
                                                              (d.field.empty() ? "" : " (" + d.field + ")")};
    if (d.node >= 0) issues_[d.node].push_back(i);
    else global_issues_.push_back(format(d));
  }
  for (const auto& d : rep.shader) {
    std::string where = d.stage + ":" + std::to_string(d.line) + (d.file.empty() ? "" : " (" + d.file + ":" + std::to_string(d.file_line) + ")");
    NodeIssue i{d.severity == "error", where + ": " + d.message};
    if (d.node >= 0) issues_[d.node].push_back(i);
    else global_issues_.push_back(where + ": " + d.message);
  }
  if (!ok && issues_.empty() && global_issues_.empty()) {
    // Texture and driver errors name the node in their text.
    std::smatch m;
    static const std::regex node_re("node ([0-9]+)");
    if (std::regex_search(err, m, node_re)) issues_[std::stoi(m[1])].push_back({true, err});
    else global_issues_.push_back(err);
  }
  if (rep.generated) shown_ = rep.generated;
  else if (renderer_->shader()) shown_ = *renderer_->shader();
  applied_ = doc_.graph();
  applied_revision_ = doc_.revision();
  if (ok) {
    ++builds_;
    have_program_ = true;
    build_error_.clear();
    char buf[64];
    std::snprintf(buf, sizeof buf, " (%.0f ms)", ms);
    log("build ok: " + why + buf);
  } else {
    build_error_ = err;
    code_tab_request_ = 2;  // show what went wrong
    status("build failed (" + why + "); the last good shader keeps drawing: " + err.substr(0, err.find('\n')), true);
  }
  update_watch_list();
  built_b_for_.clear();
  return ok;
}

void App::apply_changes() {
  if (doc_.revision() == applied_revision_) return;
  std::vector<LiveChange> live;
  ChangeKind k = have_program_ && build_error_.empty() ? classify_change(applied_, doc_.graph(), &live) : ChangeKind::Structural;
  if (k == ChangeKind::Structural) {
    rebuild("graph edit");
    return;
  }
  for (const auto& c : live) {
    renderer_->set_param(c.node, c.param, c.value);
    renderer_b_->set_param(c.node, c.param, c.value);
  }
  applied_ = doc_.graph();
  applied_revision_ = doc_.revision();
}

void App::update_watch_list() {
  std::set<fs::path> files;
  if (!doc_.path().empty()) files.insert(doc_.path());
  auto add = [&](const GeneratedShader& s) {
    for (const auto& f : s.included_files) files.insert((resource_dirs().shaders / f).lexically_normal());
    for (const auto& smp : s.samplers)
      if (smp.bake < 0 && !smp.resolved.empty()) files.insert(smp.resolved);
  };
  if (report_.generated) add(*report_.generated);
  if (renderer_->shader()) add(*renderer_->shader());
  // Keep watching what an earlier build included: a deleted include must be seen when it comes back.
  for (const auto& f : watched_) files.insert(f);
  watched_.assign(files.begin(), files.end());
  watcher_.watch(watched_);
}

std::string App::stage_signature() const {
  // Names, sizes and modification times of every stage file: cheap to list, and any edit changes it.
  std::string sig;
  std::vector<fs::path> dirs = {resource_dirs().shaders / "stages"};
  for (const auto& d : Registry::user_dirs()) dirs.push_back(d);
  for (const auto& d : dirs)
    for (const auto& f : stage_files_in(d)) {
      std::error_code ec;
      auto size = fs::file_size(f, ec);
      auto mtime = fs::last_write_time(f, ec).time_since_epoch().count();
      sig += f.string() + ":" + std::to_string(size) + ":" + std::to_string(mtime) + "\n";
    }
  return sig;
}

void App::poll_stage_folders() {
  double now = now_s();
  if (now - last_stage_poll_ < 0.1) return;
  last_stage_poll_ = now;
  std::string sig = stage_signature();
  if (stage_signature_.empty()) {
    stage_signature_ = sig;
    return;
  }
  if (sig == stage_signature_) return;
  stage_signature_ = sig;
  Diagnostics ds = Registry::reload();
  ++stage_reloads_;
  size_t user = 0;
  for (const auto& t : Registry::instance().types()) user += t->user;
  log("stage folders changed: registry reloaded (" + std::to_string(Registry::instance().types().size()) + " node types, " +
      std::to_string(user) + " user stages)");
  for (const auto& d : ds) log("stage file: " + format(d));
  if (!ds.empty()) status("a stage file has a problem (left out): " + format(ds.front()), true);
  else status("stages reloaded: " + std::to_string(user) + " user stage" + (user == 1 ? "" : "s"), false);
  rebuild("stage folder change");
  ++reload_events_;
}

void App::reload_material_from_disk() {
  LoadResult r = load_material(doc_.path());
  if (!r.graph) {
    disk_error_.clear();
    for (const auto& d : r.diagnostics) disk_error_ += format(d) + "\n";
    status("the material file on disk cannot be read; keeping the graph you have: " + disk_error_.substr(0, disk_error_.find('\n')), true);
    ++reload_events_;
    return;
  }
  disk_error_.clear();
  if (doc_.dirty()) {
    status("the material file changed on disk; File > Reload from disk takes it (your unsaved edits are kept until then)", true);
    ++reload_events_;
    return;
  }
  doc_.replace(std::move(*r.graph), "reload from disk");
  doc_.mark_saved();
  autosaved_revision_ = doc_.revision();
  log("material reloaded from disk");
}

void App::handle_file_changes() {
  std::vector<FileChange> changes = watcher_.take();
  if (changes.empty()) return;
  bool need_build = false;
  bool material_changed = false;
  system_clock::time_point earliest = system_clock::now();
  std::string what;
  for (const auto& c : changes) {
    log("file changed: " + c.path.string() + (c.exists ? "" : " (deleted)"));
    earliest = std::min(earliest, c.changed_at);
    what += (what.empty() ? "" : ", ") + c.path.filename().string();
    if (!doc_.path().empty() && c.path == doc_.path()) {
      if (!c.exists) {
        status("the material file was deleted on disk; the graph is kept (save writes it back)", true);
        continue;
      }
      material_changed = true;
    } else {
      renderer_->forget_texture(c.path);
      renderer_b_->forget_texture(c.path);
      height_images_.erase(c.path.string());
      need_build = true;
    }
  }
  uint64_t before = doc_.revision();
  if (material_changed) reload_material_from_disk();
  if (need_build || doc_.revision() != before) {
    bool ok = rebuild("reload of " + what);
    ++reload_events_;
    pending_latency_ = earliest;
    pending_latency_what_ = what + (ok ? " (ok)" : " (failed, last good shader kept)");
  }
}

// ---- scripted runs -----------------------------------------------------------------------------------

bool App::script_fail(const std::string& why) {
  std::fprintf(stderr, "relief-editor: script line %zu: %s\n", script_pc_, why.c_str());
  exit_code_ = 1;
  quit_ = true;
  return false;
}

void App::capture_preview(const std::string& tag) {
  std::vector<unsigned char> px(size_t(preview_.w) * preview_.h * 4);
  glGetTextureImage(preview_.color.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(px.size()), px.data());
  captures_[tag] = std::move(px);
}

void App::script_step() {
  if (script_pc_ >= script_.size() || quit_) return;
  if (script_wait_frames_ > 0) {
    --script_wait_frames_;
    return;
  }
  // Waiting for a counter (reloads, autosaves) to pass the value it had when the wait began.
  auto waiting = [&](int& since, int counter, const char* what) {
    if (since < 0) return false;
    if (counter <= since) {
      if (--script_timeout_ <= 0) script_fail(std::string("no ") + what + " happened");
      return true;
    }
    since = -1;
    return false;
  };
  if (script_wait_reload_ >= 0) {
    if (!waiting(script_wait_reload_, reload_events_, "reload")) script_wait_frames_ = 1;  // then the frame drawn with it
    return;
  }
  if (waiting(script_wait_autosave_, autosaves_, "autosave")) return;
  if (script_hang_) return;
  if (script_wait_until_ > 0) {
    if (now_s() < script_wait_until_) return;
    script_wait_until_ = 0;
  }
  while (script_pc_ < script_.size() && !quit_) {
    std::string line = script_[script_pc_++];
    // Variables.
    auto subst = [&](const std::string& var, const std::string& value) {
      for (size_t p; (p = line.find(var)) != std::string::npos;) line.replace(p, var.size(), value);
    };
    subst("$SHADERS", resource_dirs().shaders.string());
    subst("$MATERIAL_DIR", doc_.path().parent_path().string());
    subst("$MATERIAL", doc_.path().string());
    auto words = split_ws(line);
    if (words.empty() || words[0][0] == '#') continue;
    const std::string& cmd = words[0];
    log("script: " + line);
    if (cmd == "wait") {
      script_wait_frames_ = words.size() > 1 ? std::stoi(words[1]) : 1;
      return;
    } else if (cmd == "wait_ms" && words.size() >= 2) {
      script_wait_until_ = now_s() + std::stod(words[1]) / 1000.0;
      return;
    } else if (cmd == "request" && words.size() >= 2) {
      request(words[1]);  // new, open, quit: asks first when there are unsaved changes
    } else if (cmd == "palette") {
      open_palette_ = true;
      palette_pos_ = glm::vec2(600.0f, 450.0f);
      if (words.size() >= 2) palette_prefill_ = words[1];
    } else if (cmd == "expect_asking") {
      if (!ask_unsaved_) return (void)script_fail("the unsaved-changes prompt is not shown");
    } else if (cmd == "note_reloads") {
      script_noted_reloads_ = reload_events_;
    } else if (cmd == "expect_no_reload") {
      if (reload_events_ != script_noted_reloads_)
        return (void)script_fail(std::to_string(reload_events_ - script_noted_reloads_) + " reloads happened since note_reloads");
    } else if (cmd == "expect_compare") {
      for (const Measure* m : {&heat_a_, &heat_b_}) {
        if (!m->ok || !m->heat) return (void)script_fail("compare mode has no measurement: " + m->error);
        char buf[200];
        std::snprintf(buf, sizeof buf, "compare: %s vs exact: mean %.4f p95 %.4f max %.3f texels, hidden %.2f%%, %.1f fetches",
                      m->method.c_str(), m->metrics.mean, m->metrics.p95, m->metrics.max, 100 * m->metrics.wrong_surface,
                      m->metrics.fetches);
        log(buf);
      }
    } else if (cmd == "wait_reload") {
      script_wait_reload_ = reload_events_;
      script_timeout_ = words.size() > 1 ? std::stoi(words[1]) : 600;
      return;
    } else if (cmd == "wait_autosave") {
      script_wait_autosave_ = autosaves_;
      script_timeout_ = 2000;
      return;
    } else if (cmd == "hang") {
      script_hang_ = true;
      log("script: hanging (waiting to be killed)");
      return;
    } else if (cmd == "quit") {
      quit_ = true;
      return;
    } else if (cmd == "edit" && words.size() >= 3) {
      // edit MODE FILE :: OLD => NEW   (MODE: inplace, rename, recreate, halfwrite)
      size_t sep = line.find(" :: "), arrow = line.find(" => ");
      if (sep == std::string::npos || arrow == std::string::npos || arrow < sep) return (void)script_fail("edit needs ' :: OLD => NEW'");
      std::string mode = words[1], file = words[2];
      std::string from = line.substr(sep + 4, arrow - sep - 4), to = line.substr(arrow + 4);
      std::string text;
      if (!read_file(file, &text, nullptr)) return (void)script_fail(file + ": cannot read");
      size_t at = text.find(from);
      if (at == std::string::npos) return (void)script_fail(file + ": '" + from + "' not found");
      text.replace(at, from.size(), to);
      if (mode == "inplace") {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out << text;
      } else if (mode == "rename") {
        std::string tmp = file + ".~new";
        { std::ofstream out(tmp, std::ios::binary | std::ios::trunc); out << text; }
        fs::rename(tmp, file);
      } else if (mode == "recreate") {
        fs::remove(file);
        std::this_thread::sleep_for(milliseconds(15));
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out << text;
      } else if (mode == "halfwrite") {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out << text.substr(0, text.size() / 2);
        out.flush();
        std::this_thread::sleep_for(milliseconds(12));
        out << text.substr(text.size() / 2);
      } else {
        return (void)script_fail("unknown edit mode " + mode);
      }
    } else if (cmd == "burst" && words.size() >= 3) {
      // burst N FILE :: OLD => NEW: N rapid in-place saves alternating between the file and the file with
      // OLD replaced by NEW, ending on the file as it was.
      size_t sep = line.find(" :: "), arrow = line.find(" => ");
      if (sep == std::string::npos || arrow == std::string::npos || arrow < sep) return (void)script_fail("burst needs ' :: OLD => NEW'");
      int n = std::stoi(words[1]);
      std::string file = words[2], text;
      if (!read_file(file, &text, nullptr)) return (void)script_fail(file + ": cannot read");
      std::string from = line.substr(sep + 4, arrow - sep - 4), to = line.substr(arrow + 4), other = text;
      size_t at = other.find(from);
      if (at == std::string::npos) return (void)script_fail(file + ": '" + from + "' not found");
      other.replace(at, from.size(), to);
      for (int i = 0; i < n; ++i) {
        std::ofstream out(file, std::ios::binary | std::ios::trunc);
        out << (i % 2 ? text : other);
      }
      std::ofstream out(file, std::ios::binary | std::ios::trunc);
      out << text;
    } else if (cmd == "set" && words.size() >= 4) {
      int node = std::stoi(words[1]);
      const Node* n = doc_.graph().find(node);
      const NodeType* t = n ? Registry::instance().find(n->type) : nullptr;
      const ParamDesc* d = t ? t->param(words[2]) : nullptr;
      if (!d) return (void)script_fail("set: node " + words[1] + " has no parameter " + words[2]);
      Value v = d->def;
      if (v.kind == ParamKind::Enum || v.kind == ParamKind::Texture) v.str = words[3];
      else
        for (int i = 0; i < component_count(v.kind) && i + 3 < int(words.size()); ++i) v.num[i] = std::stod(words[3 + i]);
      std::string err;
      if (!doc_.set_param(node, words[2], v, false, &err)) return (void)script_fail(err);
    } else if (cmd == "expect_param" && words.size() >= 4) {
      const Node* n = doc_.graph().find(std::stoi(words[1]));
      const Value* v = n ? doc_.graph().param(*n, words[2]) : nullptr;
      if (!v || std::fabs(v->num[0] - std::stod(words[3])) > 1e-9)
        return (void)script_fail("expected node " + words[1] + " " + words[2] + " = " + words[3] +
                                 (v ? ", it is " + glsl_float(v->num[0]) : ", it has none"));
    } else if (cmd == "expect_error" && words.size() >= 2) {
      int node = std::stoi(words[1]);
      bool found = false;
      for (const auto& i : issues_[node]) found |= i.error;
      if (!found) return (void)script_fail("expected an error on node " + words[1]);
      log("script: node " + words[1] + " shows: " + issues_[node].front().text);
    } else if (cmd == "expect_clean") {
      for (const auto& [n, list] : issues_)
        for (const auto& i : list)
          if (i.error) return (void)script_fail("unexpected error on node " + std::to_string(n) + ": " + i.text);
      if (!build_error_.empty() || !have_program_) return (void)script_fail("the last build failed: " + build_error_);
    } else if (cmd == "expect_dirty" && words.size() >= 2) {
      if (doc_.dirty() != (words[1] == "yes")) return (void)script_fail(std::string("the document is ") + (doc_.dirty() ? "" : "not ") + "dirty");
    } else if (cmd == "expect_prompt") {
      if (!ask_recovery_) return (void)script_fail("no recovery prompt is shown");
    } else if (cmd == "capture" && words.size() >= 2) {
      capture_preview(words[1]);
    } else if ((cmd == "expect_same" || cmd == "expect_differ") && words.size() >= 3) {
      auto a = captures_.find(words[1]), b = captures_.find(words[2]);
      if (a == captures_.end() || b == captures_.end()) return (void)script_fail("no such capture");
      bool same = a->second == b->second;
      if (same != (cmd == "expect_same"))
        return (void)script_fail("captures " + words[1] + " and " + words[2] + (same ? " are the same" : " differ"));
    } else if (cmd == "screenshot" && words.size() >= 2) {
      opt_.screenshot = words[1];
      screenshot_now_ = true;
      return;
    } else if (cmd == "select" && words.size() >= 2) {
      selected_ = {std::stoi(words[1])};
    } else if (cmd == "undo") {
      doc_.undo();
    } else if (cmd == "redo") {
      doc_.redo();
    } else if (cmd == "save") {
      if (!save(false)) return (void)script_fail("save failed");
    } else if (cmd == "compare" && words.size() >= 2) {
      compare_ = words[1] != "off";
      if (compare_) method_b_ = words[1];
    } else if (cmd == "copy" && words.size() >= 3) {
      // copy SRC DST: as a user dropping a file into a folder (written beside it, then renamed into place).
      std::string text;
      if (!read_file(words[1], &text, nullptr)) return (void)script_fail(words[1] + ": cannot read");
      std::string tmp = words[2] + ".~new";
      { std::ofstream out(tmp, std::ios::binary | std::ios::trunc); out << text; }
      fs::rename(tmp, words[2]);
    } else if (cmd == "remove" && words.size() >= 2) {
      fs::remove(words[1]);
    } else if (cmd == "wait_stage" && words.size() >= 2) {
      // wait_stage ID [present|absent]: until the registry has (or no longer has) the stage.
      bool want = words.size() < 3 || words[2] != "absent";
      if ((Registry::instance().find(words[1]) != nullptr) != want) {
        --script_pc_;
        if (++script_stage_frames_ > 600) return (void)script_fail("stage " + words[1] + (want ? " never appeared" : " never went away"));
        return;
      }
      script_stage_frames_ = 0;
    } else if (cmd == "expect_palette" && words.size() >= 2) {
      // The palette lists the registry: the stage must be there (and marked as a user stage when it is one).
      const NodeType* t = Registry::instance().find(words[1]);
      if (!t) return (void)script_fail("the palette has no " + words[1]);
      log("script: palette has " + t->id + (t->user ? " [user] from " + t->source.string() : ""));
    } else if (cmd == "set_type" && words.size() >= 3) {
      std::string err;
      if (!doc_.set_type(std::stoi(words[1]), words[2], &err)) return (void)script_fail("set_type: " + err);
    } else if (cmd == "log") {
      log(line.substr(4));
    } else {
      return (void)script_fail("unknown command: " + line);
    }
  }
}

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
    status("screenshot failed: " + err, true);
    return false;
  }
  log("screenshot " + path.string() + " (" + std::to_string(w) + "x" + std::to_string(h) + ")");
  return true;
}

// ---- the loop ----------------------------------------------------------------------------------------

int App::run() {
  if (quit_) return exit_code_;
  if (opt_.material) {
    std::string err;
    if (!open(*opt_.material, &err)) {
      std::fprintf(stderr, "relief-editor: %s", err.c_str());
      if (err.back() != '\n') std::fputc('\n', stderr);
      return 1;
    }
  } else {
    open_default();
  }
  while (!quit_) {
    glfwPollEvents();
    if (glfwWindowShouldClose(window_)) {
      glfwSetWindowShouldClose(window_, GLFW_FALSE);
      request("quit");
    }
    handle_file_changes();
    poll_stage_folders();
    script_step();
    apply_changes();
    autosave();

    ImGui_NewFrame();
    draw_menu();
    draw_canvas();
    draw_code();
    draw_preview();
    draw_inspector();
    draw_status();
    draw_modals();
    ImGui_Render();

    ++frame_;
    bool last = opt_.frames >= 0 && frame_ >= opt_.frames;
    if ((last && opt_.screenshot) || screenshot_now_) {
      screenshot(*opt_.screenshot);
      screenshot_now_ = false;
    }
    glfwSwapBuffers(window_);
    if (pending_latency_) {
      glFinish();
      double ms = duration<double, std::milli>(system_clock::now() - *pending_latency_).count();
      last_reload_ms_ = ms;
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.1f ms", ms);
      log("reload latency: " + pending_latency_what_ + ": " + buf + " from the file's change to the first frame drawn");
      pending_latency_.reset();
    }
    if (last) quit_ = true;
  }
  return exit_code_;
}

}  // namespace relief::editor
