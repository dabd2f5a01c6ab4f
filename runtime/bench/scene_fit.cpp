#include "bench/scene_fit.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "gl/renderer.hpp"
#include <memory>

namespace relief::bench {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool measured(const ScenePixels& px, size_t i) { return traced(px, i); }

bool bad(MetricsTally::Kind k) {
  return k == MetricsTally::Kind::Hidden || k == MetricsTally::Kind::NoHit || k == MetricsTally::Kind::NonFinite;
}

// One candidate over the groups of pixels: per group, the worst camera's p99 in pixels, the rays that missed their
// surface or are not finite, the fetches and the cost summed, and the pixels.
struct GroupStats {
  std::vector<double> worst_p99, fetches, cost;
  std::vector<long> bad, pixels;
};

GroupStats group_stats(const SceneFitCandidate& c, const std::vector<SceneView>& views,
                       const std::vector<std::vector<int>>& group, int groups) {
  GroupStats s;
  s.worst_p99.assign(groups, 0.0);
  s.fetches.assign(groups, 0.0);
  s.cost.assign(groups, 0.0);
  s.bad.assign(groups, 0);
  s.pixels.assign(groups, 0);
  std::vector<std::vector<float>> errors(groups);
  for (size_t v = 0; v < views.size(); ++v) {
    for (auto& e : errors) e.clear();
    const SceneTrace& t = c.traces[v];
    // A fetch's cost: 1, or the view's time above the floor shared among its pixels by their fetches.
    double per_fetch = 1.0;
    if (v < c.above_floor.size()) {
      double fetches = 0;
      long n = 0;
      for (size_t i = 0; i < group[v].size(); ++i)
        if (group[v][i] >= 0) fetches += t.fetches[i], ++n;
      per_fetch = fetches > 0 ? std::max(0.0, c.above_floor[v]) * double(n) / fetches : 0.0;
    }
    for (size_t i = 0; i < group[v].size(); ++i) {
      int g = group[v][i];
      if (g < 0) continue;
      errors[g].push_back(t.error_px[i]);
      s.bad[g] += bad(t.kind[i]);
      s.fetches[g] += t.fetches[i];
      s.cost[g] += t.fetches[i] * per_fetch;
      ++s.pixels[g];
    }
    for (int g = 0; g < groups; ++g)
      if (!errors[g].empty()) s.worst_p99[g] = std::max(s.worst_p99[g], percentile(errors[g], 0.99));
  }
  return s;
}

bool usable(const SceneFitCandidate& c, size_t views) { return c.failed.empty() && c.traces.size() == views; }

std::string fmt(const char* f, double a) {
  char b[64];
  std::snprintf(b, sizeof b, f, a);
  return b;
}

// Why no band choice covers `samples` (angle groups of one set): the first group where no usable setting is within
// `budget`, and the one that came closest there (fewest bad rays, then the lowest worst p99).
std::string unreachable_reason(const std::vector<SceneFitCandidate>& cands, size_t views, const std::vector<GroupStats>& stats,
                               const std::vector<int>& samples, int bins, double bin, double budget) {
  auto ok = [&](size_t c, int k) { return usable(cands[c], views) && stats[c].bad[k] == 0 && stats[c].worst_p99[k] <= budget; };
  for (int k : samples) {
    bool any = false;
    for (size_t c = 0; c < cands.size(); ++c) any |= ok(c, k);
    if (any) continue;
    int closest = -1;
    for (size_t c = 0; c < cands.size(); ++c)
      if (usable(cands[c], views) &&
          (closest < 0 || std::make_pair(stats[c].bad[k], stats[c].worst_p99[k]) <
                              std::make_pair(stats[closest].bad[k], stats[closest].worst_p99[k])))
        closest = int(c);
    int a = k % bins;
    std::string why = "no setting keeps the pixels seen " + fmt("%g", a * bin) + "-" + fmt("%g", std::min(90.0, (a + 1) * bin)) +
                      " deg from the normal within " + fmt("%g", budget) + " px";
    if (closest >= 0)
      why += "; the closest, " + cands[closest].setting.label() + ", has p99 " + fmt("%.3g", stats[closest].worst_p99[k]) + " px there" +
             (stats[closest].bad[k] ? " and " + std::to_string(stats[closest].bad[k]) + " rays on hidden surfaces or not finite" : "");
    return why;
  }
  return "";
}

}  // namespace

