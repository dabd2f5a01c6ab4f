// The error on a scene, in pixels (bench/scene_trace): given rays trace as the grid does, a pixel's derivatives
// reach the stage's fetches, and on a plane seen head-on the error in pixels is the error in texels divided by the
// texel density the camera's geometry gives (docs/SCENES.md, "Error in pixels").
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "bench/bench.hpp"
#include "bench/scene_stats.hpp"
#include "bench/scene_trace.hpp"
#include "bench/scene_fit.hpp"
#include "core/geometry/mesh.hpp"
#include "core/model/conventions.hpp"
#include "gl/renderer.hpp"
#include "core/model/validate.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"
#include "scene_files.hpp"

namespace relief {
namespace {

class SceneTraceTest : public test::GLTest {};

gl::ImageLoader loader_of(const Image& img) {
  return [img](const std::filesystem::path&, std::string*) -> std::optional<Image> { return img; };
}

// A 64^2 field of sharp-edged blocks over a slope: POM with few steps errs by a fraction of a texel to a few texels.
Image blocks_map(int n = 64) {
  Image img(n, n, 1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      bool block = ((x / 8) + (y / 8)) % 2 == 0;
      img.at(x, y, 0) = float(0.2 + 0.3 * double(x) / n + (block ? 0.4 : 0.0));
    }
  return img;
}

// texture -> height -> `method` at `depth` (bench_graph), as find_material_stage probes it.
bench::MaterialStage probe(const Image& map, const std::string& method, std::map<std::string, Value> params, double depth) {
  bench::Setting s{method, std::move(params)};
  bench::HeightMap hm{"blocks", map};
  Graph g = bench::bench_graph(s, hm, depth);
  bench::MaterialStage ms;
  std::string err;
  EXPECT_TRUE(bench::find_material_stage(g, -1, &ms, &err)) << err;
  return ms;
}

using test::camera_at;
using test::plane_scene;

// n x n pixels, every one covered, for rays a test sets itself.
bench::ScenePixels square_pixels(int n) {
  bench::ScenePixels px;
  px.width = px.height = n;
  px.rays.resize(size_t(n) * n);
  px.covered_mask.assign(size_t(n) * n, 1);
  px.covered = long(n) * n;
  return px;
}

TEST_F(SceneTraceTest, GivenRaysTraceAsTheGridDoes) {
  // The grid's own rays (entry uv, one view vector, no derivatives) given one by one: the same hits, bit for bit.
  Image map = blocks_map();
  bench::MaterialStage ms = probe(map, "pom", {{"min_steps", Value::i(6)}, {"max_steps", Value::i(6)}}, 0.1);
  std::string err;
  gl::Tracer grid(loader_of(map)), given(loader_of(map));
  ASSERT_TRUE(grid.set_stage(ms.graph, ms.stage, "grid", &err, false)) << err;
  ASSERT_TRUE(given.set_stage(ms.graph, ms.stage, "given", &err, false, true)) << err;
  const int n = 32;  // (i + 0.5) / n exact in float on every device, as the given rays compute it here
  const glm::vec3 V(view_vector(70.0, 30.0));
  Image a, b;
  ASSERT_TRUE(grid.run(n, V, &a, &err)) << err;
  bench::ScenePixels px = square_pixels(n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) px.rays[size_t(j) * n + i] = {glm::vec2((i + 0.5f) / n, (j + 0.5f) / n), V, glm::vec2(0.0f), glm::vec2(0.0f)};
  ASSERT_TRUE(given.run_rays(bench::ray_image(px), &b, &err)) << err;
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  long differ = 0;
  for (size_t k = 0; k < a.pixels.size(); ++k) differ += a.pixels[k] != b.pixels[k];
  EXPECT_EQ(differ, 0);
  // A grid tracer refuses given rays and the other way round: each was generated for its own input.
  EXPECT_FALSE(grid.run_rays(bench::ray_image(px), &b, &err));
  EXPECT_FALSE(given.run(n, V, &b, &err));
}

TEST_F(SceneTraceTest, APixelsDerivativesReachTheStagesFetches) {
  // The same rays with a minified footprint (8 texels per pixel) fetch a coarser mip, as the render does: the hits move.
  Image map = blocks_map();
  bench::MaterialStage ms = probe(map, "pom", {{"min_steps", Value::i(16)}, {"max_steps", Value::i(16)}}, 0.1);
  std::string err;
  gl::Tracer given(loader_of(map));
  ASSERT_TRUE(given.set_stage(ms.graph, ms.stage, "given", &err, false, true)) << err;
  const int n = 16;
  bench::ScenePixels px = square_pixels(n);
  const glm::vec3 V(view_vector(60.0, 0.0));
  auto run = [&](float texels_per_pixel) {
    const float d = texels_per_pixel / 64.0f;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) px.rays[size_t(j) * n + i] = {glm::vec2((i + 0.5f) / n, (j + 0.5f) / n), V, glm::vec2(d, 0.0f), glm::vec2(0.0f, d)};
    Image out;
    EXPECT_TRUE(given.run_rays(bench::ray_image(px), &out, &err)) << err;
    return out;
  };
  Image fine = run(0.5f), coarse = run(8.0f);
  double moved = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) moved = std::max(moved, 64.0 * std::abs(double(fine.at(i, j, 0)) - coarse.at(i, j, 0)));
  EXPECT_GT(moved, 0.25);  // texels
}

