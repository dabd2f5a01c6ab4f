#include "editor/script.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/util/atomic_file.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "editor/canvas_panel.hpp"
#include "editor/compare_panel.hpp"
#include "editor/files_panel.hpp"
#include "editor/fit_panel.hpp"
#include "editor/preview_panel.hpp"

namespace fs = std::filesystem;
using namespace std::chrono;

namespace relief::editor {

namespace {

std::vector<std::string> split_ws(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

// The " :: OLD => NEW" that ends an edit or burst line.
bool replacement(const std::string& line, std::string* from, std::string* to) {
  size_t sep = line.find(" :: "), arrow = line.find(" => ");
  if (sep == std::string::npos || arrow == std::string::npos || arrow < sep) return false;
  *from = line.substr(sep + 4, arrow - sep - 4);
  *to = line.substr(arrow + 4);
  return true;
}

}  // namespace

const std::map<std::string, Script::Command, std::less<>>& Script::commands() {
  static const std::map<std::string, Command, std::less<>> table = {
      {"wait", {0, &Script::wait, "wait [N]: let N frames pass (1)"}},
      {"wait_ms", {1, &Script::wait_ms, "wait_ms MS: let MS milliseconds pass"}},
      {"wait_reload", {0, &Script::wait_reload,
                       "wait_reload [FRAMES]: the next hot reload (ok or failed) and the frame drawn after it"}},
      {"wait_autosave", {0, &Script::wait_autosave, "wait_autosave: the next autosave"}},
      {"wait_stage", {1, &Script::wait_stage,
                      "wait_stage ID [present|absent]: until the registry has the stage (or no longer has it)"}},
      {"hang", {0, &Script::hang, "hang: stop reading commands (to be killed)"}},
      {"quit", {0, &Script::quit, "quit: quit without asking"}},
      {"log", {0, &Script::log, "log TEXT: print TEXT"}},
      {"edit", {2, &Script::edit,
                "edit MODE FILE :: OLD => NEW: replace the first OLD as another program would save (MODE: inplace, "
                "rename, recreate, halfwrite)"}},
      {"burst", {2, &Script::burst,
                 "burst N FILE :: OLD => NEW: N rapid saves alternating with the edited file, ending as it was"}},
      {"copy", {2, &Script::copy, "copy SRC DST: SRC dropped in as DST (written beside it, then renamed into place)"}},
      {"remove", {1, &Script::remove, "remove FILE: delete FILE"}},
      {"mkdir", {1, &Script::make_dir, "mkdir DIR: make the folder DIR (and its parents)"}},
      {"request", {1, &Script::request,
                   "request new|open|quit: as the menu does (asks first when there are unsaved changes)"}},
      {"palette", {0, &Script::palette, "palette [TEXT]: open the stage palette with TEXT in its search box"}},
      {"set", {3, &Script::set, "set NODE PARAM VALUE...: set a parameter through the document (as the inspector)"}},
      {"set_type", {2, &Script::set_type, "set_type NODE TYPE: swap the node's type (as the inspector's type box)"}},
      {"select", {1, &Script::select, "select NODE: select only NODE"}},
      {"undo", {0, &Script::undo, "undo: as Edit > Undo"}},
      {"redo", {0, &Script::redo, "redo: as Edit > Redo"}},
      {"save", {0, &Script::save, "save: as File > Save"}},
      {"compare", {1, &Script::compare, "compare METHOD|off: compare mode against METHOD, or off"}},
      {"fit", {3, &Script::fit,
               "fit MIN MAX BUDGET [quick|full] [time|fetches] [ID,ID...]: start the Fit panel's fit (quick, time, every stage)"}},
      {"fit_scene", {1, &Script::fit_scene,
                     "fit_scene BUDGET_PX [all|view] [WIDTH] [time|fetches]: the Fit panel's fit for the loaded scene (all its "
                     "cameras, 240 wide, by time)"}},
      {"overlay", {1, &Script::overlay, "overlay off|branch|error: the preview's overlay on the scene"}},
      {"wait_overlay", {0, &Script::wait_overlay, "wait_overlay: until the overlay is traced for the view shown; fails on its error"}},
      {"wait_fit", {0, &Script::wait_fit, "wait_fit: until the fit is done; fails when it fails"}},
      {"apply_fit", {0, &Script::apply_fit, "apply_fit: the Fit panel's Apply"}},
      {"full_check", {0, &Script::full_check, "full_check: the Fit panel's Full check after a quick first pass (wait_fit waits for it)"}},
      {"screenshot", {1, &Script::screenshot, "screenshot PNG: the window to PNG at the end of this frame"}},
      {"capture", {1, &Script::capture, "capture TAG: grab the preview's pixels"}},
      {"expect_asking", {0, &Script::expect_asking, "expect_asking: the unsaved-changes prompt is showing"}},
      {"expect_prompt", {0, &Script::expect_prompt, "expect_prompt: the restore prompt is showing"}},
      {"note_reloads", {0, &Script::note_reloads, "note_reloads: remember the reload count for expect_no_reload"}},
      {"expect_no_reload", {0, &Script::expect_no_reload, "expect_no_reload: no reload happened since note_reloads"}},
      {"expect_compare", {0, &Script::expect_compare, "expect_compare: compare mode measured both methods; logs them"}},
      {"expect_param", {3, &Script::expect_param, "expect_param NODE PARAM VALUE: the parameter is VALUE"}},
      {"expect_error", {1, &Script::expect_error, "expect_error NODE: an error is shown on NODE"}},
      {"expect_clean", {0, &Script::expect_clean, "expect_clean: no errors and the last build succeeded"}},
      {"expect_links_clear", {0, &Script::expect_links_clear, "expect_links_clear: no link is drawn under a node it does not join"}},
      {"expect_status_line", {1, &Script::expect_status_line,
                              "expect_status_line TEXT: the status bar's one line (first line and a count of the rest) holds TEXT"}},
      {"expect_dirty", {1, &Script::expect_dirty, "expect_dirty yes|no: the document has unsaved changes, or not"}},
      {"expect_status", {1, &Script::expect_status, "expect_status [!]TEXT: the status bar shows TEXT (with !: does not)"}},
      {"expect_same", {2, &Script::expect_same_or_differ, "expect_same A B: two captures are identical"}},
      {"expect_differ", {2, &Script::expect_same_or_differ, "expect_differ A B: two captures differ"}},
      {"expect_palette", {1, &Script::expect_palette, "expect_palette ID: the palette lists the stage"}},
  };
  return table;
}

bool Script::load(const fs::path& file) {
  std::ifstream in(file);
  bool ok = bool(in);
  for (std::string line; std::getline(in, line);) lines_.push_back(line);
  return ok;
}

Script::Next Script::fail(const std::string& why) {
  std::fprintf(stderr, "relief-editor: script line %zu: %s\n", pc_, why.c_str());
  s_.requests.exit_code = 1;
  s_.requests.quit = true;
  return Next::Frame;
}

bool Script::waiting() {
  if (wait_frames_ > 0) {
    --wait_frames_;
    return true;
  }
  // Waiting for a counter (reloads, autosaves) to pass the value it had when the wait began.
  auto counting = [&](int& since, int counter, const char* what) {
    if (since < 0) return false;
    if (counter <= since) {
      if (--timeout_ <= 0) fail(std::string("no ") + what + " happened");
      return true;
    }
    since = -1;
    return false;
  };
  if (wait_reload_ >= 0) {
    if (!counting(wait_reload_, t_.reload_events, "reload")) wait_frames_ = 1;  // then the frame drawn with it
    return true;
  }
  if (counting(wait_autosave_, t_.files.autosaves(), "autosave")) return true;
  if (hang_) return true;
  if (wait_until_ > 0) {
    if (now_s() < wait_until_) return true;
    wait_until_ = 0;
  }
  return false;
}

void Script::step() {
  if (pc_ >= lines_.size() || s_.requests.quit) return;
  if (waiting()) return;
  while (pc_ < lines_.size() && !s_.requests.quit) {
    std::string line = lines_[pc_++];
    // Variables.
    auto subst = [&](const std::string& var, const std::string& value) {
      for (size_t p; (p = line.find(var)) != std::string::npos;) line.replace(p, var.size(), value);
    };
    subst("$SHADERS", resource_dirs().shaders.string());
    subst("$MATERIAL_DIR", s_.doc.path().parent_path().string());
    subst("$MATERIAL", s_.doc.path().string());
    auto words = split_ws(line);
    if (words.empty() || words[0][0] == '#') continue;
    s_.log.print("script: " + line);
    auto it = commands().find(words[0]);
    if (it == commands().end() || words.size() - 1 < it->second.min_args) {
      fail("unknown command: " + line);
      return;
    }
    if ((this->*it->second.run)(Args{line, words}) == Next::Frame) return;
  }
}

// ---- waits and flow ----------------------------------------------------------------------------------

Script::Next Script::wait(const Args& a) {
  wait_frames_ = a.words.size() > 1 ? std::stoi(a.words[1]) : 1;
  return Next::Frame;
}

Script::Next Script::wait_ms(const Args& a) {
  wait_until_ = now_s() + std::stod(a.words[1]) / 1000.0;
  return Next::Frame;
}

Script::Next Script::wait_reload(const Args& a) {
  wait_reload_ = t_.reload_events;
  timeout_ = a.words.size() > 1 ? std::stoi(a.words[1]) : 600;
  return Next::Frame;
}

Script::Next Script::wait_autosave(const Args&) {
  wait_autosave_ = t_.files.autosaves();
  timeout_ = 2000;
  return Next::Frame;
}

Script::Next Script::wait_stage(const Args& a) {
  // wait_stage ID [present|absent]: until the registry has (or no longer has) the stage. The line runs
  // again each frame until then.
  bool want = a.words.size() < 3 || a.words[2] != "absent";
  if ((Registry::instance().find(a.words[1]) != nullptr) != want) {
    --pc_;
    if (++stage_frames_ > 600) return fail("stage " + a.words[1] + (want ? " never appeared" : " never went away"));
    return Next::Frame;
  }
  stage_frames_ = 0;
  return Next::Line;
}

Script::Next Script::hang(const Args&) {
  hang_ = true;
  s_.log.print("script: hanging (waiting to be killed)");
  return Next::Frame;
}

Script::Next Script::quit(const Args&) {
  s_.requests.quit = true;
  return Next::Frame;
}

Script::Next Script::log(const Args& a) {
  s_.log.print(a.line.substr(4));
  return Next::Line;
}

// ---- files on disk -----------------------------------------------------------------------------------

Script::Next Script::edit(const Args& a) {
  // edit MODE FILE :: OLD => NEW   (MODE: inplace, rename, recreate, halfwrite)
  std::string from, to;
  if (!replacement(a.line, &from, &to)) return fail("edit needs ' :: OLD => NEW'");
  const std::string &mode = a.words[1], &file = a.words[2];
  std::string text;
  if (!read_file(file, &text, nullptr)) return fail(file + ": cannot read");
  size_t at = text.find(from);
  if (at == std::string::npos) return fail(file + ": '" + from + "' not found");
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
    return fail("unknown edit mode " + mode);
  }
  return Next::Line;
}

Script::Next Script::burst(const Args& a) {
  // burst N FILE :: OLD => NEW: N rapid in-place saves alternating between the file and the file with
  // OLD replaced by NEW, ending on the file as it was.
  std::string from, to;
  if (!replacement(a.line, &from, &to)) return fail("burst needs ' :: OLD => NEW'");
  int n = std::stoi(a.words[1]);
  std::string file = a.words[2], text;
  if (!read_file(file, &text, nullptr)) return fail(file + ": cannot read");
  std::string other = text;
  size_t at = other.find(from);
  if (at == std::string::npos) return fail(file + ": '" + from + "' not found");
  other.replace(at, from.size(), to);
  for (int i = 0; i < n; ++i) {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out << (i % 2 ? text : other);
  }
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  return Next::Line;
}

Script::Next Script::copy(const Args& a) {
  // copy SRC DST: as a user dropping a file into a folder (written beside it, then renamed into place).
  std::string text;
  if (!read_file(a.words[1], &text, nullptr)) return fail(a.words[1] + ": cannot read");
  std::string tmp = a.words[2] + ".~new";
  { std::ofstream out(tmp, std::ios::binary | std::ios::trunc); out << text; }
  fs::rename(tmp, a.words[2]);
  return Next::Line;
}

Script::Next Script::remove(const Args& a) {
  fs::remove(a.words[1]);
  return Next::Line;
}

Script::Next Script::make_dir(const Args& a) {
  std::error_code ec;
  fs::create_directories(a.words[1], ec);
  if (ec) return fail("mkdir " + a.words[1] + ": " + ec.message());
  return Next::Line;
}

// ---- editing, as the UI does -------------------------------------------------------------------------

Script::Next Script::request(const Args& a) {
  t_.files.request(a.words[1]);  // new, open, quit: asks first when there are unsaved changes
  return Next::Line;
}

Script::Next Script::palette(const Args& a) {
  t_.canvas.open_palette(glm::vec2(600.0f, 450.0f));
  if (a.words.size() >= 2) t_.canvas.prefill_palette(a.words[1]);
  return Next::Line;
}

Script::Next Script::set(const Args& a) {
  const auto& words = a.words;
  int node = std::stoi(words[1]);
  const Node* n = s_.doc.graph().find(node);
  const NodeType* t = n ? Registry::instance().find(n->type) : nullptr;
  const ParamDesc* d = t ? t->param(words[2]) : nullptr;
  if (!d) return fail("set: node " + words[1] + " has no parameter " + words[2]);
  Value v = d->def;
  if (v.kind == ParamKind::Enum || v.kind == ParamKind::Texture) v.str = words[3];
  else
    for (int i = 0; i < component_count(v.kind) && i + 3 < int(words.size()); ++i) v.num[i] = std::stod(words[3 + i]);
  std::string err;
  if (!s_.doc.set_param(node, words[2], v, false, &err)) return fail(err);
  return Next::Line;
}

Script::Next Script::set_type(const Args& a) {
  std::string err;
  if (!s_.doc.set_type(std::stoi(a.words[1]), a.words[2], &err)) return fail("set_type: " + err);
  return Next::Line;
}

Script::Next Script::select(const Args& a) {
  s_.selected = {std::stoi(a.words[1])};
  return Next::Line;
}

Script::Next Script::undo(const Args&) {
  s_.doc.undo();
  return Next::Line;
}

Script::Next Script::redo(const Args&) {
  s_.doc.redo();
  return Next::Line;
}

Script::Next Script::save(const Args&) {
  if (!t_.files.save(false)) return fail("save failed");
  return Next::Line;
}

Script::Next Script::compare(const Args& a) {
  t_.compare.on = a.words[1] != "off";
  if (t_.compare.on) t_.compare.method_b = a.words[1];
  return Next::Line;
}

Script::Next Script::fit(const Args& a) {
  bool quick = a.words.size() < 5 || a.words[4] != "full";
  bool fetches = a.words.size() >= 6 && a.words[5] == "fetches";
  std::vector<std::string> methods;
  if (a.words.size() >= 7) {
    std::stringstream ss(a.words[6]);
    for (std::string id; std::getline(ss, id, ',');) methods.push_back(id);
  }
  if (!t_.fit.start(std::stod(a.words[1]), std::stod(a.words[2]), std::stod(a.words[3]), quick, fetches, methods))
    return fail("fit did not start: " + t_.fit.error());
  fit_frames_ = 0;
  return Next::Frame;
}

Script::Next Script::fit_scene(const Args& a) {
  bool all = a.words.size() < 3 || a.words[2] != "view";
  int width = a.words.size() >= 4 ? std::stoi(a.words[3]) : 240;
  bool fetches = a.words.size() >= 5 && a.words[4] == "fetches";
  if (!t_.fit.start_scene(std::stod(a.words[1]), all, std::clamp(width, 16, 1920), fetches))
    return fail("the scene fit did not start: " + t_.fit.error());
  fit_frames_ = 0;
  return Next::Frame;
}

Script::Next Script::overlay(const Args& a) {
  const std::string& m = a.words[1];
  if (m != "off" && m != "branch" && m != "error") return fail("overlay: expected off, branch or error, not " + m);
  t_.preview.overlay().mode = m == "off" ? SceneOverlay::Mode::Off : m == "branch" ? SceneOverlay::Mode::Branch : SceneOverlay::Mode::Error;
  fit_frames_ = 0;
  return Next::Frame;
}

Script::Next Script::wait_overlay(const Args&) {
  const SceneOverlay& o = t_.preview.overlay();
  if (o.settled() && !o.error().empty()) return fail("the overlay failed: " + o.error());
  if (!o.ready()) {
    --pc_;
    if (++fit_frames_ > 20000) return fail("the overlay was not traced (is a scene shown?)");
    return Next::Frame;
  }
  return Next::Line;
}

Script::Next Script::wait_fit(const Args&) {
  if (t_.fit.running()) {
    --pc_;
    if (++fit_frames_ > 100000) return fail("the fit did not finish");
    return Next::Frame;
  }
  if (!t_.fit.finished()) return fail("the fit failed: " + t_.fit.error());
  return Next::Line;
}

Script::Next Script::full_check(const Args&) {
  if (!t_.fit.check_fully()) return fail("no quick first pass to check fully");
  fit_frames_ = 0;
  return Next::Frame;
}

Script::Next Script::apply_fit(const Args&) {
  if (!t_.fit.apply()) return fail("no fit to apply");
  return Next::Frame;
}

Script::Next Script::screenshot(const Args& a) {
  s_.requests.take_screenshot(a.words[1]);
  return Next::Frame;
}

Script::Next Script::capture(const Args& a) {
  captures_[a.words[1]] = t_.preview.pixels();
  return Next::Line;
}

// ---- checks ------------------------------------------------------------------------------------------

Script::Next Script::expect_asking(const Args&) {
  if (!t_.files.asking_unsaved()) return fail("the unsaved-changes prompt is not shown");
  return Next::Line;
}

Script::Next Script::expect_prompt(const Args&) {
  if (!t_.files.asking_recovery()) return fail("no recovery prompt is shown");
  return Next::Line;
}

Script::Next Script::note_reloads(const Args&) {
  noted_reloads_ = t_.reload_events;
  return Next::Line;
}

Script::Next Script::expect_no_reload(const Args&) {
  if (t_.reload_events != noted_reloads_)
    return fail(std::to_string(t_.reload_events - noted_reloads_) + " reloads happened since note_reloads");
  return Next::Line;
}

Script::Next Script::expect_compare(const Args&) {
  for (const ComparePanel::Measure* m : {&t_.compare.heat_a(), &t_.compare.heat_b()}) {
    if (!m->ok || !m->heat) return fail("compare mode has no measurement: " + m->error);
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "compare: %s vs exact (%dx%d rays, view %g deg, azimuth %g deg): mean %.4f p95 %.4f max %.3f texels, "
                  "hidden %.2f%%, no hit %.2f%%, %.1f fetches",
                  m->method.c_str(), m->rays, m->rays, m->view_angle, m->azimuth, m->metrics.mean, m->metrics.p95,
                  m->metrics.max, 100 * m->metrics.wrong_surface, 100 * m->metrics.no_hit, m->metrics.fetches);
    s_.log.print(buf);
  }
  return Next::Line;
}

