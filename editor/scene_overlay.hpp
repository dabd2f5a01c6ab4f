// The preview's overlay on the user's scene (docs/SCENES.md, "In the editor"): which branch of a dispatch each pixel
// takes, or each pixel's hit error in screen pixels against the exact ground truth, for the view the preview shows.
// The material's parallax stage is traced at every covered pixel of that view (bench::trace_scene, at most 320 pixels
// wide) once the view and the material have been still for a moment; while they change, the last overlay is shown
// dimmed and marked stale.
#pragma once
#include <imgui.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "bench/scene_trace.hpp"
#include "core/edit/document.hpp"
#include "core/geometry/scene.hpp"
#include "gl/gl.hpp"
#include "gl/renderer.hpp"

namespace relief::gl {
class Tracer;
}

namespace relief::editor {

class SceneOverlay {
 public:
  enum class Mode { Off = 0, Branch, Error };
  explicit SceneOverlay(gl::ImageLoader loader);
  ~SceneOverlay();
  Mode mode = Mode::Off;

  // Once a frame while the preview shows the scene: traces again when the material (its revision, or `build`: the
  // editor's build count, which a stage file or texture changed on disk also moves), the camera or the preview's size
  // changed and have stayed so for `settle_s` seconds.
  void update(const Document& doc, int build, const Scene& scene, const SceneCamera& camera, int preview_w, int preview_h,
              double settle_s = 0.35);
  // The overlay over the preview image at p (size), with its legend in the bottom left corner.
  void draw(ImDrawList* dl, ImVec2 p, ImVec2 size) const;

  bool settled() const { return key_ == current_key_; }               // traced (or failed) for the view shown now
  bool ready() const { return traced_ > 0 && settled() && error_.empty(); }  // the overlay is of the view shown now
  int traces() const { return traced_; }                               // views traced so far
  double last_ms() const { return last_ms_; }                          // the last trace's time
  const std::string& error() const { return error_; }
  const bench::SceneTrace& trace() const { return trace_; }
  const std::vector<double>& branch_shares() const { return shares_; }
  const std::vector<std::string>& branch_labels() const { return labels_; }

 private:
  bool compute(const Document& doc, const std::string& stage_key, const Scene& scene, const SceneCamera& camera, int w, int h);
  const Image* height(const std::filesystem::path& path, std::string* error);

  gl::ImageLoader loader_;
  std::unique_ptr<gl::Tracer> tracer_;
  std::string stage_key_;  // the document revision and build count whose stage the tracer holds
  std::map<std::string, std::pair<long long, Image>> heights_;  // path -> (file time, image)
  std::string key_, current_key_, pending_key_;
  double pending_since_ = 0;
  int traced_ = 0;
  double last_ms_ = 0;
  std::string error_;
  bench::SceneTrace trace_;
  std::vector<double> shares_;
  std::vector<std::string> labels_;
  std::string stage_type_;
  gl::Texture branch_tex_, error_tex_;
  int tex_w_ = 0, tex_h_ = 0, err_w_ = 0, err_h_ = 0;
};

}  // namespace relief::editor
