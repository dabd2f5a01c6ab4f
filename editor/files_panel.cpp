#include "editor/files_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "core/util/atomic_file.hpp"
#include "export/package.hpp"
#include "core/model/material_io.hpp"
#include "core/model/new_material.hpp"
#include "core/util/paths.hpp"

namespace fs = std::filesystem;

namespace relief::editor {

namespace {
fs::path recent_file() { return Document::recovery_dir().parent_path() / "recent.txt"; }
}  // namespace

FilesPanel::FilesPanel(Document& doc, Log& log, Requests& requests, std::string restore, int autosave_ms, Hooks hooks)
    : doc_(doc),
      log_(log),
      requests_(requests),
      restore_(std::move(restore)),
      autosave_ms_(autosave_ms),
      hooks_(std::move(hooks)) {
  std::ifstream in(recent_file());
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && recent_.size() < 10) recent_.push_back(line);
}

bool FilesPanel::open(const fs::path& path, std::string* error) {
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
  log_.status("opened " + doc_.path().string());
  return true;
}

void FilesPanel::open_default() {
  LoadResult r = load_default_material();
  Graph g = r.graph ? *r.graph : Graph{};
  doc_.reset(std::move(g), {});
  after_open();
  log_.status("the embedded default material (untitled: save as to keep it)");
}

void FilesPanel::new_material() {
  // A material from the user's own height map (as relief new does): ask for it.
  fs::path start = doc_.path().empty() ? fs::current_path() : doc_.path().parent_path();
  ask_path("new", start / "");
}

void FilesPanel::new_from_height(const fs::path& height) {
  std::error_code ec;
  if (!fs::is_regular_file(height, ec)) {
    log_.status("new material: " + height.string() + " is not a file: pick a height map", true);
    return;
  }
  NewMaterialOptions o;
  o.height = height;
  std::string err;
  // Texture paths relative to the height map's folder; Save as rebases them to wherever the material goes.
  auto g = relief::new_material(o, fs::absolute(height).parent_path(), &err);
  if (!g) {
    log_.status("new material: " + err, true);
    return;
  }
  doc_.discard_recovery();
  doc_.reset(std::move(*g), {});
  after_open();
  log_.status("new material from " + height.filename().string() + " (untitled: Save as to keep it)");
}

void FilesPanel::after_open() {
  hooks_.opened();
  autosaved_revision_ = doc_.revision();
  recovery_ = Document::find_recovery(doc_.path());
  if (!recovery_) return;
  log_.print("recovery: found " + recovery_->file.string());
  if (restore_ == "yes") {
    LoadResult r = parse_material(recovery_->text, recovery_->file.string(), doc_.graph().base_dir);
    if (r.graph) {
      doc_.replace(*r.graph, "restore autosaved graph");
      log_.print("recovery: restored the autosaved graph");
    }
    recovery_.reset();
  } else if (restore_ == "no") {
    doc_.discard_recovery();
    log_.print("recovery: discarded");
    recovery_.reset();
  } else {
    ask_recovery_ = true;
    log_.print("recovery: asking whether to restore");
  }
}