Script::Next Script::expect_param(const Args& a) {
  const auto& words = a.words;
  const Node* n = s_.doc.graph().find(std::stoi(words[1]));
  const Value* v = n ? s_.doc.graph().param(*n, words[2]) : nullptr;
  if (!v || std::fabs(v->num[0] - std::stod(words[3])) > 1e-9)
    return fail("expected node " + words[1] + " " + words[2] + " = " + words[3] +
                (v ? ", it is " + glsl_float(v->num[0]) : ", it has none"));
  return Next::Line;
}

Script::Next Script::expect_error(const Args& a) {
  int node = std::stoi(a.words[1]);
  bool found = false;
  for (const auto& i : s_.build.issues[node]) found |= i.error;
  if (!found) return fail("expected an error on node " + a.words[1]);
  s_.log.print("script: node " + a.words[1] + " shows: " + s_.build.issues[node].front().text);
  return Next::Line;
}

Script::Next Script::expect_links_clear(const Args&) {
  const auto& under = t_.canvas.links_under_nodes();
  if (!under.empty()) return fail(under.front() + (under.size() > 1 ? " (and " + std::to_string(under.size() - 1) + " more)" : ""));
  s_.log.print("script: links clear of the nodes");
  return Next::Line;
}

Script::Next Script::expect_status_line(const Args& a) {
  std::string text = a.line.substr(a.line.find(a.words[1], a.line.find(a.words[0]) + a.words[0].size()));
  std::string line = s_.log.status_line();
  if (line.find('\n') != std::string::npos) return fail("the status line has a line break: " + line);
  if (line.find(text) == std::string::npos) return fail("the status line is \"" + line + "\", not with \"" + text + "\"");
  s_.log.print("script: status line: " + line);
  return Next::Line;
}

