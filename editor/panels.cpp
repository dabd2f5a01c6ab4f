// The editor's panels: menu, node canvas, inspector, code and diagnostics, preview with its overlay and
// compare mode, status bar and the modal prompts.
#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/export.hpp"
#include "core/ground_truth.hpp"
#include "core/material_io.hpp"
#include "core/paths.hpp"
#include "core/registry.hpp"
#include "core/validate.hpp"
#include "editor/app.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;

namespace relief::editor {

namespace {

ImVec2 operator+(ImVec2 a, ImVec2 b) { return {a.x + b.x, a.y + b.y}; }
ImVec2 operator-(ImVec2 a, ImVec2 b) { return {a.x - b.x, a.y - b.y}; }
ImVec2 operator*(ImVec2 a, float s) { return {a.x * s, a.y * s}; }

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

// Fonts loaded by main.cpp: 0 the UI, 1 code, 2 a large copy for the zoomable canvas.
ImFont* font_at(int i) {
  ImGuiIO& io = ImGui::GetIO();
  return i < io.Fonts->Fonts.Size ? io.Fonts->Fonts[i] : io.Fonts->Fonts[0];
}

Geom node_geom(const Node& n, const NodeType* t, ImVec2 origin, glm::vec2 pan, float zoom) {
  Geom g;
  int rows = t ? int(std::max(t->inputs.size(), t->outputs.size())) : 0;
  g.header = kHeader * zoom;
  g.row = kRow * zoom;
  g.min = origin + ImVec2(pan.x, pan.y) + ImVec2(float(n.x), float(n.y)) * zoom;
  g.max = g.min + ImVec2(kNodeW * zoom, g.header + std::max(rows, 1) * g.row + 6.0f * zoom);
  return g;
}

const char* kMeshes[] = {"plane", "sphere", "cube", "torus"};

void heat_color(double texels, float* rgb) {
  // log scale: 0.01 texel (and less) dark blue, 1 texel yellow-green, 10 texels (and more) red.
  double t = std::clamp((std::log10(std::max(texels, 1e-4)) + 2.0) / 3.0, 0.0, 1.0);
  const float stops[5][3] = {{0.05f, 0.05f, 0.35f}, {0.1f, 0.45f, 0.8f}, {0.2f, 0.8f, 0.4f}, {0.95f, 0.85f, 0.2f}, {0.9f, 0.15f, 0.1f}};
  double s = t * 4.0;
  int i = std::min(3, int(s));
  float f = float(s - i);
  for (int c = 0; c < 3; ++c) rgb[c] = stops[i][c] * (1 - f) + stops[i + 1][c] * f;
}

}  // namespace

// ---- menu --------------------------------------------------------------------------------------------

void App::draw_menu() {
  ImGuiIO& io = ImGui::GetIO();
  bool ctrl = io.KeyCtrl, shift = io.KeyShift;
  if (!io.WantTextInput) {
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Z, false)) shift ? (void)doc_.redo() : (void)doc_.undo();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_Y, false)) doc_.redo();
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_S, false)) save(shift);
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_O, false)) request("open");
    if (ctrl && ImGui::IsKeyPressed(GLFW_KEY_N, false)) request("new");
  }
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New", "Ctrl+N")) request("new");
    if (ImGui::MenuItem("Open...", "Ctrl+O")) request("open");
    if (ImGui::BeginMenu("Open recent", !recent_.empty())) {
      for (const auto& r : recent_)
        if (ImGui::MenuItem(r.c_str())) request("open:" + r.string());
      ImGui::EndMenu();
    }
    if (ImGui::MenuItem("Reload from disk", nullptr, false, !doc_.path().empty())) {
      LoadResult r = load_material(doc_.path());
      if (r.graph) {
        doc_.replace(std::move(*r.graph), "reload from disk");
        doc_.mark_saved();
      } else {
        status("cannot reload: " + (r.diagnostics.empty() ? std::string("unreadable") : format(r.diagnostics.front())), true);
      }
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Save", "Ctrl+S")) save(false);
    if (ImGui::MenuItem("Save as...", "Ctrl+Shift+S")) {
      path_action_ = "save_as";
      std::snprintf(path_buf_, sizeof path_buf_, "%s",
                    (doc_.path().empty() ? (fs::current_path() / "material.json") : doc_.path()).c_str());
      ask_path_ = true;
    }
    if (ImGui::MenuItem("Export shaders...")) {
      path_action_ = "export";
      std::snprintf(path_buf_, sizeof path_buf_, "%s", (fs::current_path() / "exported").c_str());
      ask_path_ = true;
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Quit")) request("quit");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("Edit")) {
    std::string u = "Undo " + doc_.undo_label(), r = "Redo " + doc_.redo_label();
    if (ImGui::MenuItem(u.c_str(), "Ctrl+Z", false, doc_.can_undo())) doc_.undo();
    if (ImGui::MenuItem(r.c_str(), "Ctrl+Shift+Z", false, doc_.can_redo())) doc_.redo();
    ImGui::Separator();
    std::vector<int> sel(selected_.begin(), selected_.end());
    if (ImGui::MenuItem("Copy", "Ctrl+C", false, !sel.empty())) clipboard_ = doc_.copy(sel);
    if (ImGui::MenuItem("Paste", "Ctrl+V", false, !clipboard_.empty())) {
      auto ids = doc_.paste(clipboard_, 40, 40);
      selected_ = std::set<int>(ids.begin(), ids.end());
    }
    if (ImGui::MenuItem("Delete", "Del", false, !sel.empty())) {
      doc_.remove_nodes(sel);
      selected_.clear();
    }
    if (ImGui::MenuItem("Frame all", "F")) frame_all_ = true;
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    ImGui::MenuItem("Compare two methods", nullptr, &compare_);
    ImGui::MenuItem("Wireframe", nullptr, &view_.wireframe);
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

// ---- node canvas -------------------------------------------------------------------------------------

void App::canvas_palette() {
  if (open_palette_) {
    ImGui::OpenPopup("palette");
    std::snprintf(palette_filter_, sizeof palette_filter_, "%s", palette_prefill_.c_str());
    palette_prefill_.clear();
    open_palette_ = false;
  }
  if (!ImGui::BeginPopup("palette")) return;
  if (ImGui::IsWindowAppearing()) ImGui::SetKeyboardFocusHere();
  bool enter = ImGui::InputTextWithHint("##filter", "search stages...", palette_filter_, sizeof palette_filter_,
                                        ImGuiInputTextFlags_EnterReturnsTrue);
  std::string filter = palette_filter_;
  std::string chosen;
  std::string last_family;
  for (const auto& t : Registry::instance().types()) {
    std::string family(to_string(t->family));
    if (!filter.empty() && !icontains(t->id, filter) && !icontains(t->title, filter) && !icontains(family, filter)) continue;
    if (family != last_family) {
      ImGui::TextDisabled("%s", family.c_str());
      last_family = family;
    }
    std::string label = "  " + t->title + "  (" + t->id + ")" + (t->user ? "  [user]" : "");
    if (ImGui::Selectable(label.c_str()) || (enter && chosen.empty())) chosen = t->id;
    if (ImGui::IsItemHovered() && !t->doc.empty()) ImGui::SetTooltip("%s\ncost: %s", t->doc.c_str(), t->cost.c_str());
  }
  if (!chosen.empty()) {
    int id = doc_.add_node(chosen, palette_pos_.x, palette_pos_.y);
    if (id >= 0) selected_ = {id};
    ImGui::CloseCurrentPopup();
  }
  ImGui::EndPopup();
}

void App::draw_canvas() {
  ImGuiIO& io = ImGui::GetIO();
  float mh = ImGui::GetFrameHeight();
  float W = io.DisplaySize.x, H = io.DisplaySize.y - mh - 24.0f;
  ImGui::SetNextWindowPos(ImVec2(0, mh));
  ImGui::SetNextWindowSize(ImVec2(W * 0.58f, H * 0.6f));
  ImGui::Begin("Graph", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                     ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  const Graph& g = doc_.graph();
  const Registry& reg = Registry::instance();
  ImVec2 origin = ImGui::GetCursorScreenPos();
  ImVec2 size = ImGui::GetContentRegionAvail();
  size.x = std::max(size.x, 50.0f);
  size.y = std::max(size.y, 50.0f);
  ImDrawList* dl = ImGui::GetWindowDrawList();

  if (frame_all_ && !g.nodes.empty()) {
    double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
    for (const auto& n : g.nodes) {
      const NodeType* t = reg.find(n.type);
      int rows = t ? int(std::max(t->inputs.size(), t->outputs.size())) : 1;
      x0 = std::min(x0, n.x);
      y0 = std::min(y0, n.y);
      x1 = std::max(x1, n.x + kNodeW);
      y1 = std::max(y1, n.y + kHeader + rows * kRow + 6);
    }
    float zx = float(size.x - 40) / float(x1 - x0), zy = float(size.y - 40) / float(y1 - y0);
    zoom_ = std::clamp(std::min(zx, zy), 0.25f, 1.5f);
    pan_ = glm::vec2(size.x * 0.5f - float(x0 + x1) * 0.5f * zoom_, size.y * 0.5f - float(y0 + y1) * 0.5f * zoom_);
    frame_all_ = false;
  }

  ImGui::InvisibleButton("canvas", size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight |
                                              ImGuiButtonFlags_MouseButtonMiddle);
  bool hovered = ImGui::IsItemHovered();
  bool focused = ImGui::IsWindowFocused();
  dl->PushClipRect(origin, origin + size, true);
  dl->AddRectFilled(origin, origin + size, IM_COL32(28, 28, 33, 255));
  float grid = 32.0f * zoom_;
  for (float x = std::fmod(pan_.x, grid); x < size.x; x += grid)
    dl->AddLine(ImVec2(origin.x + x, origin.y), ImVec2(origin.x + x, origin.y + size.y), IM_COL32(40, 40, 48, 255));
  for (float y = std::fmod(pan_.y, grid); y < size.y; y += grid)
    dl->AddLine(ImVec2(origin.x, origin.y + y), ImVec2(origin.x + size.x, origin.y + y), IM_COL32(40, 40, 48, 255));

  // Geometry and hit tests.
  std::map<int, Geom> geoms;
  for (const auto& n : g.nodes) geoms[n.id] = node_geom(n, reg.find(n.type), origin, pan_, zoom_);
  ImVec2 mouse = io.MousePos;
  int hover_node = -1;
  Endpoint hover_pin{-1, ""};
  bool hover_pin_out = false;
  float pin_r = std::max(4.0f, 5.5f * zoom_);
  for (const auto& n : g.nodes) {
    const NodeType* t = reg.find(n.type);
    const Geom& gm = geoms[n.id];
    if (mouse.x >= gm.min.x && mouse.x <= gm.max.x && mouse.y >= gm.min.y && mouse.y <= gm.max.y) hover_node = n.id;
    if (!t) continue;
    auto near = [&](ImVec2 p) {
      ImVec2 d = mouse - p;
      return d.x * d.x + d.y * d.y <= (pin_r + 4) * (pin_r + 4);
    };
    for (size_t i = 0; i < t->inputs.size(); ++i)
      if (near(gm.in_pin(int(i)))) hover_pin = {n.id, t->inputs[i].name}, hover_pin_out = false;
    for (size_t i = 0; i < t->outputs.size(); ++i)
      if (near(gm.out_pin(int(i)))) hover_pin = {n.id, t->outputs[i].name}, hover_pin_out = true;
  }
  auto pin_pos = [&](const Endpoint& e, bool out) -> ImVec2 {
    const Node* n = g.find(e.node);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    if (!t) return origin;
    const auto& ports = out ? t->outputs : t->inputs;
    for (size_t i = 0; i < ports.size(); ++i)
      if (ports[i].name == e.port) return out ? geoms[e.node].out_pin(int(i)) : geoms[e.node].in_pin(int(i));
    return origin;
  };
  auto port_type = [&](const Endpoint& e, bool out) {
    const Node* n = g.find(e.node);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    const PortDesc* p = t ? (out ? t->output(e.port) : t->input(e.port)) : nullptr;
    return p ? p->type : PortType::Float;
  };

  // Input.
  if (hovered && ImGui::IsMouseClicked(ImGuiMouseButton_Left)) {
    if (hover_pin.node >= 0) {
      dragging_link_ = true;
      if (!hover_pin_out) {
        if (const Link* l = g.link_into(hover_pin)) {
          // Picking up a link from its input: drag it elsewhere, or drop it on nothing to remove it.
          link_from_ = l->from;
          link_from_output_ = true;
          doc_.disconnect(hover_pin);
        } else {
          link_from_ = hover_pin;
          link_from_output_ = false;
        }
      } else {
        link_from_ = hover_pin;
        link_from_output_ = true;
      }
    } else if (hover_node >= 0) {
      if (io.KeyCtrl) {
        if (!selected_.erase(hover_node)) selected_.insert(hover_node);
      } else if (!selected_.count(hover_node)) {
        selected_ = {hover_node};
      }
      dragging_node_ = hover_node;
    } else {
      if (!io.KeyCtrl) selected_.clear();
      box_selecting_ = true;
      box_start_ = glm::vec2(mouse.x, mouse.y);
    }
  }
  if (dragging_node_ >= 0 && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f) && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0)) {
    doc_.move_nodes(std::vector<int>(selected_.begin(), selected_.end()), io.MouseDelta.x / zoom_, io.MouseDelta.y / zoom_, true);
  }
  if (ImGui::IsMouseReleased(ImGuiMouseButton_Left)) {
    if (dragging_node_ >= 0) doc_.end_merge();
    dragging_node_ = -1;
    if (dragging_link_) {
      dragging_link_ = false;
      if (hover_pin.node >= 0 && hover_pin_out != link_from_output_) {
        Endpoint from = link_from_output_ ? link_from_ : hover_pin;
        Endpoint to = link_from_output_ ? hover_pin : link_from_;
        std::string why;
        if (!doc_.connect(from, to, &why)) {
          refusal_ = "link refused: " + why;
          refusal_until_ = ImGui::GetTime() + 4.0;
          status(refusal_, true);
        }
      } else if (hover_pin.node >= 0) {
        refusal_ = std::string("link refused: links go from an output pin to an input pin");
        refusal_until_ = ImGui::GetTime() + 4.0;
        status(refusal_, true);
      }
    }
    if (box_selecting_) {
      box_selecting_ = false;
      ImVec2 a(std::min(box_start_.x, mouse.x), std::min(box_start_.y, mouse.y));
      ImVec2 b(std::max(box_start_.x, mouse.x), std::max(box_start_.y, mouse.y));
      for (const auto& [id, gm] : geoms)
        if (gm.max.x >= a.x && gm.min.x <= b.x && gm.max.y >= a.y && gm.min.y <= b.y && (b.x - a.x > 3 || b.y - a.y > 3))
          selected_.insert(id);
    }
  }
  if (hovered && (ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.0f) || ImGui::IsMouseDragging(ImGuiMouseButton_Right, 4.0f))) {
    pan_.x += io.MouseDelta.x;
    pan_.y += io.MouseDelta.y;
  }
  if (hovered && ImGui::IsMouseReleased(ImGuiMouseButton_Right) && ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).x == 0 &&
      ImGui::GetMouseDragDelta(ImGuiMouseButton_Right).y == 0) {
    open_palette_ = true;
    palette_pos_ = (glm::vec2(mouse.x - origin.x, mouse.y - origin.y) - pan_) / zoom_;
  }
  if (hovered && io.MouseWheel != 0.0f) {
    float old = zoom_;
    zoom_ = std::clamp(zoom_ * std::pow(1.12f, io.MouseWheel), 0.2f, 2.5f);
    glm::vec2 m(mouse.x - origin.x, mouse.y - origin.y);
    pan_ = m - (m - pan_) * (zoom_ / old);
  }
  if (focused && !io.WantTextInput) {
    std::vector<int> sel(selected_.begin(), selected_.end());
    if ((ImGui::IsKeyPressed(GLFW_KEY_DELETE) || ImGui::IsKeyPressed(GLFW_KEY_BACKSPACE)) && !sel.empty()) {
      doc_.remove_nodes(sel);
      selected_.clear();
    }
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_C, false) && !sel.empty()) clipboard_ = doc_.copy(sel);
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_X, false) && !sel.empty()) {
      clipboard_ = doc_.copy(sel);
      doc_.remove_nodes(sel);
      selected_.clear();
    }
    if (io.KeyCtrl && (ImGui::IsKeyPressed(GLFW_KEY_V, false) || ImGui::IsKeyPressed(GLFW_KEY_D, false))) {
      std::string text = ImGui::IsKeyPressed(GLFW_KEY_D, false) ? doc_.copy(sel) : clipboard_;
      if (!text.empty()) {
        auto ids = doc_.paste(text, 40, 40);
        selected_ = std::set<int>(ids.begin(), ids.end());
      }
    }
    if (io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_A, false))
      for (const auto& n : g.nodes) selected_.insert(n.id);
    if (!io.KeyCtrl && ImGui::IsKeyPressed(GLFW_KEY_F, false)) frame_all_ = true;
    if (!io.KeyCtrl && (ImGui::IsKeyPressed(GLFW_KEY_TAB, false) || ImGui::IsKeyPressed(GLFW_KEY_SPACE, false))) {
      open_palette_ = true;
      palette_pos_ = (glm::vec2(mouse.x - origin.x, mouse.y - origin.y) - pan_) / zoom_;
    }
  }

  // Links.
  auto bezier = [&](ImVec2 a, ImVec2 b, ImU32 col, float thick) {
    float dx = std::max(40.0f * zoom_, std::fabs(b.x - a.x) * 0.5f);
    dl->AddBezierCubic(a, a + ImVec2(dx, 0), b - ImVec2(dx, 0), b, col, thick);
  };
  for (const auto& l : g.links) {
    if (!g.find(l.from.node) || !g.find(l.to.node)) continue;
    bool sel = selected_.count(l.from.node) || selected_.count(l.to.node);
    ImU32 c = port_color(port_type(l.from, true));
    bezier(pin_pos(l.from, true), pin_pos(l.to, false), sel ? IM_COL32_WHITE : c, (sel ? 3.0f : 2.0f) * std::max(zoom_, 0.6f));
  }
  if (dragging_link_) {
    ImVec2 p = pin_pos(link_from_, link_from_output_);
    ImU32 c = port_color(port_type(link_from_, link_from_output_));
    // Show whether the pin under the mouse would accept the link.
    if (hover_pin.node >= 0 && hover_pin_out != link_from_output_) {
      Endpoint from = link_from_output_ ? link_from_ : hover_pin, to = link_from_output_ ? hover_pin : link_from_;
      std::string why;
      Graph probe = g;
      std::erase_if(probe.links, [&](const Link& x) { return x.to == to; });
      if (!can_link(probe, from, to, &why)) {
        c = IM_COL32(230, 60, 60, 255);
        ImGui::SetTooltip("%s", why.c_str());
      }
    }
    if (link_from_output_) bezier(p, mouse, c, 2.5f);
    else bezier(mouse, p, c, 2.5f);
  }

  // Nodes.
  ImFont* font = font_at(2);
  float fs = 15.0f * zoom_;
  for (const auto& n : g.nodes) {
    const NodeType* t = reg.find(n.type);
    const Geom& gm = geoms[n.id];
    bool err = false, warn = false;
    if (auto it = issues_.find(n.id); it != issues_.end())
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
    if (hovered && hover_node == n.id && hover_pin.node < 0 && !dragging_link_) {
      std::string tip = idtext;
      if (auto it = issues_.find(n.id); it != issues_.end())
        for (const auto& i : it->second) tip += std::string("\n") + (i.error ? "error: " : "warning: ") + i.text;
      ImGui::SetTooltip("%s", tip.c_str());
    }
  }
  if (hover_pin.node >= 0 && !dragging_link_) {
    const Node* n = g.find(hover_pin.node);
    const NodeType* t = n ? reg.find(n->type) : nullptr;
    const PortDesc* p = t ? (hover_pin_out ? t->output(hover_pin.port) : t->input(hover_pin.port)) : nullptr;
    if (p) ImGui::SetTooltip("%s %s (%s)%s%s", hover_pin_out ? "output" : "input", p->name.c_str(), std::string(to_string(p->type)).c_str(),
                             p->doc.empty() ? "" : "\n", p->doc.c_str());
  }
  if (box_selecting_) {
    dl->AddRectFilled(ImVec2(box_start_.x, box_start_.y), mouse, IM_COL32(90, 140, 240, 40));
    dl->AddRect(ImVec2(box_start_.x, box_start_.y), mouse, IM_COL32(90, 140, 240, 200));
  }
  if (!refusal_.empty() && ImGui::GetTime() < refusal_until_)
    dl->AddText(origin + ImVec2(8, size.y - 22), IM_COL32(250, 110, 110, 255), refusal_.c_str());
  dl->AddText(origin + ImVec2(8, 6), IM_COL32(150, 150, 160, 255),
              "right click / Tab: add stage   drag pins: link   F: frame all   wheel: zoom   right drag: pan");
  dl->PopClipRect();
  canvas_palette();
  ImGui::End();
}