TEST_F(SceneTraceTest, OnAPlaneSeenHeadOnThePixelErrorIsTheTexelErrorOverTheDensity) {
  // The built-in plane (2 x 2 world units, uv 0..1 over it, 64^2 texels: 32 texels per world unit) seen straight down
  // from `dist` through a 30-degree field of view at 64 pixels high: one pixel spans 2 dist tan(15 deg) / 64 world
  // units, so the camera sees T = 32 * 2 dist tan(15 deg) / 64 texels per pixel, the same at every pixel (a plane
  // facing the camera projects by a uniform scale). The pixel's uv Jacobian is then T / 64 times the identity, and a
  // hit off by e texels is off by e / T pixels. Off-centre pixels see the plane up to 7 degrees off its normal, where
  // a 4-step POM errs.
  const double want_density = 2.0, yfov = glm::radians(30.0);
  const double dist = want_density * 64.0 / (32.0 * 2.0 * std::tan(yfov / 2.0));
  Scene s = plane_scene();
  Image map = blocks_map();
  bench::MaterialStage ms = probe(map, "pom", {{"min_steps", Value::i(4)}, {"max_steps", Value::i(4)}}, 0.2);
  HeightSampler h = ms.sampler(map);
  std::string err;
  bench::ScenePixels px;
  ASSERT_TRUE(bench::scene_pixels(s, camera_at({0, 0, float(dist)}, {0, 0, 0}, float(yfov)), 64, 64, glm::vec2(64.0f), &px, &err))
      << err;
  ASSERT_GT(px.covered, 64 * 64 / 5);
  gl::Tracer given(loader_of(map));
  ASSERT_TRUE(given.set_stage(ms.graph, ms.stage, "plane", &err, false, true)) << err;
  bench::SceneTrace t;
  ASSERT_TRUE(bench::trace_scene(given, ms, h, px, &t, &err)) << err;
  EXPECT_EQ(t.behind, 0);
  long compared = 0;
  for (size_t i = 0; i < t.kind.size(); ++i) {
    if (!px.covered_mask[i]) continue;
    EXPECT_NEAR(px.footprint[i], want_density, 0.01 * want_density) << i;
    if (!(t.error_texels[i] > 0.01)) continue;
    EXPECT_NEAR(t.error_px[i] * want_density, t.error_texels[i], 0.01 * t.error_texels[i]) << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);  // POM's 4 steps err at most of the off-centre pixels
  EXPECT_GT(t.metrics.p99, 0.05);
  EXPECT_NEAR(t.metrics.p99_px * want_density, t.metrics.p99, 0.01 * t.metrics.p99);
  EXPECT_NEAR(t.metrics.max_px * want_density, t.metrics.max, 0.01 * t.metrics.max);
}