std::optional<SceneChoice> choose_scene(const std::vector<SceneFitCandidate>& cands, const std::vector<SceneView>& views,
                                        const SceneFitOptions& o, int* single, double* single_cost_out, std::string* why) {
  const double bin = std::max(0.5, o.angle_bin);
  const int bins = int(std::ceil(90.0 / bin));
  long total = 0;
  for (const auto& v : views)
    for (size_t i = 0; i < v.px.covered_mask.size(); ++i) total += measured(v.px, i);
  if (single) *single = -1;
  if (single_cost_out) *single_cost_out = 0;
  if (total == 0) {
    if (why) *why = "no camera sees a pixel of the scene from above its surface";
    return std::nullopt;
  }
  if (std::none_of(cands.begin(), cands.end(), [&](const SceneFitCandidate& c) { return usable(c, views.size()); })) {
    if (why) *why = "no candidate setting could be traced here";
    return std::nullopt;
  }
  std::vector<double> thresholds = {0.0};
  for (double f : o.footprints)
    if (f > 0 && std::isfinite(f)) thresholds.push_back(f);
  std::optional<SceneChoice> best;
  std::string first_why;
  for (double F : thresholds) {
    // Group per pixel: its view angle's bin, offset by `bins` for the footprint branch's pixels; -1 not measured.
    const int groups = 2 * bins;
    std::vector<std::vector<int>> group(views.size());
    long minified_pixels = 0;
    for (size_t v = 0; v < views.size(); ++v) {
      const ScenePixels& px = views[v].px;
      group[v].assign(px.covered_mask.size(), -1);
      for (size_t i = 0; i < px.covered_mask.size(); ++i) {
        if (!measured(px, i)) continue;
        bool minified = F > 0 && px.footprint[i] >= F;
        group[v][i] = std::clamp(int(px.angle_deg[i] / bin), 0, bins - 1) + (minified ? bins : 0);
        minified_pixels += minified;
      }
    }
    if (F > 0 && minified_pixels == 0) continue;  // the same as no footprint branch
    std::vector<GroupStats> stats(cands.size());
    for (size_t c = 0; c < cands.size(); ++c)
      if (usable(cands[c], views.size())) stats[c] = group_stats(cands[c], views, group, groups);
    auto ok = [&](size_t c, int g) {
      return usable(cands[c], views.size()) && stats[c].bad[g] == 0 && stats[c].worst_p99[g] <= o.budget_px;
    };
    // The bands of one set of angle groups (the footprint branch's, from `first`, or the others'), each group weighted
    // by its share of every measured pixel. Empty bands when the set has no pixels; nullopt when no cover exists.
    auto bands_of = [&](int first, double* cost, long* pixels, int* single_c, double* single_cost) -> std::optional<std::vector<FitBand>> {
      std::vector<int> samples;
      std::vector<double> angles;
      *pixels = 0;
      *cost = 0;
      for (int k = 0; k < bins; ++k) {
        long n = 0;
        for (size_t c = 0; c < cands.size() && n == 0; ++c)
          if (usable(cands[c], views.size())) n = stats[c].pixels[first + k];
        if (n == 0) continue;
        samples.push_back(first + k);
        angles.push_back(std::min(90.0, (k + 0.5) * bin));
        *pixels += n;
      }
      if (samples.empty()) return std::vector<FitBand>{};
      std::vector<FitCandidate> fc(cands.size());
      const double K = double(samples.size());
      for (size_t c = 0; c < cands.size(); ++c) {
        size_t n = samples.size();
        fc[c].setting = cands[c].setting;
        fc[c].at.assign(n, Metrics{});
        fc[c].measured.assign(n, 1);
        fc[c].ok.assign(n, 0);
        fc[c].off.assign(n, 0);
        fc[c].cost.assign(n, 0.0);
        if (!usable(cands[c], views.size())) {
          fc[c].ruled_out = cands[c].failed.empty() ? "not traced" : cands[c].failed;
          continue;
        }
        for (size_t s = 0; s < n; ++s) {
          int k = samples[s];
          fc[c].at[s].p99 = stats[c].worst_p99[k];
          fc[c].at[s].fetches = stats[c].fetches[k] / double(std::max(1L, stats[c].pixels[k]));
          fc[c].ok[s] = ok(c, k);
          // The band choice minimises the mean of its samples' costs: each group's cost over every measured pixel,
          // times the samples, makes that mean the cost per pixel of the whole choice.
          fc[c].cost[s] = stats[c].cost[k] / double(total) * K + 1e-12;
        }
      }
      std::optional<BandChoice> bc = choose_bands(fc, angles, 0.0, 90.0, o.max_branches, o.branch_overhead);
      if (single_c && bc) *single_c = bc->single, *single_cost = bc->single_cost;
      if (!bc) {
        if (F == 0 && why && first_why.empty()) first_why = unreachable_reason(cands, views.size(), stats, samples, bins, bin, o.budget_px);
        return std::nullopt;
      }
      // The bands' own figures over their pixels (the band choice averages its samples).
      for (auto& b : bc->bands) {
        double f = 0, cost = 0, worst = 0;
        long n = 0;
        for (size_t s = 0; s < samples.size(); ++s)
          if (angles[s] >= b.lo && angles[s] < b.hi + 1e-9) {
            f += stats[b.candidate].fetches[samples[s]];
            cost += stats[b.candidate].cost[samples[s]];
            n += stats[b.candidate].pixels[samples[s]];
            worst = std::max(worst, stats[b.candidate].worst_p99[samples[s]]);
          }
        b.fetches = n > 0 ? f / double(n) : 0.0;
        b.cost = n > 0 ? cost / double(n) : 0.0;
        b.worst_p99 = worst;
      }
      *cost = bc->cost;
      return bc->bands;
    };
    SceneChoice choice;
    double minified_cost = 0, banded_cost = 0;
    int single_c = -1;
    double single_cost = 0;
    auto minified = bands_of(bins, &minified_cost, &choice.minified_pixels, nullptr, nullptr);
    auto banded = bands_of(0, &banded_cost, &choice.banded_pixels, F == 0 ? &single_c : nullptr, &single_cost);
    if (F == 0 && single_c >= 0) {
      if (single) *single = single_c;
      if (single_cost_out) *single_cost_out = single_cost;
    }
    if (!minified || !banded) continue;
    if (F > 0) {
      choice.min_texels = F;
      choice.minified_bands = *minified;
    }
    choice.bands = *banded;
    double cost = minified_cost + banded_cost;
    // The footprint test itself: one more compare per pixel, charged as a branch.
    if (F > 0 && !banded->empty()) cost *= 1.0 + o.branch_overhead;
    choice.cost = cost;
    if (!best || cost < best->cost - 1e-12) best = choice;
  }
  if (!best && why) *why = first_why.empty() ? "no choice of settings keeps every camera within the budget" : first_why;
  return best;
}

