#include "editor/canvas_panel.hpp"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cctype>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "editor/ui.hpp"

namespace relief::editor {

namespace {

ImU32 port_color(PortType t) {
  switch (t) {
    case PortType::Float: return IM_COL32(160, 160, 160, 255);
    case PortType::Vec2: return IM_COL32(110, 200, 120, 255);
    case PortType::Vec3: return IM_COL32(230, 200, 90, 255);
    case PortType::Vec4: return IM_COL32(230, 140, 80, 255);
    case PortType::Sampler2D: return IM_COL32(200, 110, 220, 255);
    case PortType::Sampler3D: return IM_COL32(160, 90, 230, 255);
    case PortType::HeightField: return IM_COL32(90, 170, 240, 255);
  }
  return IM_COL32_WHITE;
}

ImU32 family_color(Family f) {
  switch (f) {
    case Family::Source: return IM_COL32(70, 80, 100, 255);
    case Family::Height: return IM_COL32(50, 95, 130, 255);
    case Family::Parallax: return IM_COL32(40, 110, 90, 255);
    case Family::Normal: return IM_COL32(110, 90, 50, 255);
    case Family::Shading: return IM_COL32(110, 60, 60, 255);
    case Family::Output: return IM_COL32(90, 60, 110, 255);
    default: return IM_COL32(80, 80, 80, 255);
  }
}

bool icontains(const std::string& hay, const std::string& needle) {
  auto it = std::search(hay.begin(), hay.end(), needle.begin(), needle.end(),
                        [](char a, char b) { return std::tolower((unsigned char)a) == std::tolower((unsigned char)b); });
  return it != hay.end();
}

struct Geom {
  ImVec2 min, max;
  float header = 0, row = 0;
  ImVec2 in_pin(int i) const { return {min.x, min.y + header + (i + 0.5f) * row}; }
  ImVec2 out_pin(int i) const { return {max.x, min.y + header + (i + 0.5f) * row}; }
};

constexpr float kNodeW = 165.0f, kHeader = 24.0f, kRow = 20.0f;

Geom node_geom(const Node& n, const NodeType* t, ImVec2 origin, glm::vec2 pan, float zoom) {
  Geom g;
  int rows = t ? int(std::max(t->inputs.size(), t->outputs.size())) : 0;
  g.header = kHeader * zoom;
  g.row = kRow * zoom;
  g.min = origin + ImVec2(pan.x, pan.y) + ImVec2(float(n.x), float(n.y)) * zoom;
  g.max = g.min + ImVec2(kNodeW * zoom, g.header + std::max(rows, 1) * g.row + 6.0f * zoom);
  return g;
}

}  // namespace

// This frame's canvas: where it is, every node's rectangle, and the node or pin under the mouse (hit_test),
// all taken before the frame's input edits the graph. A node added by that input has no rectangle until the next frame
// (geoms[] gives it an empty one).
struct CanvasPanel::Frame {
  const Graph& g;
  const Registry& reg;
  ImDrawList* dl;
  ImVec2 origin, size, mouse;
  bool hovered = false, focused = false;
  std::map<int, Geom> geoms;
  float pin_r = 0;
  int hover_node = -1;
  Endpoint hover_pin{-1, ""};
  bool hover_pin_out = false;

