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
  // How the fitted material is checked between the sampled angles: fully (at least every degree, the fit's
  // azimuths and those halfway between, a 1.5x finer grid), or quickly (halfway between the sampled angles and
  // either side of each threshold, at the fit's own azimuths and grid). A quick check can be followed by the full
  // one (Fitter::check_fully).
  bool full_check = true;
};
FitOptions quick_fit_options();  // a 32x32 grid, 4 azimuths, a 320x180 cost frame
// The editor's first pass: quick_fit_options sampled every 2 deg, costs timed every 20 deg with fewer frames, and a
// quick check; the full check is a second step (Fitter::check_fully). About 3x faster than --quick.
FitOptions first_pass_fit_options();

// Whether the budget is in screen pixels (budget_px and texel_density both set).
bool budget_in_pixels(const FitOptions& o);
// The texel budget at a view angle (the screen-space budget converted, else the texel budget).
double budget_at(const FitOptions& o, double angle);

// The settings a fit tries: every single-stage parallax stage's `@fit` settings (else its `@bench` ones, else its
// defaults), only the stages in `methods` when it is not empty.
std::vector<Setting> fit_settings(const std::vector<std::string>& methods);
// g with node `stage` running setting s: the method and its own parameters change, the rest stays (an extra input
// of the stage it replaced, a slope stage's normal map, goes).
Graph with_setting(const Graph& g, int stage, const Setting& s);
// g with node `stage` a dispatch of `branches` (one branch: that branch's setting as a plain stage).
Graph with_branches(const Graph& g, int stage, std::vector<Branch> branches);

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
  double wrong_surface = 0, non_finite = 0;  // fractions of the rays (wrong_surface: Metrics::missed, the floor too)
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
  bool fully_checked = false;             // the last check was the full one (FitOptions::full_check)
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
  // After step() failed: whether it failed because no setting meets the budget at some angle (relief fit's exit 6),
  // as opposed to a shader or driver error.
  bool budget_unreachable() const { return unreachable_; }
  // After a fit with a quick check: the full check of the fitted material, as a second step (step() until done()
  // again). What it finds takes settings off and the choice is made again, as in the fit. False when there is
  // nothing to do (not done, or already fully checked).
  bool check_fully();
  // Progress and time, of the current step (the fit, or the full check after it). Seconds are the fit's own work
  // (the time step() took, not what a caller does between steps). remaining_s() is estimated from what the steps
  // so far took (docs/FITTING.md, "Time"), and progress() is elapsed / (elapsed + remaining), so the bar moves
  // with the clock; it never goes back, and reaches 1 only when done.
  double progress() const;             // 0..1
  double elapsed_s() const { return busy_s_; }
  double remaining_s() const;
  // The estimate rests on measured steps (every candidate compiled and measured at the first sampled angle).
  bool estimate_ready() const;
  // The full check's estimated time, before it runs (0 when it is not to be had).
  double full_check_estimate_s() const;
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
  int matched_by(size_t i) const;  // the setting of the same stage that matches candidate i (-1: none)
  bool timing_step(std::string* error);
  bool choose(std::string* error);
  bool unreachable(std::string* error, bool checked) const;
  bool verify_step(std::string* error);
  void plan_checks();
  std::vector<Setting> candidate_settings() const;
  std::vector<double> verify_azimuths(bool full) const;
  int verify_grid(bool full) const;
  std::vector<double> check_angles(bool full) const;
  // The time model (seconds of step()): what is left of each phase, from the measured steps.
  double error_left_s() const;
  double timing_left_s() const;
  double verify_left_s(bool full, size_t from) const;
  double verify_angle_s(double angle, int candidate, bool full) const;
  double measured_s(size_t c, size_t k) const;  // candidate c's measurement at sampled angle k (or its nearest)
  double timing_unit_s(size_t cursor, size_t sub) const;  // one cost angle of the floor (0) or candidate cursor-1
  void record_step(Phase phase, size_t cursor, size_t sub, double seconds, double predicted);
  void fit_per_fetch();
  bool advance(std::string* error);
  mutable double reported_ = 0;
  mutable bool unreachable_ = false;  // budget_unreachable()
  double busy_s_ = 0, segment_start_s_ = 0;
  double compile_s_ = 0;                          // all compiles so far
  size_t compiles_ = 0;
  std::vector<double> exact_s_;                   // per sampled angle: the exact hits' time (0: not yet)
  std::vector<std::vector<double>> measure_s_;    // per candidate, per sampled angle: its measurement's time
  double measure_overhead_s_ = 0;                 // a measurement's time that does not trace (fit_per_fetch)
  double ray_s(size_t c) const;
  bool first_of_several(size_t c, size_t k) const;                   // a traced ray's time for candidate c (its measurements, less the overhead)
  std::vector<double> compile_each_s_;            // per candidate: its compile's time
  double timing_done_s_ = 0, timing_predicted_s_ = 0;  // the timing phase so far, and what the model said it would take
  double verify_done_s_ = 0, verify_predicted_s_ = 0;
  double floor_frame_s_ = 0;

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
  std::vector<double> timing_ms_;  // the candidate being timed, per cost angle
  std::vector<double> verify_angles_;
  std::vector<int> verify_owner_;  // band index per verify angle
  std::map<std::pair<double, int>, std::vector<FitVerification>> verify_cache_;  // (angle, candidate) -> checks
  Mesh plane_;
};

}  // namespace relief::bench