TEST_F(SceneTraceTest, PyramidalsToleranceInPixelsBoundsEveryHitOnEveryBenchMap) {
  // docs/CONVENTIONS.md, "The footprint bound": with tolerance_px = P the walk may end at the midpoint of a stretch of
  // ray it has shown to hold the first crossing and that spans at most 2 P pixels, so every hit is within P pixels of
  // the exact one, measured through each pixel's own uv Jacobian against the ground truth; P = 0 traces exactly. On
  // every bench map, from straight down to 89 degrees, magnified (0.5 texels per pixel) and minified (4).
  std::vector<const char*> maps = {"smooth", "spikes", "steps", "noise", "npot", "texels", "walls"};
  if (test::light_run()) maps = {"spikes", "noise", "walls"};
  const int n = 16;
  const double P = 0.5;
  double worst = 0, fetches_exact = 0, fetches_bounded = 0, grid_exact = 0, grid_bounded = 0;
  for (const char* name : maps) {
    std::string err;
    auto map = load_image(test::texture(std::string(name) + "_height.png"), &err);
    ASSERT_TRUE(map) << err;
    bench::MaterialStage exact = probe(*map, "pyramidal", {}, 0.05);
    bench::MaterialStage bounded = probe(*map, "pyramidal", {{"tolerance_px", Value::f(P)}}, 0.05);
    HeightSampler h = exact.sampler(*map);
    gl::Tracer te(loader_of(*map)), tb(loader_of(*map));
    ASSERT_TRUE(te.set_stage(exact.graph, exact.stage, "exact", &err, false, true)) << err;
    ASSERT_TRUE(tb.set_stage(bounded.graph, bounded.stage, "bounded", &err, false, true)) << err;
    for (double angle : {0.0, 45.0, 70.0, 80.0, 89.0})
      for (double density : {0.5, 4.0}) {
        bench::ScenePixels px = square_pixels(n);
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            bench::PixelRay& r = px.rays[size_t(j) * n + i];
            r.uv = glm::vec2((i + 0.37f) / n, (j + 0.61f) / n);
            // A plane's pixel at `density` texels per pixel seen from the ray's view (the grid traces' footprint).
            const glm::dvec3 V = view_vector(angle, 30.0 + 97.0 * ((i * 7 + j) % 4));
            const glm::dmat2 fp = bench::plane_footprint(h, V, density);
            r.view = glm::vec3(V);
            r.dx = glm::vec2(fp[0]);
            r.dy = glm::vec2(fp[1]);
          }
        bench::SceneTrace t0, tp;
        ASSERT_TRUE(bench::trace_scene(te, exact, h, px, &t0, &err)) << err;
        ASSERT_TRUE(bench::trace_scene(tb, bounded, h, px, &tp, &err, &t0.exact)) << err;
        const std::string where = std::string(name) + " at " + std::to_string(int(angle)) + " deg, " + std::to_string(density) + " texels/px";
        EXPECT_LT(t0.metrics.max_px, 0.01) << where;  // tolerance 0: exact
        EXPECT_EQ(t0.hidden + t0.no_hit + t0.non_finite, 0) << where;
        EXPECT_LE(tp.metrics.max_px, P + 0.005) << where;  // every ray, not a percentile
        EXPECT_EQ(tp.hidden + tp.no_hit + tp.non_finite, 0) << where;
        worst = std::max(worst, tp.metrics.max_px);
        if (density > 1) fetches_exact += t0.metrics.fetches, fetches_bounded += tp.metrics.fetches;
      }
    // A grid trace (relief trace, the bench, the fit) gives its rays a plane's footprint at the texel density: the
    // bound holds there too, and the early end happens (fewer fetches than the exact trace at 4 texels per pixel).
    gl::Tracer ge(loader_of(*map)), gb(loader_of(*map));
    ASSERT_TRUE(ge.set_stage(exact.graph, exact.stage, "grid exact", &err, false)) << err;
    ASSERT_TRUE(gb.set_stage(bounded.graph, bounded.stage, "grid bounded", &err, false)) << err;
    bounded.texel_density = exact.texel_density = 4;
    bounded.misses_in_pixels = true;
    bench::Measurement me, mb;
    const glm::dvec3 V = view_vector(60.0, 30.0);
    ASSERT_TRUE(bench::measure(ge, exact, h, 24, V, &me, &err)) << err;
    ASSERT_TRUE(bench::measure(gb, bounded, h, 24, V, &mb, &err, &me.exact)) << err;
    EXPECT_LE(mb.metrics.max_px, P + 0.005) << name << ", a grid at 4 texels per pixel";
    EXPECT_EQ(mb.metrics.missed() + mb.metrics.non_finite, 0.0) << name;
    grid_exact += me.metrics.fetches, grid_bounded += mb.metrics.fetches;
  }
  EXPECT_LT(grid_bounded, grid_exact);
  std::printf("tolerance %.1f px: worst hit %.4f px; minified, fetches per ray summed over the cases %.2f against %.2f exact\n", P, worst,
              fetches_bounded, fetches_exact);
  EXPECT_GT(worst, 0.2);                            // the walk did end early (the bound is not vacuous)
  EXPECT_LT(fetches_bounded, fetches_exact);        // and saved fetches where pixels are minified
}

