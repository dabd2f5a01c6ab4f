#include "editor/code_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <string_view>
#include <vector>

#include "editor/ui.hpp"

namespace relief::editor {

void CodePanel::draw(const Rect& r) {
  place_next_window(r);
  ImGui::Begin("Code", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  int sel = selected_.size() == 1 ? *selected_.begin() : -1;
  if (sel != follow_node_) {
    // A newly selected node: show its first generated line (fragment shader).
    follow_node_ = sel;
    if (sel >= 0 && build_.shown)
      for (size_t i = 0; i < build_.shown->fragment.lines.size(); ++i)
        if (build_.shown->fragment.lines[i].node == sel) {
          scroll_to_ = int(i) + 1;
          scroll_stage_ = "fragment";
          break;
        }
  }
  if (ImGui::BeginTabBar("code_tabs")) {
    const GeneratedShader* s = build_.shown ? &*build_.shown : nullptr;
    draw_code_tab("Fragment", s ? &s->fragment : nullptr, "fragment", sel);
    draw_code_tab("Vertex", s ? &s->vertex : nullptr, "vertex", sel);
    draw_diagnostics_tab();
    ImGui::EndTabBar();
  }
  ImGui::End();
}

void CodePanel::draw_code_tab(const char* name, const StageCode* code, const std::string& stage, int sel) {
  bool requested = (tab_request_ == 0 && stage == "fragment") || (tab_request_ == 1 && stage == "vertex");
  ImGuiTabItemFlags flags = requested ? ImGuiTabItemFlags_SetSelected : 0;
  if (!ImGui::BeginTabItem(name, nullptr, flags)) return;
  if (flags) tab_request_ = -1;
  if (!code) {
    ImGui::TextDisabled("no code was generated (see Diagnostics)");
    ImGui::EndTabItem();
    return;
  }
  // Split into lines once per frame: cheap for a few hundred lines.
  std::vector<std::string_view> lines;
  std::string_view text = code->text;
  for (size_t p = 0; p <= text.size();) {
    size_t e = text.find('\n', p);
    if (e == std::string_view::npos) e = text.size();
    lines.push_back(text.substr(p, e - p));
    p = e + 1;
  }
  std::map<int, std::string> errors;
  for (const auto& d : build_.report.shader)
    if (d.stage == stage && d.line > 0) errors[d.line] += d.message + " ";
  ImGui::BeginChild("code", ImVec2(0, 0), false, ImGuiWindowFlags_HorizontalScrollbar);
  ImGui::PushFont(font_at(1));
  float lh = ImGui::GetTextLineHeightWithSpacing();
  if (scroll_to_ > 0 && stage == scroll_stage_) {
    ImGui::SetScrollY(std::max(0.0f, (scroll_to_ - 5) * lh));
    scroll_to_ = -1;
  }
  ImGuiListClipper clip;
  clip.Begin(int(lines.size()));
  while (clip.Step())
    for (int i = clip.DisplayStart; i < clip.DisplayEnd; ++i) {
      const LineOrigin* o = code->origin(i + 1);
      ImVec2 p = ImGui::GetCursorScreenPos();
      bool is_err = errors.count(i + 1) > 0;
      if (is_err) ImGui::GetWindowDrawList()->AddRectFilled(p, p + ImVec2(4000, lh), IM_COL32(120, 30, 30, 200));
      else if (o && o->node == sel && sel >= 0) ImGui::GetWindowDrawList()->AddRectFilled(p, p + ImVec2(4000, lh), IM_COL32(50, 70, 110, 160));
      char num[16];
      std::snprintf(num, sizeof num, "%4d ", i + 1);
      ImGui::PushID(i);
      std::string line = std::string(num) + std::string(lines[i]);
      if (ImGui::Selectable(line.c_str(), false) && o && o->node >= 0) selected_ = {o->node};
      if (ImGui::IsItemHovered() && (o || is_err)) {
        std::string tip;
        if (o && o->node >= 0) tip = "node " + std::to_string(o->node);
        if (o && !o->file.empty()) tip += " " + o->file + ":" + std::to_string(o->file_line);
        if (is_err) tip += "\n" + errors[i + 1];
        if (!tip.empty()) ImGui::SetTooltip("%s", tip.c_str());
      }
      ImGui::PopID();
    }
  ImGui::PopFont();
  ImGui::EndChild();
  ImGui::EndTabItem();
}

void CodePanel::draw_diagnostics_tab() {
  const gl::BuildReport& report = build_.report;
  size_t n_issues = report.graph.size() + report.shader.size() + (build_.disk_error.empty() ? 0 : 1);
  bool failed = !build_.error.empty() || !build_.disk_error.empty();
  std::string diag =
      "Diagnostics (" + std::to_string(n_issues + build_.global_issues.size()) + ")###diag";
  if (failed) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.45f, 1));
  bool open = ImGui::BeginTabItem(diag.c_str(), nullptr, tab_request_ == 2 ? ImGuiTabItemFlags_SetSelected : 0);
  if (open && tab_request_ == 2) tab_request_ = -1;
  if (failed) ImGui::PopStyleColor();
  if (!open) return;
  if (!build_.disk_error.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "material file: %s", build_.disk_error.c_str());
  if (!build_.error.empty()) ImGui::TextColored(ImVec4(1, 0.6f, 0.3f, 1), "the last good shader keeps drawing until this is fixed");
  int k = 0;
  for (const auto& d : report.graph) {
    ImGui::PushID(k++);
    ImVec4 c = d.severity == Diagnostic::Severity::Error ? ImVec4(1, 0.45f, 0.45f, 1) : ImVec4(1, 0.8f, 0.3f, 1);
    ImGui::PushStyleColor(ImGuiCol_Text, c);
    if (ImGui::Selectable(format(d).c_str()) && d.node >= 0) selected_ = {d.node};
    ImGui::PopStyleColor();
    ImGui::PopID();
  }
  for (const auto& d : report.shader) {
    ImGui::PushID(k++);
    std::string text = report.generated ? format_with_context(d, *report.generated) : d.message;
    ImGui::PushStyleColor(ImGuiCol_Text, d.severity == "error" ? ImVec4(1, 0.45f, 0.45f, 1) : ImVec4(1, 0.8f, 0.3f, 1));
    if (ImGui::Selectable(text.c_str())) {
      if (d.node >= 0) selected_ = {d.node};
      scroll_to_ = d.line;
      scroll_stage_ = d.stage;
      tab_request_ = d.stage == "vertex" ? 1 : 0;
    }
    ImGui::PopStyleColor();
    ImGui::PopID();
  }
  for (const auto& gi : build_.global_issues) ImGui::TextColored(ImVec4(1, 0.45f, 0.45f, 1), "%s", gi.c_str());
  if (k == 0 && build_.global_issues.empty() && build_.disk_error.empty()) ImGui::TextDisabled("no problems");
  ImGui::EndTabItem();
}

}  // namespace relief::editor
