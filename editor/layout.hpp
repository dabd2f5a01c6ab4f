// The fixed tiling of the window: the graph top left with the code below it, the preview top right with the
// inspector below it, between the main menu bar and the status bar. Nothing moves, resizes or is remembered
// (io.IniFilename is null), so the rectangles follow from the window's size alone.
#pragma once
#include <imgui.h>

namespace relief::editor {

struct Rect {
  ImVec2 pos, size;
};

struct Layout {
  Rect canvas, preview, code, inspector, status;
  // For the display size and the main menu bar's height (ImGui::GetFrameHeight()).
  static Layout of(ImVec2 display, float menu_height);
};

// The next ImGui window at r.
void place_next_window(const Rect& r);

}  // namespace relief::editor