Graph scene_fitted(const Graph& material, const MaterialStage& stage, const SceneFitResult& r) {
  const SceneChoice& ch = r.choice;
  std::vector<Branch> branches;
  auto branch = [&](int c) {
    Branch b;
    b.method = r.candidates[c].setting.method;
    b.params = r.candidates[c].setting.params;
    return b;
  };
  for (size_t i = 0; i < ch.minified_bands.size(); ++i) {
    Branch b = branch(ch.minified_bands[i].candidate);
    b.min_texels = ch.min_texels;
    if (i + 1 < ch.minified_bands.size()) b.max_angle = ch.minified_bands[i].hi;
    branches.push_back(b);
  }
  for (size_t i = 0; i < ch.bands.size(); ++i) {
    Branch b = branch(ch.bands[i].candidate);
    if (i + 1 < ch.bands.size()) b.max_angle = ch.bands[i].hi;
    branches.push_back(b);
  }
  if (branches.empty()) return material;
  // Footprint branches alone serve every pixel: the last takes the rest.
  if (ch.bands.empty()) branches.back().min_texels = std::numeric_limits<double>::quiet_NaN();
  return with_branches(material, stage.stage, std::move(branches));
}

Graph scene_single(const Graph& material, const MaterialStage& stage, const SceneFitResult& r) {
  if (r.single < 0) return material;
  return with_setting(material, stage.stage, r.candidates[r.single].setting);
}

bool time_scene_render(gl::Renderer& r, const Graph& g, const std::string& name, const Scene& scene, const SceneCamera& camera,
                       int w, int h, int warmup, int frames, bool software, double* ms, std::string* error) {
  // Textures come through the loader (raw files on the GPU machine): they are read, not looked for.
  CodegenOptions no_check;
  no_check.check_textures = false;
  if (!r.set_material(g, name, error, no_check)) return false;
  gl::RenderOptions ro;
  ro.width = w;
  ro.height = h;
  ro.samples = 1;
  ro.scene = &scene;
  gl::use_scene_camera(ro, camera);
  return r.time_frames(ro, warmup, frames, software, ms, error);
}