TEST_F(SceneTraceTest, PixelsSeenFromBehindTheirNormalAreCountedAndLeftOut) {
  // A plane whose normals are bent away from the camera on one half: those pixels have V.z <= 0.
  Scene s;
  Mesh m = make_plane(4, 2.0f);
  for (size_t k = 0; k < m.vertices.size(); ++k)
    if (m.vertices[k].position.x > 0.0f) m.vertices[k].normal = glm::normalize(glm::vec3(1.0f, 0.0f, -0.2f));
  s.meshes.push_back({"bent", m, false});
  s.draws.push_back({0, "bent", glm::mat4(1.0f)});
  Image map = blocks_map();
  bench::MaterialStage ms = probe(map, "pom", {{"min_steps", Value::i(8)}, {"max_steps", Value::i(8)}}, 0.1);
  HeightSampler h = ms.sampler(map);
  std::string err;
  bench::ScenePixels px;
  ASSERT_TRUE(bench::scene_pixels(s, camera_at({0, 0, 3}, {0, 0, 0}, glm::radians(40.0f)), 48, 48, glm::vec2(64.0f), &px, &err)) << err;
  gl::Tracer given(loader_of(map));
  ASSERT_TRUE(given.set_stage(ms.graph, ms.stage, "bent", &err, false, true)) << err;
  bench::SceneTrace t;
  ASSERT_TRUE(bench::trace_scene(given, ms, h, px, &t, &err)) << err;
  long behind = 0;
  for (size_t i = 0; i < px.rays.size(); ++i) behind += px.covered_mask[i] && !(px.rays[i].view.z > 0.0f);
  EXPECT_GT(behind, 0);
  EXPECT_EQ(t.behind, behind);
  Image img = bench::error_image(t);
  for (size_t i = 0; i < t.kind.size(); ++i) {
    if (t.kind[i] != bench::MetricsTally::Kind::Behind) continue;
    EXPECT_FALSE(std::isfinite(t.error_px[i]));  // NaN: not measured
    EXPECT_FLOAT_EQ(img.pixels[3 * i], 0.4f);
  }
  // A mesh with one uv everywhere: no uv footprint, so no error in pixels; its pixels are counted and left out too.
  Scene flat;
  Mesh fm = make_plane(4, 2.0f);
  for (auto& v : fm.vertices) v.uv = glm::vec2(0.3f, 0.6f);
  flat.meshes.push_back({"flat", fm, false});
  flat.draws.push_back({0, "flat", glm::mat4(1.0f)});
  bench::ScenePixels fpx;
  ASSERT_TRUE(bench::scene_pixels(flat, camera_at({0, 0, 3}, {0, 0, 0}, glm::radians(40.0f)), 32, 32, glm::vec2(64.0f), &fpx, &err)) << err;
  bench::SceneTrace ft;
  ASSERT_TRUE(bench::trace_scene(given, ms, h, fpx, &ft, &err)) << err;
  EXPECT_GT(fpx.covered, 0);
  EXPECT_EQ(ft.flat, fpx.covered);
  EXPECT_EQ(ft.metrics.max_px, 0.0);  // nothing measured: no error, and no inf
}

