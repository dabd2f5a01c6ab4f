#include "editor/layout.hpp"

namespace relief::editor {

Layout Layout::of(ImVec2 display, float mh) {
  constexpr float kStatusH = 24.0f;
  float W = display.x, H = display.y - mh - kStatusH;
  float x = W * 0.58f, top = H * 0.6f;  // the left column's width, the top row's height
  Layout l;
  l.canvas = {ImVec2(0, mh), ImVec2(x, top)};
  l.preview = {ImVec2(x, mh), ImVec2(W - x, top)};
  l.code = {ImVec2(0, mh + top), ImVec2(x, H - top)};
  l.inspector = {ImVec2(x, mh + top), ImVec2(W - x, H - top)};
  l.status = {ImVec2(0, display.y - kStatusH), ImVec2(display.x, kStatusH)};
  return l;
}

void place_next_window(const Rect& r) {
  ImGui::SetNextWindowPos(r.pos);
  ImGui::SetNextWindowSize(r.size);
}

}  // namespace relief::editor
