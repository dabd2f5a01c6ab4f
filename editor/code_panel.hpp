// The code panel: the fragment and vertex shaders as generated (or as they failed), with line numbers, the
// selected node's lines highlighted and scrolled to, and the Diagnostics tab.
#pragma once
#include <string>

#include "editor/layout.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class CodePanel {
 public:
  CodePanel(Selection& selected, const BuildState& build) : selected_(selected), build_(build) {}
  void draw(const Rect& r);
  void show_diagnostics() { tab_request_ = 2; }  // on the next frame (a failed build shows what went wrong)

 private:
  void draw_code_tab(const char* name, const StageCode* code, const std::string& stage, int sel);
  void draw_diagnostics_tab();

  Selection& selected_;
  const BuildState& build_;
  int scroll_to_ = -1;       // a line to scroll to in the tab of scroll_stage_
  std::string scroll_stage_;
  int follow_node_ = -1;     // the node whose lines were last scrolled to
  int tab_request_ = -1;     // 0 fragment, 1 vertex, 2 diagnostics: selected on the next frame
};

}  // namespace relief::editor