// A view of n pixels, pixel i at angle[i] degrees and footprint[i] texels per pixel, all covered and seen from above.
bench::SceneView synthetic_view(const std::string& name, const std::vector<float>& angle, const std::vector<float>& footprint) {
  bench::SceneView v;
  v.camera = name;
  int n = int(angle.size());
  v.px.width = n;
  v.px.height = 1;
  v.px.angle_deg = angle;
  v.px.footprint = footprint;
  v.px.stretch = footprint;
  v.px.covered_mask.assign(n, 1);
  v.px.rays.resize(n);
  for (int i = 0; i < n; ++i) {
    v.px.rays[i].view = glm::vec3(view_vector(angle[i], 0.0));
    v.px.rays[i].dx = {1e-3f, 0.0f};  // a uv that moves across the pixel (traced() measures only those)
    v.px.rays[i].dy = {0.0f, 1e-3f};
  }
  v.px.covered = n;
  return v;
}

// A candidate's trace of a synthetic view: error(i) pixels and `fetches` at every pixel, hidden where hidden(i).
template <class Error, class Hidden>
bench::SceneTrace synthetic_trace(const bench::SceneView& v, Error error, Hidden hidden, float fetches) {
  bench::SceneTrace t;
  int n = v.px.width;
  t.width = n;
  t.height = 1;
  t.fetches.assign(n, fetches);
  for (int i = 0; i < n; ++i) {
    t.kind.push_back(hidden(i) ? bench::MetricsTally::Kind::Hidden : bench::MetricsTally::Kind::Ok);
    t.error_px.push_back(error(i));
  }
  return t;
}

