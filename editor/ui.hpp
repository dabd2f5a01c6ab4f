// Small ImGui helpers the panels share.
#pragma once
#include <imgui.h>

namespace relief::editor {

inline ImVec2 operator+(ImVec2 a, ImVec2 b) { return {a.x + b.x, a.y + b.y}; }
inline ImVec2 operator-(ImVec2 a, ImVec2 b) { return {a.x - b.x, a.y - b.y}; }
inline ImVec2 operator*(ImVec2 a, float s) { return {a.x * s, a.y * s}; }

// Fonts loaded by main.cpp: 0 the UI, 1 code, 2 a large copy for the zoomable canvas.
inline ImFont* font_at(int i) {
  ImGuiIO& io = ImGui::GetIO();
  return i < io.Fonts->Fonts.Size ? io.Fonts->Fonts[i] : io.Fonts->Fonts[0];
}

}  // namespace relief::editor