namespace {
bool time_scene_frame(gl::Renderer& r, const Graph& g, const std::string& name, const SceneFitOptions& o, size_t view,
                      const ScenePixels& px, double* ms, std::string* error) {
  return time_scene_render(r, g, name, *o.scene, o.cameras[view], px.width, px.height, o.warmup, o.frames, o.software, ms, error);
}
}  // namespace

bool scene_view(const Scene& scene, const SceneCamera& camera, int w, int h, const MaterialStage& stage, const Image& height,
                SceneView* out, std::string* error) {
  // A file's aspect is only known to be positive: the height is kept to what a trace can hold.
  if (h <= 0) h = int(std::clamp(std::lround(w / double(camera.aspect.value_or(4.0f / 3.0f))), 1L, 8192L));
  const glm::vec2 ts = stage.sampler(height).texel_size();
  out->camera = camera.name;
  out->exact.clear();
  return scene_pixels(scene, camera, w, h, glm::vec2(1.0f / ts.x, 1.0f / ts.y), &out->px, error,
                      {glm::vec2(stage.uv_scale), glm::vec2(stage.uv_offset)});
}

SceneFitter::SceneFitter(const Graph& material, const MaterialStage& stage, const Image& height, gl::ImageLoader loader,
                         std::vector<SceneView> views, SceneFitOptions o)
    : material_(material), stage_(stage), height_(height), loader_(std::move(loader)), views_(std::move(views)),
      o_(std::move(o)), h_(stage_.sampler(height_)) {
  h_.image = &height_;
  settings_ = o_.settings.empty() ? fit_settings(o_.methods) : o_.settings;
}

SceneFitter::~SceneFitter() = default;

double SceneFitter::progress() const {
  // A step each: the candidates, the choice, the timed choices (before the choice, as many as it may make: one
  // per number of branches, with and without the footprint branches) and the check.
  if (phase_ == Phase::Done) return 1.0;
  const bool chosen = phase_ != Phase::Candidates;
  double tries = chosen ? double(tries_.size()) : o_.cost_by_time ? 2.0 * std::max(1, o_.max_branches) : 0.0;
  double total = double(settings_.size()) + 1.0 + tries + 1.0;
  double done = double(next_) + double(next_view_) / double(std::max<size_t>(1, views_.size())) + (chosen ? 1.0 : 0.0) +
                double(next_try_);
  return std::min(1.0, done / total);
}

std::string SceneFitter::status() const {
  switch (phase_) {
    case Phase::Candidates:
      if (next_ >= settings_.size()) return "choosing";
      return "tracing " + settings_[next_].label() + " (" + std::to_string(next_ + 1) + "/" + std::to_string(settings_.size()) +
             (views_.size() > 1 ? ", camera " + std::to_string(next_view_ + 1) + "/" + std::to_string(views_.size()) : std::string()) + ")";
    case Phase::Tries: return "timing choice " + std::to_string(next_try_ + 1) + "/" + std::to_string(tries_.size());
    case Phase::Check: return "checking the fitted material";
    case Phase::Done: return failed_ ? "failed" : "done";
  }
  return "";
}

bool SceneFitter::fail(const std::string& why, bool unreachable, std::string* error) {
  failed_ = true;
  unreachable_ = unreachable;
  phase_ = Phase::Done;
  if (error) *error = why;
  return false;
}