TEST(SceneFit, TheChoiceServesEachGroupOfPixelsWithTheCheapestSettingWithinTheBudgetAtEveryCamera) {
  // Two cameras of 400 pixels: half minified (4 texels per pixel), half magnified; angles 0-80 deg.
  std::vector<float> angle, foot;
  for (int i = 0; i < 400; ++i) {
    angle.push_back(float(i % 200) * 0.4f);  // 0..79.6 deg
    foot.push_back(i < 200 ? 4.0f : 0.5f);
  }
  std::vector<bench::SceneView> views = {synthetic_view("a", angle, foot), synthetic_view("b", angle, foot)};
  auto A = [&](int v, int i) { return views[v].px.angle_deg[i]; };
  auto F = [&](int v, int i) { return views[v].px.footprint[i]; };
  std::vector<bench::SceneFitCandidate> cands(4);
  cands[0].setting = {"cheap", {}};  // within budget only where minified and below 60 deg
  cands[1].setting = {"middle", {}}; // within budget below 60 deg everywhere, but over it at camera b's magnified 30-40 deg
  cands[2].setting = {"exact", {}};  // within budget everywhere, dear
  cands[3].setting = {"liar", {}};   // no error but a hidden surface in every group of pixels: never chosen
  for (int v = 0; v < 2; ++v) {
    cands[0].traces.push_back(synthetic_trace(views[v], [&](int i) { return F(v, i) >= 2 && A(v, i) < 60 ? 0.2f : 3.0f; },
                                              [](int) { return false; }, 1.0f));
    cands[1].traces.push_back(synthetic_trace(views[v], [&](int i) {
      bool bad = v == 1 && F(v, i) < 2 && A(v, i) >= 30 && A(v, i) < 40;
      return A(v, i) < 60 && !bad ? 0.3f : 2.0f; }, [](int) { return false; }, 4.0f));
    cands[2].traces.push_back(synthetic_trace(views[v], [](int) { return 0.01f; }, [](int) { return false; }, 12.0f));
    cands[3].traces.push_back(synthetic_trace(views[v], [](int) { return 0.0f; }, [](int i) { return i % 5 == 2; }, 0.5f));
  }
  bench::SceneFitOptions o;
  o.budget_px = 0.5;
  int single = -2;
  double single_cost = 0;
  std::string why;
  auto ch = bench::choose_scene(cands, views, o, &single, &single_cost, &why);
  ASSERT_TRUE(ch) << why;
  EXPECT_EQ(single, 2);  // only the exact one serves every pixel alone
  EXPECT_NEAR(single_cost, 12.0, 1e-6);
  // Minified pixels (the first threshold that parts the two halves: 1 texel per pixel): cheap below 60 deg, exact
  // above. The others: middle below 30 deg, exact from there (camera b's 30-40 deg rules middle out; going back to it
  // at 40-60 deg would need a fourth band).
  EXPECT_EQ(ch->min_texels, 1.0);
  ASSERT_EQ(ch->minified_bands.size(), 2u);
  EXPECT_EQ(ch->minified_bands[0].candidate, 0);
  EXPECT_NEAR(ch->minified_bands[0].hi, 60.0, 1e-9);
  EXPECT_EQ(ch->minified_bands[1].candidate, 2);
  ASSERT_EQ(ch->bands.size(), 2u);
  EXPECT_EQ(ch->bands[0].candidate, 1);
  EXPECT_NEAR(ch->bands[0].hi, 30.0, 1e-9);
  EXPECT_EQ(ch->bands[1].candidate, 2);
  // Fetches per pixel: half the pixels minified (3/4 of them at 1 fetch, 1/4 at 12), half not (3/8 at 4, 5/8 at 12),
  // each set's two bands charged 2%, and the footprint test 2% on the whole.
  const double want = (0.5 * (0.75 * 1 + 0.25 * 12) * 1.02 + 0.5 * (0.375 * 4 + 0.625 * 12) * 1.02) * 1.02;
  EXPECT_NEAR(ch->cost, want, 1e-6);
  EXPECT_LT(ch->cost, single_cost);
  // Costed by time: a setting's timed frame above the floor, shared by its fetches. The exact one timed as cheap as a
  // single fetch everywhere (at 0.1 x floor above it) beats every mix: one stage, no branch.
  for (auto& c : cands) c.above_floor = {1.0, 1.0};
  cands[2].above_floor = {0.1, 0.1};
  auto timed = bench::choose_scene(cands, views, o, &single, &single_cost, &why);
  ASSERT_TRUE(timed) << why;
  EXPECT_EQ(timed->min_texels, 0.0);
  ASSERT_EQ(timed->bands.size(), 1u);
  EXPECT_EQ(timed->bands[0].candidate, 2);
  EXPECT_NEAR(timed->cost, 0.1, 1e-6);  // its frame's time above the floor, over its pixels
  // A budget nothing meets: no choice, and the reason names the angles.
  o.budget_px = 0.001;
  EXPECT_FALSE(bench::choose_scene(cands, views, o, &single, &single_cost, &why));
  EXPECT_NE(why.find("deg from the normal"), std::string::npos) << why;
  EXPECT_EQ(single, -1);
}

// The plane seen from two cameras: one far and steep (minified pixels), one close and grazing (magnified ones), with
// the blocks under POM: what the scene fits below start from.
struct PlaneViews {
  Image map = blocks_map();
  Graph material;
  bench::MaterialStage ms;
  std::vector<bench::SceneView> views;
};
void plane_views(PlaneViews* p) {
  Scene s = plane_scene();
  bench::Setting start{"pom", {}};
  bench::HeightMap hm{"blocks", p->map};
  p->material = bench::bench_graph(start, hm, 0.05);
  std::string err;
  ASSERT_TRUE(bench::find_material_stage(p->material, -1, &p->ms, &err)) << err;
  std::vector<SceneCamera> cams = {camera_at({0.0f, -1.0f, 6.0f}, {0, 0, 0}, glm::radians(30.0f)),
                                   camera_at({0.0f, -1.6f, 0.35f}, {0.0f, 0.3f, 0.0f}, glm::radians(50.0f))};
  for (size_t c = 0; c < cams.size(); ++c) {
    bench::SceneView v;
    v.camera = "cam" + std::to_string(c);
    ASSERT_TRUE(bench::scene_pixels(s, cams[c], 64, 48, glm::vec2(64.0f), &v.px, &err)) << err;
    ASSERT_GT(v.px.covered, 500);
    p->views.push_back(std::move(v));
  }
}

