// relief fit --scene: the cheapest dispatch for the pixels a scene's cameras see (docs/SCENES.md, "The scene fit").
// Every candidate setting is traced at every covered pixel of every camera (its own entry uv, view vector and uv
// derivatives: bench/scene_trace) against the exact ground truth; the pixels are grouped by their footprint (texels of
// the height map per pixel) and view angle, and the choice is view-angle bands for the minified pixels (the footprint
// branches) and view-angle bands for the others, each served by the setting that keeps every camera's p99 error in
// pixels within the budget there (no hidden surface, all finite) at the fewest height fetches over the pixels it serves. The fitted material is then
// traced as generated (its own dispatch code) at every camera, the check of the choice.
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "bench/fit.hpp"
#include "bench/scene_stats.hpp"
#include "bench/scene_trace.hpp"

namespace relief::bench {

struct SceneFitOptions {
  double budget_px = 0.5;               // p99 hit error in screen pixels, at every camera
  int max_branches = 3;                 // view-angle bands for each of the two sets (minified pixels, the others)
  double branch_overhead = 0.02;        // relative cost charged per extra branch (as relief fit's)
  double angle_bin = 2;                 // degrees: the view-angle groups the bands are made of
  std::vector<double> footprints = {0.5, 1, 2, 4, 8};  // texels per pixel tried as the footprint branch's threshold
  std::vector<std::string> methods;     // only these stages (empty: every single-method parallax stage)
  std::vector<Setting> settings;        // the candidates themselves (empty: fit_settings(methods), the stages' @fit lines)
  // What "cheapest" means. Fetches (default): the height fetches per pixel the trace counts (deterministic). Time: each
  // candidate's render of the scene (the whole material with that setting) through each camera, timed against a floor
  // pass in the same run, its time above the floor shared among the pixels in proportion to their fetches: the cost of
  // a group of pixels is then its share of the frame, in units of the floor pass. Needs `scene` and `cameras` (one per
  // view, the views' sizes).
  bool cost_by_time = false;
  const Scene* scene = nullptr;
  std::vector<SceneCamera> cameras;
  int warmup = 3, frames = 9;
  bool software = false;                // time with glFinish and a clock (llvmpipe)
};

// One camera's pixels and their ground truth (filled by the first trace, reused by every other).
struct SceneView {
  std::string camera;
  ScenePixels px;
  std::vector<ExactHit> exact;
};

// One camera's pixels for a stage: scene_pixels at w x h (h 0: from the camera's aspect, 4:3 without one) in the
// stage's uv (its texcoord node's tiling and offset), with the height map's texels per uv. The ground truth is empty.
bool scene_view(const Scene& scene, const SceneCamera& camera, int w, int h, const MaterialStage& stage, const Image& height,
                SceneView* out, std::string* error);

struct SceneFitCandidate {
  Setting setting;
  std::vector<SceneTrace> traces;  // per view
  std::vector<double> above_floor; // per view, with cost_by_time: (frame time - floor) / floor of its render
  std::string failed;              // why it could not be traced here (a shader error); it is then never chosen
};

// View-angle bands for the pixels of min_texels texels or more (the footprint branches) and for the other pixels.
struct SceneChoice {
  double min_texels = 0;               // 0: no footprint branch
  std::vector<FitBand> minified_bands; // the footprint branches' view-angle bands (empty: none)
  std::vector<FitBand> bands;          // the other pixels'; worst_p99 in pixels (the worst camera), fetches the band's mean
  double cost = 0;                // per measured pixel over every view, branch overhead included: fetches, or x floor
  long minified_pixels = 0, banded_pixels = 0;
};

struct SceneFitResult {
  std::vector<SceneFitCandidate> candidates;
  SceneChoice choice;
  int single = -1;                // the cheapest one candidate within the budget at every pixel (-1: none)
  double single_cost = 0;
  // With cost_by_time: every choice that was rendered and timed (at most 1, 2, ... bands per set of pixels, with and
  // without footprint branches) and its measured cost, x floor averaged over the cameras; `choice` is the fastest.
  std::vector<std::pair<SceneChoice, double>> tried;
  std::vector<SceneTrace> check;  // the fitted material traced as generated, per view
  bool check_passed = false;      // every view's p99 within the budget, no hidden surface, no non-finite result
};

// The choice alone, from the candidates' traces (no GL; tested on its own). nullopt when no choice covers every pixel;
// *why then says where the budget is out of reach.
std::optional<SceneChoice> choose_scene(const std::vector<SceneFitCandidate>& candidates, const std::vector<SceneView>& views,
                                        const SceneFitOptions& o, int* single, double* single_cost, std::string* why);

// The fit on the current GL context, a step at a time (the editor runs it between frames): a candidate traced at one
// view per step (after its last view, costed by time, its renders through every camera), then the choice, each timed
// choice and the check.
class SceneFitter {
 public:
  // `views`: each camera's pixels (scene_view); their ground truth is traced by the first candidate. The material,
  // stage and height map are copied.
  SceneFitter(const Graph& material, const MaterialStage& stage, const Image& height, gl::ImageLoader loader,
              std::vector<SceneView> views, SceneFitOptions o);
  ~SceneFitter();
  SceneFitter(const SceneFitter&) = delete;
  SceneFitter& operator=(const SceneFitter&) = delete;
  // One step; false with *error on a shader error or when no choice meets the budget (unreachable() then true).
  bool step(std::string* error, const std::function<void(const std::string&)>& progress = {});
  bool done() const { return phase_ == Phase::Done; }
  bool failed() const { return failed_; }
  bool unreachable() const { return unreachable_; }
  double progress() const;     // 0..1
  std::string status() const;  // what the next step does
  const SceneFitResult& result() const { return r_; }
  const std::vector<SceneView>& views() const { return views_; }
  const SceneFitOptions& options() const { return o_; }
  const MaterialStage& stage() const { return stage_; }

