// Files: open, new, save, save as, export, the recent list, autosave and recovery, the File menu and the
// prompts (unsaved changes, the path dialog, restoring an autosaved graph).
#pragma once
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "editor/state.hpp"

namespace relief::editor {

class FilesPanel {
 public:
  // What the rest of the editor does when the document changes file.
  struct Hooks {
    std::function<void()> opened;  // a material was opened or a new one made: before recovery is looked for
    std::function<void()> saved;   // the document was written to its path: before it is remembered as recent
    std::function<void(const std::filesystem::path&)> open_scene;  // File > Open scene...: a glTF file for the preview
  };
  // restore: what to do with an autosaved graph (ask, yes, no); autosave_ms: the autosave interval.
  FilesPanel(Document& doc, Log& log, Requests& requests, std::string restore, int autosave_ms, Hooks hooks);

  bool open(const std::filesystem::path& path, std::string* error);
  void open_default();
  bool save(bool as, const std::filesystem::path& as_path = {});
  void ask_save_as();  // the Save as prompt (File > Save as, Ctrl+Shift+S)
  void new_from_height(const std::filesystem::path& height);  // File > New: a material from the user's height map
  // Whether the material's texture paths, as saving at `target` writes them, stay in its library there.
  bool paths_allowed_at(const std::filesystem::path& target, std::string* why) const;
  void request(const std::string& action);  // "new", "open", "quit": asks first when there are unsaved changes
  void autosave();
  void mark_autosaved() { autosaved_revision_ = doc_.revision(); }  // the current revision needs no autosave

  void draw_menu();     // the File menu of the main menu bar
  void draw_prompts();  // the modal prompts, when asked for

  bool asking_unsaved() const { return ask_unsaved_; }
  bool asking_recovery() const { return ask_recovery_; }
  int autosaves() const { return autosaves_; }

 private:
  void after_open();
  void new_material();
  void do_action(const std::string& action);
  void remember_recent(const std::filesystem::path& p);
  void ask_path(const std::string& action, const std::filesystem::path& initial);
  void draw_recovery_prompt();
  void draw_unsaved_prompt();
  void draw_path_dialog();
  void export_shaders(const std::filesystem::path& path);

  Document& doc_;
  Log& log_;
  Requests& requests_;
  std::string restore_;
  int autosave_ms_;
  Hooks hooks_;

  std::vector<std::filesystem::path> recent_;
  std::string pending_action_;   // waiting on the unsaved-changes prompt
  bool ask_unsaved_ = false;
  std::optional<std::filesystem::path> confirm_overwrite_;
  std::optional<std::filesystem::path> screenshot_next_;
  std::optional<std::filesystem::path> offer_copy_;  // a save refused for its texture paths: offer to copy them
  void draw_copy_prompt();
  bool copy_textures_beside(const std::filesystem::path& target, std::string* error);  // the screenshot asked for, taken on the next frame  // Save as onto an existing file: asked first
  void draw_overwrite_prompt();
  bool ask_path_ = false;
  std::string path_action_;      // "open", "save_as", "export"
  char path_buf_[1024] = "";
  int export_target_ = 0;
  std::optional<Document::Recovery> recovery_;
  bool ask_recovery_ = false;
  uint64_t autosaved_revision_ = 0;
  double last_autosave_ = 0;
  int autosaves_ = 0;
};

}  // namespace relief::editor