  ImVec2 pin_pos(const Endpoint& e, bool out) {
    const Node* n = g.find(e.node);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    if (!t) return origin;
    const auto& ports = out ? t->outputs : t->inputs;
    for (size_t i = 0; i < ports.size(); ++i)
      if (ports[i].name == e.port) return out ? geoms[e.node].out_pin(int(i)) : geoms[e.node].in_pin(int(i));
    return origin;
  }
  PortType port_type(const Endpoint& e, bool out) const {
    const Node* n = g.find(e.node);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    const PortDesc* p = t ? (out ? t->output(e.port) : t->input(e.port)) : nullptr;
    return p ? p->type : PortType::Float;
  }
};

namespace {
// A node's height on the canvas, in graph units (its header and one row per port on its longer side).
double node_height(const Node& n) {
  const NodeType* t = Registry::instance().find(n.type);
  int rows = t ? int(std::max(t->inputs.size(), t->outputs.size())) : 1;
  return kHeader + std::max(rows, 1) * kRow + 6;
}
}  // namespace

void CanvasPanel::paste(const std::string& text) {
  // Just below the copied nodes, clear of every node there already (a second paste goes below the first), so
  // that the copy never hides the original.
  double dx = 40, dy = 40;
  LoadResult clip = parse_material(text, "<clipboard>", doc_.graph().base_dir);
  if (clip.graph && !clip.graph->nodes.empty()) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const auto& n : clip.graph->nodes) {
      x0 = std::min(x0, n.x), y0 = std::min(y0, n.y);
      x1 = std::max(x1, n.x + kNodeW), y1 = std::max(y1, n.y + node_height(n));
    }
    double step = y1 - y0 + 30;
    for (int k = 1; k <= 50; ++k) {
      dx = 0, dy = k * step;
      bool clear = true;
      for (const auto& n : doc_.graph().nodes)
        clear &= n.x + kNodeW <= x0 + dx || n.x >= x1 + dx || n.y + node_height(n) <= y0 + dy || n.y >= y1 + dy;
      if (clear) break;
    }
  }
  auto ids = doc_.paste(text, dx, dy);
  selected_ = std::set<int>(ids.begin(), ids.end());
}

void CanvasPanel::remove(const std::vector<int>& sel) {
  doc_.remove_nodes(sel);
  selected_.clear();
}

void CanvasPanel::fit_view(ImVec2 size) {
  const Graph& g = doc_.graph();
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (const auto& n : g.nodes) {
    x0 = std::min(x0, n.x);
    y0 = std::min(y0, n.y);
    x1 = std::max(x1, n.x + kNodeW);
    y1 = std::max(y1, n.y + node_height(n));
  }
  float zx = float(size.x - 40) / float(x1 - x0), zy = float(size.y - 40) / float(y1 - y0);
  zoom_ = std::clamp(std::min(zx, zy), 0.25f, 1.5f);
  pan_ = glm::vec2(size.x * 0.5f - float(x0 + x1) * 0.5f * zoom_, size.y * 0.5f - float(y0 + y1) * 0.5f * zoom_);
}

