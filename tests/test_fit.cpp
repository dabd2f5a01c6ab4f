// relief fit and the per-pixel dispatch: the choice on small synthetic maps whose answer is known, the
// unreachable budget, the seams of a fitted dispatch traced densely against the exact ground truth, that a
// dispatch generates only its branches, and the branches' rules in material files.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "bench/fit.hpp"
#include "core/codegen/codegen.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/model/material_io.hpp"
#include "core/model/validate.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"

namespace relief {
namespace {

// The band choice on its own, without GL: hand-made candidates with known costs and usable angles.
bench::FitCandidate band_candidate(const std::string& method, double cost, std::vector<char> ok) {
  bench::FitCandidate c;
  c.setting.method = method;
  size_t k = ok.size();
  c.at.assign(k, bench::Metrics{});
  c.measured.assign(k, 1);
  c.ok = std::move(ok);
  c.off.assign(k, 0);
  c.cost.assign(k, cost);
  return c;
}

// The exit-6 message names the real reason at the worst angle, without GL: hand-made measurements.
TEST(FitBands, UnreachableNamesTheRealReasonTheAngleAndTheClosestSetting) {
  std::vector<double> angles = {0, 20, 40};
  bench::FitOptions o;
  o.min_angle = 0;
  o.max_angle = 40;
  o.budget = 0.5;
  auto cand = [&](const std::string& method, std::vector<char> ok) {
    bench::FitCandidate c = band_candidate(method, 1.0, ok);
    for (size_t k = 0; k < ok.size(); ++k) c.at[k].p99 = ok[k] ? 0.1 : 2.0;
    return c;
  };
  // Every setting lands rays on hidden surfaces at 40 deg, though their p99 is small.
  std::vector<bench::FitCandidate> hidden = {cand("pom", {1, 1, 0}), cand("relief", {1, 1, 0})};
  hidden[0].at[2] = {};
  hidden[0].at[2].p99 = 0.001;
  hidden[0].at[2].wrong_surface = 0.004;
  hidden[1].at[2].p99 = 0.002;
  hidden[1].at[2].wrong_surface = 0.001;
  auto m = bench::explain_unreachable(hidden, angles, o, false, {});
  ASSERT_TRUE(m);
  EXPECT_NE(m->find("every setting lands rays on hidden surfaces at 40 deg; the fewest: relief (0.10% hidden"), std::string::npos) << *m;
  EXPECT_EQ(m->find("raise --budget"), std::string::npos) << *m;  // a larger budget would not help

  // Within reach but over the budget: the budget is the reason, with the closest setting.
  std::vector<bench::FitCandidate> over = {cand("pom", {1, 1, 0}), cand("relief", {1, 1, 0})};
  over[1].at[2].p99 = 0.9;
  m = bench::explain_unreachable(over, angles, o, false, {});
  ASSERT_TRUE(m);
  EXPECT_NE(m->find("no stage or setting meets the budget (p99 <= 0.5 texels"), std::string::npos) << *m;
  EXPECT_NE(m->find("at 40 deg; the closest without hidden surfaces there is relief with p99 0.9 texels"), std::string::npos) << *m;
  EXPECT_NE(m->find("raise --budget"), std::string::npos) << *m;

  // After the check of a fitted material took settings off: what the check found, and where.
  std::vector<bench::FitCandidate> checked = {cand("pom", {1, 1, 1})};
  checked[0].at[2].p99 = 0.0009;
  checked[0].off[2] = 1;
  bench::FitVerification miss;
  miss.angle = 35.5;
  miss.azimuth = 45;
  miss.p99 = 0.0009;
  miss.budget = 0.5;
  miss.wrong_surface = 0.003;
  miss.setting = "pom min_steps=256 max_steps=256";
  m = bench::explain_unreachable(checked, angles, o, true, {miss});
  ASSERT_TRUE(m);
  EXPECT_NE(m->find("no setting is left at 40 deg: the check of the fitted material between the sampled angles found hidden "
                    "surfaces (0.30% of rays) with pom min_steps=256 max_steps=256 at 35.5 deg, azimuth 45"),
            std::string::npos)
      << *m;

  // Every angle served: nothing to explain.
  EXPECT_FALSE(bench::explain_unreachable({cand("pom", {1, 1, 1})}, angles, o, false, {}));
}

TEST(FitBands, ASettingReadsAsReliefFitWritesIt) {
  // The inspector shows a dispatch's branches this way: ints as ints, enums by name (issue 26, item 19).
  bench::Setting s{"pom", {{"max_steps", Value::i(32)}, {"min_steps", Value::i(8)}}};
  EXPECT_EQ(s.label(), "pom max_steps=32 min_steps=8");
  bench::Setting r{"relaxed_cone", {{"refine", Value::e("binary")}, {"refine_steps", Value::i(6)}}};
  EXPECT_EQ(r.label(), "relaxed_cone refine=binary refine_steps=6");
}

TEST(FitBands, TheDynamicProgramPicksTheCheapestCoverWithoutGl) {
  std::vector<double> angles = {0, 10, 20, 30, 40, 50};
  std::vector<bench::FitCandidate> cands = {
      band_candidate("cheap_low", 1.0, {1, 1, 1, 0, 0, 0}),  // fine near the normal only
      band_candidate("everywhere", 3.0, {1, 1, 1, 1, 1, 1}),
      band_candidate("mid_high", 2.0, {0, 0, 0, 1, 1, 1}),
  };
  auto one = bench::choose_bands(cands, angles, 0, 55, 1, 0.02);
  ASSERT_TRUE(one);
  ASSERT_EQ(one->bands.size(), 1u);
  EXPECT_EQ(one->bands[0].candidate, 1);
  EXPECT_DOUBLE_EQ(one->cost, 3.0);
  EXPECT_EQ(one->single, 1);
  EXPECT_DOUBLE_EQ(one->single_cost, 3.0);

  auto two = bench::choose_bands(cands, angles, 0, 55, 3, 0.02);
  ASSERT_TRUE(two);
  ASSERT_EQ(two->bands.size(), 2u);
  EXPECT_EQ(two->bands[0].candidate, 0);
  EXPECT_EQ(two->bands[1].candidate, 2);
  EXPECT_DOUBLE_EQ(two->bands[0].lo, 0);
  EXPECT_DOUBLE_EQ(two->bands[0].hi, 25);  // halfway between the last sample of one band and the first of the next
  EXPECT_DOUBLE_EQ(two->bands[1].lo, 25);
  EXPECT_DOUBLE_EQ(two->bands[1].hi, 55);
  EXPECT_DOUBLE_EQ(two->cost, (3 * 1.0 + 3 * 2.0) / 6 * 1.02);  // one extra band's overhead
  EXPECT_EQ(two->single, 1);

  // An overhead above the saving keeps one band.
  auto dear = bench::choose_bands(cands, angles, 0, 55, 3, 1.5);
  ASSERT_TRUE(dear);
  EXPECT_EQ(dear->bands.size(), 1u);

  // A candidate not timed (cost 0), taken off or ruled out is never chosen; no cover at all gives nullopt.
  cands[1].off[4] = 1;
  auto gap = bench::choose_bands(cands, angles, 0, 55, 1, 0.02);
  EXPECT_FALSE(gap);
  cands[2].ruled_out = "did not build";
  EXPECT_FALSE(bench::choose_bands(cands, angles, 0, 55, 3, 0.02));
}

// A square block of height 1 on a floor of 0 (sharp walls), or a flat surface at `level`.
Image block_map(int n) {
  Image img(n, n, 1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) img.at(x, y, 0) = (x >= n / 4 && x < 3 * n / 4 && y >= n / 4 && y < 3 * n / 4) ? 1.0f : 0.0f;
  return img;
}
Image flat_map(int n, float level) {
  Image img(n, n, 1);
  for (auto& p : img.pixels) p = level;
  return img;
}

// texture -> height -> stage -> normal from height -> shade -> output, the texture read from memory.
Graph material(const std::string& stage, double depth) {
  test::Builder b;
  int tex = b.node("texture", {{"file", Value::tex("mem-map")}});
  int h = b.node("height");
  int st = b.node(stage, {{"depth", Value::f(depth)}});
  int nm = b.node("normal_from_height", {{"depth", Value::f(depth)}});
  int shade = b.node("shade");
  int out = b.node("output");
  b.link(tex, "tex", h, "map").link(h, "field", st, "field").link(h, "field", nm, "field").link(st, "uv", nm, "uv");
  b.link(nm, "normal", shade, "normal").link(shade, "color", out, "color");
  return b.g;
}

gl::ImageLoader loader_of(const Image& img) {
  return [img](const std::filesystem::path&, std::string*) -> std::optional<Image> { return img; };
}

bench::FitOptions small_options() {
  bench::FitOptions o;
  o.grid = 16;
  o.azimuths = {0, 90, 180, 270};
  o.cost_by_fetches = true;  // deterministic: the test asserts the choice
  o.step = 5;
  return o;
}

struct FitRun {
  std::unique_ptr<bench::Fitter> fit;
  bool ok = false;
  std::string error;
};
FitRun run_fit(const Graph& g, const Image& map, const bench::FitOptions& o) {
  FitRun r;
  bench::MaterialStage ms;
  if (!bench::find_material_stage(g, -1, &ms, &r.error)) return r;
  r.fit = std::make_unique<bench::Fitter>(g, ms, map, loader_of(map), o);
  double last = 0;
  while (!r.fit->done()) {
    if (!r.fit->step(&r.error)) return r;
    EXPECT_GE(r.fit->progress(), last);  // progress only grows
    last = r.fit->progress();
  }
  EXPECT_DOUBLE_EQ(r.fit->progress(), 1.0);
  r.ok = true;
  return r;
}

class Fit : public test::GLTest {};

TEST_F(Fit, FlatSurfaceIsExactForEveryStageAndTakesTheFewestFetches) {
  // Seen anywhere, a flat surface at the top is hit where the ray enters: every stage is exact at every angle,
  // so the fit keeps one stage (a dispatch would only add compares), the one with the fewest fetches.
  Image map = flat_map(16, 1.0f);
  bench::FitOptions o = small_options();
  o.min_angle = 0;
  o.max_angle = 60;
  o.budget = 0.05;
  o.step = 20;
  FitRun r = run_fit(material("pom", 0.05), map, o);
  ASSERT_TRUE(r.ok) << r.error;
  const auto& res = r.fit->result();
  for (const auto& c : res.candidates) {
    if (!c.ruled_out.empty() && c.ruled_out.rfind("did not build", 0) == 0) ADD_FAILURE() << c.setting.label() << ": " << c.ruled_out;
    for (size_t k = 0; k < res.angles.size(); ++k) {
      ASSERT_TRUE(c.measured[k]) << c.setting.label() << " at " << res.angles[k] << " deg";
      EXPECT_LE(c.at[k].p99, o.budget) << c.setting.label() << " at " << res.angles[k] << " deg";
      EXPECT_EQ(c.at[k].missed(), 0.0) << c.setting.label() << " at " << res.angles[k] << " deg";
    }
  }
  ASSERT_EQ(res.bands.size(), 1u);
  const auto& chosen = res.candidates[res.bands[0].candidate];
  auto mean_fetches = [&](const bench::FitCandidate& c) {
    double s = 0;
    for (const auto& m : c.at) s += m.fetches;
    return s / double(c.at.size());
  };
  for (const auto& c : res.candidates) EXPECT_LE(mean_fetches(chosen), mean_fetches(c) + 1e-9) << c.setting.label();
  Graph fitted = r.fit->fitted();
  const Node* st = fitted.find(3);
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->type, chosen.setting.method);
  EXPECT_TRUE(st->branches.empty());
  EXPECT_DOUBLE_EQ(fitted.param(*st, "depth")->num[0], 0.05);  // the surface is not the fit's to change
}

// Sharp walls: at a head-on view the hit is the entry point for every stage, so a few POM steps are exact
// there; at grazing views POM misses wall corners that the exact stage finds. The fit therefore dispatches:
// POM where the view is steep, the exact stage where it grazes. The exact stage is `cone`: `pyramidal` now
// takes about one fetch head-on (its walk starts at the level the ray's span needs and gathers a patch's four
// corners at once), so by fetches it is the cheapest everywhere on this map and the fit rightly takes it alone.
struct BlockFit {
  Image map = block_map(32);
  Graph g = material("pom", 0.1);
  bench::FitOptions o = [] {
    bench::FitOptions o = small_options();
    o.methods = {"pom", "cone"};
    o.min_angle = 0;
    o.max_angle = 70;
    o.budget = 0.1;
    return o;
  }();
};

// The editor's first pass: a quick check, then the full check as a second step; both move the bar with the clock,
// and the estimate the fit gives once every candidate was measured at the first angles is right within a factor 2
// below and 4 above (see below).
TEST_F(Fit, AQuickCheckThenTheFullCheckAndAnEstimate) {
  BlockFit b;
  // Stages of one setting each, so that what the fit times is what it measures (a ladder of steps is mostly ruled
  // out as matched at the end of the error phase, which the estimate does not foresee on a map this small).
  b.o.methods = {"cone", "relaxed_cone"};
  b.o.full_check = false;
  b.o.cost_by_fetches = false;  // timed: the estimate covers the cost frames too
  b.o.timing = bench::quick_options();
  b.o.timing.warmup = 1;
  b.o.timing.frames = 2;
  b.o.timing.software = true;  // glFinish and a clock, on any device
  bench::MaterialStage ms;
  std::string err;
  ASSERT_TRUE(bench::find_material_stage(b.g, -1, &ms, &err)) << err;
  bench::Fitter fit(b.g, ms, b.map, loader_of(b.map), b.o);
  double estimate = -1, last = 0;
  EXPECT_FALSE(fit.check_fully());  // nothing to check before the fit
  while (!fit.done()) {
    ASSERT_TRUE(fit.step(&err)) << err;
    EXPECT_GE(fit.progress(), last);
    if (!fit.done()) {
      EXPECT_LT(fit.progress(), 1.0);
    }
    last = fit.progress();
    EXPECT_GE(fit.remaining_s(), 0.0);
    if (estimate < 0 && fit.estimate_ready()) estimate = fit.elapsed_s() + fit.remaining_s();
  }
  EXPECT_DOUBLE_EQ(fit.progress(), 1.0);
  EXPECT_EQ(fit.remaining_s(), 0.0);
  ASSERT_GT(estimate, 0.0) << "the fit never had an estimate";
  double took = fit.elapsed_s();
  std::printf("first pass: estimated %.2f s, took %.2f s\n", estimate, took);
  EXPECT_GE(estimate, took / 2) << fit.report();
  // On this tiny map the estimate runs long: the cost frames are predicted from the trace's time per ray, and here
  // the first measurements are a few milliseconds each. Measured on the 2-core CI machine, 2026-12-23, the same
  // before and after that day's change: 1.2-2.2x quiet, up to 3.0x under the suite's load. Hence 4, not 2.
  EXPECT_LE(estimate, took * 4) << fit.report();
  EXPECT_FALSE(fit.result().fully_checked);
  EXPECT_NE(fit.report().find("Checked quickly"), std::string::npos) << fit.report();
  // The quick check traced halfway between the sampled angles at the fit's own azimuths.
  for (const auto& c : fit.result().checks)
    EXPECT_NE(std::find(b.o.azimuths.begin(), b.o.azimuths.end(), c.azimuth), b.o.azimuths.end()) << c.azimuth;

  double full_estimate = fit.full_check_estimate_s();
  EXPECT_GT(full_estimate, 0.0);
  ASSERT_TRUE(fit.check_fully());
  EXPECT_FALSE(fit.done());
  EXPECT_LT(fit.progress(), 0.5);  // the second step's own bar starts again
  double start = fit.elapsed_s();
  last = 0;
  while (!fit.done()) {
    ASSERT_TRUE(fit.step(&err)) << err;
    EXPECT_GE(fit.progress(), last);
    last = fit.progress();
  }
  std::printf("full check: estimated %.2f s, took %.2f s in %d rounds\n", full_estimate, fit.elapsed_s() - start, fit.result().rounds);
  EXPECT_TRUE(fit.result().fully_checked);
  EXPECT_NE(fit.report().find("\nChecked: the fitted material"), std::string::npos) << fit.report();
  bool halfway_azimuth = false;
  for (const auto& c : fit.result().checks) halfway_azimuth |= std::fmod(c.azimuth, 90.0) != 0;
  EXPECT_TRUE(halfway_azimuth) << "the full check traced no azimuth between the fit's";
  for (const auto& c : fit.result().checks) EXPECT_TRUE(c.ok) << c.angle << " deg, azimuth " << c.azimuth;
  EXPECT_FALSE(fit.check_fully());  // done: nothing more to check
}

TEST_F(Fit, SharpWallsGetPomHeadOnAndTheExactStageAtGrazingViews) {
  BlockFit b;
  FitRun r = run_fit(b.g, b.map, b.o);
  ASSERT_TRUE(r.ok) << r.error;
  const auto& res = r.fit->result();
  ASSERT_GE(res.bands.size(), 2u) << r.fit->report();
  EXPECT_EQ(res.candidates[res.bands.front().candidate].setting.method, "pom") << r.fit->report();
  EXPECT_EQ(res.candidates[res.bands.back().candidate].setting.method, "cone") << r.fit->report();
  EXPECT_DOUBLE_EQ(res.bands.front().lo, 0.0);
  EXPECT_DOUBLE_EQ(res.bands.back().hi, 70.0);
  for (size_t i = 1; i < res.bands.size(); ++i) EXPECT_DOUBLE_EQ(res.bands[i].lo, res.bands[i - 1].hi);
  EXPECT_LT(res.cost, res.single_cost) << "the dispatch should be cheaper than the one stage that covers the range";
  for (const auto& c : res.checks) EXPECT_TRUE(c.ok) << c.angle << " deg, azimuth " << c.azimuth << ": p99 " << c.p99;
  Graph fitted = r.fit->fitted();
  const Node* st = fitted.find(3);
  ASSERT_NE(st, nullptr);
  EXPECT_EQ(st->type, "dispatch");
  ASSERT_EQ(st->branches.size(), res.bands.size());
  EXPECT_FALSE(std::isfinite(st->branches.back().max_angle));
  ValidateOptions vo;
  vo.check_textures = false;  // the map lives in memory
  for (const auto& d : validate(fitted, "fitted", vo)) ADD_FAILURE() << format(d);

  // One band only: the exact stage is the one setting that covers the range.
  b.o.max_branches = 1;
  FitRun one = run_fit(b.g, b.map, b.o);
  ASSERT_TRUE(one.ok) << one.error;
  ASSERT_EQ(one.fit->result().bands.size(), 1u);
  EXPECT_EQ(one.fit->result().candidates[one.fit->result().bands[0].candidate].setting.method, "cone");
  EXPECT_EQ(one.fit->fitted().find(3)->type, "cone");
}

TEST_F(Fit, FittedDispatchStaysWithinTheBudgetAcrossItsSeams) {
  // Independently of the fit's own check: the fitted material traced at every degree and a quarter degree
  // either side of each threshold, against the exact ground truth.
  BlockFit b;
  FitRun r = run_fit(b.g, b.map, b.o);
  ASSERT_TRUE(r.ok) << r.error;
  Graph fitted = r.fit->fitted();
  bench::MaterialStage ms;
  std::string err;
  ASSERT_TRUE(bench::find_material_stage(fitted, 3, &ms, &err)) << err;
  gl::Tracer tracer(loader_of(b.map));
  ASSERT_TRUE(tracer.set_stage(ms.graph, ms.stage, "fitted", &err, false)) << err;
  HeightSampler h = ms.sampler(b.map);
  std::vector<double> angles;
  for (double a = 0; a <= 70; a += 1) angles.push_back(a);
  const auto& bands = r.fit->result().bands;
  for (size_t i = 0; i + 1 < bands.size(); ++i) {
    angles.push_back(bands[i].hi - 0.25);
    angles.push_back(bands[i].hi + 0.25);
  }
  int grid = 24;
  for (double a : angles)
    for (double az : {0.0, 90.0, 180.0, 270.0}) {
      bench::Measurement m;
      ASSERT_TRUE(bench::measure(tracer, ms, h, grid, view_vector(a, az), &m, &err)) << err;
      EXPECT_LE(m.metrics.p99, b.o.budget) << a << " deg, azimuth " << az;
      EXPECT_EQ(m.metrics.missed(), 0.0) << a << " deg, azimuth " << az;
      EXPECT_EQ(m.metrics.non_finite, 0.0) << a << " deg, azimuth " << az;
    }
}

TEST_F(Fit, AStageWithAnExtraInputIsReplacedCleanly) {
  // A slope stage fed a normal map: the other stages have no such input, so the fit drops that link (and only
  // that) in the candidates and in the fitted material.
  Image map = block_map(32);
  Graph g = material("parallax_slope", 0.05);
  test::Builder b;
  b.g = g;
  int nm = b.node("texture", {{"file", Value::tex("mem-normals")}});
  b.link(nm, "tex", 3, "normal_map");
  bench::FitOptions o = small_options();
  o.methods = {"pom", "pyramidal"};
  o.max_angle = 40;
  o.step = 20;
  FitRun r = run_fit(b.g, map, o);
  ASSERT_TRUE(r.ok) << r.error;
  for (const auto& c : r.fit->result().candidates) EXPECT_EQ(c.ruled_out.find("did not build"), std::string::npos) << c.ruled_out;
  Graph fitted = r.fit->fitted();
  EXPECT_EQ(fitted.link_into({3, "normal_map"}), nullptr);
  EXPECT_NE(fitted.link_into({3, "field"}), nullptr);
  EXPECT_NE(fitted.find(nm), nullptr);
  ValidateOptions vo;
  vo.check_textures = false;
  for (const auto& d : validate(fitted, "fitted", vo))
    if (d.severity == Diagnostic::Severity::Error) ADD_FAILURE() << format(d);
}

TEST_F(Fit, UnreachableBudgetNamesTheBestReachableError) {
  // Plain parallax offset cannot follow sharp walls: no setting of it meets 0.01 texel at 40 degrees.
  Image map = block_map(32);
  bench::FitOptions o = small_options();
  o.methods = {"parallax"};
  o.min_angle = 0;
  o.max_angle = 40;
  o.step = 20;
  o.budget = 0.01;
  FitRun r = run_fit(material("pom", 0.1), map, o);
  ASSERT_FALSE(r.ok);
  EXPECT_NE(r.error.find("no stage or setting meets the budget"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("best reachable"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("raise --budget"), std::string::npos) << r.error;
}

TEST(FitBudget, ScreenSpaceBudgetGrowsWithTheViewAngle) {
  bench::FitOptions o;
  o.budget = 0.5;
  EXPECT_DOUBLE_EQ(bench::budget_at(o, 80), 0.5);
  o.budget_px = 0.5;
  o.texel_density = 2;  // two texels per pixel head-on
  EXPECT_DOUBLE_EQ(bench::budget_at(o, 0), 1.0);
  EXPECT_NEAR(bench::budget_at(o, 60), 2.0, 1e-12);
  EXPECT_NEAR(bench::budget_at(o, 89.5), bench::budget_at(o, 89), 1e-12);  // cos clamped at 89 degrees
}

Graph dispatch_material(std::vector<Branch> branches) {
  Graph g = test::make_material("dispatch", test::Normals::FromHeight);
  for (auto& n : g.nodes)
    if (n.type == "dispatch") n.branches = std::move(branches);
  return g;
}

TEST(Dispatch, GeneratesOnlyItsBranchesAndTheirBakes) {
  Graph g = dispatch_material({{35, "pom", {{"min_steps", Value::i(8)}, {"max_steps", Value::i(8)}}}, {NAN, "pyramidal", {}}});
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult r = generate(g, t, "dispatch");
    ASSERT_TRUE(r.shader) << (r.diagnostics.empty() ? "" : format(r.diagnostics[0]));
    const std::string& fs = r.shader->fragment.text;
    EXPECT_NE(fs.find("relief_pom_n"), std::string::npos);
    EXPECT_NE(fs.find("relief_pyramidal_n"), std::string::npos);
    for (const char* other : {"relief_cone", "relief_relaxed", "relief_sphere", "relief_secant", "relief_binary",
                              "relief_relief", "relief_parallax"})
      EXPECT_EQ(fs.find(other), std::string::npos) << other << " is not a branch but generated code";
    // The threshold, in V.z: cos(35 deg).
    EXPECT_NE(fs.find(".z >= " + glsl_float(std::cos(35 * M_PI / 180))), std::string::npos);
    ASSERT_EQ(r.shader->bakes.size(), 1u);
    EXPECT_EQ(r.shader->bakes[0].kind, "maxpyramid");
    ShaderCheck c = check_shader(*r.shader);
    EXPECT_TRUE(c.ok) << to_string(t);
  }
  // No baked branch: no bake at all.
  Graph plain = dispatch_material({{50, "pom", {}}, {NAN, "relief", {}}});
  CodegenResult r = generate(plain, Target::GLSL450, "dispatch");
  ASSERT_TRUE(r.shader);
  EXPECT_TRUE(r.shader->bakes.empty());
  EXPECT_EQ(r.shader->fragment.text.find("relief_pyramidal"), std::string::npos);
  // Two sphere branches with different slices: two distance volumes, one for each.
  Graph spheres = dispatch_material({{40, "sphere", {{"slices", Value::i(16)}}}, {NAN, "sphere", {{"slices", Value::i(64)}}}});
  CodegenResult rs = generate(spheres, Target::GLSL450, "dispatch");
  ASSERT_TRUE(rs.shader);
  ASSERT_EQ(rs.shader->bakes.size(), 2u);
  EXPECT_EQ(rs.shader->bakes[0].slices, 16);
  EXPECT_EQ(rs.shader->bakes[1].slices, 64);
  EXPECT_NE(rs.shader->bakes[0].sampler, rs.shader->bakes[1].sampler);
  // The same stage twice with different settings: two copies, each with its own literals.
  Graph twice = dispatch_material({{30, "pom", {{"max_steps", Value::i(8)}}}, {NAN, "pom", {{"max_steps", Value::i(64)}}}});
  CodegenResult r2 = generate(twice, Target::GLSL450, "dispatch");
  ASSERT_TRUE(r2.shader);
  EXPECT_TRUE(check_shader(*r2.shader).ok);
  EXPECT_NE(r2.shader->fragment.text.find("_b0("), std::string::npos);
  EXPECT_NE(r2.shader->fragment.text.find("_b1("), std::string::npos);
}

// A footprint branch (min_texels): Branch{max_angle, method, params, min_texels}.
Branch footprint_branch(double min_texels, double max_angle, const std::string& method, std::map<std::string, Value> params = {}) {
  Branch b{max_angle, method, std::move(params)};
  b.min_texels = min_texels;
  return b;
}

TEST(Dispatch, AFootprintBranchGeneratesItsTestAndOnlyItsStages) {
  Graph g = dispatch_material({footprint_branch(2, NAN, "parallax"),
                               {40, "pom", {{"min_steps", Value::i(8)}, {"max_steps", Value::i(8)}}},
                               {NAN, "pyramidal", {}}});
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult r = generate(g, t, "dispatch");
    ASSERT_TRUE(r.shader) << (r.diagnostics.empty() ? "" : format(r.diagnostics[0]));
    const std::string& fs = r.shader->fragment.text;
    // The pixel's texels from the setup's gradients, tested first; then the angle.
    size_t texels = fs.find("texels >= " + glsl_float(2.0));
    size_t angle = fs.find(".z >= " + glsl_float(std::cos(40 * M_PI / 180)));
    ASSERT_NE(texels, std::string::npos) << to_string(t);
    ASSERT_NE(angle, std::string::npos);
    EXPECT_LT(texels, angle);
    EXPECT_NE(fs.find("_texel();"), std::string::npos);
    EXPECT_NE(fs.find("relief_parallax"), std::string::npos);
    for (const char* other : {"relief_cone", "relief_relaxed", "relief_sphere", "relief_secant", "relief_binary", "relief_relief"})
      EXPECT_EQ(fs.find(other), std::string::npos) << other << " is not a branch but generated code";
    EXPECT_TRUE(check_shader(*r.shader).ok) << to_string(t);
  }
  // Both conditions on one branch: one test with both.
  Graph both = dispatch_material({footprint_branch(4, 60, "parallax"), {NAN, "pom", {}}});
  CodegenResult rb = generate(both, Target::GLSL450, "dispatch");
  ASSERT_TRUE(rb.shader);
  EXPECT_NE(rb.shader->fragment.text.find("texels >= " + glsl_float(4.0) + " && "), std::string::npos);
  EXPECT_TRUE(check_shader(*rb.shader).ok);
  // Without a footprint branch no footprint is computed: the angle-only dispatch is as it was.
  Graph plain = dispatch_material({{50, "pom", {}}, {NAN, "relief", {}}});
  CodegenResult rp = generate(plain, Target::GLSL450, "dispatch");
  ASSERT_TRUE(rp.shader);
  EXPECT_EQ(rp.shader->fragment.text.find("texels"), std::string::npos);
}

TEST(Dispatch, FootprintBranchRulesNameTheField) {
  auto problems = [](std::vector<Branch> b) {
    std::string all;
    for (const auto& d : validate(dispatch_material(std::move(b)), "m.json"))
      if (d.severity == Diagnostic::Severity::Error) all += d.field + ": " + d.message + "\n";
    return all;
  };
  EXPECT_EQ(problems({footprint_branch(2, 50, "pom"), footprint_branch(2, NAN, "pyramidal"), {40, "pom", {}}, {NAN, "pyramidal", {}}}), "");
  EXPECT_NE(problems({footprint_branch(0, NAN, "pom"), {NAN, "pyramidal", {}}}).find("branches[0].min_texels"), std::string::npos);
  EXPECT_NE(problems({footprint_branch(-1, NAN, "pom"), {NAN, "pyramidal", {}}}).find("above 0"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {}}, footprint_branch(2, NAN, "pom"), {NAN, "pyramidal", {}}}).find("come first"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {}}, footprint_branch(2, NAN, "pyramidal")}).find("branches[1].min_texels"), std::string::npos);
  EXPECT_NE(problems({footprint_branch(2, 95, "pom"), {NAN, "pyramidal", {}}}).find("branches[0].max_angle"), std::string::npos);
}