// One view of the current candidate (its shader built at the first), then, after the last view, its timed renders
// and its place among the candidates.
bool SceneFitter::step_candidate(std::string* error, const std::function<void(const std::string&)>& progress) {
  std::string err;
  if (next_view_ == 0) {
    cand_ = SceneFitCandidate{};
    cand_.setting = settings_[next_];
    tracer_ = std::make_unique<gl::Tracer>(loader_);
    Graph g = with_setting(stage_.graph, stage_.stage, cand_.setting);
    if (!tracer_->set_stage(g, stage_.stage, "relief fit --scene", &err, false, true)) cand_.failed = err;
  }
  if (cand_.failed.empty() && next_view_ < views_.size()) {
    SceneView& v = views_[next_view_];
    SceneTrace t;
    if (!trace_scene(*tracer_, stage_, h_, v.px, &t, &err, v.exact.empty() ? nullptr : &v.exact)) {
      cand_.failed = err;
      cand_.traces.clear();
    } else {
      if (v.exact.empty()) v.exact = std::move(t.exact);
      // What the choice reads per pixel: the error in pixels, the kind and the fetches.
      t.exact = {};
      t.error_texels = {};
      t.fetches.resize(t.kind.size());
      for (size_t i = 0; i < t.fetches.size(); ++i) t.fetches[i] = t.hits.pixels[4 * i + 3];
      t.hits = {};
      cand_.traces.push_back(std::move(t));
      if (++next_view_ < views_.size()) return true;
    }
  }
  tracer_.reset();
  if (o_.cost_by_time && cand_.failed.empty()) {
    // Its render of the scene through each camera, against the floor pass timed in the same run.
    if (!renderer_) {
      renderer_ = std::make_unique<gl::Renderer>(loader_);
      for (size_t v = 0; v < views_.size(); ++v) {
        double ms = 0;
        if (!time_scene_frame(*renderer_, floor_graph(), "floor", o_, v, views_[v].px, &ms, &err))
          return fail("timing the floor pass: " + err, false, error);
        floor_ms_.push_back(ms);
      }
    }
    Graph full = with_setting(material_, stage_.stage, cand_.setting);
    for (size_t v = 0; v < views_.size() && cand_.failed.empty(); ++v) {
      double ms = 0;
      if (!time_scene_frame(*renderer_, full, cand_.setting.label(), o_, v, views_[v].px, &ms, &err)) cand_.failed = err;
      else cand_.above_floor.push_back(floor_ms_[v] > 0 ? (ms - floor_ms_[v]) / floor_ms_[v] : 0.0);
    }
    if (!cand_.failed.empty()) cand_.traces.clear();
  }
  if (progress) {
    std::string line = "[" + std::to_string(next_ + 1) + "/" + std::to_string(settings_.size()) + "] " + cand_.setting.label();
    if (!cand_.failed.empty()) line += ": not traced (" + cand_.failed.substr(0, cand_.failed.find('\n')) + ")";
    for (size_t v = 0; v < cand_.traces.size(); ++v)
      line += "  " + views_[v].camera + " p99 " + fmt("%.3g", cand_.traces[v].metrics.p99_px) + " px" +
              (v < cand_.above_floor.size() ? " " + fmt("%.2f", 1.0 + cand_.above_floor[v]) + "x floor" : "");
    progress(line);
  }
  r_.candidates.push_back(std::move(cand_));
  cand_ = SceneFitCandidate{};
  next_view_ = 0;
  ++next_;
  return true;
}

bool SceneFitter::step(std::string* error, const std::function<void(const std::string&)>& progress) {
  if (phase_ == Phase::Done) return !failed_;
  if (o_.cost_by_time && (!o_.scene || o_.cameras.size() != views_.size()))
    return fail("a fit costed by time needs the scene and one camera per view", false, error);
  std::string err;
  if (phase_ == Phase::Candidates && next_ < settings_.size()) return step_candidate(error, progress);
  if (phase_ == Phase::Candidates) {
    std::string why;
    std::optional<SceneChoice> ch = choose_scene(r_.candidates, views_, o_, &r_.single, &r_.single_cost, &why);
    if (!ch) return fail(why, true, error);
    r_.choice = *ch;
    if (o_.cost_by_time) tries_ = timed_choices();
    phase_ = tries_.empty() ? Phase::Check : Phase::Tries;
    return true;
  }
  if (phase_ == Phase::Tries) {
    // The model adds up pixels; a device may not (a CPU rasteriser runs every branch its SIMD lanes need, a GPU every
    // branch a warp's threads take). So each choice of timed_choices() is rendered and timed through every camera, and
    // the fastest stays.
    const SceneChoice& c = tries_[next_try_];
    SceneFitResult tmp;
    tmp.candidates = r_.candidates;  // scene_fitted reads the settings
    tmp.choice = c;
    Graph g = scene_fitted(material_, stage_, tmp);
    double sum = 0;
    for (size_t v = 0; v < views_.size(); ++v) {
      double ms = 0;
      if (!time_scene_frame(*renderer_, g, "relief fit --scene (a choice)", o_, v, views_[v].px, &ms, &err))
        return fail("timing a choice: " + err, false, error);
      sum += floor_ms_[v] > 0 ? ms / floor_ms_[v] : 0.0;
    }
    double measured = sum / double(views_.size());
    r_.tried.push_back({c, measured});
    if (measured < best_try_) best_try_ = measured, r_.choice = c;
    if (++next_try_ == tries_.size()) phase_ = Phase::Check;
    return true;
  }
  // The check: the fitted material's own generated code (its dispatch, footprint condition included) at every camera.
  gl::Tracer check(loader_);
  Graph fitted = scene_fitted(stage_.graph, stage_, r_);
  if (!check.set_stage(fitted, stage_.stage, "relief fit --scene (fitted)", &err, false, true))
    return fail("the fitted material did not build: " + err, false, error);
  r_.check_passed = true;
  for (auto& v : views_) {
    SceneTrace t;
    if (!trace_scene(check, stage_, h_, v.px, &t, &err, &v.exact)) return fail(err, false, error);
    t.exact = {};
    r_.check_passed &= t.metrics.p99_px <= o_.budget_px && t.hidden == 0 && t.no_hit == 0 && t.non_finite == 0;
    r_.check.push_back(std::move(t));
  }
  phase_ = Phase::Done;
  return true;
}

