// The Fit panel (View > Fit to my scene): relief fit on the current material, between frames. The angle range
// and budget, a progress bar while it measures, this material's Pareto front on this device (cost against the
// worst p99 error over the range, one point per setting) with the fitted choice marked, the report, and
// Apply, which puts the choice in place of the material's stage as one undo step. The default is a quick first
// pass (bench::first_pass_fit_options); the full check is a second step the user starts.
// With a scene in the preview, the panel can fit for the scene instead (relief fit --scene, bench::SceneFitter): a
// budget in screen pixels, at the scene's cameras or the preview's view, each candidate traced at every covered pixel
// between frames; the choice (footprint and view-angle branches), its check and Apply as above.
#pragma once
#include <functional>
#include <memory>
#include <string>

#include "bench/fit.hpp"
#include "bench/scene_fit.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class FitPanel {
 public:
  FitPanel(Document& doc, Log& log, const SceneView& scene) : doc_(doc), log_(log), scene_(scene) {}
  bool open = false;
  std::function<SceneCamera()> preview_camera;  // the view the preview shows (set by the app)

  // Starts a fit for the loaded scene: p99 within budget_px at each camera (all the scene's, or the preview's view),
  // traced `width` pixels wide; costs by fetches or by timed renders of the scene. False (and a status line) when
  // there is no scene or no stage to fit.
  bool start_scene(double budget_px, bool all_cameras, int width, bool by_fetches);
  // Starts a fit of the document's parallax stage; false (and a status line) when it has none to fit.
  bool start(double min_angle, double max_angle, double budget, bool quick, bool by_fetches,
             const std::vector<std::string>& methods = {});
  void cancel();
  // Once a frame: runs the fit's steps for a few milliseconds.
  void update();
  void draw();
  // Puts the fitted choice into the document (one undo step). False when there is none.
  bool apply();
  // After a quick first pass: the full check of the fitted material (FitOptions::full_check), run between
  // frames like the fit. False when there is nothing to check.
  bool check_fully();

  bool running() const {
    return error_.empty() && ((fit_ && !fit_->done()) || (scene_fit_ && !scene_fit_->done()));
  }
  bool finished() const { return (fit_ && fit_->done()) || (scene_fit_ && scene_fit_->done() && !scene_fit_->failed()); }
  const std::string& error() const { return error_; }
  const bench::Fitter* fitter() const { return fit_.get(); }
  const bench::SceneFitter* scene_fitter() const { return scene_fit_.get(); }

 private:
  void draw_plot(float width, float height);
  void draw_scene_mode();
  void update_scene();
  void run_steps(const std::function<bool(std::string*)>& step);  // the fit's steps for this frame's share of time
  bool apply_graph(const Graph& fitted);

  Document& doc_;
  Log& log_;
  const SceneView& scene_;
  std::unique_ptr<bench::Fitter> fit_;
  std::unique_ptr<Scene> fit_scene_;  // the scene the scene fit measures (a copy: the preview's may reload)
  std::unique_ptr<bench::SceneFitter> scene_fit_;  // points into fit_scene_: declared after it
  bool scene_mode_ = false;  // the panel fits for the scene (shown only while one is loaded)
  float budget_px_ = 0.5f;
  bool all_cameras_ = true;
  int scene_width_ = 240;
  std::string error_;
  int stage_ = -1;
  float min_angle_ = 0, max_angle_ = 80, budget_ = 0.5f;
  bool quick_ = true, by_fetches_ = false;
  double started_ = 0;
  double last_update_end_ = 0;  // when update() last gave the frame back (the frame's time is from then on)
  bool estimate_logged_ = false;
  double busy_at_start_ = 0;     // the fitter's own seconds when this step (fit or full check) began
  double wall_per_busy_ = 1.5;   // the editor's wall seconds per second of the fit's own work (measured)
  double wall_left() const;     // the fit's time left, in the editor's wall time (its steps share it with frames)
  // What the panel last told the log (opened, where it stands, its mode and cost): each change is one line, so a test
  // driving the panel with real input can wait for what its clicks did instead of sleeping.
  void log_changes();
  bool logged_open_ = false;
  int logged_x_ = -1, logged_y_ = -1;
  int logged_mode_ = -1, logged_fetches_ = -1;
};

}  // namespace relief::editor