void CanvasPanel::draw(const Rect& r) {
  place_next_window(r);
  ImGui::Begin("Graph", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                     ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  Frame f{doc_.graph(), Registry::instance(), ImGui::GetWindowDrawList()};
  f.origin = ImGui::GetCursorScreenPos();
  f.size = ImGui::GetContentRegionAvail();
  f.size.x = std::max(f.size.x, 50.0f);
  f.size.y = std::max(f.size.y, 50.0f);

  if (frame_all_ && !f.g.nodes.empty()) {
    fit_view(f.size);
    frame_all_ = false;
  }

  ImGui::InvisibleButton("canvas", f.size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                                                ImGuiButtonFlags_MouseButtonMiddle);
  f.hovered = ImGui::IsItemHovered();
  f.focused = ImGui::IsWindowFocused();
  f.dl->PushClipRect(f.origin, f.origin + f.size, true);
  draw_grid(f);
  hit_test(f);
  handle_mouse(f);
  handle_keys(f);
  draw_links(f);
  draw_nodes(f);
  draw_overlays(f);
  f.dl->PopClipRect();
  draw_palette();
  ImGui::End();
}

void CanvasPanel::draw_grid(const Frame& f) {
  ImVec2 origin = f.origin, size = f.size;
  f.dl->AddRectFilled(origin, origin + size, IM_COL32(28, 28, 33, 255));
  float grid = 32.0f * zoom_;
  for (float x = std::fmod(pan_.x, grid); x < size.x; x += grid)
    f.dl->AddLine(ImVec2(origin.x + x, origin.y), ImVec2(origin.x + x, origin.y + size.y), IM_COL32(40, 40, 48, 255));
  for (float y = std::fmod(pan_.y, grid); y < size.y; y += grid)
    f.dl->AddLine(ImVec2(origin.x, origin.y + y), ImVec2(origin.x + size.x, origin.y + y), IM_COL32(40, 40, 48, 255));
}

void CanvasPanel::hit_test(Frame& f) {
  for (const auto& n : f.g.nodes) f.geoms[n.id] = node_geom(n, f.reg.find(n.type), f.origin, pan_, zoom_);
  f.mouse = ImGui::GetIO().MousePos;
  f.pin_r = std::max(4.0f, 5.5f * zoom_);
  for (const auto& n : f.g.nodes) {
    const NodeType* t = f.reg.find(n.type);
    const Geom& gm = f.geoms[n.id];
    if (f.mouse.x >= gm.min.x && f.mouse.x <= gm.max.x && f.mouse.y >= gm.min.y && f.mouse.y <= gm.max.y)
      f.hover_node = n.id;
    if (!t) continue;
    auto near = [&](ImVec2 p) {
      ImVec2 d = f.mouse - p;
      return d.x * d.x + d.y * d.y <= (f.pin_r + 4) * (f.pin_r + 4);
    };
    for (size_t i = 0; i < t->inputs.size(); ++i)
      if (near(gm.in_pin(int(i)))) f.hover_pin = {n.id, t->inputs[i].name}, f.hover_pin_out = false;
    for (size_t i = 0; i < t->outputs.size(); ++i)
      if (near(gm.out_pin(int(i)))) f.hover_pin = {n.id, t->outputs[i].name}, f.hover_pin_out = true;
  }
}

void CanvasPanel::draw_overlays(const Frame& f) {
  ImDrawList* dl = f.dl;
  if (f.hover_pin.node >= 0 && !dragging_link_) {
    const Node* n = f.g.find(f.hover_pin.node);
    const NodeType* t = n ? f.reg.find(n->type) : nullptr;
    const PortDesc* p = t ? (f.hover_pin_out ? t->output(f.hover_pin.port) : t->input(f.hover_pin.port)) : nullptr;
    if (p)
      ImGui::SetTooltip("%s %s (%s)%s%s", f.hover_pin_out ? "output" : "input", p->name.c_str(),
                        std::string(to_string(p->type)).c_str(), p->doc.empty() ? "" : "\n", p->doc.c_str());
  }
  if (box_selecting_) {
    dl->AddRectFilled(ImVec2(box_start_.x, box_start_.y), f.mouse, IM_COL32(90, 140, 240, 40));
    dl->AddRect(ImVec2(box_start_.x, box_start_.y), f.mouse, IM_COL32(90, 140, 240, 200));
  }
  if (!refusal_.empty() && ImGui::GetTime() < refusal_until_)
    dl->AddText(f.origin + ImVec2(8, f.size.y - 22), IM_COL32(250, 110, 110, 255), refusal_.c_str());
  dl->AddText(f.origin + ImVec2(8, 6), IM_COL32(150, 150, 160, 255),
              "right click / Tab: add stage   drag pins: link   F: frame all   wheel: zoom   right drag: pan");
}

void CanvasPanel::handle_mouse(const Frame& f) {
  ImGuiIO& io = ImGui::GetIO();
  ImVec2 mouse = f.mouse;
  if (f.hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    if (f.hover_pin.node >= 0) {
      dragging_link_ = true;
      if (!f.hover_pin_out) {
        if (const Link* l = f.g.link_into(f.hover_pin)) {
          // Picking up a link from its input: drag it elsewhere, or drop it on nothing to remove it.
          link_from_ = l->from;
          link_from_output_ = true;
          doc_.disconnect(f.hover_pin);
        } else {
          link_from_ = f.hover_pin;
          link_from_output_ = false;
        }
      } else {
        link_from_ = f.hover_pin;
        link_from_output_ = true;
      }
    } else if (f.hover_node >= 0) {
      if (io.KeyCtrl) {
        if (!selected_.erase(f.hover_node)) selected_.insert(f.hover_node);
      } else if (!selected_.count(f.hover_node)) {
        selected_ = {f.hover_node};
      }
      dragging_node_ = f.hover_node;
    } else {
      if (!io.KeyCtrl) selected_.clear();
      box_selecting_ = true;
      box_start_ = glm::vec2(mouse.x, mouse.y);
    }
  }
  // The frame of the press moves nothing: the pointer may have jumped there (a tablet, a touch screen, or
  // motion and press arriving in one frame), and that jump is no drag.
  if (dragging_node_ >= 0 && !ImGui::IsMouseClicked(ImGuiMouseButton_Left) && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f) &&
      (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
    doc_.move_nodes(std::vector<int>(selected_.begin(), selected_.end()), io.MouseDelta.x / zoom_, io.MouseDelta.y / zoom_, true);
  }
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
    if (dragging_node_ >= 0) doc_.end_merge();
    dragging_node_ = -1;
    if (dragging_link_) end_link_drag(f);
    if (box_selecting_) {
      box_selecting_ = false;
      ImVec2 a(std::min(box_start_.x, mouse.x), std::min(box_start_.y, mouse.y));
      ImVec2 b(std::max(box_start_.x, mouse.x), std::max(box_start_.y, mouse.y));
      for (const auto& [id, gm] : f.geoms)
        if (gm.max.x >= a.x && gm.min.x <= b.x && gm.max.y >= a.y && gm.min.y <= b.y && (b.x - a.x > 3 || b.y - a.y > 3))
          selected_.insert(id);
    }
  }
  if (f.hovered && ((ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.0f) && !ImGui::IsMouseClicked(ImGuiMouseButton_Middle)) ||
                    ImGui::IsMouseDragging(ImGuiMouseButton_Right, 4.0f))) {
    pan_.x += io.MouseDelta.x;
    pan_.y += io.MouseDelta.y;
  }
  if (f.hovered && ImGui::IsMouseReleased(ImGuiMouseButton_Right) && ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).x == 0 &&
      ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).y == 0) {
    open_palette((glm::vec2(mouse.x - f.origin.x, mouse.y - f.origin.y) - pan_) / zoom_);
  }
  if (f.hovered && io.MouseWheel != 0.0f) {
    float old = zoom_;
    zoom_ = std::clamp(zoom_ * std::pow(1.12f, io.MouseWheel), 0.2f, 2.5f);
    glm::vec2 m(mouse.x - f.origin.x, mouse.y - f.origin.y);
    pan_ = m - (m - pan_) * (zoom_ / old);
  }
}

