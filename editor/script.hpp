// Scripted runs (tests, documentation screenshots): one command per line, run before the frame's UI; see
// docs/EDITOR.md. The commands are a table: name, the fewest arguments it takes, its handler and a line of
// help. A failed check prints "script line N: ..." and quits with exit code 1.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "editor/state.hpp"

namespace relief::editor {

class CanvasPanel;
class ComparePanel;
class FilesPanel;
class FitPanel;
class PreviewPanel;

// What the commands drive and check beyond the shared state.
struct ScriptTargets {
  FilesPanel& files;
  CanvasPanel& canvas;
  PreviewPanel& preview;
  ComparePanel& compare;
  FitPanel& fit;
  const int& reload_events;  // completed hot reloads (ok or failed), counted by the loop
};

class Script {
 public:
  Script(EditorState& state, ScriptTargets targets) : s_(state), t_(targets) {}
  bool load(const std::filesystem::path& file);  // false: the file cannot be read
  void step();  // once a frame: waits, else runs lines until one waits or the script ends

 private:
  enum class Next { Line, Frame };  // go on with the next line, or stop until the next frame
  struct Args {
    const std::string& line;                // after variable substitution
    const std::vector<std::string>& words;  // the line split at white space; words[0] is the command
  };
  struct Command {
    size_t min_args;  // fewer arguments: an unknown command
    Next (Script::*run)(const Args&);
    const char* help;
  };
  static const std::map<std::string, Command, std::less<>>& commands();

  bool waiting();  // a wait begun by an earlier line has not ended
  Next fail(const std::string& why);

  // Waits and flow.
  Next wait(const Args& a);
  Next wait_ms(const Args& a);
  Next wait_reload(const Args& a);
  Next wait_autosave(const Args& a);
  Next wait_stage(const Args& a);
  Next hang(const Args& a);
  Next quit(const Args& a);
  Next log(const Args& a);
  // Files on disk, as other programs change them.
  Next edit(const Args& a);
  Next burst(const Args& a);
  Next copy(const Args& a);
  Next remove(const Args& a);
  Next make_dir(const Args& a);
  // Editing, as the UI does.
  Next request(const Args& a);
  Next palette(const Args& a);
  Next set(const Args& a);
  Next set_type(const Args& a);
  Next select(const Args& a);
  Next undo(const Args& a);
  Next redo(const Args& a);
  Next save(const Args& a);
  Next compare(const Args& a);
  Next fit(const Args& a);
  Next fit_scene(const Args& a);
  Next overlay(const Args& a);
  Next wait_overlay(const Args& a);
  Next wait_fit(const Args& a);
  Next apply_fit(const Args& a);
  Next full_check(const Args& a);
  Next expect_links_clear(const Args& a);
  Next expect_status_line(const Args& a);
  Next screenshot(const Args& a);
  Next capture(const Args& a);
  // Checks.
  Next expect_asking(const Args& a);
  Next expect_prompt(const Args& a);
  Next note_reloads(const Args& a);
  Next expect_no_reload(const Args& a);
  Next expect_compare(const Args& a);
  Next expect_param(const Args& a);
  Next expect_error(const Args& a);
  Next expect_clean(const Args& a);
  Next expect_dirty(const Args& a);
  Next expect_status(const Args& a);
  Next expect_same_or_differ(const Args& a);
  Next expect_palette(const Args& a);

  EditorState& s_;
  ScriptTargets t_;
  std::vector<std::string> lines_;
  size_t pc_ = 0;
  int wait_frames_ = 0;
  int wait_reload_ = -1;    // reload_events to wait past
  int wait_autosave_ = -1;  // autosaves to wait past
  int timeout_ = 0;         // frames left for the reload or autosave waited for
  int stage_frames_ = 0;    // frames waited by wait_stage
  int fit_frames_ = 0;      // frames waited by wait_fit
  int noted_reloads_ = 0;
  bool hang_ = false;
  double wait_until_ = 0;
  std::map<std::string, std::vector<unsigned char>> captures_;
};

}  // namespace relief::editor
