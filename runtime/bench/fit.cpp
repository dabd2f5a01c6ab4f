#include "bench/fit.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <limits>
#include <set>

#include "core/model/graph_edit.hpp"
#include "core/model/registry.hpp"

namespace relief::bench {

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
}  // namespace

Graph with_setting(const Graph& g, int stage, const Setting& s) {
  Graph out = g;
  Node* n = out.find(stage);
  if (!n) return out;
  const NodeType* old = Registry::instance().find(n->type);
  std::erase_if(n->params, [&](const auto& kv) { return old && old->own_param(kv.first); });
  n->type = s.method;
  n->branches.clear();
  for (const auto& [k, v] : s.params) n->params[k] = v;
  drop_links_into_missing_inputs(out, stage);
  return out;
}

Graph with_branches(const Graph& g, int stage, std::vector<Branch> branches) {
  if (branches.size() == 1) return with_setting(g, stage, {branches[0].method, branches[0].params});
  Setting dispatch;
  for (const auto& t : Registry::instance().types())
    if (t->has_branches) dispatch.method = t->id;
  Graph out = with_setting(g, stage, dispatch);
  if (Node* n = out.find(stage)) n->branches = std::move(branches);
  return out;
}

std::vector<Setting> fit_settings(const std::vector<std::string>& methods) {
  std::vector<Setting> out;
  std::set<std::string> seen;
  for (const NodeType* t : Registry::instance().of_family(Family::Parallax)) {
    if (!t->single_stage()) continue;
    if (!methods.empty() && std::find(methods.begin(), methods.end(), t->id) == methods.end()) continue;
    std::vector<Setting> mine;
    if (!t->fit.empty())
      for (const auto& b : t->fit) mine.push_back({t->id, b.params});
    else
      for (const auto& b : t->bench) mine.push_back({t->id, b.params});
    if (mine.empty()) mine.push_back({t->id, {}});
    for (auto& s : mine)
      if (seen.insert(s.label()).second) out.push_back(std::move(s));
  }
  return out;
}

namespace {

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

}  // namespace

FitOptions quick_fit_options() {
  FitOptions o;
  o.grid = 32;
  o.azimuths = {0, 90, 180, 270};
  o.timing = quick_options();
  o.timing.warmup = 3;
  o.timing.frames = 7;
  return o;
}

FitOptions first_pass_fit_options() {
  FitOptions o = quick_fit_options();
  o.step = 2;
  o.cost_step = 20;
  o.timing.warmup = 2;
  o.timing.frames = 5;
  o.full_check = false;
  return o;
}

bool budget_in_pixels(const FitOptions& o) { return o.budget_px > 0 && o.texel_density > 0; }

double budget_at(const FitOptions& o, double angle) {
  if (budget_in_pixels(o))
    return o.budget_px * o.texel_density / std::max(std::cos(angle * M_PI / 180.0), std::cos(89.0 * M_PI / 180.0));
  return o.budget;
}

bool FitCandidate::any_ok() const {
  return std::any_of(ok.begin(), ok.end(), [](char c) { return c != 0; });
}

bool FitCandidate::usable(size_t k) const { return ok[k] && !off[k] && ruled_out.empty() && cost[k] > 0; }

Fitter::Fitter(const Graph& material, const MaterialStage& stage, const Image& height, gl::ImageLoader loader, FitOptions o)
    : material_(material), stage_(stage), height_(height), loader_(std::move(loader)), opt_(std::move(o)) {
  sampler_ = stage_.sampler(height_);
  if (budget_in_pixels(opt_)) {
    // A budget in pixels: the rays stand for pixels at that density (a stage's tolerance in pixels reads that
    // footprint), and a miss is one the pixel shows (over a texel and over a pixel).
    stage_.texel_density = opt_.texel_density;
    stage_.misses_in_pixels = true;
  }
  for (double a = opt_.min_angle; a < opt_.max_angle - 1e-9; a += std::max(opt_.step, 0.01)) result_.angles.push_back(a);
  result_.angles.push_back(opt_.max_angle);
  for (const Setting& s : candidate_settings()) {
    FitCandidate c;
    c.setting = s;
    size_t k = result_.angles.size();
    c.at.resize(k);
    c.measured.assign(k, 0);
    c.ok.assign(k, 0);
    c.off.assign(k, 0);
    c.cost.assign(k, 0.0);
    result_.candidates.push_back(std::move(c));
  }
  for (double a = opt_.min_angle; a < opt_.max_angle - 1e-9; a += std::max(opt_.cost_step, 1.0)) cost_angles_.push_back(a);
  cost_angles_.push_back(opt_.max_angle);
  plane_ = screen_plane(opt_.timing.width, opt_.timing.height, height_);
  if (!opt_.cost_by_fetches) phase_ = Phase::Timing;  // the floor pass first (timing_step)
  exact_s_.assign(result_.angles.size(), 0.0);
  compile_each_s_.assign(result_.candidates.size(), 0.0);
  measure_s_.assign(result_.candidates.size(), std::vector<double>(result_.angles.size(), 0.0));
}

Fitter::~Fitter() = default;

std::vector<Setting> Fitter::candidate_settings() const {
  std::vector<Setting> all = fit_settings(opt_.methods);
  if (budget_in_pixels(opt_)) return all;
  // A budget in texels: a setting in screen pixels (a parameter named *_px, such as pyramidal's tolerance_px, above 0)
  // errs by more texels wherever a pixel spans more than the bench's frame, so only a budget in pixels can judge it.
  std::vector<Setting> out;
  for (auto& s : all)
    if (!in_screen_pixels(s)) out.push_back(std::move(s));
  return out;
}

// The time model. Every step is timed (step()); what is left is predicted from those times:
// - compiles: the mean compile so far;
// - the error phase: at each sampled angle still to come, the exact hits (the last angle's time) and every candidate
//   still measured (its own last measurement);
// - the cost frames: the floor pass's frame time plus, per pixel, the candidate's mean fetches times a traced fetch's
//   time (the slope of the error phase's measurement times against the fetches they traced), scaled by how the
//   timed steps so far compared with that prediction;
// - the check: per angle, the exact hits and the serving candidate's trace at the nearest sampled angle, scaled by
//   the rays the check traces there against the fit's, and by how the checked angles so far compared.
// progress() is elapsed / (elapsed + remaining) of the current step (the fit, or the full check after it).
double Fitter::progress() const {
  if (phase_ == Phase::Done) return reported_ = 1.0;
  double elapsed = busy_s_ - segment_start_s_, left = remaining_s();
  double p = elapsed + left > 0 ? elapsed / (elapsed + left) : 0.0;
  // Until every candidate was measured once the model guesses: the compiles move the bar over their usual share.
  if (!estimate_ready() && segment_start_s_ == 0)
    p = 0.1 * double(tracers_.size()) / double(std::max<size_t>(1, result_.candidates.size()));
  // Never backwards (a check that sends the fit back to choosing keeps the bar where it was), never 1 before done.
  reported_ = std::max(reported_, std::min(p, 0.99));
  return reported_;
}