void CanvasPanel::end_link_drag(const Frame& f) {
  dragging_link_ = false;
  if (f.hover_pin.node >= 0 && f.hover_pin_out != link_from_output_) {
    Endpoint from = link_from_output_ ? link_from_ : f.hover_pin;
    Endpoint to = link_from_output_ ? f.hover_pin : link_from_;
    std::string why;
    if (!doc_.connect(from, to, &why)) refuse("link refused: " + why);
  } else if (f.hover_pin.node >= 0) {
    refuse(std::string("link refused: links go from an output pin to an input pin"));
  }
}

bool CanvasPanel::animating() const { return !refusal_.empty() && ImGui::GetTime() < refusal_until_; }

void CanvasPanel::refuse(const std::string& why) {
  refusal_ = why;
  refusal_until_ = ImGui::GetTime() + 4.0;
  log_.status(refusal_, true);
}

void CanvasPanel::handle_keys(const Frame& f) {
  ImGuiIO& io = ImGui::GetIO();
  if (!f.focused || io.WantTextInput) return;
  std::vector<int> sel(selected_.begin(), selected_.end());
  if ((ImGui::IsKeyPressed(GLFW_KEY_DELETE) || ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE)) && !sel.empty()) remove(sel);
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_C, false) && !sel.empty()) copy(sel);
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_X, false) && !sel.empty()) {
    copy(sel);
    remove(sel);
  }
  if (io.KeyCtrl && (ImGui::IsKeyPressed(GLFW_KEY_V, false) || ImGui::IsKeyPressed(GLFW_KEY_D, false))) {
    std::string text = ImGui::IsKeyPressed(GLFW_KEY_D, false) ? doc_.copy(sel) : clipboard_;
    if (!text.empty()) paste(text);
  }
  if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_A, false))
    for (const auto& n : f.g.nodes) selected_.insert(n.id);
  if (!io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_F, false)) frame_all_ = true;
  if (!io.KeyCtrl && (ImGui::IsKeyPressed(GLFW_KEY_TAB, false) || ImGui::IsKeyPressed(GLFW_KEY_SPACE, false)))
    open_palette((glm::vec2(f.mouse.x - f.origin.x, f.mouse.y - f.origin.y) - pan_) / zoom_);
}

