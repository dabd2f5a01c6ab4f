// The node canvas (the "Graph" window): nodes and links drawn at the canvas's pan and zoom, picking, dragging,
// linking, box selection, the clipboard and the stage palette.
#pragma once
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "editor/layout.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class CanvasPanel {
 public:
  CanvasPanel(Document& doc, Selection& selected, const BuildState& build, Log& log)
      : doc_(doc), selected_(selected), build_(build), log_(log) {}
  void draw(const Rect& r);

  // The edit operations the Edit menu shares with the canvas's keys.
  void copy(const std::vector<int>& sel) { clipboard_ = doc_.copy(sel); }
  void paste(const std::string& text);
  void remove(const std::vector<int>& sel);
  const std::string& clipboard() const { return clipboard_; }
  void frame_all() { frame_all_ = true; }  // on the next frame: pan and zoom to show every node
  // Something on the canvas changes with time alone (a refused link's message, shown for a while).
  bool animating() const;

  // The stage palette on the next frame, adding at `at` (graph coordinates), with its search text.
  void open_palette(glm::vec2 at) {
    open_palette_ = true;
    palette_pos_ = at;
  }
  void prefill_palette(const std::string& text) { palette_prefill_ = text; }  // scripted runs

  const std::vector<std::string>& links_under_nodes() const { return links_under_nodes_; }
 private:
  struct Frame;  // this frame's geometry and what is under the mouse (canvas_panel.cpp)
  void fit_view(ImVec2 size);
  void draw_grid(const Frame& f);
  void hit_test(Frame& f);
  void handle_mouse(const Frame& f);
  void handle_keys(const Frame& f);
  void end_link_drag(const Frame& f);
  void refuse(const std::string& why);
  void draw_links(Frame& f);
  void draw_nodes(Frame& f);
  void draw_overlays(const Frame& f);
  void draw_palette();

  Document& doc_;
  Selection& selected_;
  const BuildState& build_;
  Log& log_;

  glm::vec2 pan_{40.0f, 40.0f};
  float zoom_ = 1.0f;
  bool frame_all_ = true;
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
  std::vector<std::string> links_under_nodes_;  // last frame: links drawn under a node they do not join
  bool palette_logged_ = false;  // its place printed once per opening
  std::string palette_prefill_;  // scripted runs: the palette's search text
  std::string refusal_;          // why the last link was refused, shown on the canvas for a while
  double refusal_until_ = 0;
};

}  // namespace relief::editor