namespace {
double ratio_or_one(double done, double predicted) {
  return done > 0 && predicted > 0 ? std::clamp(done / predicted, 0.1, 10.0) : 1.0;
}
}  // namespace

void Fitter::record_step(Phase phase, size_t cursor, size_t sub, double s, double predicted) {
  const size_t C = result_.candidates.size(), K = result_.angles.size();
  switch (phase) {
    case Phase::Compile:
      if (cursor < C) compile_s_ += s, ++compiles_, compile_each_s_[cursor] = s;
      break;
    case Phase::Error:
      if (cursor >= K) break;
      if (sub == 0) exact_s_[cursor] = s;
      else if (sub - 1 < C && result_.candidates[sub - 1].measured[cursor]) measure_s_[sub - 1][cursor] = s;
      if (sub == C) fit_per_fetch();
      break;
    case Phase::Timing:
      if (predicted > 0) timing_done_s_ += s, timing_predicted_s_ += predicted;
      if (cursor == 0 && sub + 1 == cost_angles_.size() && !floor_ms_.empty()) {
        double frames = std::max(1, opt_.timing.warmup + opt_.timing.frames);
        floor_frame_s_ = 0;
        for (double ms : floor_ms_) floor_frame_s_ += ms * 1e-3;
        floor_frame_s_ /= double(floor_ms_.size());
        // A frame on a device whose timer reads the GPU alone is shorter than the step: take the step's own time.
        floor_frame_s_ = std::max(floor_frame_s_, s / frames);
      }
      break;
    case Phase::Verify:
      if (predicted > 0) verify_done_s_ += s, verify_predicted_s_ += predicted;
      break;
    default:
      break;
  }
}

// A measurement's work that does not trace (the exact comparison, the readback): the intercept of the least-squares
// line of the measurements' times against the fetches they traced. What is left of a candidate's measurement is its
// traced rays' time, which predicts its cost frames (a pixel of a cost frame runs what a traced ray runs).
void Fitter::fit_per_fetch() {
  const auto& cands = result_.candidates;
  double rays = double(opt_.grid) * opt_.grid * double(opt_.azimuths.size());
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, lowest = kInf;
  for (size_t c = 0; c < cands.size(); ++c)
    for (size_t k = 0; k < result_.angles.size(); ++k)
      if (cands[c].measured[k] && measure_s_[c][k] > 0 && !first_of_several(c, k)) {
        double x = cands[c].at[k].fetches * rays, y = measure_s_[c][k];
        n += 1, sx += x, sy += y, sxx += x * x, sxy += x * y;
        lowest = std::min(lowest, y);
      }
  if (n < 2) return;
  double var = n * sxx - sx * sx;
  double slope = var > 0 ? (n * sxy - sx * sy) / var : 0;
  double intercept = (sy - slope * sx) / n;
  // Never more than the cheapest measurement (its rays take some time too).
  measure_overhead_s_ = std::clamp(intercept, 0.0, 0.9 * lowest);
}

// A candidate's first measurement includes what a CPU rasteriser compiles at a program's first draw: once there
// are others, the model leaves it out.
bool Fitter::first_of_several(size_t c, size_t k) const {
  const auto& m = measure_s_[c];
  size_t first = 0;
  while (first < m.size() && !(m[first] > 0)) ++first;
  if (k != first) return false;
  for (size_t j = first + 1; j < m.size(); ++j)
    if (m[j] > 0) return true;
  return false;
}

double Fitter::ray_s(size_t c) const {
  double rays = double(opt_.grid) * opt_.grid * double(opt_.azimuths.size());
  double sum = 0;
  int n = 0;
  for (size_t k = 0; k < result_.angles.size(); ++k)
    if (measure_s_[c][k] > 0 && !first_of_several(c, k)) sum += measure_s_[c][k], ++n;
  if (!n) return 0;
  return std::max(0.0, sum / n - measure_overhead_s_) / rays;
}

double Fitter::measured_s(size_t c, size_t k) const {
  const auto& m = measure_s_[c];
  for (size_t d = 0; d < m.size(); ++d) {
    if (k >= d && m[k - d] > 0 && !first_of_several(c, k - d)) return m[k - d];
    if (k + d < m.size() && m[k + d] > 0 && !first_of_several(c, k + d)) return m[k + d];
  }
  // Not measured yet: the mean of the others' measurements at the nearest measured angle, else a guess.
  double sum = 0;
  int n = 0;
  for (const auto& other : measure_s_)
    for (double x : other)
      if (x > 0) sum += x, ++n;
  return n ? sum / n : 0.01;
}

double Fitter::error_left_s() const {
  const auto& cands = result_.candidates;
  const size_t K = result_.angles.size(), C = cands.size();
  double last_exact = 0.05;
  for (double x : exact_s_)
    if (x > 0) last_exact = x;
  bool compiling = tracers_.size() < C || phase_ == Phase::Compile;
  size_t from = phase_ == Phase::Error ? cursor_ : compiling ? 0 : K;
  double left = 0;
  for (size_t k = from; k < K; ++k) {
    size_t first = k == from && phase_ == Phase::Error ? sub_ : 0;
    if (first == 0) left += last_exact;
    for (size_t c = first == 0 ? 0 : first - 1; c < C; ++c) {
      bool active = compiling ? cands[c].ruled_out.empty() : tracers_[c] && !gave_up_[c];
      if (active) left += measured_s(c, k);
    }
  }
  return left;
}

double Fitter::timing_unit_s(size_t cursor, size_t sub) const {
  (void)sub;
  double frames = std::max(1, opt_.timing.warmup + opt_.timing.frames);
  double pixels = double(opt_.timing.width) * opt_.timing.height;
  if (cursor == 0) return floor_frame_s_ > 0 ? frames * floor_frame_s_ : 0;
  if (cursor > result_.candidates.size()) return 0;
  return frames * (floor_frame_s_ + pixels * ray_s(cursor - 1));
}