// The choices the timed fit renders: at most 1, 2, ... branches per set of pixels, with and without the footprint
// branches, each once.
std::vector<SceneChoice> SceneFitter::timed_choices() const {
  std::vector<SceneChoice> tries;
  for (int b = 1; b <= std::max(1, o_.max_branches); ++b)
    for (bool footprint : {false, true}) {
      SceneFitOptions ob = o_;
      ob.max_branches = b;
      if (!footprint) ob.footprints.clear();
      auto c = choose_scene(r_.candidates, views_, ob, nullptr, nullptr, nullptr);
      if (!c) continue;
      auto same = [](const FitBand& p, const FitBand& q) { return p.candidate == q.candidate && p.hi == q.hi; };
      bool seen = false;
      for (const auto& t : tries)
        seen |= t.min_texels == c->min_texels && t.minified_bands.size() == c->minified_bands.size() &&
                t.bands.size() == c->bands.size() && std::equal(t.bands.begin(), t.bands.end(), c->bands.begin(), same) &&
                std::equal(t.minified_bands.begin(), t.minified_bands.end(), c->minified_bands.begin(), same);
      if (!seen) tries.push_back(*c);
    }
  return tries;
}

bool fit_scene(const Graph& material, const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader,
               std::vector<SceneView>& views, const SceneFitOptions& o, SceneFitResult* out, std::string* error,
               bool* unreachable, const std::function<void(const std::string&)>& progress) {
  SceneFitter f(material, stage, height, loader, std::move(views), o);
  bool ok = true;
  while (ok && !f.done()) ok = f.step(error, progress);
  if (unreachable) *unreachable = f.unreachable();
  views = f.views();
  if (ok || f.unreachable()) *out = f.result();
  return ok;
}

bool compare_on_scene(std::vector<SceneEntry>& entries, const std::vector<SceneView>& views, const SceneFitOptions& o,
                      const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader, std::string* error) {
  if (!o.scene || o.cameras.size() != views.size()) {
    if (error) *error = "the comparison needs the scene and one camera per view";
    return false;
  }
  gl::Renderer renderer(loader);
  std::string err;
  for (size_t v = 0; v < views.size(); ++v) {
    // Timed in rounds, each the floor pass then every entry, the entries' order rotated from round to round; each
    // keeps its best round, and so does the floor. One pass in a fixed order on a fresh renderer let the first camera's
    // floor and first entry pay for the device settling (on an H100 the same material timed 1.75x slower first than
    // second, and the floor was slow too).
    double floor_ms = 0;
    std::vector<double> best(entries.size(), 0.0);
    for (int round = 0; round < kCompareRounds; ++round) {
      double ms = 0;
      if (!time_scene_frame(renderer, floor_graph(), "floor", o, v, views[v].px, &ms, &err)) {
        if (error) *error = "timing the floor pass: " + err;
        return false;
      }
      if (round == 0 || ms < floor_ms) floor_ms = ms;
      for (size_t i = 0; i < entries.size(); ++i) {
        size_t k = (i + size_t(round)) % entries.size();
        if (!time_scene_frame(renderer, entries[k].graph, entries[k].name, o, v, views[v].px, &ms, &err)) {
          if (error) *error = "timing " + entries[k].name + ": " + err;
          return false;
        }
        if (round == 0 || ms < best[k]) best[k] = ms;
      }
    }
    for (size_t k = 0; k < entries.size(); ++k) {
      SceneEntry& e = entries[k];
      e.cost.push_back(floor_ms > 0 ? best[k] / floor_ms : 0.0);
      MaterialStage probe;
      gl::Tracer tracer(loader);
      SceneTrace t;
      if (find_material_stage(e.graph, stage.stage, &probe, &err) && tracer.set_stage(probe.graph, probe.stage, e.name, &err, false, true) &&
          trace_scene(tracer, probe, probe.sampler(height), views[v].px, &t, &err, views[v].exact.empty() ? nullptr : &views[v].exact)) {
        e.p99_px.push_back(t.metrics.p99_px);
        e.missed.push_back(t.hidden + t.no_hit + t.non_finite);
      } else {
        e.p99_px.push_back(NAN);
        e.missed.push_back(-1);
      }
    }
  }
  return true;
}