// ---- inspector ---------------------------------------------------------------------------------------

void App::draw_inspector() {
  ImGuiIO& io = ImGui::GetIO();
  float mh = ImGui::GetFrameHeight();
  float W = io.DisplaySize.x, H = io.DisplaySize.y - mh - 24.0f;
  float x = W * 0.58f, ph = H * 0.6f;
  ImGui::SetNextWindowPos(ImVec2(x, mh + ph));
  ImGui::SetNextWindowSize(ImVec2(W - x, H - ph));
  ImGui::Begin("Inspector", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  const Graph& g = doc_.graph();
  if (selected_.size() != 1 || !g.find(*selected_.begin())) {
    ImGui::TextWrapped("%s", g.name.c_str());
    ImGui::TextDisabled("%s", doc_.path().empty() ? "untitled" : doc_.path().c_str());
    ImGui::Text("%zu nodes, %zu links; undo steps: %zu", g.nodes.size(), g.links.size(), doc_.history_size());
    ImGui::TextDisabled("Select one node to edit its parameters.");
    ImGui::End();
    return;
  }
  int id = *selected_.begin();
  const Node& n = *g.find(id);
  const NodeType* t = Registry::instance().find(n.type);
  ImGui::Text("#%d  %s", id, t ? t->title.c_str() : n.type.c_str());
  if (t) {
    // Same-family types can stand in for each other (a method swap keeps links and shared parameters); the
    // parallax stages and vertex displacement are one family (same ports).
    auto family = [](const NodeType* x) { return x->displaces() ? Family::Parallax : x->family; };
    if (family(t) == Family::Parallax || t->family == Family::Normal) {
      ImGui::SameLine();
      ImGui::SetNextItemWidth(150);
      if (ImGui::BeginCombo("##type", n.type.c_str())) {
        for (const auto& o : Registry::instance().types())
          if (family(o.get()) == family(t) && ImGui::Selectable(o->id.c_str(), o->id == n.type)) {
            std::string err;
            if (!doc_.set_type(id, o->id, &err)) status(err, true);
          }
        ImGui::EndCombo();
      }
    }
    if (!t->doc.empty() && ImGui::IsItemHovered()) ImGui::SetTooltip("%s", t->doc.c_str());
  }
  char label[128];
  std::snprintf(label, sizeof label, "%s", n.label.c_str());
  if (ImGui::InputText("label", label, sizeof label)) doc_.set_label(id, label);
  if (ImGui::IsItemDeactivatedAfterEdit()) doc_.end_merge();
  if (auto it = issues_.find(id); it != issues_.end())
    for (const auto& i : it->second)
      ImGui::TextColored(i.error ? ImVec4(1, 0.4f, 0.4f, 1) : ImVec4(1, 0.8f, 0.3f, 1), "%s %s", i.error ? "error:" : "warning:", i.text.c_str());
  if (!t) {
    ImGui::End();
    return;
  }
  ImGui::Separator();
  for (const auto& p : t->params) {
    ImGui::PushID(p.name.c_str());
    const Value* cur = g.param(n, p.name);
    Value v = cur ? *cur : p.def;
    bool changed = false;
    std::string name = p.name + (p.live ? "" : "  (rebuild)");
    float f[4] = {float(v.num[0]), float(v.num[1]), float(v.num[2]), float(v.num[3])};
    ImGui::SetNextItemWidth(std::max(120.0f, ImGui::GetContentRegionAvail().x - 210.0f));
    switch (p.kind) {
      case ParamKind::Float:
        changed = ImGui::SliderFloat(name.c_str(), f, float(p.min), float(p.max), "%.4g", ImGuiSliderFlags_AlwaysClamp);
        break;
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
        for (int i = 0; i < 4; ++i) v.num[i] = p.kind == ParamKind::Int ? std::round(f[i]) : f[i];
      std::string err;
      // A drag is one undo step: the edits while the widget stays active merge into one.
      if (!doc_.set_param(id, p.name, v, ImGui::IsItemActive(), &err)) status(err, true);
    }
    if (ImGui::IsItemDeactivated()) doc_.end_merge();
    if (ImGui::IsItemHovered() && !p.doc.empty())
      ImGui::SetTooltip("%s\nrange [%g, %g]; %s", p.doc.c_str(), p.min, p.max, p.live ? "live: a uniform, no recompile" : "structural: regenerates the shader");
    if (n.params.count(p.name)) {
      ImGui::SameLine();
      if (ImGui::SmallButton("reset")) doc_.reset_param(id, p.name);
    }
    ImGui::PopID();
  }
  ImGui::Separator();
  if (!t->cost.empty()) ImGui::TextWrapped("cost: %s", t->cost.c_str());
  if (!t->failure_mode.empty()) ImGui::TextWrapped("failure mode: %s", t->failure_mode.c_str());
  for (const auto& in : t->inputs) {
    const Link* l = g.link_into({id, in.name});
    if (l) ImGui::TextDisabled("%s <- #%d.%s", in.name.c_str(), l->from.node, l->from.port.c_str());
    else ImGui::TextDisabled("%s: %s", in.name.c_str(), in.fallback.empty() ? (in.required ? "required, not linked" : "not linked") : in.fallback.c_str());
  }
  ImGui::End();
}

// ---- code and diagnostics ----------------------------------------------------------------------------

void App::draw_code() {
  ImGuiIO& io = ImGui::GetIO();
  float mh = ImGui::GetFrameHeight();
  float W = io.DisplaySize.x, H = io.DisplaySize.y - mh - 24.0f;
  float ch = H * 0.6f;
  ImGui::SetNextWindowPos(ImVec2(0, mh + ch));
  ImGui::SetNextWindowSize(ImVec2(W * 0.58f, H - ch));
  ImGui::Begin("Code", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse);
  int sel = selected_.size() == 1 ? *selected_.begin() : -1;
  if (sel != code_follow_node_) {
    // A newly selected node: show its first generated line (fragment shader).
    code_follow_node_ = sel;
    if (sel >= 0 && shown_)
      for (size_t i = 0; i < shown_->fragment.lines.size(); ++i)
        if (shown_->fragment.lines[i].node == sel) {
          scroll_code_to_ = int(i) + 1;
          scroll_stage_ = "fragment";
          break;
        }
  }
  size_t n_issues = report_.graph.size() + report_.shader.size() + (disk_error_.empty() ? 0 : 1);
  bool failed = !build_error_.empty() || !disk_error_.empty();
  int& want_tab = code_tab_request_;
  if (ImGui::BeginTabBar("code_tabs")) {
    auto code_tab = [&](const char* name, const StageCode* code, const std::string& stage) {
      ImGuiTabItemFlags flags = (want_tab >= 0 && stage == (want_tab == 0 ? "fragment" : "vertex")) ? ImGuiTabItemFlags_SetSelected : 0;
      if (!ImGui::BeginTabItem(name, nullptr, flags)) return;
      if (flags) want_tab = -1;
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
      for (const auto& d : report_.shader)
        if (d.stage == stage && d.line > 0) errors[d.line] += d.message + " ";
      ImGui::BeginChild("code", ImVec2(0, 0), false, ImGuiWindowFlags_HorizontalScrollbar);
      ImGui::PushFont(font_at(1));
      float lh = ImGui::GetTextLineHeightWithSpacing();
      if (scroll_code_to_ > 0 && stage == scroll_stage_) {
        ImGui::SetScrollY(std::max(0.0f, (scroll_code_to_ - 5) * lh));
        scroll_code_to_ = -1;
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
    };
    const GeneratedShader* s = shown_ ? &*shown_ : nullptr;
    code_tab("Fragment", s ? &s->fragment : nullptr, "fragment");
    code_tab("Vertex", s ? &s->vertex : nullptr, "vertex");
    std::string diag = "Diagnostics (" + std::to_string(n_issues + global_issues_.size() - (report_.graph.empty() ? 0 : 0)) + ")###diag";
    if (failed) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1, 0.45f, 0.45f, 1));
    bool open = ImGui::BeginTabItem(diag.c_str(), nullptr, want_tab == 2 ? ImGuiTabItemFlags_SetSelected : 0);
    if (open && want_tab == 2) want_tab = -1;
    if (failed) ImGui::PopStyleColor();
    if (open) {
      if (!disk_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "material file: %s", disk_error_.c_str());
      if (!build_error_.empty()) ImGui::TextColored(ImVec4(1, 0.6f, 0.3f, 1), "the last good shader keeps drawing until this is fixed");
      int k = 0;
      for (const auto& d : report_.graph) {
        ImGui::PushID(k++);
        ImVec4 c = d.severity == Diagnostic::Severity::Error ? ImVec4(1, 0.45f, 0.45f, 1) : ImVec4(1, 0.8f, 0.3f, 1);
        ImGui::PushStyleColor(ImGuiCol_Text, c);
        if (ImGui::Selectable(format(d).c_str()) && d.node >= 0) selected_ = {d.node};
        ImGui::PopStyleColor();
        ImGui::PopID();
      }
      for (const auto& d : report_.shader) {
        ImGui::PushID(k++);
        std::string text = report_.generated ? format_with_context(d, *report_.generated) : d.message;
        ImGui::PushStyleColor(ImGuiCol_Text, d.severity == "error" ? ImVec4(1, 0.45f, 0.45f, 1) : ImVec4(1, 0.8f, 0.3f, 1));
        if (ImGui::Selectable(text.c_str())) {
          if (d.node >= 0) selected_ = {d.node};
          scroll_code_to_ = d.line;
          scroll_stage_ = d.stage;
          want_tab = d.stage == "vertex" ? 1 : 0;
        }
        ImGui::PopStyleColor();
        ImGui::PopID();
      }
      for (const auto& gi : global_issues_) ImGui::TextColored(ImVec4(1, 0.45f, 0.45f, 1), "%s", gi.c_str());
      if (k == 0 && global_issues_.empty() && disk_error_.empty()) ImGui::TextDisabled("no problems");
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
}

// ---- preview -----------------------------------------------------------------------------------------

glm::vec3 App::view_vector() const {
  float t = glm::radians(view_.camera.view_angle_deg), p = glm::radians(view_.camera.azimuth_deg);
  return glm::vec3(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
}

int App::measured_stage() const {
  const Graph& g = doc_.graph();
  auto is_parallax = [&](int id) {
    const Node* n = g.find(id);
    const NodeType* t = n ? Registry::instance().find(n->type) : nullptr;
    return t && t->displaces() && g.link_into({id, "field"});
  };
  if (selected_.size() == 1 && is_parallax(*selected_.begin())) return *selected_.begin();
  for (int id : reachable_post_order(g))
    if (is_parallax(id)) return id;
  return -1;
}

bool App::measure(Measure& m, const Graph& graph, int stage, bool with_error, int n) {
  // The stage alone over the unit square, as the ground truth sees it: what feeds its uv and view inputs
  // (texture coordinates with tiling, say) is left out.
  Graph g = graph;
  std::erase_if(g.links, [&](const Link& l) { return l.to.node == stage && (l.to.port == "uv" || l.to.port == "view"); });
  m.ok = false;
  m.error.clear();
  m.stage = stage;
  const Node* node = g.find(stage);
  if (!node) {
    m.error = "no parallax stage";
    return false;
  }
  m.method = node->type;
  if (const NodeType* t = Registry::instance().find(node->type); t && t->family == Family::Displacement) {
    m.error = "the rasterized reference: real geometry, no per-ray trace to measure";
    return false;
  }
  gl::Tracer tracer(loader_);
  std::string err;
  if (!tracer.set_stage(g, stage, doc_.path().string(), &err)) {
    m.error = err;
    return false;
  }
  glm::vec3 V = view_vector();
  if (!with_error) {
    Image hits;
    if (!tracer.run(n, V, &hits, &err)) {
      m.error = err;
      return false;
    }
    double fetches = 0;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) fetches += hits.at(i, j, 3);
    m.fetches = fetches / (double(n) * n);
    m.ok = true;
    return true;
  }
  int hn = -1;
  std::string file;
  if (!bench::height_of_stage(g, stage, &hn, &file)) {
    m.error = "the stage's height field has no texture to compare against";
    return false;
  }
  fs::path path = g.resolve(file);
  auto it = height_images_.find(path.string());
  if (it == height_images_.end()) {
    auto img = load_image(path, &err);
    if (!img) {
      m.error = err;
      return false;
    }
    it = height_images_.emplace(path.string(), std::move(*img)).first;
  }
  HeightSampler hs = HeightSampler::from_graph(g, hn, &it->second);
  double depth = g.param(*node, "depth") ? g.param(*node, "depth")->num[0] : 0.05;
  bench::Measurement mm;
  if (!bench::measure(tracer, hs, n, glm::dvec3(V), depth, &mm, &err)) {
    m.error = err;
    return false;
  }
  m.metrics = mm.metrics;
  m.fetches = mm.metrics.fetches;
  m.ok = true;
  Image heat(n, n, 3);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      double e = mm.error[size_t(j) * n + i];
      heat_color(std::isfinite(e) ? e : 1e3, &heat.at(i, j, 0));
    }
  m.heat = gl::upload_texture(heat, "clamp");
  glTextureParameteri(m.heat.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  return true;
}

void App::update_compare() {
  int stage = measured_stage();
  if (compare_ && !Registry::instance().find(method_b_)) {
    // No method B yet (or it was a user stage that went away): the first other parallax stage of the registry.
    const Node* n = stage >= 0 ? doc_.graph().find(stage) : nullptr;
    for (const NodeType* t : Registry::instance().of_family(Family::Parallax))
      if (!n || t->id != n->type) {
        method_b_ = t->id;
        break;
      }
  }
  glm::vec3 V = view_vector();
  double t = ImGui::GetTime();
  // Measuring compiles a trace program and runs the exact intersection: wait until edits and camera moves
  // have settled, so that it never delays a frame while the user drags or a reload is due.
  std::string state = std::to_string(doc_.revision()) + ":" + std::to_string(builds_) + ":" + std::to_string(stage) + ":" +
                      std::to_string(V.x) + "," + std::to_string(V.y) + ":" + (compare_ ? method_b_ : "");
  if (state != measure_state_seen_) {
    measure_state_seen_ = state;
    last_measure_time_ = t;
  }
  if (state == measure_state_done_ || t - last_measure_time_ < 0.3 || stage < 0 || !build_error_.empty()) return;
  measure_state_done_ = state;
  measure(fetch_measure_, doc_.graph(), stage, false, 32);
  fetch_measure_.view = V;
  if (compare_) {
    Graph b = doc_.graph();
    swap_node_type(b, stage, method_b_);
    measure(heat_a_, doc_.graph(), stage, true, 64);
    measure(heat_b_, b, stage, true, 64);
  }
}

void App::render_preview(int w, int h) {
  preview_.resize(w, h);
  float el = glm::radians(light_elevation_), az = glm::radians(light_azimuth_);
  view_.light_dir = glm::vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  view_.width = preview_.w;
  view_.height = preview_.h;
  view_.clear = false;
  int stage = measured_stage();
  if (compare_ && stage >= 0) {
    std::string key = std::to_string(doc_.revision()) + ":" + method_b_ + ":" + std::to_string(stage);
    if (key != built_b_for_) {
      built_b_for_ = key;
      Graph b = doc_.graph();
      swap_node_type(b, stage, method_b_);
      std::string err;
      if (!renderer_b_->set_material(b, "compare", &err)) status("compare (" + method_b_ + "): " + err, true);
    }
  }
  glBindFramebuffer(GL_FRAMEBUFFER, preview_.fbo.id());
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, preview_.w, preview_.h);
  glClearColor(view_.background.r, view_.background.g, view_.background.b, 1.0f);
  glClearDepth(1.0);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  int slot = timer_frame_ % 4;
  auto t0 = std::chrono::steady_clock::now();
  if (software_) glFinish();
  else {
    if (timer_pending_[slot]) {
      GLuint64 ns = 0;
      glGetQueryObjectui64v(timer_queries_[slot].id(), GL_QUERY_RESULT, &ns);
      gpu_ms_ = ns * 1e-6;
    }
    glBeginQuery(GL_TIME_ELAPSED, timer_queries_[slot].id());
  }
  std::string err;
  if (have_program_) {
    if (compare_ && stage >= 0 && renderer_b_->shader()) {
      glEnable(GL_SCISSOR_TEST);
      glScissor(0, 0, preview_.w / 2, preview_.h);
      renderer_->draw_into(view_, &err);
      glScissor(preview_.w / 2, 0, preview_.w - preview_.w / 2, preview_.h);
      renderer_b_->draw_into(view_, &err);
      glDisable(GL_SCISSOR_TEST);
    } else {
      renderer_->draw_into(view_, &err);
    }
  }
  if (software_) {
    glFinish();
    gpu_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  } else {
    glEndQuery(GL_TIME_ELAPSED);
    timer_pending_[slot] = true;
    ++timer_frame_;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void App::draw_preview() {
  ImGuiIO& io = ImGui::GetIO();
  float mh = ImGui::GetFrameHeight();
  float W = io.DisplaySize.x, H = io.DisplaySize.y - mh - 24.0f;
  float x = W * 0.58f;
  ImGui::SetNextWindowPos(ImVec2(x, mh));
  ImGui::SetNextWindowSize(ImVec2(W - x, H * 0.6f));
  ImGui::Begin("Preview", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                       ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  int mesh = int(view_.mesh);
  ImGui::SetNextItemWidth(80);
  if (ImGui::Combo("##mesh", &mesh, kMeshes, 4)) view_.mesh = MeshKind(mesh);
  ImGui::SameLine();
  ImGui::Checkbox("wire", &view_.wireframe);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::DragFloat("tiling", &view_.uv_scale, 0.02f, 0.25f, 8.0f, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  ImGui::SameLine();
  ImGui::Checkbox("compare", &compare_);
  if (compare_) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    if (ImGui::BeginCombo("##methodb", method_b_.c_str())) {
      for (const auto& t : Registry::instance().types())
        if (t->displaces() && ImGui::Selectable(t->id.c_str(), t->id == method_b_))
          method_b_ = t->id;
      ImGui::EndCombo();
    }
  }
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("light az", &light_azimuth_, -180.0f, 180.0f, "%.0f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("light el", &light_elevation_, 0.0f, 90.0f, "%.0f deg");
  ImGui::SameLine();
  if (ImGui::Button("screenshot")) {
    opt_.screenshot = fs::current_path() / "relief-screenshot.png";
    screenshot_now_ = true;
  }
  ImVec2 avail = ImGui::GetContentRegionAvail();
  float heat_h = compare_ ? std::min(150.0f, avail.y * 0.4f) : 0.0f;
  ImVec2 img_size(std::max(16.0f, avail.x), std::max(16.0f, avail.y - heat_h));
  render_preview(int(img_size.x), int(img_size.y));
  ImVec2 p = ImGui::GetCursorScreenPos();
  preview_pos_ = glm::vec2(p.x, p.y);
  preview_size_ = glm::vec2(img_size.x, img_size.y);
  ImGui::Image((ImTextureID)(intptr_t)preview_.color.id(), img_size, ImVec2(0, 1), ImVec2(1, 0));
  bool hovered = ImGui::IsItemHovered();
  if (hovered && ImGui::IsMouseDragging(ImGuiMouseButton_Left, 0.0f)) {
    view_.camera.azimuth_deg -= io.MouseDelta.x * 0.4f;
    view_.camera.view_angle_deg = std::clamp(view_.camera.view_angle_deg - io.MouseDelta.y * 0.3f, 0.0f, 89.9f);
  }
  if (hovered && (ImGui::IsMouseDragging(ImGuiMouseButton_Right, 0.0f) || ImGui::IsMouseDragging(ImGuiMouseButton_Middle, 0.0f))) {
    glm::mat4 v = view_.camera.view();
    glm::vec3 right(v[0][0], v[1][0], v[2][0]), up(v[0][1], v[1][1], v[2][1]);
    float s = view_.camera.distance * 0.0015f;
    view_.camera.target += (-io.MouseDelta.x * right + io.MouseDelta.y * up) * s;
  }
  if (hovered && io.MouseWheel != 0.0f)
    view_.camera.distance = std::clamp(view_.camera.distance * std::pow(0.9f, io.MouseWheel), 0.3f, 20.0f);
  // Overlay: frame time, fetches per pixel, compare labels.
  update_compare();
  ImDrawList* dl = ImGui::GetWindowDrawList();
  char buf[256];
  if (software_) std::snprintf(buf, sizeof buf, "preview %.1f ms/frame (software renderer: glFinish + clock)", gpu_ms_);
  else std::snprintf(buf, sizeof buf, "GPU %.3f ms/frame (timer query), %dx%d", gpu_ms_, preview_.w, preview_.h);
  dl->AddRectFilled(p, p + ImVec2(img_size.x, 38), IM_COL32(0, 0, 0, 120));
  dl->AddText(p + ImVec2(6, 3), IM_COL32(230, 230, 230, 255), buf);
  if (fetch_measure_.ok) {
    std::snprintf(buf, sizeof buf, "%s #%d: %.1f height fetches/pixel at %.0f deg (plane, measured by the shader)",
                  fetch_measure_.method.c_str(), fetch_measure_.stage, fetch_measure_.fetches, view_.camera.view_angle_deg);
    dl->AddText(p + ImVec2(6, 19), IM_COL32(230, 230, 230, 255), buf);
  }
  if (!have_program_) dl->AddText(p + ImVec2(6, 44), IM_COL32(250, 110, 110, 255), "no shader could be built yet (see Diagnostics)");
  else if (!build_error_.empty()) dl->AddText(p + ImVec2(6, 44), IM_COL32(250, 150, 90, 255), "build failed: showing the last good shader");
  if (compare_) {
    float mid = p.x + img_size.x * 0.5f;
    dl->AddLine(ImVec2(mid, p.y), ImVec2(mid, p.y + img_size.y), IM_COL32(255, 255, 255, 200), 2.0f);
    int stage = measured_stage();
    const Node* sn = stage >= 0 ? doc_.graph().find(stage) : nullptr;
    dl->AddText(ImVec2(p.x + 6, p.y + img_size.y - 20), IM_COL32_WHITE, sn ? sn->type.c_str() : "(no parallax stage)");
    dl->AddText(ImVec2(mid + 6, p.y + img_size.y - 20), IM_COL32_WHITE, method_b_.c_str());
    draw_compare_panel();
  }
  ImGui::End();
}

void App::draw_compare_panel() {
  float side = std::max(40.0f, std::min(140.0f, ImGui::GetContentRegionAvail().y - 4));
  auto one = [&](const Measure& m) {
    ImGui::BeginGroup();
    if (m.heat) ImGui::Image((ImTextureID)(intptr_t)m.heat.id(), ImVec2(side, side), ImVec2(0, 1), ImVec2(1, 0));
    ImGui::EndGroup();
    ImGui::SameLine();
    ImGui::BeginGroup();
    ImGui::Text("%s vs exact", m.method.c_str());
    if (!m.ok && !m.error.empty()) ImGui::TextColored(ImVec4(1, 0.5f, 0.5f, 1), "%s", m.error.substr(0, 80).c_str());
    else {
      ImGui::Text("mean %.3f  p95 %.3f", m.metrics.mean, m.metrics.p95);
      ImGui::Text("max %.2f texels", m.metrics.max);
      ImGui::Text("hidden surface %.1f%%", 100.0 * m.metrics.wrong_surface);
      ImGui::Text("%.1f fetches/pixel", m.metrics.fetches);
    }
    ImGui::EndGroup();
  };
  one(heat_a_);
  ImGui::SameLine(0, 24);
  one(heat_b_);
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("hit-uv error per entry point, 64x64 rays at the preview's view angle\nblue 0.01 texel, green 0.1, yellow 1, red 10");
}

// ---- status and modals -------------------------------------------------------------------------------

void App::draw_status() {
  ImGuiIO& io = ImGui::GetIO();
  ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - 24));
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, 24));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(6, 4));
  ImGui::Begin("##status", nullptr, ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings);
  ImGui::Text("%s", doc_.title().c_str());
  ImGui::SameLine();
  if (last_reload_ms_ >= 0) {
    ImGui::TextDisabled("| last reload %.0f ms", last_reload_ms_);
    ImGui::SameLine();
  }
  ImGui::TextDisabled("| %zu files watched |", watched_.size());
  ImGui::SameLine();
  ImGui::TextColored(status_error_ ? ImVec4(1, 0.5f, 0.5f, 1) : ImVec4(0.75f, 0.75f, 0.8f, 1), "%s", status_.c_str());
  ImGui::End();
  ImGui::PopStyleVar();
}