double Fitter::timing_left_s() const {
  if (opt_.cost_by_fetches) return 0;
  const auto& cands = result_.candidates;
  const double angles = double(cost_angles_.size());
  bool in_timing = phase_ == Phase::Timing;
  double left = 0;
  if (floor_ms_.empty()) left += (angles - (in_timing && cursor_ == 0 ? double(sub_) : 0)) * timing_unit_s(0, 0);
  for (size_t c = 0; c < cands.size(); ++c) {
    if (in_timing && c + 1 < cursor_) continue;
    bool timed = std::any_of(cands[c].cost.begin(), cands[c].cost.end(), [](double x) { return x > 0; });
    if (timed || !cands[c].ruled_out.empty()) continue;
    // Before the error phase ends, a candidate still measured may yet be within the budget somewhere.
    bool compiling = tracers_.size() < cands.size() || phase_ == Phase::Compile;
    bool will = cands[c].any_ok() || compiling || (phase_ == Phase::Error && tracers_[c] && !gave_up_[c]);
    // Counted even where another setting of its stage matches it so far: early angles match most of a ladder of
    // steps, grazing ones few (predicting from the early angles halved the estimate on 512^2 maps).
    if (!will) continue;
    double n = in_timing && c + 1 == cursor_ ? angles - double(sub_) : angles;
    left += n * timing_unit_s(c + 1, 0);
  }
  return left * ratio_or_one(timing_done_s_, timing_predicted_s_);
}

double Fitter::verify_angle_s(double angle, int candidate, bool full) const {
  const auto& angles = result_.angles;
  size_t k = 0;
  for (size_t i = 0; i < angles.size(); ++i)
    if (std::abs(angles[i] - angle) < std::abs(angles[k] - angle)) k = i;
  double exact = 0;
  for (size_t d = 0; d < exact_s_.size() && exact == 0; ++d) {
    if (k >= d && exact_s_[k - d] > 0) exact = exact_s_[k - d];
    else if (k + d < exact_s_.size() && exact_s_[k + d] > 0) exact = exact_s_[k + d];
  }
  double trace = candidate >= 0 ? measured_s(size_t(candidate), k) : 0;
  double g = verify_grid(full);
  double scale = (g * g * double(verify_azimuths(full).size())) / (double(opt_.grid) * opt_.grid * double(opt_.azimuths.size()));
  return (exact + trace) * scale;
}

double Fitter::verify_left_s(bool full, size_t from) const {
  std::vector<double> planned;
  std::vector<int> owner;
  const auto& cands = result_.candidates;
  if (phase_ == Phase::Verify && full == opt_.full_check) {
    planned = verify_angles_;
    for (int o : verify_owner_) owner.push_back(result_.bands[size_t(o)].candidate);
  } else {
    planned = check_angles(full);
    for (double a : planned) {
      int serve = -1;
      for (const auto& b : result_.bands)
        if (a >= b.lo - 1e-9 && a <= b.hi + 1e-9) serve = b.candidate;
      if (serve < 0) {
        // Not chosen yet: the candidate with the fewest fetches within the budget at the nearest sampled angle.
        size_t k = 0;
        for (size_t i = 0; i < result_.angles.size(); ++i)
          if (std::abs(result_.angles[i] - a) < std::abs(result_.angles[k] - a)) k = i;
        for (size_t c = 0; c < cands.size(); ++c)
          if (cands[c].ok[k] && (serve < 0 || cands[c].at[k].fetches < cands[size_t(serve)].at[k].fetches)) serve = int(c);
      }
      owner.push_back(serve);
    }
    from = 0;
  }
  // The fitted material's compile: a dispatch compiles each of its branches' stages.
  double left = 0;
  if (from == 0) {
    std::set<int> stages(owner.begin(), owner.end());
    for (int c : stages) left += c >= 0 && compile_each_s_[size_t(c)] > 0 ? compile_each_s_[size_t(c)] : 0.15;
  }
  for (size_t i = from; i < planned.size(); ++i) left += verify_angle_s(planned[i], owner[i], full);
  return left * ratio_or_one(verify_done_s_, verify_predicted_s_);
}

double Fitter::remaining_s() const {
  const size_t C = result_.candidates.size();
  double compile_each = compiles_ ? compile_s_ / double(compiles_) : 0.15;
  // The floor pass is timed first, then the candidates compiled: both come before the error phase.
  bool compiling = tracers_.size() < C || phase_ == Phase::Compile;
  switch (phase_) {
    case Phase::Done: return 0;
    case Phase::Verify: return verify_left_s(opt_.full_check, cursor_);
    case Phase::Choose: return verify_left_s(opt_.full_check, 0);
    default: break;
  }
  double left = 0;
  if (compiling) left += double(C - tracers_.size()) * compile_each;
  if (compiling || phase_ == Phase::Error) left += error_left_s();
  return left + timing_left_s() + verify_left_s(opt_.full_check, 0);
}

bool Fitter::estimate_ready() const {
  bool compiling = tracers_.size() < result_.candidates.size() || phase_ == Phase::Compile;
  // After two angles: a CPU rasteriser compiles a program at its first draw, so the first measurements run long.
  return !compiling && !(phase_ == Phase::Error && cursor_ < 2);
}

double Fitter::full_check_estimate_s() const {
  if (phase_ != Phase::Done || result_.fully_checked) return 0;
  return verify_left_s(true, 0);
}

bool Fitter::check_fully() {
  if (phase_ != Phase::Done || result_.fully_checked || result_.bands.empty()) return false;
  opt_.full_check = true;
  segment_start_s_ = busy_s_;
  reported_ = 0;
  verify_cache_.clear();
  verify_done_s_ = verify_predicted_s_ = 0;
  plan_checks();
  ++result_.rounds;
  phase_ = Phase::Verify;
  cursor_ = 0;
  return true;
}

std::string Fitter::status() const {
  switch (phase_) {
    case Phase::Compile:
      return cursor_ < result_.candidates.size() ? "compiling " + result_.candidates[cursor_].setting.label() : "compiling";
    case Phase::Error:
      return cursor_ < result_.angles.size() ? "measuring the error at " + fmt("%g", result_.angles[cursor_]) + " deg" : "measuring";
    case Phase::Timing:
      return cursor_ == 0 ? "timing the floor pass"
             : cursor_ <= result_.candidates.size()
                 ? "timing " + result_.candidates[cursor_ - 1].setting.label() + " (" + std::to_string(cursor_) + "/" +
                       std::to_string(result_.candidates.size()) + ")"
                 : "timing";
    case Phase::Choose: return "choosing";
    case Phase::Verify:
      return std::string(opt_.full_check ? "checking the fitted material fully" : "checking the fitted material quickly") +
             " between and across its thresholds" +
             (cursor_ > 0 ? " (" + std::to_string(std::min(cursor_, verify_angles_.size())) + "/" + std::to_string(verify_angles_.size()) + ")" : "");
    case Phase::Done: return "done";
  }
  return "";
}