TEST(Dispatch, BranchRulesNameTheField) {
  auto problems = [](std::vector<Branch> b) {
    std::string all;
    for (const auto& d : validate(dispatch_material(std::move(b)), "m.json"))
      if (d.severity == Diagnostic::Severity::Error) all += d.field + ": " + d.message + "\n";
    return all;
  };
  EXPECT_EQ(problems({{40, "pom", {}}, {NAN, "pyramidal", {}}}), "");
  EXPECT_NE(problems({}).find("at least one branch"), std::string::npos);
  EXPECT_NE(problems({{40, "pomm", {}}, {NAN, "pyramidal", {}}}).find("branches[0].method"), std::string::npos);
  EXPECT_NE(problems({{40, "pomm", {}}, {NAN, "pyramidal", {}}}).find("did you mean"), std::string::npos);
  EXPECT_NE(problems({{40, "dispatch", {}}, {NAN, "pyramidal", {}}}).find("branches[0].method"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {}}, {30, "pom", {}}, {NAN, "pyramidal", {}}}).find("branches[1].max_angle"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {}}, {NAN, "pyramidal", {}}, {NAN, "cone", {}}}).find("branches[1].max_angle"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {}}, {60, "pyramidal", {}}}).find("branches[1].max_angle"), std::string::npos);
  EXPECT_NE(problems({{40, "pom", {{"max_steps", Value::i(9999)}}}, {NAN, "pyramidal", {}}}).find("branches[0].params.max_steps"),
            std::string::npos);
  EXPECT_NE(problems({{40, "pom", {{"depth", Value::f(0.1)}}}, {NAN, "pyramidal", {}}}).find("dispatch node's"), std::string::npos);
  // Branches on a node that is not a dispatch.
  Graph g = test::make_material("pom", test::Normals::FromHeight);
  for (auto& n : g.nodes)
    if (n.type == "pom") n.branches = {{NAN, "pyramidal", {}}};
  bool found = false;
  for (const auto& d : validate(g, "m.json")) found |= d.message.find("only a dispatch node has branches") != std::string::npos;
  EXPECT_TRUE(found);
}