Script::Next Script::expect_clean(const Args&) {
  for (const auto& [n, list] : s_.build.issues)
    for (const auto& i : list)
      if (i.error) return fail("unexpected error on node " + std::to_string(n) + ": " + i.text);
  if (!s_.build.error.empty() || !s_.build.have_program) return fail("the last build failed: " + s_.build.error);
  return Next::Line;
}

Script::Next Script::expect_status(const Args& a) {
  std::string text = a.line.substr(a.line.find(a.words[1], a.line.find(a.words[0]) + a.words[0].size()));
  bool absent = text[0] == '!';
  if (absent) text = text.substr(1);
  bool shown = s_.log.status_text().find(text) != std::string::npos;
  if (shown == absent) return fail("the status bar " + std::string(absent ? "shows" : "does not show") + " \"" + text + "\": " + s_.log.status_text());
  return Next::Line;
}

Script::Next Script::expect_dirty(const Args& a) {
  if (s_.doc.dirty() != (a.words[1] == "yes"))
    return fail(std::string("the document is ") + (s_.doc.dirty() ? "" : "not ") + "dirty");
  return Next::Line;
}

Script::Next Script::expect_same_or_differ(const Args& a) {
  const auto& words = a.words;
  auto x = captures_.find(words[1]), y = captures_.find(words[2]);
  if (x == captures_.end() || y == captures_.end()) return fail("no such capture");
  bool same = x->second == y->second;
  if (same != (words[0] == "expect_same"))
    return fail("captures " + words[1] + " and " + words[2] + (same ? " are the same" : " differ"));
  return Next::Line;
}

Script::Next Script::expect_palette(const Args& a) {
  // The palette lists the registry: the stage must be there (and marked as a user stage when it is one).
  const NodeType* t = Registry::instance().find(a.words[1]);
  if (!t) return fail("the palette has no " + a.words[1]);
  s_.log.print("script: palette has " + t->id + (t->user ? " [user] from " + t->source.string() : ""));
  return Next::Line;
}

}  // namespace relief::editor