bool Fitter::step(std::string* error) {
  // Each step is timed: the time model (remaining_s) rests on what the steps took.
  const Phase phase = phase_;
  const size_t cursor = cursor_, sub = sub_;
  double predicted = 0;
  if (phase == Phase::Timing && !opt_.cost_by_fetches) predicted = timing_unit_s(cursor, sub);
  if (phase == Phase::Verify && cursor > 0 && cursor - 1 < verify_angles_.size())
    predicted = verify_angle_s(verify_angles_[cursor - 1], result_.bands[size_t(verify_owner_[cursor - 1])].candidate, opt_.full_check);
  auto t0 = std::chrono::steady_clock::now();
  bool ok = advance(error);
  double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  busy_s_ += s;
  record_step(phase, cursor, sub, s, predicted);
  return ok;
}

bool Fitter::advance(std::string* error) {
  switch (phase_) {
    case Phase::Compile: return compile_step();
    case Phase::Error: return error_step(error);
    case Phase::Timing: return timing_step(error);
    case Phase::Choose:
      if (!choose(error)) return false;
      phase_ = Phase::Verify;
      cursor_ = 0;
      return true;
    case Phase::Verify:
      return verify_step(error);
    case Phase::Done:
      return true;
  }
  return true;
}

// One candidate's trace program built (a setting that does not build is ruled out with the reason).
bool Fitter::compile_step() {
  auto& cands = result_.candidates;
  if (cursor_ < cands.size()) {
    auto tr = std::make_unique<gl::Tracer>(loader_);
    std::string err;
    Graph g = with_setting(stage_.graph, stage_.stage, cands[cursor_].setting);
    if (!tr->set_stage(g, stage_.stage, "fit:" + cands[cursor_].setting.label(), &err, false)) {
      cands[cursor_].ruled_out = "did not build: " + err;
      tr.reset();
    }
    tracers_.push_back(std::move(tr));
    ++cursor_;
    return true;
  }
  phase_ = Phase::Error;
  cursor_ = sub_ = 0;
  gave_up_.assign(cands.size(), 0);
  return true;
}

// A setting that another setting of the same stage matches everywhere (within the budget wherever it is, with no
// more fetches there) costs at least as much: it is not timed.
int Fitter::matched_by(size_t i) const {
  const auto& cands = result_.candidates;
  const auto& angles = result_.angles;
  if (!cands[i].any_ok() || !cands[i].ruled_out.empty()) return -1;
  for (size_t j = 0; j < cands.size(); ++j) {
    if (i == j || cands[j].setting.method != cands[i].setting.method || !cands[j].ruled_out.empty()) continue;
    bool covers = true, fewer = false;
    for (size_t k = 0; k < angles.size() && covers; ++k) {
      if (!cands[i].ok[k]) continue;
      covers = cands[j].ok[k] && cands[j].at[k].fetches <= cands[i].at[k].fetches;
      fewer |= cands[j].at[k].fetches < cands[i].at[k].fetches;
    }
    if (covers && (fewer || j < i)) return int(j);
  }
  return -1;
}

void Fitter::rule_out_matched() {
  auto& cands = result_.candidates;
  for (size_t i = 0; i < cands.size(); ++i)
    if (int j = matched_by(i); j >= 0)
      cands[i].ruled_out = "matched by " + cands[size_t(j)].setting.label() + " with fewer fetches wherever it is within the budget";
}

// The error phase: at each sampled angle, the exact hits per azimuth, then each candidate measured against them.
bool Fitter::error_step(std::string* error) {
  auto& cands = result_.candidates;
  const auto& angles = result_.angles;
  if (cursor_ >= angles.size()) {
    // Every sampled angle needs a candidate within the budget.
    if (!unreachable(error, false)) return false;
    rule_out_matched();
    phase_ = Phase::Timing;
    cursor_ = 0;
    return true;
  }
  double a = angles[cursor_];
  if (sub_ == 0) {
    exact_.clear();
    for (double az : opt_.azimuths) {
      exact_.push_back(exact_for(stage_, sampler_, opt_.grid, view_vector(a, az)));
    }
    ++sub_;
    return true;
  }
  size_t ci = sub_ - 1;
  if (ci < cands.size()) {
    FitCandidate& c = cands[ci];
    // A candidate that missed the budget at give_up_after angles in a row is measured no further.
    int streak = 0;
    for (size_t k = cursor_; k-- > 0 && c.measured[k] && !c.ok[k];) ++streak;
    if (streak >= opt_.give_up_after) gave_up_[ci] = 1;
    if (tracers_[ci] && !gave_up_[ci]) {
      Metrics worst;
      double fetches = 0;
      for (size_t z = 0; z < opt_.azimuths.size(); ++z) {
        Measurement mm;
        glm::dvec3 V = view_vector(a, opt_.azimuths[z]);
        if (!measure(*tracers_[ci], stage_, sampler_, opt_.grid, V, &mm, error, &exact_[z])) return false;
        const Metrics& m = mm.metrics;
        worst.mean = std::max(worst.mean, m.mean);
        worst.p95 = std::max(worst.p95, m.p95);
        worst.p99 = std::max(worst.p99, m.p99);
        worst.max = std::max(worst.max, m.max);
        worst.wrong_surface = std::max(worst.wrong_surface, m.wrong_surface);
        worst.no_hit = std::max(worst.no_hit, m.no_hit);
        worst.non_finite = std::max(worst.non_finite, m.non_finite);
        fetches += m.fetches;
      }
      worst.fetches = fetches / double(opt_.azimuths.size());
      c.at[cursor_] = worst;
      c.measured[cursor_] = 1;
      c.ok[cursor_] = worst.p99 <= budget_at(opt_, a) && worst.missed() == 0 && worst.non_finite == 0;
    }
    ++sub_;
    return true;
  }
  ++cursor_;
  sub_ = 0;
  return true;
}