 private:
  enum class Phase { Candidates, Tries, Check, Done };
  bool fail(const std::string& why, bool unreachable, std::string* error);
  bool step_candidate(std::string* error, const std::function<void(const std::string&)>& progress);
  std::vector<SceneChoice> timed_choices() const;

  Graph material_;
  MaterialStage stage_;
  Image height_;
  gl::ImageLoader loader_;
  std::vector<SceneView> views_;
  SceneFitOptions o_;
  HeightSampler h_;
  std::vector<Setting> settings_;
  size_t next_ = 0, next_view_ = 0, next_try_ = 0;
  SceneFitCandidate cand_;              // the candidate being traced, view by view
  std::unique_ptr<gl::Tracer> tracer_;  // its shader
  std::vector<SceneChoice> tries_;
  double best_try_ = 1e300;
  std::unique_ptr<gl::Renderer> renderer_;
  std::vector<double> floor_ms_;
  SceneFitResult r_;
  Phase phase_ = Phase::Candidates;
  bool failed_ = false, unreachable_ = false;
};

// The fit on the current GL context, all at once (a SceneFitter run to the end). `views`: each camera's pixels (scene_pixels with the stage's uv transform and the
// height map's texels per uv); their ground truth is traced here. False with *error on a shader error or when no choice
// meets the budget (*unreachable then set).
bool fit_scene(const Graph& material, const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader,
               std::vector<SceneView>& views, const SceneFitOptions& o, SceneFitResult* out, std::string* error,
               bool* unreachable = nullptr, const std::function<void(const std::string&)>& progress = {});

// The scene's render through `camera` at w x h with material g (the renderer's material is set to it): the median
// frame time in ms (timer queries on a GPU, glFinish and a clock with `software`).
bool time_scene_render(gl::Renderer& r, const Graph& g, const std::string& name, const Scene& scene, const SceneCamera& camera,
                       int w, int h, int warmup, int frames, bool software, double* ms, std::string* error);

// One material of the timed comparison on a scene, per camera: its frame time over the floor pass's in the same run,
// and its error on the same pixels.
struct SceneEntry {
  std::string name;
  Graph graph;
  std::vector<double> cost, p99_px;
  std::vector<long> missed;  // rays on hidden surfaces, with no hit or not finite (-1: it could not be traced)
};
// Renders each entry through every view's camera (o.scene, o.cameras, o.software, o.warmup, o.frames) in
// kCompareRounds rounds, each a floor pass then every entry in an order rotated from round to round; an entry's cost is
// its best round over the floor's best. Then traces it on the view's pixels (their ground truth reused).
constexpr int kCompareRounds = 3;
bool compare_on_scene(std::vector<SceneEntry>& entries, const std::vector<SceneView>& views, const SceneFitOptions& o,
                      const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader, std::string* error);
std::string comparison_report(const std::vector<SceneEntry>& entries, const std::vector<SceneView>& views);
// Today's angle-only fit (relief fit without --scene) for the same budget and range: 0 to the largest view angle the
// views see (at most 89), at budget_px pixels for a surface at 1 texel per pixel, with `o`'s sampling and grid.
bool angle_only_fit(const Graph& material, const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader,
                    FitOptions o, const std::vector<SceneView>& views, double budget_px, Graph* out, std::string* error);

// The material with the choice in place of its stage (a dispatch when it has several branches).
Graph scene_fitted(const Graph& material, const MaterialStage& stage, const SceneFitResult& r);
// The material with the single cheapest stage (the source material when there is none).
Graph scene_single(const Graph& material, const MaterialStage& stage, const SceneFitResult& r);

// The candidates per footprint and angle group, the choice and the check (text).
std::string scene_fit_report(const SceneFitResult& r, const std::vector<SceneView>& views, const SceneFitOptions& o);

}  // namespace relief::bench
