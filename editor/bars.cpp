#include "editor/bars.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <string>
#include <vector>

#include "editor/canvas_panel.hpp"
#include "editor/compare_panel.hpp"
#include "editor/files_panel.hpp"
#include "editor/fit_panel.hpp"

namespace relief::editor {

void draw_main_menu(Document& doc, const Selection& selected, FilesPanel& files, CanvasPanel& canvas,
                    ComparePanel& compare, FitPanel& fit, gl::RenderOptions& view) {
  ImGuiIO& io = ImGui::GetIO();
  bool ctrl = io.KeyCtrl, shift = io.KeyShift;
  if (!io.WantTextInput) {
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) shift ? (void)doc.redo() : (void)doc.undo();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) doc.redo();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) shift ? files.ask_save_as() : (void)files.save(false);
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) files.request("open");
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_N, false)) files.request("new");
  }
  if (!ImGui::BeginMainMenuBar()) return;
  files.draw_menu();
  if (ImGui::BeginMenu("Edit")) {
    std::string u = "Undo " + doc.undo_label(), r = "Redo " + doc.redo_label();
    if (ImGui::MenuItem(u.c_str(), "Ctrl+Z", false, doc.can_undo())) doc.undo();
    if (ImGui::MenuItem(r.c_str(), "Ctrl+Shift+Z", false, doc.can_redo())) doc.redo();
    ImGui::Separator();
    std::vector<int> sel(selected.begin(), selected.end());
    if (ImGui::MenuItem("Copy", "Ctrl+C", false, !sel.empty())) canvas.copy(sel);
    if (ImGui::MenuItem("Paste", "Ctrl+V", false, !canvas.clipboard().empty())) canvas.paste(canvas.clipboard());
    if (ImGui::MenuItem("Delete", "Del", false, !sel.empty())) canvas.remove(sel);
    if (ImGui::MenuItem("Frame all", "F")) canvas.frame_all();
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Compare two methods", nullptr, &compare.on);
    ImGui::MenuItem("Wireframe", nullptr, &view.wireframe);
    ImGui::MenuItem("Fit to my scene...", nullptr, &fit.open);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void draw_status_bar(const Rect& r, const Document& doc, const Log& log, double last_reload_ms, size_t files_watched) {
  place_next_window(r);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 4));
  ImGui::Begin("##status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
  ImGui::Text("%s", doc.title().c_str());
  ImGui::SameLine();
  if (last_reload_ms >= 0) {
    ImGui::TextDisabled("| last reload %.0f ms", last_reload_ms);
    ImGui::SameLine();
  }
  ImGui::TextDisabled("| %zu files watched |", files_watched);
  ImGui::SameLine();
  // One line: a message of several (a glslang error with its notes) shows its first and says how many follow.
  std::string line = log.status_line();
  ImGui::TextColored(log.status_is_error() ? ImVec4(1, 0.5f, 0.5f, 1) : ImVec4(0.75f, 0.75f, 0.8f, 1), "%s", line.c_str());
  if (line != log.status_text() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", log.status_text().c_str());
  ImGui::End();
  ImGui::PopStyleVar();
}

}  // namespace relief::editor