// The cost phase: the floor pass, then each candidate within the budget somewhere, timed at the cost angles (one
// angle a step) and interpolated between them (or costed by fetches).
bool Fitter::timing_step(std::string* error) {
  auto& cands = result_.candidates;
  const auto& angles = result_.angles;
  CodegenOptions no_check;
  no_check.check_textures = false;  // the loader is the authority on textures (raw files on the GPU machine)
  if (opt_.cost_by_fetches) {
    for (auto& c : cands)
      for (size_t k = 0; k < angles.size(); ++k) c.cost[k] = c.measured[k] ? std::max(c.at[k].fetches, 1e-3) : 0.0;
    phase_ = Phase::Choose;
    return true;
  }
  if (!renderer_) renderer_ = std::make_unique<gl::Renderer>(loader_);
  if (cursor_ == 0 && !floor_ms_.empty() && sub_ == 0) cursor_ = 1;  // timed in an earlier round
  auto time_at = [&](size_t i, double* ms) {
    return renderer_->time_frames(frame_options(opt_.timing, plane_, view_vector(cost_angles_[i], opt_.azimuths[0])),
                                  opt_.timing.warmup, opt_.timing.frames, opt_.timing.software, ms, error);
  };
  if (cursor_ == 0) {
    if (sub_ == 0) {
      timing_ms_.assign(cost_angles_.size(), 0.0);
      if (!renderer_->set_material(floor_graph(), "floor", error, no_check)) return false;
    }
    if (!time_at(sub_, &timing_ms_[sub_])) return false;
    if (++sub_ == cost_angles_.size()) {
      floor_ms_ = timing_ms_;
      ++cursor_;
      sub_ = 0;
      // The fit's first step: the floor's frame time is what the time model predicts the cost frames from.
      if (tracers_.empty()) phase_ = Phase::Compile, cursor_ = 0;
    }
    return true;
  }
  size_t ci = cursor_ - 1;
  if (ci >= cands.size()) {
    phase_ = Phase::Choose;
    return true;
  }
  FitCandidate& c = cands[ci];
  bool timed = std::any_of(c.cost.begin(), c.cost.end(), [](double x) { return x > 0; });
  if (!c.any_ok() || !c.ruled_out.empty() || timed) {
    ++cursor_;
    return true;
  }
  if (sub_ == 0) {
    timing_ms_.assign(cost_angles_.size(), 0.0);
    Graph g = with_setting(material_, stage_.stage, c.setting);
    if (!renderer_->set_material(g, "fit:" + c.setting.label(), error, no_check)) return false;
  }
  double ms = 0;
  if (!time_at(sub_, &ms)) return false;
  timing_ms_[sub_] = floor_ms_[sub_] > 0 ? ms / floor_ms_[sub_] : ms;
  if (++sub_ < cost_angles_.size()) return true;
  // Piecewise linear between the timed angles.
  const std::vector<double>& ratio = timing_ms_;
  for (size_t k = 0; k < angles.size(); ++k) {
    double a = angles[k];
    size_t i = 0;
    while (i + 1 < cost_angles_.size() && cost_angles_[i + 1] < a) ++i;
    if (i + 1 >= cost_angles_.size()) {
      c.cost[k] = ratio.back();
    } else {
      double t = (a - cost_angles_[i]) / std::max(cost_angles_[i + 1] - cost_angles_[i], 1e-9);
      c.cost[k] = ratio[i] + std::clamp(t, 0.0, 1.0) * (ratio[i + 1] - ratio[i]);
    }
    c.cost[k] = std::max(c.cost[k], 1e-6);
  }
  ++cursor_;
  sub_ = 0;
  return true;
}

// False (with the message) when some sampled angle has no setting within the budget (with `checked`: none the
// check left in place either). The message names the angle, the best setting there and the best reachable budget.
std::optional<std::string> explain_unreachable(const std::vector<FitCandidate>& cands, const std::vector<double>& angles,
                                               const FitOptions& o, bool checked, const std::vector<FitVerification>& misses) {
  auto clean = [](const Metrics& m) { return m.missed() == 0 && m.non_finite == 0; };
  // The worst sampled angle no setting serves: the one whose best clean p99 is largest (none clean: worst of all).
  double worst_best = -1;
  int worst = -1;
  for (size_t k = 0; k < angles.size(); ++k) {
    bool any = false;
    double best = kInf;
    for (const auto& c : cands) {
      any |= checked ? c.usable(k) : c.ok[k] != 0;
      if (c.measured[k] && clean(c.at[k])) best = std::min(best, c.at[k].p99);
    }
    double key = std::isfinite(best) ? best : 1e300;
    if (!any && key > worst_best) worst_best = key, worst = int(k);
  }
  if (worst < 0) return std::nullopt;
  const double a = angles[size_t(worst)], budget = budget_at(o, a);
  // What the settings measured there: the closest clean one, else the one with the fewest hidden surfaces or
  // non-finite results.
  const FitCandidate* closest = nullptr;
  const FitCandidate* least_hidden = nullptr;
  bool any_finite_fail = false, any_hidden = false;
  for (const auto& c : cands) {
    size_t k = size_t(worst);
    if (!c.measured[k]) continue;
    const Metrics& m = c.at[k];
    if (clean(m)) {
      if (!closest || m.p99 < closest->at[k].p99) closest = &c;
    } else {
      any_hidden |= m.missed() > 0;
      any_finite_fail |= m.non_finite > 0;
      if (!least_hidden || m.missed() + m.non_finite < least_hidden->at[k].missed() + least_hidden->at[k].non_finite)
        least_hidden = &c;
    }
  }
  std::string where = fmt("%g", a) + " deg";
  std::string reason;
  if (checked && !misses.empty()) {
    // The check took the settings off: say what it found, at its worst miss (hidden surfaces first).
    const FitVerification* w = &misses.front();
    auto rank = [](const FitVerification& f) {
      return f.wrong_surface > 0 ? 2e300 + f.wrong_surface : f.non_finite > 0 ? 1e300 + f.non_finite : f.p99 / std::max(f.budget, 1e-12);
    };
    for (const auto& f : misses)
      if (rank(f) > rank(*w)) w = &f;
    std::string what = w->wrong_surface > 0 ? "hidden surfaces (" + fmt("%.2f", 100 * w->wrong_surface) + "% of rays)"
                       : w->non_finite > 0  ? "non-finite results (" + fmt("%.2f", 100 * w->non_finite) + "% of rays)"
                                            : "p99 " + fmt("%.3g", w->p99) + " texels over the budget of " + fmt("%.3g", w->budget);
    reason = "no setting is left at " + where + ": the check of the fitted material between the sampled angles found " + what +
             " with " + w->setting + " at " + fmt("%g", w->angle) + " deg, azimuth " + fmt("%g", w->azimuth) + " (" +
             std::to_string(misses.size()) + " missed checks in all), and took the settings that missed off around them";
  } else if (!closest && least_hidden) {
    const Metrics& m = least_hidden->at[size_t(worst)];
    reason = std::string("every setting lands rays on ") +
             (any_hidden && !any_finite_fail ? "hidden surfaces" : !any_hidden ? "non-finite results" : "hidden surfaces or non-finite results") +
             " at " + where + "; the fewest: " + least_hidden->setting.label() + " (" + fmt("%.2f", 100 * m.missed()) +
             "% hidden, " + fmt("%.2f", 100 * m.non_finite) + "% non-finite)";
  } else {
    reason = "no stage or setting meets the budget (p99 <= " + fmt("%.3g", budget) + " texels, no hidden surface, all finite) at " +
             where;
  }
  if (closest) {
    reason += "; the closest without hidden surfaces there is " + closest->setting.label() + " with p99 " +
              fmt("%.3g", closest->at[size_t(worst)].p99) + " texels";
  } else if (!least_hidden) {
    reason += "; no setting was measured there";
  }
  double reach = 0, reach_angle = 0;
  for (size_t k = 0; k < angles.size(); ++k) {
    double best = kInf;
    for (const auto& c : cands)
      if (c.measured[k] && clean(c.at[k])) best = std::min(best, c.at[k].p99);
    if (best > reach) reach = best, reach_angle = angles[k];
  }
  reason += ". The best reachable over " + fmt("%g", o.min_angle) + "-" + fmt("%g", o.max_angle) + " deg is p99 " +
            (std::isfinite(reach) ? fmt("%.3g", reach) : std::string("(none)")) + " texels (at " + fmt("%g", reach_angle) + " deg); " +
            (closest ? "raise --budget or narrow --view-angles" : "narrow --view-angles or try other --methods");
  return reason;
}

