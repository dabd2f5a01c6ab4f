// The preview: the material on the chosen mesh or the user's scene (through its cameras or the orbit camera), orbit/pan/zoom camera, light, tiling and wireframe, the
// overlay (frame time, fetches per pixel) and, in compare mode, method B in the right half with the heatmaps
// below.
#pragma once
#include <vector>

#include "editor/compare_panel.hpp"
#include "editor/layout.hpp"
#include "editor/scene_overlay.hpp"
#include "editor/state.hpp"

namespace relief::editor {

// A preview target: colour texture plus depth, resized with the panel.
struct PreviewTarget {
  gl::Framebuffer fbo;
  gl::Texture color;
  gl::Renderbuffer depth;
  int w = 0, h = 0;
  bool resize(int width, int height);
};

class PreviewPanel {
 public:
  PreviewPanel(const Document& doc, const BuildState& build, Renderers& renderers, gl::RenderOptions& view,
               Requests& requests, ComparePanel& compare, SceneView& scene, Log& log);
  void draw(const Rect& r);
  void frame_scene();  // the orbit camera around the loaded scene's bounds
  // The camera the preview shows the scene through: the chosen scene camera (the framing one when the file has none)
  // or the orbit camera, its near and far planes from the scene's size; its aspect the preview's.
  SceneCamera preview_camera() const;
  SceneOverlay& overlay() { return overlay_; }
  std::vector<unsigned char> pixels() const;  // the last preview drawn, RGBA8 (scripted comparisons)

 private:
  void draw_toolbar();
  void render(int w, int h);
  void handle_camera(bool hovered);
  void draw_overlay(ImVec2 p, ImVec2 size);

  const Document& doc_;
  const BuildState& build_;
  Renderers& renderers_;
  gl::RenderOptions& view_;
  Requests& requests_;
  ComparePanel& compare_;
  SceneView& scene_;
  Log& log_;
  SceneOverlay overlay_;
  std::string overlay_error_;  // the overlay's last error, logged once

  PreviewTarget target_;
  float light_azimuth_ = -140.0f, light_elevation_ = 45.0f;
  gl::Query timer_queries_[4];
  bool timer_pending_[4] = {false, false, false, false};
  int timer_frame_ = 0;
  double gpu_ms_ = 0;
  bool orbiting_ = false, panning_ = false;  // a drag begun on the preview (left: orbit; right, middle: pan)
  bool software_ = false;  // Mesa's llvmpipe or softpipe, whose timer queries are not trustworthy
};

}  // namespace relief::editor
