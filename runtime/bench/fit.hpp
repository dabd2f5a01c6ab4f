// relief fit: chooses, for one material on this GL device, the cheapest stage (or per-pixel dispatch of stages by
// view angle) whose error stays within a budget over a range of view angles. It measures, never guesses: the
// error of every candidate setting against the exact ground truth on the material's own height field, at every
// sampled angle and azimuth, and the cost of the material's full shader with that setting, as a ratio to a floor
// pass timed in the same run. docs/FITTING.md says what the numbers mean.
//
// The work is split into small steps (step()), so that the editor can run a fit between frames with a progress
// bar, and the command line can print progress.
#pragma once
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bench/bench.hpp"
#include "gl/renderer.hpp"

namespace relief::bench {

struct FitOptions {
  double min_angle = 0, max_angle = 80;  // degrees from the normal
  double step = 1;                       // sampled every `step` degrees (and at max_angle)
  std::vector<double> azimuths = {0, 45, 90, 135, 180, 225, 270, 315};
  double budget = 0.5;                   // p99 hit error, texels of the height texture as the field samples it
  // A screen-space budget: budget_px pixels for a surface seen head-on at texel_density texels per pixel. Both
  // > 0: the texel budget at view angle t is budget_px * texel_density / cos(t) (the hit error lies along the
  // view's azimuth, foreshortened by cos t on screen; cos clamped at 89 deg). docs/FITTING.md derives it.
  double budget_px = 0, texel_density = 0;
  int grid = 48;                         // entry points per side for the error
  int max_branches = 3;                  // bands of a dispatch
  double branch_overhead = 0.02;         // relative cost charged per extra branch (compares, code size)
  int give_up_after = 5;                 // stop measuring a candidate after this many failed angles in a row
  std::vector<std::string> methods;      // only these stages (empty: every single-method parallax stage)
  Options timing;                        // frame size, warmup and frames of the cost measurement
  double cost_step = 10;                 // costs timed every cost_step degrees (and at both ends), interpolated
  // What "cheapest" means: the timed frame cost (default), or the mean height fetches per pixel the trace
  // counted (deterministic; for a device whose timer cannot be trusted, and for tests).
  bool cost_by_fetches = false;
};
FitOptions quick_fit_options();  // a 32x32 grid, 4 azimuths, a 320x180 cost frame

// The texel budget at a view angle (the screen-space budget converted, else the texel budget).
double budget_at(const FitOptions& o, double angle);

struct FitCandidate {
  Setting setting;
  std::vector<Metrics> at;     // per sampled angle: worst p99/p95/max, hidden, non-finite over the azimuths; mean fetches
  std::vector<char> measured;  // per sampled angle
  std::vector<char> ok;        // within the budget there (measured, p99 <= budget, no hidden surface, all finite)
  std::vector<char> off;       // taken off there by the check of a fitted material (it missed between angles)
  std::vector<double> cost;    // per sampled angle, x floor (interpolated from the timed angles); 0 until timed
  std::string ruled_out;       // why it is never chosen, when it is not
  bool any_ok() const;
  bool usable(size_t k) const;  // ok, not taken off, not ruled out, and timed
};

struct FitBand {
  double lo = 0, hi = 0;  // degrees covered
  int candidate = -1;
  double cost = 0;        // mean x floor over the band's sampled angles
  double worst_p99 = 0;   // over the band's sampled angles and azimuths
  double fetches = 0;     // mean height fetches per pixel
};

struct FitVerification {
  double angle = 0, azimuth = 0, p99 = 0, budget = 0;
  double wrong_surface = 0, non_finite = 0;  // fractions of the rays
  std::string setting;                       // the setting that served this view
  bool ok = false;
};

struct FitResult {
  std::vector<double> angles;             // sampled angles
  std::vector<FitCandidate> candidates;
  std::vector<FitBand> bands;             // the choice, in angle order (the first from min_angle)
  double cost = 0;                        // mean x floor of the choice over the sampled angles
  int single = -1;                        // the cheapest one candidate meeting the budget over the whole range
  double single_cost = 0;
  std::vector<FitVerification> checks;   // the fitted material traced between and across the thresholds
  std::vector<FitVerification> misses;   // every check that missed, over all rounds (what took settings off)
  int rounds = 0;                         // choose/verify rounds
};

// The band choice, a pure dynamic program (no GL; tested on its own): the cheapest cover of the sampled `angles` by
// at most `max_branches` contiguous bands, each served by one candidate usable (FitCandidate::usable) at every
// sample of its band, the cost the mean over the samples with `branch_overhead` charged per extra band. Bands run
// from min_angle to max_angle, their thresholds halfway between samples. `single`: the cheapest one candidate
// usable over the whole range (-1: none). nullopt when no cover exists.
struct BandChoice {
  std::vector<FitBand> bands;  // in angle order: the first from min_angle, the last to max_angle
  double cost = 0;
  int single = -1;
  double single_cost = 0;
};
std::optional<BandChoice> choose_bands(const std::vector<FitCandidate>& candidates, const std::vector<double>& angles,
                                       double min_angle, double max_angle, int max_branches, double branch_overhead);

// Why no setting serves some sampled angle (the fit's exit-6 message), or nullopt when every angle has one. It names
// the real reason at the worst angle — the budget, hidden surfaces or non-finite results, or (after the check of a
// fitted material took settings off) what the check found between the sampled angles and where — the setting that
// came closest there, and the best reachable error over the range. `checked`: count only settings the check left.
std::optional<std::string> explain_unreachable(const std::vector<FitCandidate>& candidates, const std::vector<double>& angles,
                                               const FitOptions& o, bool checked, const std::vector<FitVerification>& misses);

class Fitter {
 public:
  // `material`: the user's material (written back with only the stage changed); `stage`: what find_material_stage
  // found in it; `height`: its height texture's image; `loader`: reads the material's textures for the cost frames.
  Fitter(const Graph& material, const MaterialStage& stage, const Image& height, gl::ImageLoader loader, FitOptions o);
  ~Fitter();
  // Runs the next unit of work (a few traces or one timing). False with *error when a step fails, including a
  // budget that no candidate meets at some angle (the message names the best reachable error).
  bool step(std::string* error);
  bool done() const { return phase_ == Phase::Done; }
  double progress() const;             // 0..1
  std::string status() const;          // what the current step does
  const FitResult& result() const { return result_; }
  const FitOptions& options() const { return opt_; }
  // The material with the choice in place of its stage: one stage when one band won, else a dispatch. Only the
  // stage's method and its own parameters change; depth, reference plane and options stay.
  Graph fitted() const;
  // The material with the cheapest one setting that meets the budget over the whole range (the comparison for a
  // dispatch); the source material when none does.
  Graph single() const;
  // The table of candidates per angle band, the choice, what was ruled out and the verification (text).
  std::string report() const;