void App::draw_modals() {
  if (ask_recovery_) ImGui::OpenPopup("Restore unsaved changes?");
  if (ImGui::BeginPopupModal("Restore unsaved changes?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("Relief did not close cleanly while %s had unsaved changes.", doc_.path().empty() ? "an untitled material" : doc_.path().filename().c_str());
    ImGui::TextDisabled("autosaved in %s", recovery_ ? recovery_->file.c_str() : "");
    if (ImGui::Button("Restore the autosaved graph")) {
      if (recovery_) {
        LoadResult r = parse_material(recovery_->text, recovery_->file.string(), doc_.graph().base_dir);
        if (r.graph) doc_.replace(*r.graph, "restore autosaved graph");
        log("recovery: restored the autosaved graph");
      }
      recovery_.reset();
      ask_recovery_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard it")) {
      doc_.discard_recovery();
      recovery_.reset();
      ask_recovery_ = false;
      log("recovery: discarded");
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  if (ask_unsaved_) ImGui::OpenPopup("Unsaved changes");
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("%s has unsaved changes.", doc_.path().empty() ? "The untitled material" : doc_.path().filename().c_str());
    if (ImGui::Button("Save")) {
      ask_unsaved_ = false;
      ImGui::CloseCurrentPopup();
      if (save(false)) do_action(pending_action_);
    }
    ImGui::SameLine();
    if (ImGui::Button("Discard changes")) {
      ask_unsaved_ = false;
      ImGui::CloseCurrentPopup();
      do_action(pending_action_);
    }
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) {
      ask_unsaved_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  if (ask_path_) ImGui::OpenPopup("File");
  if (ImGui::BeginPopupModal("File", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    const char* what = path_action_ == "open" ? "Open material" : path_action_ == "save_as" ? "Save material as" : "Export shaders into folder";
    ImGui::Text("%s", what);
    ImGui::SetNextItemWidth(520);
    bool enter = ImGui::InputText("##path", path_buf_, sizeof path_buf_, ImGuiInputTextFlags_EnterReturnsTrue);
    if (path_action_ == "export") {
      const char* targets[] = {"all", "glsl450", "gles300", "spirv"};
      ImGui::Combo("target", &export_target_, targets, 4);
    }
    // The folder's materials, to pick from.
    fs::path dir = fs::is_directory(path_buf_) ? fs::path(path_buf_) : fs::path(path_buf_).parent_path();
    std::error_code ec;
    if (path_action_ != "export" && fs::is_directory(dir, ec)) {
      ImGui::BeginChild("files", ImVec2(520, 160), true);
      if (ImGui::Selectable("..")) std::snprintf(path_buf_, sizeof path_buf_, "%s/", dir.parent_path().c_str());
      std::vector<fs::path> entries;
      for (const auto& e : fs::directory_iterator(dir, ec))
        if (e.is_directory() || e.path().extension() == ".json") entries.push_back(e.path());
      std::sort(entries.begin(), entries.end());
      for (const auto& e : entries) {
        std::string name = e.filename().string() + (fs::is_directory(e) ? "/" : "");
        if (ImGui::Selectable(name.c_str())) std::snprintf(path_buf_, sizeof path_buf_, "%s%s", e.c_str(), fs::is_directory(e) ? "/" : "");
      }
      ImGui::EndChild();
    }
    bool ok = ImGui::Button("OK") || enter;
    ImGui::SameLine();
    bool cancel = ImGui::Button("Cancel");
    if (ok) {
      fs::path path(path_buf_);
      if (path_action_ == "open") {
        std::string err;
        doc_.discard_recovery();
        if (!open(path, &err)) status(err, true);
      } else if (path_action_ == "save_as") {
        save(true, path);
      } else {
        std::vector<Target> targets = export_target_ == 0 ? std::vector<Target>{Target::GLSL450, Target::GLES300, Target::Vulkan}
                                                          : std::vector<Target>{Target(export_target_ - 1)};
        std::string base = doc_.path().empty() ? "material" : doc_.path().stem().string();
        std::string msg;
        bool all_ok = true;
        for (Target t : targets) {
          fs::path out = targets.size() > 1 ? path / std::string(to_string(t)) : path;
          ExportResult r = export_material(doc_.graph(), doc_.path().string(), t, out, base);
          all_ok &= r.ok;
          for (const auto& e : r.errors) msg += e + "\n";
          for (const auto& d : r.diagnostics) msg += format(d) + "\n";
        }
        status(all_ok ? "exported to " + path.string() : "export failed: " + msg, !all_ok);
      }
      ask_path_ = false;
      ImGui::CloseCurrentPopup();
    }
    if (cancel) {
      ask_path_ = false;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
}

}  // namespace relief::editor