bool Fitter::unreachable(std::string* error, bool checked) const {
  auto why = explain_unreachable(result_.candidates, result_.angles, opt_, checked, result_.misses);
  if (!why) return true;
  *error = *why;
  unreachable_ = true;
  return false;
}

std::optional<BandChoice> choose_bands(const std::vector<FitCandidate>& cands, const std::vector<double>& angles,
                                       double min_angle, double max_angle, int max_branches, double branch_overhead) {
  size_t K = angles.size(), C = cands.size();
  int B = std::max(1, max_branches);
  // prefix[c][k]: summed cost over samples [0, k); start[c][k]: first sample of the run of ok samples ending at k.
  std::vector<std::vector<double>> prefix(C, std::vector<double>(K + 1, 0.0));
  std::vector<std::vector<int>> start(C, std::vector<int>(K, -1));
  for (size_t c = 0; c < C; ++c)
    for (size_t k = 0; k < K; ++k) {
      prefix[c][k + 1] = prefix[c][k] + cands[c].cost[k];
      bool ok = cands[c].usable(k);
      start[c][k] = ok ? (k > 0 && start[c][k - 1] >= 0 ? start[c][k - 1] : int(k)) : -1;
    }
  // best[b][j]: the cheapest cover of samples [0, j) with b bands; from[b][j]: (i, c) of its last band.
  std::vector<std::vector<double>> best(B + 1, std::vector<double>(K + 1, kInf));
  std::vector<std::vector<std::pair<int, int>>> from(B + 1, std::vector<std::pair<int, int>>(K + 1, {-1, -1}));
  best[0][0] = 0;
  for (int b = 1; b <= B; ++b)
    for (size_t j = 1; j <= K; ++j)
      for (size_t c = 0; c < C; ++c) {
        int s = start[c][j - 1];
        if (s < 0) continue;
        for (size_t i = size_t(s); i < j; ++i) {
          if (!std::isfinite(best[b - 1][i])) continue;
          double v = best[b - 1][i] + prefix[c][j] - prefix[c][i];
          if (v < best[b][j]) {
            best[b][j] = v;
            from[b][j] = {int(i), int(c)};
          }
        }
      }
  int bands = -1;
  double total = kInf;
  for (int b = 1; b <= B; ++b) {
    if (!std::isfinite(best[b][K])) continue;
    double t = best[b][K] / double(K) * (1.0 + branch_overhead * (b - 1));
    if (t < total - 1e-12) total = t, bands = b;
  }
  if (bands < 0) return std::nullopt;
  BandChoice out;
  out.cost = total;
  for (size_t j = K; j > 0;) {
    auto [i, c] = from[bands][j];
    FitBand band;
    band.candidate = c;
    band.lo = i == 0 ? min_angle : 0.5 * (angles[i - 1] + angles[i]);
    band.hi = j == K ? max_angle : 0.5 * (angles[j - 1] + angles[j]);
    double cost = 0, fetches = 0;
    for (size_t k = size_t(i); k < j; ++k) {
      cost += cands[c].cost[k];
      fetches += cands[c].at[k].fetches;
      band.worst_p99 = std::max(band.worst_p99, cands[c].at[k].p99);
    }
    band.cost = cost / double(j - i);
    band.fetches = fetches / double(j - i);
    out.bands.insert(out.bands.begin(), band);
    j = size_t(i);
    --bands;
  }
  out.single = -1;
  out.single_cost = kInf;
  for (size_t c = 0; c < C; ++c)
    if (K > 0 && start[c][K - 1] == 0 && prefix[c][K] / double(K) < out.single_cost) {
      out.single = int(c);
      out.single_cost = prefix[c][K] / double(K);
    }
  if (out.single < 0) out.single_cost = 0;
  return out;
}

bool Fitter::choose(std::string* error) {
  auto& cands = result_.candidates;
  const auto& angles = result_.angles;
  size_t K = angles.size();
  int B = std::max(1, opt_.max_branches);
  for (auto& c : cands) {
    if (!c.ruled_out.empty() || c.any_ok()) continue;
    // Why it is never within the budget: its first failing angle.
    for (size_t k = 0; k < K; ++k)
      if (c.measured[k] && !c.ok[k]) {
        const Metrics& m = c.at[k];
        c.ruled_out = m.non_finite > 0   ? "non-finite results at " + fmt("%g", angles[k]) + " deg"
                      : m.missed() > 0 ? "hidden surfaces (" + fmt("%.2f", 100 * m.missed()) + "% of rays) at " +
                                                  fmt("%g", angles[k]) + " deg"
                                            : "p99 " + fmt("%.3g", m.p99) + " texels at " + fmt("%g", angles[k]) + " deg";
        break;
      }
  }
  std::optional<BandChoice> choice = choose_bands(cands, angles, opt_.min_angle, opt_.max_angle, B, opt_.branch_overhead);
  if (!choice) {
    if (!unreachable(error, true)) return false;
    *error = "no cover of " + fmt("%g", opt_.min_angle) + "-" + fmt("%g", opt_.max_angle) + " deg with at most " +
             std::to_string(B) + " bands meets the budget at every sampled angle (more branches, --max-branches, may)";
    unreachable_ = true;
    return false;
  }
  result_.cost = choice->cost;
  result_.bands = choice->bands;
  result_.single = choice->single;
  result_.single_cost = choice->single_cost;
  plan_checks();
  result_.checks.clear();
  ++result_.rounds;
  return true;
}