// The fitted material traced again, on its own, at every camera: within the budget, nothing on a hidden surface.
void check_fitted(const PlaneViews& p, const bench::SceneFitResult& r, double budget_px, gl::Tracer* tracer) {
  Graph fitted = bench::scene_fitted(p.material, p.ms, r);
  ValidateOptions vo;
  vo.check_textures = false;  // the map is in memory
  for (const auto& d : validate(fitted, "fitted", vo)) EXPECT_NE(d.severity, Diagnostic::Severity::Error) << format(d);
  bench::MaterialStage fs;
  std::string err;
  ASSERT_TRUE(bench::find_material_stage(fitted, p.ms.stage, &fs, &err)) << err;
  ASSERT_TRUE(tracer->set_stage(fs.graph, fs.stage, "fitted", &err, false, true)) << err;
  for (auto& v : p.views) {
    bench::SceneTrace t;
    ASSERT_TRUE(bench::trace_scene(*tracer, fs, fs.sampler(p.map), v.px, &t, &err)) << err;
    EXPECT_LE(t.metrics.p99_px, budget_px) << v.camera;
    EXPECT_EQ(t.hidden + t.no_hit + t.non_finite, 0) << v.camera;
  }
}

TEST_F(SceneTraceTest, FitsARealSceneWithinItsBudgetAtEveryCamera) {
  PlaneViews p;
  ASSERT_NO_FATAL_FAILURE(plane_views(&p));
  bench::SceneFitOptions o;
  o.budget_px = 0.5;
  // The exact stage traced exactly: with a tolerance in pixels it serves the minified pixels too, and no footprint
  // branch is needed (the next test fits with it).
  for (const auto& st : bench::fit_settings({"parallax", "pom", "pyramidal"}))
    if (!bench::in_screen_pixels(st)) o.settings.push_back(st);
  bench::SceneFitResult r;
  bool unreachable = false;
  std::string err;
  ASSERT_TRUE(bench::fit_scene(p.material, p.ms, p.map, loader_of(p.map), p.views, o, &r, &err, &unreachable)) << err;
  EXPECT_TRUE(r.check_passed) << bench::scene_fit_report(r, p.views, o);
  gl::Tracer tracer(loader_of(p.map));
  check_fitted(p, r, o.budget_px, &tracer);
  // The far camera's minified pixels take a footprint branch: its test is in the generated code.
  EXPECT_GT(r.choice.min_texels, 0.0);
  EXPECT_FALSE(r.choice.minified_bands.empty());
  EXPECT_NE(tracer.shader().fragment.text.find("texels >= "), std::string::npos);
  // Cheaper than the single setting that meets the budget alone, by the fit's own measure.
  ASSERT_GE(r.single, 0);
  EXPECT_LE(r.choice.cost, r.single_cost);
}

