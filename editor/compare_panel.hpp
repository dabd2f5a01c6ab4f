// Compare mode and the measurements behind the preview's overlay: the parallax stage they measure, method B
// (the same material with that stage swapped, drawn in the preview's right half), the fetch counter, the
// error heatmaps against the exact ground truth, and the heatmap panel under the preview.
#pragma once
#include <map>
#include <string>

#include <glm/glm.hpp>

#include "bench/bench.hpp"
#include "editor/state.hpp"

namespace relief::editor {

class ComparePanel {
 public:
  // A measurement of one method: its fetches per pixel, and with the error its metrics and heatmap.
  struct Measure {
    std::string method;
    int stage = -1;
    double fetches = -1;
    bench::Metrics metrics;
    int rays = 0;                      // per side of the measured grid
    double view_angle = 0, azimuth = 0;  // the preview's view it was measured at, degrees
    gl::Texture heat;
    bool ok = false;
    std::string error;
  };

  ComparePanel(const Document& doc, const Selection& selected, const BuildState& build, Renderers& renderers,
               const gl::RenderOptions& view, Log& log)
      : doc_(doc), selected_(selected), build_(build), renderers_(renderers), view_(view), log_(log) {}

  bool on = false;       // compare mode (the preview's box, View > Compare two methods, scripts)
  std::string method_b;  // compare mode's other method; empty: the first other parallax stage

  int measured_stage() const;  // the parallax node the overlay and compare mode measure
  glm::vec3 view_vector() const;
  // Builds method B's material into the compare renderer when the document, method or stage changed.
  void prepare_b(int stage);
  void invalidate_b() { built_b_for_.clear(); }  // a new build or document: build method B again
  void forget_height(const std::string& path) { height_images_.erase(path); }  // the file changed on disk
  // Measures once edits and camera moves have settled.
  void update();
  // A measurement is waiting for the settle time: the loop keeps drawing frames until it has run.
  bool measure_due() const { return measure_due_; }
  uint64_t measurements() const { return measurements_; }  // how many measurements have been made
  void draw_heatmaps();  // under the preview, in its window

  const Measure& fetch_measure() const { return fetch_measure_; }
  const Measure& heat_a() const { return heat_a_; }
  const Measure& heat_b() const { return heat_b_; }

 private:
  bool measure(Measure& m, const Graph& g, int stage, bool with_error, int n);

  const Document& doc_;
  const Selection& selected_;
  const BuildState& build_;
  Renderers& renderers_;
  const gl::RenderOptions& view_;
  Log& log_;

  std::string built_b_for_;  // the document revision, method and stage method B was built for
  Measure fetch_measure_, heat_a_, heat_b_;
  double last_measure_time_ = 0;
  std::string measure_state_seen_, measure_state_done_;
  bool measure_due_ = false;
  uint64_t measurements_ = 0;
  std::map<std::string, Image> height_images_;  // by path: the ground truth's height fields
};

}  // namespace relief::editor
