#include "editor/preview_panel.hpp"

#include <imgui.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <glm/gtc/matrix_transform.hpp>

#include "core/model/registry.hpp"
#include "editor/ui.hpp"
#include "io/image_io.hpp"

namespace fs = std::filesystem;

namespace relief::editor {

namespace {
const char* kMeshes[] = {"plane", "sphere", "cube", "torus"};
}  // namespace

bool PreviewTarget::resize(int width, int height) {
  width = std::max(1, width);
  height = std::max(1, height);
  if (width == w && height == h && fbo) return true;
  w = width;
  h = height;
  fbo = gl::make_framebuffer();
  color = gl::make_texture(GL_TEXTURE_2D);
  depth = gl::make_renderbuffer();
  glTextureStorage2D(color.id(), 1, GL_RGBA8, w, h);
  glTextureParameteri(color.id(), GL_TEXTURE_MIN_FILTER, GL_LINEAR);
  glTextureParameteri(color.id(), GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glNamedRenderbufferStorage(depth.id(), GL_DEPTH_COMPONENT24, w, h);
  glNamedFramebufferTexture(fbo.id(), GL_COLOR_ATTACHMENT0, color.id(), 0);
  glNamedFramebufferRenderbuffer(fbo.id(), GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth.id());
  return glCheckNamedFramebufferStatus(fbo.id(), GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
}

PreviewPanel::PreviewPanel(const Document& doc, const BuildState& build, Renderers& renderers, gl::RenderOptions& view,
                           Requests& requests, ComparePanel& compare, SceneView& scene, Log& log)
    : doc_(doc), build_(build), renderers_(renderers), view_(view), requests_(requests), compare_(compare), scene_(scene),
      log_(log), overlay_([](const fs::path& path, std::string* e) { return load_image(path, e); }) {
  std::string renderer;
  if (const GLubyte* r = glGetString(GL_RENDERER)) renderer = reinterpret_cast<const char*>(r);
  software_ = renderer.find("llvmpipe") != std::string::npos || renderer.find("softpipe") != std::string::npos;
  for (auto& q : timer_queries_) q = gl::make_query(GL_TIME_ELAPSED);
}

std::vector<unsigned char> PreviewPanel::pixels() const {
  std::vector<unsigned char> px(size_t(target_.w) * target_.h * 4);
  glGetTextureImage(target_.color.id(), 0, GL_RGBA, GL_UNSIGNED_BYTE, GLsizei(px.size()), px.data());
  return px;
}

void PreviewPanel::render(int w, int h) {
  target_.resize(w, h);
  float el = glm::radians(light_elevation_), az = glm::radians(light_azimuth_);
  view_.light_dir = glm::vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  view_.width = target_.w;
  view_.height = target_.h;
  view_.clear = false;
  // The scene, through its camera or the orbit camera; else the built-in mesh.
  view_.view_proj.reset();
  view_.eye.reset();
  view_.scene = nullptr;
  if (scene_.on && scene_.scene) {
    view_.scene = &*scene_.scene;
    gl::use_scene_camera(view_, preview_camera());
  }
  int stage = compare_.measured_stage();
  if (compare_.on && stage >= 0) compare_.prepare_b(stage);
  glBindFramebuffer(GL_FRAMEBUFFER, target_.fbo.id());
  glDisable(GL_SCISSOR_TEST);
  glViewport(0, 0, target_.w, target_.h);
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
  if (build_.have_program) {
    if (compare_.on && stage >= 0 && renderers_.compare->shader()) {
      glEnable(GL_SCISSOR_TEST);
      glScissor(0, 0, target_.w / 2, target_.h);
      renderers_.main->draw_into(view_, &err);
      glScissor(target_.w / 2, 0, target_.w - target_.w / 2, target_.h);
      renderers_.compare->draw_into(view_, &err);
      glDisable(GL_SCISSOR_TEST);
    } else {
      renderers_.main->draw_into(view_, &err);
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

void PreviewPanel::draw(const Rect& r) {
  place_next_window(r);
  ImGui::Begin("Preview", nullptr, ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                                       ImGuiWindowFlags_NoScrollbar | ImGuiWindowFlags_NoScrollWithMouse);
  draw_toolbar();
  ImVec2 avail = ImGui::GetContentRegionAvail();
  // The heatmaps' row holds its figures whole: six lines of text (with the "stale" line) at least.
  float text_h = 6 * ImGui::GetTextLineHeightWithSpacing() + 2 * ImGui::GetStyle().ItemSpacing.y;
  float heat_h = compare_.on ? std::max(text_h, std::min(150.0f, avail.y * 0.4f)) : 0.0f;
  ImVec2 img_size(std::max(16.0f, avail.x), std::max(16.0f, avail.y - heat_h));
  render(int(img_size.x), int(img_size.y));
  bool overlay = scene_.on && scene_.scene && overlay_.mode != SceneOverlay::Mode::Off;
  // The overlay follows the view once it has been still for a moment (a drag does not trace every frame).
  if (overlay) {
    int before = overlay_.traces();
    overlay_.update(doc_, build_.builds, *scene_.scene, preview_camera(), target_.w, target_.h, orbiting_ || panning_ ? 1e9 : 0.35);
    if (overlay_.traces() != before) {
      const bench::SceneTrace& t = overlay_.trace();
      char buf[200];
      std::snprintf(buf, sizeof buf, "preview overlay: traced %s (%dx%d, %ld covered) in %.0f ms: p99 %.3f px, max %.3f px, %ld hidden; branches:",
                    preview_camera().name.c_str(), t.width, t.height, t.covered, overlay_.last_ms(), t.metrics.p99_px, t.metrics.max_px, t.hidden);
      std::string line = buf;
      for (size_t b = 0; b < overlay_.branch_labels().size(); ++b)
        line += (b ? ", " : " ") + overlay_.branch_labels()[b] + " " + std::to_string(int(std::lround(100 * overlay_.branch_shares()[b]))) + "%";
      log_.print(line);
    } else if (!overlay_.error().empty() && overlay_.error() != overlay_error_) {
      log_.print("preview overlay: " + overlay_.error());
    }
    overlay_error_ = overlay_.error();
  }
  ImVec2 p = ImGui::GetCursorScreenPos();
  ImGui::Image((ImTextureID)(intptr_t)target_.color.id(), img_size, ImVec2(0, 1), ImVec2(1, 0));
  handle_camera(ImGui::IsItemHovered());
  if (overlay) overlay_.draw(ImGui::GetWindowDrawList(), p, img_size);
  // Overlay: frame time, fetches per pixel, compare labels.
  compare_.update();
  draw_overlay(p, img_size);
  if (compare_.on) compare_.draw_heatmaps();
  ImGui::End();
}

SceneCamera PreviewPanel::preview_camera() const {
  if (!scene_.scene) return {};
  const auto& cams = scene_.scene->cameras;
  const float aspect = float(std::max(1, target_.w)) / float(std::max(1, target_.h));  // the preview's (a fit of this view)
  if (scene_.camera >= 0) {
    SceneCamera c = scene_.camera < static_cast<int>(cams.size()) ? cams[scene_.camera] : scene_.framing;
    c.aspect = aspect;
    return c;
  }
  // The orbit camera with near and far planes from the scene's size (the built-in meshes' fixed ones clip a room away).
  const glm::vec3 &lo = scene_.lo, &hi = scene_.hi;
  float radius = std::max(glm::length(hi - lo) * 0.5f, 1e-3f);
  float to_centre = glm::length(view_.camera.eye() - (lo + hi) * 0.5f);
  float znear = std::max(0.005f * radius, to_centre - 1.5f * radius), zfar = to_centre + 1.5f * radius;
  SceneCamera c;
  c.name = "orbit";
  c.world = glm::inverse(view_.camera.view());
  c.yfov = glm::radians(view_.camera.fov_deg);
  c.znear = std::min(znear, zfar * 0.5f);
  c.zfar = zfar;
  c.aspect = aspect;
  return c;
}

void PreviewPanel::frame_scene() {
  if (!scene_.scene) return;
  const glm::vec3 &lo = scene_.lo, &hi = scene_.hi;
  view_.camera.target = (lo + hi) * 0.5f;
  view_.camera.distance = std::clamp(glm::length(hi - lo) * 0.5f / std::sin(glm::radians(view_.camera.fov_deg) * 0.5f), 0.3f, 500.0f);
}

void PreviewPanel::draw_toolbar() {
  // The mesh: one of the built-in four, or the loaded scene.
  bool have_scene = scene_.scene.has_value();
  int mesh = scene_.on && have_scene ? 4 : int(view_.mesh);
  const char* meshes[] = {kMeshes[0], kMeshes[1], kMeshes[2], kMeshes[3], "scene"};
  ImGui::SetNextItemWidth(80);
  if (ImGui::Combo("##mesh", &mesh, meshes, have_scene ? 5 : 4)) {
    scene_.on = mesh == 4;
    if (mesh < 4) view_.mesh = MeshKind(mesh);
  }
  if (scene_.on && have_scene) {
    // Its cameras, and the orbit camera (framed on the scene when picked).
    const auto& cams = scene_.scene->cameras;
    std::string current = scene_.camera < 0 ? "orbit" : cams.empty() ? "framing" : cams[std::min<size_t>(scene_.camera, cams.size() - 1)].name;
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    if (ImGui::BeginCombo("##camera", current.c_str())) {
      int before = scene_.camera;
      if (ImGui::Selectable("orbit", scene_.camera < 0) && scene_.camera >= 0) {
        scene_.camera = -1;
        frame_scene();
      }
      if (cams.empty() && ImGui::Selectable("framing", scene_.camera >= 0)) scene_.camera = 0;
      for (int i = 0; i < static_cast<int>(cams.size()); ++i)
        if (ImGui::Selectable((cams[i].name + "##cam" + std::to_string(i)).c_str(), scene_.camera == i)) scene_.camera = i;
      if (scene_.camera != before)
        log_.print("preview camera: " + std::string(scene_.camera < 0 ? "orbit" : cams.empty() ? "framing" : cams[scene_.camera].name));
      ImGui::EndCombo();
    }
    // Which branch each pixel takes, or its hit error in pixels (traced for the view shown).
    const char* modes[] = {"overlay: off", "overlay: branch", "overlay: error px"};
    int mode = int(overlay_.mode);
    ImGui::SameLine();
    ImGui::SetNextItemWidth(140);
    if (ImGui::Combo("##overlay", &mode, modes, 3)) {
      overlay_.mode = SceneOverlay::Mode(mode);
      log_.print(std::string("preview ") + modes[mode]);
    }
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("branch: which of the dispatch's branches each pixel takes (a single stage: one)\n"
                        "error px: each pixel's hit error in screen pixels against the exact intersection\n"
                        "traced for the view shown once it stops moving");
  }
  ImGui::SameLine();
  ImGui::Checkbox("wire", &view_.wireframe);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70);
  ImGui::DragFloat("tiling", &view_.uv_scale, 0.02f, 0.25f, 8.0f, "%.2f", ImGuiSliderFlags_AlwaysClamp);
  ImGui::SameLine();
  ImGui::Checkbox("compare", &compare_.on);
  if (compare_.on) {
    ImGui::SameLine();
    ImGui::SetNextItemWidth(110);
    if (ImGui::BeginCombo("##methodb", compare_.method_b.c_str())) {
      for (const auto& t : Registry::instance().types())
        if (t->single_stage() && ImGui::Selectable(t->id.c_str(), t->id == compare_.method_b))
          compare_.method_b = t->id;
      ImGui::EndCombo();
    }
  }
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("light az", &light_azimuth_, -180.0f, 180.0f, "%.0f deg");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110);
  ImGui::SliderFloat("light el", &light_elevation_, 0.0f, 90.0f, "%.0f deg");
  ImGui::SameLine();
  if (ImGui::Button("screenshot")) requests_.ask_screenshot = true;  // the file name is asked (files panel)
}

void PreviewPanel::handle_camera(bool hovered) {
  ImGuiIO& io = ImGui::GetIO();
  // A drag moves the camera only when it began on the preview (one begun on the graph and passing over it
  // does not), and the frame of the press moves nothing: the pointer may have jumped there.
  auto drag = [&](bool& on, std::initializer_list<ImGuiMouseButton> buttons) {
    bool down = false, pressed = false;
    for (ImGuiMouseButton b : buttons) down |= ImGui::IsMouseDown(b), pressed |= ImGui::IsMouseClicked(b);
    if (pressed && hovered) on = true;
    if (!down) on = false;
    return on && !pressed && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0);
  };
  bool scene_camera = scene_.on && scene_.scene && scene_.camera >= 0;
  // A drag begun on the preview (orbiting_, panning_: set at its press) that moves; a plain click moves nothing.
  bool dragging = (orbiting_ || panning_) && (io.MouseDelta.x != 0 || io.MouseDelta.y != 0);
  if (scene_camera && ((hovered && io.MouseWheel != 0.0f) || dragging)) {
    // A scene camera stays where the file put it: a drag or the wheel takes the orbit camera, from where the scene's
    // camera stands, with its field of view.
    const auto& cams = scene_.scene->cameras;
    SceneCamera c = scene_.camera < static_cast<int>(cams.size()) ? cams[scene_.camera] : scene_.framing;
    view_.camera.fov_deg = std::clamp(glm::degrees(c.yfov), 1.0f, 150.0f);
    glm::vec3 eye = c.eye(), fwd = -glm::vec3(c.world[2]);
    const glm::vec3 &lo = scene_.lo, &hi = scene_.hi;
    float dist = std::max(glm::dot((lo + hi) * 0.5f - eye, fwd), 0.3f);
    view_.camera.target = eye + fwd * dist;
    view_.camera.distance = dist;
    glm::vec3 back = -fwd;
    view_.camera.view_angle_deg = glm::degrees(std::acos(std::clamp(back.z, -1.0f, 1.0f)));
    view_.camera.azimuth_deg = glm::degrees(std::atan2(back.y, back.x));
    scene_.camera = -1;
    log_.print("preview camera: orbit, from " + c.name);
  }
  if (drag(orbiting_, {ImGuiMouseButton_Left})) {
    view_.camera.azimuth_deg -= io.MouseDelta.x * 0.4f;
    view_.camera.view_angle_deg = std::clamp(view_.camera.view_angle_deg - io.MouseDelta.y * 0.3f, 0.0f, 89.9f);
  }
  if (drag(panning_, {ImGuiMouseButton_Right, ImGuiMouseButton_Middle})) {
    glm::mat4 v = view_.camera.view();
    glm::vec3 right(v[0][0], v[1][0], v[2][0]), up(v[0][1], v[1][1], v[2][1]);
    float s = view_.camera.distance * 0.0015f;
    view_.camera.target += (-io.MouseDelta.x * right + io.MouseDelta.y * up) * s;
  }
  if (hovered && io.MouseWheel != 0.0f)
    view_.camera.distance = std::clamp(view_.camera.distance * std::pow(0.9f, io.MouseWheel), 0.3f, scene_.on ? 500.0f : 20.0f);
}

void PreviewPanel::draw_overlay(ImVec2 p, ImVec2 img_size) {
  ImDrawList* dl = ImGui::GetWindowDrawList();
  char buf[256];
  if (software_) std::snprintf(buf, sizeof buf, "preview %.1f ms/frame (software renderer: glFinish + clock)", gpu_ms_);
  else std::snprintf(buf, sizeof buf, "GPU %.3f ms/frame (timer query), %dx%d", gpu_ms_, target_.w, target_.h);
  dl->AddRectFilled(p, p + ImVec2(img_size.x, 38), IM_COL32(0, 0, 0, 120));
  dl->AddText(p + ImVec2(6, 3), IM_COL32(230, 230, 230, 255), buf);
  const ComparePanel::Measure& fm = compare_.fetch_measure();
  if (fm.ok) {
    std::snprintf(buf, sizeof buf, "%s #%d: %.1f height fetches/pixel at %.0f deg (plane, measured by the shader)",
                  fm.method.c_str(), fm.stage, fm.fetches, view_.camera.view_angle_deg);
    dl->AddText(p + ImVec2(6, 19), IM_COL32(230, 230, 230, 255), buf);
  }
  if (!build_.have_program) dl->AddText(p + ImVec2(6, 44), IM_COL32(250, 110, 110, 255), "no shader could be built yet (see Diagnostics)");
  else if (!build_.error.empty()) dl->AddText(p + ImVec2(6, 44), IM_COL32(250, 150, 90, 255), "build failed: showing the last good shader");
  if (compare_.on) {
    float mid = p.x + img_size.x * 0.5f;
    dl->AddLine(ImVec2(mid, p.y), ImVec2(mid, p.y + img_size.y), IM_COL32(255, 255, 255, 200), 2.0f);
    int stage = compare_.measured_stage();
    const Node* sn = stage >= 0 ? doc_.graph().find(stage) : nullptr;
    dl->AddText(ImVec2(p.x + 6, p.y + img_size.y - 20), IM_COL32_WHITE, sn ? sn->type.c_str() : "(no parallax stage)");
    dl->AddText(ImVec2(mid + 6, p.y + img_size.y - 20), IM_COL32_WHITE, compare_.method_b.c_str());
  }
}

}  // namespace relief::editor
