// Small ImGui helpers the panels share.
#pragma once
#include <imgui.h>

#include "gl/gl.hpp"

namespace relief::editor {

inline ImVec2 operator+(ImVec2 a, ImVec2 b) { return {a.x + b.x, a.y + b.y}; }
inline ImVec2 operator-(ImVec2 a, ImVec2 b) { return {a.x - b.x, a.y - b.y}; }
inline ImVec2 operator*(ImVec2 a, float s) { return {a.x * s, a.y * s}; }

// Fonts loaded by main.cpp: 0 the UI, 1 code, 2 a large copy for the zoomable canvas.
inline ImFont* font_at(int i) {
  ImGuiIO& io = ImGui::GetIO();
  return i < io.Fonts->Fonts.Size ? io.Fonts->Fonts[i] : io.Fonts->Fonts[0];
}

// Keeps the frame's draw framebuffer and viewport across work that changes them (a fit's step, a trace), also when
// that work throws.
class KeepFramebuffer {
 public:
  KeepFramebuffer() {
    glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &fbo_);
    glGetIntegerv(GL_VIEWPORT, viewport_);
  }
  ~KeepFramebuffer() {
    glBindFramebuffer(GL_FRAMEBUFFER, GLuint(fbo_));
    glViewport(viewport_[0], viewport_[1], viewport_[2], viewport_[3]);
  }
  KeepFramebuffer(const KeepFramebuffer&) = delete;
  KeepFramebuffer& operator=(const KeepFramebuffer&) = delete;

 private:
  GLint fbo_ = 0, viewport_[4] = {0, 0, 0, 0};
};

// A progress bar with a dark fill under white text (ImGui's default fill is yellow, on which white cannot be read).
inline void progress_bar(double fraction, const char* text) {
  ImGui::PushStyleColor(ImGuiCol_PlotHistogram, ImVec4(0.18f, 0.42f, 0.70f, 1.0f));
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 1, 1, 1));
  ImGui::ProgressBar(float(fraction), ImVec2(-1, 0), text);
  ImGui::PopStyleColor(2);
}

}  // namespace relief::editor
