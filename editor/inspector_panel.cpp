#include "editor/inspector_panel.hpp"

#include "bench/bench.hpp"

#include <imgui.h>

#include <charconv>
#include <cmath>
#include <cstdlib>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace relief::editor {

void InspectorPanel::draw(const Rect& r) {
  place_next_window(r);
  ImGui::Begin("Inspector", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const Graph& g = doc_.graph();
  if (selected_.size() != 1 || !g.find(*selected_.begin())) {
    draw_summary();
    ImGui::End();
    return;
  }
  int id = *selected_.begin();
  // A copy: an edit below (label, type, a parameter) replaces the document's graph, and with it this node.
  const Node n = *g.find(id);
  const NodeType* t = Registry::instance().find(n.type);
  ImGui::Text("#%d  %s", id, t ? t->title.c_str() : n.type.c_str());
  if (t) draw_type_box(id, n, t);
  char label[128];
  std::snprintf(label, sizeof label, "%s", n.label.c_str());
  if (ImGui::InputText("label", label, sizeof label)) doc_.set_label(id, label);
  if (ImGui::IsItemDeactivatedAfterEdit()) doc_.end_merge();
  if (auto it = build_.issues.find(id); it != build_.issues.end())
    for (const auto& i : it->second)
      ImGui::TextColored(i.error ? ImVec4(1, 0.4f, 0.4f, 1) : ImVec4(1, 0.8f, 0.3f, 1), "%s %s", i.error ? "error:" : "warning:", i.text.c_str());
  if (!t) {
    ImGui::End();
    return;
  }
  ImGui::Separator();
  for (const auto& p : t->params) draw_param(id, n, p);
  ImGui::Separator();
  draw_node_info(id, *t);
  ImGui::End();
}

void InspectorPanel::draw_summary() {
  const Graph& g = doc_.graph();
  ImGui::TextWrapped("%s", g.name.c_str());
  ImGui::TextDisabled("%s", doc_.path().empty() ? "untitled" : doc_.path().c_str());
  ImGui::Text("%zu nodes, %zu links; undo steps: %zu", g.nodes.size(), g.links.size(), doc_.history_size());
  ImGui::TextDisabled("Select one node to edit its parameters.");
  type_box_logged_ = -1;  // the next node shown prints its type box again
}

void InspectorPanel::draw_type_box(int id, const Node& n, const NodeType* t) {
  // Same-family types can stand in for each other (a method swap keeps links and shared parameters); the
  // parallax stages and vertex displacement are one family (same ports).
  auto family = [](const NodeType* x) { return x->displaces() ? Family::Parallax : x->family; };
  if (family(t) == Family::Parallax || t->family == Family::Normal) {
    // As wide as the longest type it offers (never cut short), within the panel.
    float widest = 0;
    for (const auto& o : Registry::instance().types())
      if (family(o.get()) == family(t) && !o->has_branches) widest = std::max(widest, ImGui::CalcTextSize(o->id.c_str()).x);
    ImGui::SameLine();
    float width = widest + ImGui::GetFrameHeight() + 2 * ImGui::GetStyle().FramePadding.x;
    ImGui::SetNextItemWidth(std::min(width, std::max(80.0f, ImGui::GetContentRegionAvail().x)));
    if (id != type_box_logged_) {  // printed once per node shown (the input test reads it)
      char buf[160];
      std::snprintf(buf, sizeof buf, "inspector: node %d's type box is %.0f px for types up to %.0f px wide (%s)", id,
                    std::min(width, std::max(80.0f, ImGui::GetContentRegionAvail().x)), widest,
                    width <= ImGui::GetContentRegionAvail().x ? "whole" : "cut by the panel");
      log_.print(buf);
      type_box_logged_ = id;
    }
    if (ImGui::BeginCombo("##type", n.type.c_str())) {
      for (const auto& o : Registry::instance().types())
        if (family(o.get()) == family(t) && !o->has_branches && ImGui::Selectable(o->id.c_str(), o->id == n.type)) {
          std::string err;
          if (!doc_.set_type(id, o->id, &err)) log_.status(err, true);
        }
      ImGui::EndCombo();
    }
  }
  if (!t->doc.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", t->doc.c_str());
}

namespace {
// A widget's float as the double its shortest decimal text reads as: 0.09f is saved as 0.09, not as
// 0.09000000357627869 (what was typed is what is saved).
double shortest_double(float x) {
  char buf[48];
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::strtod(std::string(buf, r.ptr).c_str(), nullptr);
}
}  // namespace

void InspectorPanel::draw_param(int id, const Node& n, const ParamDesc& p) {
  ImGui::PushID(p.name.c_str());
  const Value* cur = doc_.graph().param(n, p.name);
  Value v = cur ? *cur : p.def;
  bool changed = false;
  // The label shows whether a change rebuilds; the ID after ### stays the parameter's, also where that changes with the
  // value (literal_at), so that a drag across it is not lost.
  std::string name = p.name + (p.uniform_for(v) ? "" : "  (rebuild)") + "###" + p.name;
  float f[4] = {float(v.num[0]), float(v.num[1]), float(v.num[2]), float(v.num[3])};
  ImGui::SetNextItemWidth(std::max(120.0f, ImGui::GetContentRegionAvail().x - 210.0f));
  switch (p.kind) {
    case ParamKind::Float: {
      // The slider spans the soft range (depth: 0-0.3); Ctrl+click types any value in the valid range.
      bool soft = std::isfinite(p.soft_min) && std::isfinite(p.soft_max);
      changed = ImGui::SliderFloat(name.c_str(), f, float(soft ? p.soft_min : p.min), float(soft ? p.soft_max : p.max), "%.4g",
                                   soft ? ImGuiSliderFlags_None : ImGuiSliderFlags_AlwaysClamp);
      break;
    }
    case ParamKind::Int: {
      int i = int(v.num[0]);
      changed = ImGui::SliderInt(name.c_str(), &i, int(p.min), int(p.max), "%d", ImGuiSliderFlags_AlwaysClamp);
      f[0] = float(i);
      break;
    }
    case ParamKind::Bool: {
      bool b = v.num[0] != 0;
      changed = ImGui::Checkbox(name.c_str(), &b);
      f[0] = b ? 1.0f : 0.0f;
      break;
    }
    case ParamKind::Vec2: changed = ImGui::DragFloat2(name.c_str(), f, 0.01f, float(p.min), float(p.max), "%.4g", ImGuiSliderFlags_AlwaysClamp); break;
    case ParamKind::Vec3: changed = ImGui::DragFloat3(name.c_str(), f, 0.01f, float(p.min), float(p.max), "%.4g", ImGuiSliderFlags_AlwaysClamp); break;
    case ParamKind::Vec4: changed = ImGui::DragFloat4(name.c_str(), f, 0.01f, float(p.min), float(p.max), "%.4g", ImGuiSliderFlags_AlwaysClamp); break;
    case ParamKind::Enum:
      if (ImGui::BeginCombo(name.c_str(), v.str.c_str())) {
        for (const auto& c : p.choices)
          if (ImGui::Selectable(c.c_str(), c == v.str)) {
            v.str = c;
            changed = true;
          }
        ImGui::EndCombo();
      }
      break;
    case ParamKind::Texture: {
      char buf[512];
      std::snprintf(buf, sizeof buf, "%s", v.str.c_str());
      if (ImGui::InputText(name.c_str(), buf, sizeof buf, ImGuiInputTextFlags_EnterReturnsTrue)) {
        v.str = buf;
        changed = true;
      }
      break;
    }
  }
  if (changed) {
    if (p.kind != ParamKind::Enum && p.kind != ParamKind::Texture)
      for (int i = 0; i < 4; ++i) v.num[i] = p.kind == ParamKind::Int ? std::round(f[i]) : shortest_double(f[i]);
    std::string err;
    // A drag is one undo step: the edits while the widget stays active merge into one.
    if (!doc_.set_param(id, p.name, v, ImGui::IsItemActive(), &err)) log_.status(err, true);
  }
  if (ImGui::IsItemDeactivated()) doc_.end_merge();
  if (ImGui::IsItemHovered() && !p.doc.empty()) {
    std::string how = !p.live       ? "structural: regenerates the shader"
                      : p.literal_at ? "live: a uniform, no recompile, except " + glsl_float(*p.literal_at) +
                                           ", which is compiled in (a change to or from it regenerates)"
                                     : "live: a uniform, no recompile";
    ImGui::SetTooltip("%s\nrange [%g, %g]%s; %s\nCtrl+click to type a value", p.doc.c_str(), p.min, p.max,
                      std::isfinite(p.soft_max) ? (", slider to " + glsl_float(p.soft_max)).c_str() : "", how.c_str());
  }
  if (n.params.count(p.name)) {
    ImGui::SameLine();
    if (ImGui::SmallButton("reset")) doc_.reset_param(id, p.name);
  }
  ImGui::PopID();
}

void InspectorPanel::draw_node_info(int id, const NodeType& t) {
  const Graph& g = doc_.graph();
  if (const Node* n = g.find(id); n && !n->branches.empty()) {
    // A dispatch's branches (made by the Fit panel or written in the file): read here, refit to change them.
    ImGui::Separator();
    ImGui::TextUnformatted("branches (by footprint, then view angle from the normal):");
    double lo = 0;
    for (const auto& b : n->branches) {
      // As relief fit prints a setting: ints as ints ("max_steps=32").
      std::string label = bench::Setting{b.method, b.params}.label();
      if (!std::isnan(b.min_texels)) {
        // A footprint branch: minified pixels, at any angle (or up to its own).
        if (std::isfinite(b.max_angle))
          ImGui::BulletText(">= %g texels/px, 0-%g deg: %s", b.min_texels, b.max_angle, label.c_str());
        else
          ImGui::BulletText(">= %g texels/px: %s", b.min_texels, label.c_str());
        continue;
      }
      double hi = std::isfinite(b.max_angle) ? b.max_angle : 90;
      ImGui::BulletText("%g-%g deg: %s", lo, hi, label.c_str());
      lo = hi;
    }
    ImGui::TextDisabled("View > Fit to my scene measures and chooses them");
  }
  if (!t.cost.empty()) ImGui::TextWrapped("cost: %s", t.cost.c_str());
  if (!t.failure_mode.empty()) ImGui::TextWrapped("failure mode: %s", t.failure_mode.c_str());
  for (const auto& in : t.inputs) {
    const Link* l = g.link_into({id, in.name});
    if (l) ImGui::TextDisabled("%s <- #%d.%s", in.name.c_str(), l->from.node, l->from.port.c_str());
    else ImGui::TextDisabled("%s: %s", in.name.c_str(), in.fallback.empty() ? (in.required ? "required, not linked" : "not linked") : in.fallback.c_str());
  }
}

}  // namespace relief::editor