TEST_F(SceneTraceTest, TheSceneFitChoosesTheExactStagesToleranceInPixels) {
  // With pyramidal's tolerances among the candidates (its @fit lines: 0, 0.25 and 0.5 px), the same scene at the same
  // budget: the grazing pixels take the exact stage with a tolerance, and the fit costs less than without them.
  PlaneViews p;
  ASSERT_NO_FATAL_FAILURE(plane_views(&p));
  bench::SceneFitOptions o;
  o.budget_px = 0.5;
  o.methods = {"parallax", "pom", "pyramidal"};
  std::string err;
  bool unreachable = false;
  bench::SceneFitResult with, without;
  ASSERT_TRUE(bench::fit_scene(p.material, p.ms, p.map, loader_of(p.map), p.views, o, &with, &err, &unreachable)) << err;
  EXPECT_TRUE(with.check_passed) << bench::scene_fit_report(with, p.views, o);
  gl::Tracer tracer(loader_of(p.map));
  check_fitted(p, with, o.budget_px, &tracer);
  bool tolerant = false;
  for (const auto& b : with.choice.bands) tolerant |= with.candidates[b.candidate].setting.params.count("tolerance_px") > 0;
  for (const auto& b : with.choice.minified_bands) tolerant |= with.candidates[b.candidate].setting.params.count("tolerance_px") > 0;
  EXPECT_TRUE(tolerant) << bench::scene_fit_report(with, p.views, o);
  for (const auto& st : bench::fit_settings(o.methods))
    if (!bench::in_screen_pixels(st)) o.settings.push_back(st);
  ASSERT_TRUE(bench::fit_scene(p.material, p.ms, p.map, loader_of(p.map), p.views, o, &without, &err, &unreachable)) << err;
  EXPECT_LT(with.choice.cost, without.choice.cost);
}

TEST_F(SceneTraceTest, TheSceneFitRunsAStepAtATimeAsTheEditorRunsIt) {
  // bench::SceneFitter, which the editor's Fit panel steps between frames: one candidate at one camera per step,
  // then the choice, then the check; the same result as fit_scene, which runs it to the end; an unreachable budget
  // ends it with the reason and the candidates kept.
  PlaneViews p;
  ASSERT_NO_FATAL_FAILURE(plane_views(&p));
  bench::SceneFitOptions o;
  o.budget_px = 0.5;
  for (const auto& st : bench::fit_settings({"parallax", "pyramidal"}))
    if (!bench::in_screen_pixels(st)) o.settings.push_back(st);
  std::string err;
  bench::SceneFitter f(p.material, p.ms, p.map, loader_of(p.map), p.views, o);
  int steps = 0;
  double last = -1;
  while (!f.done()) {
    EXPECT_FALSE(f.status().empty());
    ASSERT_TRUE(f.step(&err)) << err;
    EXPECT_GE(f.progress(), last);
    last = f.progress();
    ASSERT_LT(++steps, 100);
  }
  EXPECT_EQ(steps, int(o.settings.size() * p.views.size()) + 2);  // each candidate at each camera, the choice, the check
  EXPECT_DOUBLE_EQ(f.progress(), 1.0);
  const bench::SceneFitResult& r = f.result();
  EXPECT_EQ(r.candidates.size(), o.settings.size());
  for (const auto& v : f.views()) EXPECT_FALSE(v.exact.empty()) << v.camera;  // the ground truth, traced once
  // The stepped fit's own check: the fitted material's generated code within the budget at every camera.
  EXPECT_TRUE(r.check_passed) << bench::scene_fit_report(r, f.views(), o);
  ASSERT_EQ(r.check.size(), p.views.size());
  for (const auto& t : r.check) {
    EXPECT_LE(t.metrics.p99_px, o.budget_px);
    EXPECT_EQ(t.hidden + t.no_hit + t.non_finite, 0);
  }
  ASSERT_FALSE(r.choice.bands.empty());
  ASSERT_GE(r.single, 0);
  EXPECT_LE(r.choice.cost, r.single_cost);
  bench::SceneFitOptions tight = o;
  tight.settings = {bench::Setting{"parallax", {}}};
  tight.budget_px = 1e-4;
  bench::SceneFitter g(p.material, p.ms, p.map, loader_of(p.map), p.views, tight);
  bool ok = true;
  while (ok && !g.done()) ok = g.step(&err);
  EXPECT_FALSE(ok);
  EXPECT_TRUE(g.unreachable());
  EXPECT_TRUE(g.done() && g.failed());
  EXPECT_FALSE(err.empty());
  EXPECT_EQ(g.result().candidates.size(), 1u);
}

}  // namespace
}  // namespace relief