std::string comparison_report(const std::vector<SceneEntry>& entries, const std::vector<SceneView>& views) {
  std::string s = "| material |";
  for (const auto& v : views) s += " " + v.camera + ": x floor | p99 px |";
  s += "\n|---|";
  for (size_t v = 0; v < views.size(); ++v) s += "---|---|";
  s += "\n";
  for (const auto& e : entries) {
    s += "| " + e.name + " |";
    for (size_t v = 0; v < views.size() && v < e.cost.size(); ++v)
      s += " " + fmt("%.2f", e.cost[v]) + " | " + fmt("%.3g", e.p99_px[v]) +
           (e.missed[v] > 0 ? " (" + std::to_string(e.missed[v]) + " missed)" : e.missed[v] < 0 ? " (not traced)" : "") + " |";
    s += "\n";
  }
  for (size_t k = 1; k < entries.size(); ++k) {
    double ratio = 0;
    for (size_t v = 0; v < views.size(); ++v) ratio += entries[0].cost[v] / std::max(1e-9, entries[k].cost[v]);
    s += "\n" + entries[0].name + " / " + entries[k].name + ": " + fmt("%.2f", ratio / double(views.size())) + "x (the mean over the cameras)";
  }
  return s + "\n";
}

bool angle_only_fit(const Graph& material, const MaterialStage& stage, const Image& height, const gl::ImageLoader& loader,
                    FitOptions o, const std::vector<SceneView>& views, double budget_px, Graph* out, std::string* error) {
  double widest = 0;
  for (const auto& v : views)
    for (size_t i = 0; i < v.px.angle_deg.size(); ++i)
      if (measured(v.px, i)) widest = std::max(widest, double(v.px.angle_deg[i]));
  o.min_angle = 0;
  o.max_angle = std::clamp(std::ceil(widest), 1.0, 89.0);
  o.budget_px = budget_px;
  o.texel_density = 1;
  Fitter fit(material, stage, height, loader, o);
  while (!fit.done())
    if (!fit.step(error)) return false;
  *out = fit.fitted();
  return true;
}