// Where the fitted material is checked: between the sampled angles (halfway; fully, at least every degree), and
// just either side of each threshold of the current choice.
std::vector<double> Fitter::check_angles(bool full) const {
  const auto& angles = result_.angles;
  const auto& bands = result_.bands;
  std::vector<double> v, out;
  for (size_t k = 0; k + 1 < angles.size(); ++k) {
    int parts = full ? std::max(1, int(std::ceil(angles[k + 1] - angles[k] - 1e-9))) : 1;
    for (int i = 0; i < parts; ++i) v.push_back(angles[k] + (angles[k + 1] - angles[k]) * (i + 0.5) / parts);
  }
  for (size_t b = 0; b + 1 < bands.size(); ++b) {
    v.push_back(bands[b].hi - 0.01);
    v.push_back(bands[b].hi + 0.01);
  }
  std::sort(v.begin(), v.end());
  for (double a : v) {
    if (a < opt_.min_angle || a > opt_.max_angle) continue;
    // An angle on a threshold is the shader's float compare's to settle: the checks 0.01 either side cover it.
    bool on_threshold = false;
    for (size_t b = 0; b + 1 < bands.size(); ++b) on_threshold |= std::abs(a - bands[b].hi) < 0.005;
    if (!on_threshold) out.push_back(a);
  }
  return out;
}

void Fitter::plan_checks() {
  verify_angles_ = check_angles(opt_.full_check);
  verify_owner_.clear();
  for (double a : verify_angles_) {
    int owner = 0;
    while (owner + 1 < int(result_.bands.size()) && a > result_.bands[size_t(owner)].hi) ++owner;
    verify_owner_.push_back(owner);
  }
  result_.checks.clear();
}

bool Fitter::verify_step(std::string* error) {
  if (cursor_ == 0) {
    Graph g = fitted();
    MaterialStage ms;
    if (!find_material_stage(g, stage_.stage, &ms, error)) return false;
    verify_tracer_ = std::make_unique<gl::Tracer>(loader_);
    if (!verify_tracer_->set_stage(ms.graph, ms.stage, "fit:fitted", error, false)) return false;
    ++cursor_;
    return true;
  }
  size_t vi = cursor_ - 1;
  if (vi < verify_angles_.size()) {
    double a = verify_angles_[vi];
    // At one view the dispatch runs one branch: a check of this angle with the same setting serving it stands.
    auto key = std::make_pair(a, result_.bands[verify_owner_[vi]].candidate);
    if (auto it = verify_cache_.find(key); it != verify_cache_.end()) {
      result_.checks.insert(result_.checks.end(), it->second.begin(), it->second.end());
      ++cursor_;
      return true;
    }
    size_t first = result_.checks.size();
    for (double az : verify_azimuths(opt_.full_check)) {
      glm::dvec3 V = view_vector(a, az);
      Measurement mm;
      if (!measure(*verify_tracer_, stage_, sampler_, verify_grid(opt_.full_check), V, &mm, error)) return false;
      FitVerification f;
      f.angle = a;
      f.azimuth = az;
      f.p99 = mm.metrics.p99;
      f.budget = budget_at(opt_, a);
      f.wrong_surface = mm.metrics.missed();
      f.non_finite = mm.metrics.non_finite;
      f.setting = result_.candidates[size_t(result_.bands[verify_owner_[vi]].candidate)].setting.label();
      f.ok = f.p99 <= f.budget && f.wrong_surface == 0 && f.non_finite == 0;
      result_.checks.push_back(f);
      if (!f.ok) result_.misses.push_back(f);
    }
    verify_cache_[key].assign(result_.checks.begin() + long(first), result_.checks.end());
    ++cursor_;
    return true;
  }
  // Any miss: the owning candidate is taken off at the sampled angles around it, and the choice is made again.
  bool failed = false;
  const auto& angles = result_.angles;
  for (const auto& f : result_.checks) {
    if (f.ok) continue;
    failed = true;
    size_t idx = std::find_if(verify_angles_.begin(), verify_angles_.end(), [&](double x) { return x == f.angle; }) -
                 verify_angles_.begin();
    // Errors grow toward grazing views: the setting is taken off from just before the miss to its band's end.
    const FitBand& band = result_.bands[verify_owner_[idx]];
    for (size_t k = 0; k < angles.size(); ++k)
      if (angles[k] >= f.angle - opt_.step - 1e-9 && angles[k] <= band.hi + 1e-9) result_.candidates[band.candidate].off[k] = 1;
  }
  if (failed) {
    // A setting ruled out as matched by one the check took off may serve there after all: it is timed now and
    // takes part in the next choice.
    bool untimed = false;
    for (auto& c : result_.candidates) {
      if (c.ruled_out.rfind("matched by ", 0) != 0) continue;
      for (const auto& d : result_.candidates)
        if (c.ruled_out.rfind("matched by " + d.setting.label() + " with", 0) == 0 &&
            std::any_of(d.off.begin(), d.off.end(), [](char x) { return x != 0; })) {
          c.ruled_out.clear();
          untimed = true;
          break;
        }
    }
    // Each round takes at least one (setting, angle) off for good, so the rounds end; the bound is a guard.
    if (result_.rounds >= 500) {
      *error = "the fitted material missed the budget between the sampled angles after 500 rounds; sample more densely (--step, --grid)";
      return false;
    }
    phase_ = untimed && !opt_.cost_by_fetches ? Phase::Timing : Phase::Choose;
    cursor_ = 1;
    sub_ = 0;
    return true;
  }
  result_.fully_checked = opt_.full_check;
  phase_ = Phase::Done;
  return true;
}

// The full check samples what the fit did not: azimuths halfway between the fit's too, and a finer grid of rays.
std::vector<double> Fitter::verify_azimuths(bool full) const {
  std::vector<double> az = opt_.azimuths;
  if (!full) return az;
  std::sort(az.begin(), az.end());
  std::vector<double> out;
  for (size_t i = 0; i < az.size(); ++i) {
    out.push_back(az[i]);
    double next = i + 1 < az.size() ? az[i + 1] : az[0] + 360;
    if (az.size() > 1 && next - az[i] > 1e-6) out.push_back(0.5 * (az[i] + next));
  }
  return out;
}

int Fitter::verify_grid(bool full) const { return full ? std::min(128, opt_.grid + opt_.grid / 2) : opt_.grid; }

Graph Fitter::single() const {
  if (result_.single < 0) return material_;
  return with_setting(material_, stage_.stage, result_.candidates[result_.single].setting);
}

Graph Fitter::fitted() const {
  const auto& bands = result_.bands;
  if (bands.empty()) return material_;
  const auto& cands = result_.candidates;
  std::vector<Branch> branches;
  for (size_t b = 0; b < bands.size(); ++b) {
    Branch br;
    const Setting& s = cands[bands[b].candidate].setting;
    br.method = s.method;
    br.params = s.params;
    if (b + 1 < bands.size()) br.max_angle = bands[b].hi;
    branches.push_back(br);
  }
  return with_branches(material_, stage_.stage, std::move(branches));
}

