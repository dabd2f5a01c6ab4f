// The Fit panel (View > Fit to my scene): relief fit on the current material, between frames. The angle range
// and budget, a progress bar while it measures, this material's Pareto front on this device (cost against the
// worst p99 error over the range, one point per setting) with the fitted choice marked, the report, and
// Apply, which puts the choice in place of the material's stage as one undo step. The default is a quick first
// pass (bench::first_pass_fit_options); the full check is a second step the user starts.
#pragma once
#include <memory>
#include <string>

#include "bench/fit.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class FitPanel {
 public:
  FitPanel(Document& doc, Log& log) : doc_(doc), log_(log) {}
  bool open = false;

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

  bool running() const { return fit_ && !fit_->done() && error_.empty(); }
  bool finished() const { return fit_ && fit_->done(); }
  const std::string& error() const { return error_; }
  const bench::Fitter* fitter() const { return fit_.get(); }

 private:
  void draw_plot(float width, float height);

  Document& doc_;
  Log& log_;
  std::unique_ptr<bench::Fitter> fit_;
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
};

}  // namespace relief::editor