std::string scene_fit_report(const SceneFitResult& r, const std::vector<SceneView>& views, const SceneFitOptions& o) {
  std::string s;
  char line[512];
  long total = 0;
  for (const auto& v : views)
    for (size_t i = 0; i < v.px.covered_mask.size(); ++i) total += measured(v.px, i);
  std::snprintf(line, sizeof line, "Budget: p99 hit error <= %g px at every camera, no hidden surface, all finite; %zu camera(s), %ld pixels seen from above.\n",
                o.budget_px, views.size(), total);
  s += line;
  s += "\nCandidates: p99 error in pixels and height fetches per pixel, per camera, each setting alone on the whole scene.\n";
  int width = 40;
  for (const auto& c : r.candidates) width = std::max(width, int(c.setting.label().size()));
  std::snprintf(line, sizeof line, "%-*s", width, "setting");
  s += line;
  for (const auto& v : views) {
    std::snprintf(line, sizeof line, " %22s", (v.camera.substr(0, 14) + " p99/fetch").c_str());
    s += line;
  }
  s += "\n";
  for (const auto& c : r.candidates) {
    std::snprintf(line, sizeof line, "%-*s", width, c.setting.label().c_str());
    s += line;
    if (!c.failed.empty()) {
      s += "  not traced: " + c.failed.substr(0, c.failed.find('\n')) + "\n";
      continue;
    }
    for (const auto& t : c.traces) {
      std::string cell = fmt("%.3g", t.metrics.p99_px) + (t.hidden + t.no_hit + t.non_finite ? "!" : "") + " / " + fmt("%.1f", t.metrics.fetches);
      std::snprintf(line, sizeof line, " %22s", cell.c_str());
      s += line;
    }
    s += "\n";
  }
  s += "(! where some ray landed on a hidden surface, ran to the floor past one, or was not finite)\n\nChoice:\n";
  const SceneChoice& ch = r.choice;
  for (size_t i = 0; i < ch.minified_bands.size(); ++i) {
    const FitBand& b = ch.minified_bands[i];
    std::snprintf(line, sizeof line, "  pixels of %g texels or more, %g-%g deg: %s, p99 %.3g px at the worst camera, %.1f fetches per pixel\n",
                  ch.min_texels, b.lo, i + 1 < ch.minified_bands.size() ? b.hi : 90.0, r.candidates[b.candidate].setting.label().c_str(),
                  b.worst_p99, b.fetches);
    s += line;
  }
  if (!ch.minified_bands.empty()) {
    std::snprintf(line, sizeof line, "  (%ld pixels, %.1f%%, take the footprint branches)\n", ch.minified_pixels,
                  100.0 * ch.minified_pixels / std::max(1L, total));
    s += line;
  }
  for (size_t i = 0; i < ch.bands.size(); ++i) {
    const FitBand& b = ch.bands[i];
    std::snprintf(line, sizeof line, "  %s%g-%g deg: %s, p99 %.3g px at the worst camera, %.1f fetches per pixel\n",
                  ch.minified_bands.empty() ? "" : "other pixels, ", b.lo, i + 1 < ch.bands.size() ? b.hi : 90.0,
                  r.candidates[b.candidate].setting.label().c_str(), b.worst_p99, b.fetches);
    s += line;
  }
  const char* unit = o.cost_by_time ? "x floor above the floor pass, modelled from each setting's timed render" : "height fetches per pixel";
  std::snprintf(line, sizeof line, "  cost: %.3g %s (branch overhead included)", ch.cost, unit);
  s += line;
  if (r.single >= 0) {
    std::snprintf(line, sizeof line, "; the cheapest single setting within the budget, %s: %.3g\n",
                  r.candidates[r.single].setting.label().c_str(), r.single_cost);
    s += line;
  } else {
    s += "; no single setting is within the budget at every pixel\n";
  }
  if (!r.tried.empty()) {
    s += "\nThe choices rendered and timed (x floor, the mean over the cameras; * the fastest, kept):\n";
    auto bands = [&](const std::vector<FitBand>& bs) {
      std::string out;
      for (size_t i = 0; i < bs.size(); ++i)
        out += (i ? ", " : "") + r.candidates[bs[i].candidate].setting.label() + (i + 1 < bs.size() ? " to " + fmt("%g", bs[i].hi) + " deg" : "");
      return out;
    };
    for (const auto& [c, cost] : r.tried) {
      std::string what = c.minified_bands.empty() ? bands(c.bands)
                                                  : ">= " + fmt("%g", c.min_texels) + " texels/px: " + bands(c.minified_bands) +
                                                        (c.bands.empty() ? "" : "; others: " + bands(c.bands));
      bool kept = c.min_texels == ch.min_texels && c.bands.size() == ch.bands.size() && c.minified_bands.size() == ch.minified_bands.size() &&
                  std::abs(c.cost - ch.cost) < 1e-12;
      std::snprintf(line, sizeof line, "  %s %7.2fx  (modelled %.3g)  %s\n", kept ? "*" : " ", cost, c.cost, what.c_str());
      s += line;
    }
  }
  s += "\nCheck (the fitted material traced as generated):\n";
  for (size_t v = 0; v < r.check.size(); ++v) {
    const SceneTrace& t = r.check[v];
    std::snprintf(line, sizeof line, "  %s: p99 %.4f px, max %.3f px, hidden surface %ld, no hit %ld, non-finite %ld, %.2f fetches per pixel\n",
                  views[v].camera.c_str(), t.metrics.p99_px, t.metrics.max_px, t.hidden, t.no_hit, t.non_finite, t.metrics.fetches);
    s += line;
  }
  s += r.check_passed ? "  within the budget at every camera\n" : "  NOT within the budget at some camera\n";
  return s;
}

}  // namespace relief::bench