std::string Fitter::report() const {
  const auto& cands = result_.candidates;
  const auto& angles = result_.angles;
  std::string r;
  char line[512];
  const char* unit = opt_.cost_by_fetches ? " fetches" : "x floor";
  bool screen = budget_in_pixels(opt_);
  std::snprintf(line, sizeof line, "Budget: p99 hit error <= %s, no hidden surface, all finite; view angles %g-%g deg every %g deg, %zu azimuths, %dx%d rays each.\n",
                screen ? (fmt("%g", opt_.budget_px) + " px at " + fmt("%g", opt_.texel_density) + " texels/px (" +
                          fmt("%.3g", budget_at(opt_, opt_.min_angle)) + "-" + fmt("%.3g", budget_at(opt_, opt_.max_angle)) + " texels)").c_str()
                       : (fmt("%g", opt_.budget) + " texels").c_str(),
                opt_.min_angle, opt_.max_angle, opt_.step, opt_.azimuths.size(), opt_.grid, opt_.grid);
  r += line;
  // Columns: bands of ten degrees.
  std::vector<std::pair<double, double>> cols;
  for (double a = opt_.min_angle; a < opt_.max_angle - 1e-9; a += 10) cols.push_back({a, std::min(a + 10, opt_.max_angle)});
  r += std::string("\nCandidates per angle band: cost (") + (opt_.cost_by_fetches ? "height fetches per pixel" : "x floor") +
       ") where every sampled angle of the band is within the budget\n"
       "(! where the check took it off for part of the band, ok where it was not timed: see Ruled out), else the worst\n"
       "p99 in texels, or (hidden) for hits on hidden surfaces; '-' where it was not measured (gave up); * the choice.\n\n";
  // The setting column fits the longest name: a setting is never cut short.
  int width = 46;
  for (const auto& c : cands) width = std::max(width, int(c.setting.label().size()));
  std::snprintf(line, sizeof line, "%-*s", width, "setting");
  r += line;
  for (auto [lo, hi] : cols) {
    std::snprintf(line, sizeof line, " %9s", (fmt("%g", lo) + "-" + fmt("%g", hi)).c_str());
    r += line;
  }
  r += "\n";
  for (size_t c = 0; c < cands.size(); ++c) {
    r += cands[c].setting.label() + std::string(width - cands[c].setting.label().size(), ' ');
    for (auto [lo, hi] : cols) {
      bool all_ok = true, any = false, hidden = false, off = false;
      double cost = 0, worst = 0;
      int n = 0;
      for (size_t k = 0; k < angles.size(); ++k) {
        if (angles[k] < lo - 1e-9 || angles[k] > hi + 1e-9) continue;
        if (!cands[c].measured[k]) {
          all_ok = false;
          continue;
        }
        any = true;
        all_ok &= cands[c].ok[k] != 0;
        off |= cands[c].off[k] != 0;
        hidden |= cands[c].at[k].missed() > 0 || cands[c].at[k].non_finite > 0;
        cost += cands[c].cost[k];
        worst = std::max(worst, cands[c].at[k].p99);
        ++n;
      }
      bool chosen = false;
      for (const auto& b : result_.bands)
        if (b.candidate == int(c) && b.lo < hi && b.hi > lo) chosen = true;
      std::string cell = !any                      ? "-"
                         : all_ok && cost > 0      ? fmt(opt_.cost_by_fetches ? "%.1f" : "%.2fx", cost / n) + (off ? "!" : "")
                         : all_ok                  ? "ok"
                         : hidden && worst <= budget_at(opt_, hi) ? "(hidden)"
                                                   : "(" + fmt("%.3g", worst) + ")";
      std::snprintf(line, sizeof line, " %8s%s", cell.c_str(), chosen ? "*" : " ");
      r += line;
    }
    r += "\n";
  }
  r += "\nChoice:\n";
  for (const auto& b : result_.bands) {
    std::snprintf(line, sizeof line, "  %5.1f - %5.1f deg: %-44s cost %.2f%s, worst p99 %.3f texels, %.1f fetches\n", b.lo,
                  b.hi, cands[b.candidate].setting.label().c_str(), b.cost, unit, b.worst_p99, b.fetches);
    r += line;
  }
  if (!result_.bands.empty()) {
    std::snprintf(line, sizeof line, "  mean cost over the range: %.2f%s (%zu branch%s, %.0f%% charged per extra branch)\n",
                  result_.cost, unit, result_.bands.size(), result_.bands.size() == 1 ? "" : "es", 100 * opt_.branch_overhead);
    r += line;
  }
  if (result_.single >= 0) {
    std::snprintf(line, sizeof line, "  the cheapest single setting over the whole range: %s, %.2f%s%s\n",
                  cands[result_.single].setting.label().c_str(), result_.single_cost, unit,
                  result_.bands.size() > 1 ? (" (the dispatch costs " + fmt("%.0f", 100 * result_.cost / result_.single_cost) + "% of it)").c_str() : "");
    r += line;
  } else if (!result_.bands.empty()) {
    r += "  no single setting meets the budget over the whole range\n";
  }
  if (!result_.checks.empty()) {
    double worst = 0, wa = 0, wz = 0;
    bool all = true;
    for (const auto& f : result_.checks) {
      all &= f.ok;
      if (f.p99 / f.budget > worst) worst = f.p99 / f.budget, wa = f.angle, wz = f.azimuth;
    }
    const bool full = result_.fully_checked;
    std::snprintf(line, sizeof line,
                  full ? "\nChecked: the fitted material traced at %zu angles between the sampled ones and 0.01 deg either side of each "
                         "threshold, %zu azimuths (the fit's and those halfway between), a finer grid of rays: %s; worst p99 %.0f%% of the "
                         "budget (%g deg, azimuth %g)%s\n"
                       : "\nChecked quickly: the fitted material traced at %zu angles halfway between the sampled ones and 0.01 deg either "
                         "side of each threshold, the fit's %zu azimuths and grid: %s; worst p99 %.0f%% of the budget (%g deg, azimuth "
                         "%g)%s. The full check (every degree, more azimuths, a finer grid) is still to run.\n",
                  result_.checks.size() / std::max<size_t>(1, verify_azimuths(full).size()), verify_azimuths(full).size(),
                  all ? "all within the budget" : "MISSES", 100 * worst, wa, wz,
                  result_.rounds > 1 ? (", after " + std::to_string(result_.rounds) + " rounds").c_str() : "");
    r += line;
  }
  std::string ruled;
  for (const auto& c : cands)
    if (!c.ruled_out.empty()) ruled += "  " + c.setting.label() + ": " + c.ruled_out + "\n";
  if (!ruled.empty()) r += "\nRuled out:\n" + ruled;
  return r;
}

}  // namespace relief::bench