void CanvasPanel::draw_links(Frame& f) {
  const Graph& g = f.g;
  auto bezier = [&](ImVec2 a, ImVec2 b, ImU32 col, float thick) {
    float dx = std::max(40.0f * zoom_, std::fabs(b.x - a.x) * 0.5f);
    f.dl->AddBezierCubic(a, a + ImVec2(dx, 0), b - ImVec2(dx, 0), b, col, thick);
  };
  links_under_nodes_.clear();
  for (const auto& l : g.links) {
    if (!g.find(l.from.node) || !g.find(l.to.node)) continue;
    bool sel = selected_.count(l.from.node) || selected_.count(l.to.node);
    ImU32 c = port_color(f.port_type(l.from, true));
    ImVec2 a = f.pin_pos(l.from, true), b = f.pin_pos(l.to, false);
    bezier(a, b, sel ? IM_COL32_WHITE : c, (sel ? 3.0f : 2.0f) * std::max(zoom_, 0.6f));
    // A link drawn under a node it does not join is hidden there (the script's expect_links_clear reads these).
    float dx = std::max(40.0f * zoom_, std::fabs(b.x - a.x) * 0.5f);
    ImVec2 p1 = a + ImVec2(dx, 0), p2 = b - ImVec2(dx, 0);
    for (const auto& [id, gm] : f.geoms) {
      if (id == l.from.node || id == l.to.node || gm.max.x <= gm.min.x) continue;
      bool under = false;
      for (int i = 1; i < 32 && !under; ++i) {
        float t = float(i) / 32, u = 1 - t;
        ImVec2 q = a * (u * u * u) + p1 * (3 * u * u * t) + p2 * (3 * u * t * t) + b * (t * t * t);
        under = q.x > gm.min.x + 2 && q.x < gm.max.x - 2 && q.y > gm.min.y + 2 && q.y < gm.max.y - 2;
      }
      if (under)
        links_under_nodes_.push_back("the link " + std::to_string(l.from.node) + "." + l.from.port + " -> " + std::to_string(l.to.node) +
                                     "." + l.to.port + " runs under node " + std::to_string(id));
    }
  }
  if (!dragging_link_) return;
  ImVec2 p = f.pin_pos(link_from_, link_from_output_);
  ImU32 c = port_color(f.port_type(link_from_, link_from_output_));
  // Show whether the pin under the mouse would accept the link.
  if (f.hover_pin.node >= 0 && f.hover_pin_out != link_from_output_) {
    Endpoint from = link_from_output_ ? link_from_ : f.hover_pin, to = link_from_output_ ? f.hover_pin : link_from_;
    std::string why;
    Graph probe = g;
    std::erase_if(probe.links, [&](const Link& x) { return x.to == to; });
    if (!can_link(probe, from, to, &why)) {
      c = IM_COL32(230, 60, 60, 255);
      ImGui::SetTooltip("%s", why.c_str());
    }
  }
  if (link_from_output_) bezier(p, f.mouse, c, 2.5f);
  else bezier(f.mouse, p, c, 2.5f);
}