 private:
  enum class Phase { Compile, Error, Timing, Choose, Verify, Done };
  bool compile_step();
  bool error_step(std::string* error);
  void rule_out_matched();
  bool timing_step(std::string* error);
  bool choose(std::string* error);
  bool unreachable(std::string* error, bool checked) const;
  bool verify_step(std::string* error);
  std::vector<Setting> candidate_settings() const;
  std::vector<double> verify_azimuths() const;
  double phase_progress() const;
  mutable double reported_ = 0;
  int verify_grid() const;

  Graph material_;
  MaterialStage stage_;
  Image height_;
  HeightSampler sampler_;
  gl::ImageLoader loader_;
  FitOptions opt_;
  FitResult result_;
  Phase phase_ = Phase::Compile;
  size_t cursor_ = 0, sub_ = 0;
  std::vector<std::unique_ptr<gl::Tracer>> tracers_;
  std::vector<std::vector<ExactHit>> exact_;  // per azimuth, for the angle being measured
  std::unique_ptr<gl::Renderer> renderer_;
  std::unique_ptr<gl::Tracer> verify_tracer_;
  std::vector<double> cost_angles_, floor_ms_;
  std::vector<char> gave_up_;  // per candidate: measured no further
  std::vector<double> verify_angles_;
  std::vector<int> verify_owner_;  // band index per verify angle
  std::map<std::pair<double, int>, std::vector<FitVerification>> verify_cache_;  // (angle, candidate) -> checks
  Mesh plane_;
};

}  // namespace relief::bench