TEST(Dispatch, BranchesRoundTripThroughTheMaterialFile) {
  Graph g = dispatch_material({{12.5, "pom", {{"min_steps", Value::i(4)}, {"max_steps", Value::i(4)}}}, {NAN, "sphere", {{"slices", Value::i(16)}}}});
  std::string text = serialize_material(g);
  LoadResult r = parse_material(text, "m.json", g.base_dir);
  ASSERT_TRUE(r.graph);
  EXPECT_TRUE(r.diagnostics.empty());
  const Node* a = nullptr;
  for (const auto& n : g.nodes)
    if (n.type == "dispatch") a = &n;
  const Node* b = r.graph->find(a->id);
  ASSERT_NE(b, nullptr);
  EXPECT_EQ(a->branches, b->branches);
  EXPECT_EQ(serialize_material(*r.graph), text);
  // Bad shapes are reported with their field and nothing else is lost.
  std::string bad = text;
  bad.replace(bad.find("\"max_angle\": 12.5"), 17, "\"max_angle\": \"x\"");
  LoadResult rb = parse_material(bad, "m.json", g.base_dir);
  bool named = false;
  for (const auto& d : rb.diagnostics) named |= d.field.find("branches[0].max_angle") != std::string::npos;
  EXPECT_TRUE(named);
  // A footprint branch keeps its min_texels; a bad one is named.
  Graph f = dispatch_material({footprint_branch(2.5, 50, "parallax"), {NAN, "pyramidal", {}}});
  std::string ftext = serialize_material(f);
  EXPECT_NE(ftext.find("\"min_texels\": 2.5"), std::string::npos);
  LoadResult rf = parse_material(ftext, "m.json", f.base_dir);
  ASSERT_TRUE(rf.graph);
  for (const auto& n : f.nodes) {
    if (n.type == "dispatch") {
      EXPECT_EQ(rf.graph->find(n.id)->branches, n.branches);
    }
  }
  std::string fbad = ftext;
  fbad.replace(fbad.find("\"min_texels\": 2.5"), 17, "\"min_texels\": true");
  LoadResult rfb = parse_material(fbad, "m.json", f.base_dir);
  named = false;
  for (const auto& d : rfb.diagnostics) named |= d.field.find("branches[0].min_texels") != std::string::npos;
  EXPECT_TRUE(named);
}

}  // namespace
}  // namespace relief