void CanvasPanel::draw_nodes(Frame& f) {
  const Graph& g = f.g;
  ImDrawList* dl = f.dl;
  float pin_r = f.pin_r;
  ImFont* font = font_at(2);
  float fs = 15.0f * zoom_;
  for (const auto& n : g.nodes) {
    const NodeType* t = f.reg.find(n.type);
    const Geom& gm = f.geoms[n.id];
    bool err = false, warn = false;
    if (auto it = build_.issues.find(n.id); it != build_.issues.end())
      for (const auto& i : it->second) (i.error ? err : warn) = true;
    float rounding = 5.0f * zoom_;
    dl->AddRectFilled(gm.min, gm.max, IM_COL32(48, 48, 56, 240), rounding);
    dl->AddRectFilled(gm.min, ImVec2(gm.max.x, gm.min.y + gm.header), t ? family_color(t->family) : IM_COL32(120, 40, 40, 255),
                      rounding, ImDrawFlags_RoundCornersTop);
    std::string title = (n.label.empty() ? (t ? t->title : n.type) : n.label);
    if (font->CalcTextSizeA(fs, FLT_MAX, 0, title.c_str()).x > gm.max.x - gm.min.x - 24 * zoom_) title = n.label.empty() ? n.type : title;
    std::string idtext = "#" + std::to_string(n.id) + " " + n.type;
    if (zoom_ > 0.45f) {
      dl->PushClipRect(gm.min, ImVec2(gm.max.x - 4, gm.max.y), true);
      dl->AddText(font, fs, gm.min + ImVec2(6 * zoom_, 4 * zoom_), IM_COL32_WHITE, title.c_str());
      dl->PopClipRect();
    }
    ImU32 border = err ? IM_COL32(240, 60, 60, 255) : warn ? IM_COL32(240, 190, 60, 255)
                   : selected_.count(n.id) ? IM_COL32(255, 255, 255, 255) : IM_COL32(20, 20, 24, 255);
    dl->AddRect(gm.min, gm.max, border, rounding, 0, (err || warn || selected_.count(n.id)) ? 2.5f : 1.0f);
    if (err || warn) {
      ImVec2 b(gm.max.x - 14 * zoom_, gm.min.y + 11 * zoom_);
      dl->AddCircleFilled(b, 7 * zoom_, err ? IM_COL32(240, 60, 60, 255) : IM_COL32(240, 190, 60, 255));
      dl->AddText(font, fs, b - ImVec2(2.5f * zoom_, 7 * zoom_), IM_COL32_BLACK, "!");
    }
    if (!t) continue;
    for (size_t i = 0; i < t->inputs.size(); ++i) {
      ImVec2 p = gm.in_pin(int(i));
      bool linked = g.link_into({n.id, t->inputs[i].name}) != nullptr;
      ImU32 c = port_color(t->inputs[i].type);
      if (linked) dl->AddCircleFilled(p, pin_r, c);
      else dl->AddCircle(p, pin_r, c, 0, 2.0f);
      if (zoom_ > 0.45f) {
        std::string label = t->inputs[i].name + (t->inputs[i].required ? " *" : "");
        dl->AddText(font, fs * 0.92f, p + ImVec2(pin_r + 4, -fs * 0.46f), IM_COL32(210, 210, 210, 255), label.c_str());
      }
    }
    for (size_t i = 0; i < t->outputs.size(); ++i) {
      ImVec2 p = gm.out_pin(int(i));
      dl->AddCircleFilled(p, pin_r, port_color(t->outputs[i].type));
      if (zoom_ > 0.45f) {
        const std::string& label = t->outputs[i].name;
        float w = font->CalcTextSizeA(fs * 0.92f, FLT_MAX, 0, label.c_str()).x;
        dl->AddText(font, fs * 0.92f, p - ImVec2(pin_r + 4 + w, fs * 0.46f), IM_COL32(210, 210, 210, 255), label.c_str());
      }
    }
    if (f.hovered && f.hover_node == n.id && f.hover_pin.node < 0 && !dragging_link_) {
      std::string tip = idtext;
      if (auto it = build_.issues.find(n.id); it != build_.issues.end())
        for (const auto& i : it->second) tip += std::string("\n") + (i.error ? "error: " : "warning: ") + i.text;
      ImGui::SetTooltip("%s", tip.c_str());
    }
  }
}

