// The editor's model: a material graph being edited, its file, and an undo stack of graph edits.
// Free of UI and GL, so every command, undo, redo and the crash-recovery file are tested without a window.
#pragma once
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/model/graph.hpp"
#include "core/model/graph_edit.hpp"

namespace relief {

class Document {
 public:
  Document();
  // Replaces the graph (open, new, restore); clears the history. `path` empty: untitled.
  void reset(Graph g, std::filesystem::path path, bool dirty = false);
  const Graph& graph() const { return graph_; }
  const std::filesystem::path& path() const { return path_; }
  std::string title() const;  // file name or "untitled", with "*" when dirty
  bool dirty() const { return revision_ != saved_revision_; }
  void mark_saved() { saved_revision_ = revision_; }  // the graph now equals the file (a reload from disk)
  uint64_t revision() const { return revision_; }  // changes with every edit, undo and redo

  // Edits. Each is one undo step unless `merge` continues the previous step with the same key (one slider
  // drag, one node drag); end_merge() closes it. Each returns false with *error set when refused, and then
  // nothing changed.
  int add_node(const std::string& type, double x, double y, std::string* error = nullptr);
  bool remove_nodes(const std::vector<int>& ids, std::string* error = nullptr);
  bool connect(const Endpoint& from, const Endpoint& to, std::string* error = nullptr);  // replaces a link into `to`
  bool disconnect(const Endpoint& to, std::string* error = nullptr);
  bool move_nodes(const std::vector<int>& ids, double dx, double dy, bool merge = false);
  bool set_param(int node, const std::string& name, const Value& v, bool merge = false, std::string* error = nullptr);
  bool reset_param(int node, const std::string& name, std::string* error = nullptr);  // back to the default
  bool set_label(int node, const std::string& label);
  bool set_type(int node, const std::string& type, std::string* error = nullptr);  // keeps links and shared params
  // Replaces the whole graph as one undoable step (a reload from disk of the material file).
  void replace(Graph g, const std::string& label);
  void end_merge() { merge_open_ = false; }

  // Copy: the nodes and the links among them as material text. Paste: adds them with fresh ids, moved by
  // (dx, dy); returns the new ids (empty with *error set on bad text).
  std::string copy(const std::vector<int>& ids) const;
  std::vector<int> paste(const std::string& text, double dx, double dy, std::string* error = nullptr);

  bool can_undo() const { return cursor_ > 0; }
  bool can_redo() const { return cursor_ < steps_.size(); }
  std::string undo_label() const;
  std::string redo_label() const;
  bool undo();
  bool redo();
  size_t history_size() const { return steps_.size(); }

  // Atomic save (temporary file + rename); texture paths are rebased when the folder changes. On failure
  // nothing changes, on disk or here.
  bool save(std::string* error);
  bool save_as(const std::filesystem::path& path, std::string* error);
  std::string text() const;  // what save() writes

  // Crash recovery: the graph is written (atomically) to a recovery file beside nothing the user owns
  // ($RELIEF_RECOVERY_DIR, else $XDG_STATE_HOME/relief/recovery, else ~/.local/state/relief/recovery),
  // one per material path. A clean save or close removes it.
  static std::filesystem::path recovery_dir();
  static std::filesystem::path recovery_path(const std::filesystem::path& material);
  bool write_recovery(std::string* error);
  void discard_recovery() const;
  struct Recovery {
    std::filesystem::path file;       // the recovery file
    std::filesystem::path material;   // the material it belongs to (empty: untitled)
    std::string text;                 // material text
  };
  // A recovery file for `material` whose graph differs from the file on disk, if any.
  static std::optional<Recovery> find_recovery(const std::filesystem::path& material);

 private:
  struct Step {
    std::string label;
    Graph before, after;
    std::string merge_key;
  };
  // Runs `edit` on a copy; if it returns true and changed something, the copy becomes the graph as a step.
  bool apply(const std::string& label, const std::string& merge_key, const std::function<bool(Graph&)>& edit);

  Graph graph_;
  std::filesystem::path path_;
  std::vector<Step> steps_;
  size_t cursor_ = 0;  // steps_[0, cursor_) are done
  bool merge_open_ = false;
  uint64_t revision_ = 1, saved_revision_ = 1, next_revision_ = 2;
  std::vector<uint64_t> step_revisions_;  // revision after steps_[i]
  uint64_t base_revision_ = 1;            // revision before any step
};

}  // namespace relief