void FilesPanel::remember_recent(const fs::path& p) {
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

void FilesPanel::ask_path(const std::string& action, const fs::path& initial) {
  path_action_ = action;
  std::snprintf(path_buf_, sizeof path_buf_, "%s", initial.c_str());
  ask_path_ = true;
}

void FilesPanel::ask_save_as() {
  ask_path("save_as", doc_.path().empty() ? (fs::current_path() / "material.json") : doc_.path());
}

bool FilesPanel::save(bool as, const fs::path& as_path) {
  std::string err;
  if (!as && doc_.path().empty()) {
    ask_save_as();
    return false;
  }
  if (as && as_path.empty()) {  // no file name: ask for one
    ask_save_as();
    return false;
  }
  fs::path target = as ? as_path : doc_.path();
  // What is written must be what `relief validate` accepts: texture paths inside the material's library.
  if (std::string why; !paths_allowed_at(target, &why)) {
    log_.status("not saved: " + why, true);
    offer_copy_ = target;  // offers to copy the textures beside it (draw_copy_prompt)
    return false;
  }
  bool ok = as ? doc_.save_as(target, &err) : doc_.save(&err);
  if (!ok) {
    log_.status("save failed: " + err, true);
    return false;
  }
  hooks_.saved();
  remember_recent(doc_.path());
  log_.status("saved " + doc_.path().string());
  return true;
}

void FilesPanel::request(const std::string& action) {
  if (doc_.dirty()) {
    pending_action_ = action;
    ask_unsaved_ = true;
    return;
  }
  do_action(action);
}

void FilesPanel::do_action(const std::string& action) {
  if (action == "quit") {
    doc_.discard_recovery();
    requests_.quit = true;
  } else if (action == "new") {
    doc_.discard_recovery();
    new_material();
  } else if (action == "open") {
    ask_path("open", doc_.path().empty() ? resource_dirs().assets / "materials" : doc_.path().parent_path());
  } else if (action.rfind("open:", 0) == 0) {
    doc_.discard_recovery();
    std::string err;
    if (!open(action.substr(5), &err)) log_.status(err, true);
  }
}

void FilesPanel::autosave() {
  double t = now_s();
  if (!doc_.dirty()) {
    if (autosaved_revision_ != doc_.revision()) {
      doc_.discard_recovery();  // back to what the file says: nothing to recover
      autosaved_revision_ = doc_.revision();
    }
    return;
  }
  if (doc_.revision() == autosaved_revision_ || (t - last_autosave_) * 1000.0 < autosave_ms_) return;
  std::string err;
  if (doc_.write_recovery(&err)) {
    autosaved_revision_ = doc_.revision();
    last_autosave_ = t;
    ++autosaves_;
    log_.print("autosaved to " + Document::recovery_path(doc_.path()).string());
  } else {
    log_.status("autosave failed: " + err, true);
    last_autosave_ = t;
  }
}

// ---- the File menu and the prompts -------------------------------------------------------------------

void FilesPanel::draw_menu() {
  if (!ImGui::BeginMenu("File")) return;
  if (ImGui::MenuItem("New", "Ctrl+N")) request("new");
  if (ImGui::MenuItem("Open...", "Ctrl+O")) request("open");
  if (ImGui::BeginMenu("Open recent", !recent_.empty())) {
    for (const auto& r : recent_)
      if (ImGui::MenuItem(r.c_str())) request("open:" + r.string());
    ImGui::EndMenu();
  }
  if (ImGui::MenuItem("Reload from disk", nullptr, false, !doc_.path().empty())) {
    LoadResult r = load_material(doc_.path());
    if (r.graph) {
      doc_.replace(std::move(*r.graph), "reload from disk");
      doc_.mark_saved();
    } else {
      log_.status("cannot reload: " + (r.diagnostics.empty() ? std::string("unreadable") : format(r.diagnostics.front())), true);
    }
  }
  ImGui::Separator();
  if (ImGui::MenuItem("Save", "Ctrl+S")) save(false);
  if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S")) ask_save_as();
  if (ImGui::MenuItem("Export shaders...")) ask_path("export", fs::current_path() / "exported");
  ImGui::Separator();
  if (ImGui::MenuItem("Open scene...")) ask_path("scene", fs::current_path() / "");
  ImGui::Separator();
  if (ImGui::MenuItem("Quit")) request("quit");
  ImGui::EndMenu();
}

void FilesPanel::draw_prompts() {
  if (screenshot_next_) {
    requests_.take_screenshot(*screenshot_next_);
    screenshot_next_.reset();
  }
  if (requests_.ask_screenshot) {
    requests_.ask_screenshot = false;
    // Next to the material by default (its name and a number that is free), else the working folder.
    fs::path dir = doc_.path().empty() ? fs::current_path() : doc_.path().parent_path();
    std::string stem = doc_.path().empty() ? "relief" : doc_.path().stem().string();
    fs::path p;
    std::error_code ec;
    for (int i = 1; i < 1000 && (p.empty() || fs::exists(p, ec)); ++i) p = dir / (stem + "-screenshot-" + std::to_string(i) + ".png");
    ask_path("screenshot", p);
  }
  draw_recovery_prompt();
  draw_unsaved_prompt();
  draw_path_dialog();
  draw_overwrite_prompt();
  draw_copy_prompt();
}

bool FilesPanel::paths_allowed_at(const fs::path& target, std::string* why) const {
  if (trust_texture_paths()) return true;
  Graph g = doc_.graph();
  fs::path dir = fs::absolute(target).parent_path();
  // The texture paths as save_as will write them (rebased), checked against the library there.
  for (auto& n : g.nodes)
    for (auto& [name, v] : n.params)
      if (v.kind == ParamKind::Texture && !v.str.empty()) {
        fs::path abs = g.resolve(v.str);
        fs::path rel = abs.lexically_relative(dir);
        if (!rel.empty() && fs::path(v.str).is_relative()) v.str = rel.generic_string();
      }
  g.base_dir = dir;
  g.texture_root = library_root(dir);
  for (const auto& n : g.nodes)
    for (const auto& [name, v] : n.params) {
      std::string w;
      if (v.kind == ParamKind::Texture && !v.str.empty() && !g.texture_allowed(v.str, &w)) {
        *why = "node " + std::to_string(n.id) + ": " + w;
        return false;
      }
    }
  return true;
}

bool FilesPanel::copy_textures_beside(const fs::path& target, std::string* error) {
  fs::path dir = fs::absolute(target).parent_path() / "textures";
  std::error_code ec;
  const Graph& g = doc_.graph();
  fs::path lib = library_root(fs::absolute(target).parent_path());
  std::vector<std::tuple<int, std::string, fs::path>> moves;  // node, parameter, the copy
  for (const auto& n : g.nodes)
    for (const auto& [name, v] : n.params) {
      if (v.kind != ParamKind::Texture || v.str.empty()) continue;
      fs::path src = fs::weakly_canonical(g.resolve(v.str), ec);
      if (path_inside(src, lib)) continue;  // inside the library already
      // The same name with other contents gets a new name (an equal file is reused).
      bool written = false;
      fs::path dst = copy_into_folder(src, dir, &written, error);
      if (dst.empty()) return false;
      moves.push_back({n.id, name, dst});
    }
  for (const auto& [node, name, dst] : moves) {
    fs::path base = g.base_dir.empty() ? fs::current_path() : g.base_dir;
    if (!doc_.set_param(node, name, Value::tex(fs::relative(dst, base, ec).generic_string()), false, error)) return false;
  }
  log_.status("copied " + std::to_string(moves.size()) + " texture(s) into " + dir.string());
  return true;
}

void FilesPanel::draw_copy_prompt() {
  if (offer_copy_) ImGui::OpenPopup("Textures outside the library");
  if (!ImGui::BeginPopupModal("Textures outside the library", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("Not saved yet: at %s, some texture paths would leave the material's library,", offer_copy_ ? offer_copy_->c_str() : "");
  ImGui::Text("and `relief validate` (and anyone opening the file) would refuse them.");
  // Keys count from the frame after the prompt appeared: the Enter that confirmed the path is not an answer.
  bool keys = !ImGui::IsWindowAppearing();
  if (ImGui::Button("Copy them into textures/ beside the material, then save (Enter)") ||
      (keys && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Enter), false))) {
    fs::path target = *offer_copy_;
    offer_copy_.reset();
    ImGui::CloseCurrentPopup();
    std::string err;
    if (!copy_textures_beside(target, &err)) log_.status("not saved: " + err, true);
    else save(true, target);
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel") || (keys && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false))) {
    offer_copy_.reset();
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void FilesPanel::draw_overwrite_prompt() {
  if (confirm_overwrite_) ImGui::OpenPopup("Replace the file?");
  if (!ImGui::BeginPopupModal("Replace the file?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("%s exists already.", confirm_overwrite_ ? confirm_overwrite_->c_str() : "");
  if (ImGui::Button("Replace it")) {
    fs::path p = *confirm_overwrite_;
    confirm_overwrite_.reset();
    ImGui::CloseCurrentPopup();
    save(true, p);
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel") || (!ImGui::IsWindowAppearing() && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false))) {
    confirm_overwrite_.reset();
    log_.status("not saved: the file exists and was kept");
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void FilesPanel::draw_recovery_prompt() {
  if (ask_recovery_) ImGui::OpenPopup("Restore unsaved changes?");
  if (!ImGui::BeginPopupModal("Restore unsaved changes?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("Relief did not close cleanly while %s had unsaved changes.", doc_.path().empty() ? "an untitled material" : doc_.path().filename().c_str());
  ImGui::TextDisabled("autosaved in %s", recovery_ ? recovery_->file.c_str() : "");
  if (ImGui::Button("Restore the autosaved graph")) {
    if (recovery_) {
      LoadResult r = parse_material(recovery_->text, recovery_->file.string(), doc_.graph().base_dir);
      if (r.graph) doc_.replace(*r.graph, "restore autosaved graph");
      log_.print("recovery: restored the autosaved graph");
    }
    recovery_.reset();
    ask_recovery_ = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::SameLine();
  if (ImGui::Button("Discard it")) {
    doc_.discard_recovery();
    recovery_.reset();
    ask_recovery_ = false;
    log_.print("recovery: discarded");
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void FilesPanel::draw_unsaved_prompt() {
  if (ask_unsaved_) ImGui::OpenPopup("Unsaved changes");
  if (!ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  ImGui::Text("%s has unsaved changes.", doc_.path().empty() ? "The untitled material" : doc_.path().filename().c_str());
  if (ImGui::Button("Save")) {
    ask_unsaved_ = false;
    ImGui::CloseCurrentPopup();
    if (save(false)) do_action(pending_action_);
  }
  ImGui::SameLine();
  if (ImGui::Button("Discard changes")) {
    ask_unsaved_ = false;
    ImGui::CloseCurrentPopup();
    do_action(pending_action_);
  }
  ImGui::SameLine();
  // Escape is Cancel, from the frame after the prompt appeared (the key that asked is no answer).
  bool keys = !ImGui::IsWindowAppearing();
  if (ImGui::Button("Cancel (Esc)") || (keys && ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false))) {
    ask_unsaved_ = false;
    ImGui::CloseCurrentPopup();
    log_.status((pending_action_.rfind("open", 0) == 0 ? std::string("open") : pending_action_) +
                " cancelled: the unsaved changes are kept");
  }
  ImGui::EndPopup();
}

void FilesPanel::draw_path_dialog() {
  if (ask_path_) ImGui::OpenPopup("File");
  if (!ImGui::BeginPopupModal("File", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) return;
  const char* what = path_action_ == "open"         ? "Open material"
                     : path_action_ == "save_as"    ? "Save material as"
                     : path_action_ == "screenshot" ? "Save the window as PNG"
                     : path_action_ == "new"        ? "New material from a height map (PNG, TIFF, EXR)"
                     : path_action_ == "scene"      ? "Open a glTF 2.0 scene for the preview (.gltf, .glb)"
                                                    : "Export shaders into folder";
  ImGui::Text("%s", what);
  ImGui::SetNextItemWidth(520);
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();  // type the path straight away
  bool enter = ImGui::InputText("##path", path_buf_, sizeof path_buf_, ImGuiInputTextFlags_EnterReturnsTrue);
  if (path_action_ == "export") {
    const char* targets[] = {"all", "glsl450", "gles300", "spirv", "hlsl", "threejs"};
    ImGui::Combo("target", &export_target_, targets, 6);
  }
  // The folder's materials, to pick from.
  std::error_code ec;
  fs::path dir = fs::is_directory(path_buf_, ec) ? fs::path(path_buf_) : fs::path(path_buf_).parent_path();
  bool images = path_action_ == "new";
  if (path_action_ != "export" && path_action_ != "screenshot" && fs::is_directory(dir, ec)) {
    ImGui::BeginChild("files", ImVec2(520, 160), true);
    if (ImGui::Selectable("..")) std::snprintf(path_buf_, sizeof path_buf_, "%s/", dir.parent_path().c_str());
    std::vector<fs::path> entries;
    for (const auto& e : fs::directory_iterator(dir, ec))
      if (e.is_directory(ec) || (path_action_ == "scene" && (e.path().extension() == ".gltf" || e.path().extension() == ".glb")) ||
          (!images && path_action_ != "scene" && e.path().extension() == ".json") ||
          (images && (e.path().extension() == ".png" || e.path().extension() == ".exr" || e.path().extension() == ".tif" ||
                      e.path().extension() == ".tiff")))
        entries.push_back(e.path());
    std::sort(entries.begin(), entries.end());
    for (const auto& e : entries) {
      std::string name = e.filename().string() + (fs::is_directory(e, ec) ? "/" : "");
      if (ImGui::Selectable(name.c_str())) std::snprintf(path_buf_, sizeof path_buf_, "%s%s", e.c_str(), fs::is_directory(e, ec) ? "/" : "");
    }
    ImGui::EndChild();
  }
  bool ok = ImGui::Button("OK") || enter;
  ImGui::SameLine();
  bool cancel = ImGui::Button("Cancel") || ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape), false);
  if (ok) {
    fs::path path(path_buf_);
    if (path_action_ == "open") {
      std::string err;
      doc_.discard_recovery();
      if (!open(path, &err)) log_.status(err, true);
    } else if (path_action_ == "save_as") {
      std::error_code ec;
      if (fs::is_directory(path, ec)) {
        log_.status(path.string() + " is a folder: give the material a file name", true);
        return ImGui::EndPopup();
      }
      if (fs::exists(path, ec) && fs::absolute(path).lexically_normal() != doc_.path()) {
        confirm_overwrite_ = path;  // asks first (draw_overwrite_prompt)
      } else {
        save(true, path);
      }
    } else if (path_action_ == "screenshot") {
      screenshot_next_ = path;  // next frame: this one still draws the prompt
      log_.status("screenshot: " + path.string());
    } else if (path_action_ == "new") {
      new_from_height(path);
    } else if (path_action_ == "scene") {
      if (hooks_.open_scene) hooks_.open_scene(path);
    } else {
      export_shaders(path);
    }
    ask_path_ = false;
    ImGui::CloseCurrentPopup();
  }
  if (cancel) {
    ask_path_ = false;
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void FilesPanel::export_shaders(const fs::path& path) {
  PackageOptions po;
  if (export_target_ > 0) po.targets = {all_package_targets()[export_target_ - 1]};
  // The names `relief export` writes (PackageOptions' basename, "material"), whatever the material's file is called.
  // The whole package (docs/EXPORT.md): shaders, textures, bakes as EXR files and the manifest.
  PackageResult r = export_package(doc_.graph(), doc_.path().empty() ? "<unsaved material>" : doc_.path().string(), path, po);
  std::string msg;
  for (const auto& e : r.errors) msg += e + "\n";
  for (const auto& d : r.diagnostics) msg += format(d) + "\n";
  log_.status(r.ok ? "exported to " + path.string() + " (" + std::to_string(r.files.size()) + " files)" : "export failed: " + msg, !r.ok);
}

}  // namespace relief::editor