void CanvasPanel::draw_palette() {
  if (open_palette_) {
    ImGui::OpenPopup("palette");
    palette_logged_ = false;
    std::snprintf(palette_filter_, sizeof palette_filter_, "%s", palette_prefill_.c_str());
    palette_prefill_.clear();
    open_palette_ = false;
  }
  // The list scrolls under its search box where the stages would not fit the window (a long user stage folder,
  // a small window): the palette never reaches past the window's edge.
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowSizeConstraints(ImVec2(0, 0), ImVec2(display.x - 16, std::max(120.0f, display.y - 16)));
  if (!ImGui::BeginPopup("palette")) return;
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  bool enter = ImGui::InputTextWithHint("##filter", "search stages...", palette_filter_, sizeof palette_filter_,
                                        ImGuiInputTextFlags_EnterReturnsTrue);
  std::string filter = palette_filter_;
  struct Row {
    std::string text, id, tip;
    bool header = false;
  };
  std::vector<Row> rows;
  std::string last_family;
  float widest = ImGui::CalcTextSize("search stages...").x;
  for (const auto& t : Registry::instance().types()) {
    if (t->has_branches) continue;  // a dispatch comes from the Fit panel (its branches are the fit's choice)
    std::string family(to_string(t->family));
    if (!filter.empty() && !icontains(t->id, filter) && !icontains(t->title, filter) && !icontains(family, filter)) continue;
    if (family != last_family) {
      rows.push_back({family, "", "", true});
      last_family = family;
    }
    std::string label = "  " + t->title + "  (" + t->id + ")" + (t->user ? "  [user]" : "");
    widest = std::max(widest, ImGui::CalcTextSize(label.c_str()).x);
    rows.push_back({label, t->id, t->doc.empty() ? "" : t->doc + "\ncost: " + t->cost, false});
  }
  const ImGuiStyle& style = ImGui::GetStyle();
  float line = ImGui::GetTextLineHeightWithSpacing();
  float room = display.y - 16 - 2 * style.WindowPadding.y - ImGui::GetFrameHeightWithSpacing();
  float list_h = std::max(3 * line, std::min(line * float(rows.size()) + style.ItemSpacing.y, room));
  std::string chosen;
  ImGui::BeginChild("##stages", ImVec2(widest + style.ScrollbarSize + 2 * style.FramePadding.x, list_h));
  for (const Row& r : rows) {
    if (r.header) {
      ImGui::TextDisabled("%s", r.text.c_str());
      continue;
    }
    if (ImGui::Selectable(r.text.c_str()) || (enter && chosen.empty())) chosen = r.id;
    if (ImGui::IsItemHovered() && !r.tip.empty()) ImGui::SetTooltip("%s", r.tip.c_str());
  }
  ImGui::EndChild();
  // Where it lies, once ImGui has placed it (the input test checks that it stays inside the window).
  ImVec2 pos = ImGui::GetWindowPos(), size = ImGui::GetWindowSize();
  if (!palette_logged_ && !ImGui::IsWindowAppearing()) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "palette: %.0fx%.0f at %.0f,%.0f in a %.0fx%.0f window (%zu rows)", size.x, size.y, pos.x, pos.y,
                  display.x, display.y, rows.size());
    log_.print(buf);
    palette_logged_ = true;
  }
  // Escape closes it (its search box would otherwise only give up the keyboard).
  if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE, false)) ImGui::CloseCurrentPopup();
  if (!chosen.empty()) {
    int id = doc_.add_node(chosen, palette_pos_.x, palette_pos_.y);
    if (id >= 0) selected_ = {id};
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

}  // namespace relief::editor
