// The benchmark's metrics, checked on hits whose errors are known.
#include <gtest/gtest.h>

#include <cmath>

#include "bench/bench.hpp"

using namespace relief;

namespace {
Image hits_from(const std::vector<ExactHit>& exact, int n, glm::dvec2 shift, double d_shift = 0) {
  Image img(n, n, 4);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const ExactHit& e = exact[size_t(j) * n + i];
      img.at(i, j, 0) = float(e.uv.x + shift.x);
      img.at(i, j, 1) = float(e.uv.y + shift.y);
      img.at(i, j, 2) = float(std::min(1.0, e.d + d_shift));
      img.at(i, j, 3) = 3.0f;
    }
  return img;
}
}  // namespace

TEST(BenchMetrics, ZeroForTheExactAnswerAndKnownForAShift) {
  Image hm(32, 32, 1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) hm.at(x, y, 0) = 0.5f + 0.3f * std::sin(x * 0.4f) * std::cos(y * 0.3f);
  HeightSampler h;
  h.image = &hm;
  glm::dvec3 V(std::sin(1.0), 0.0, std::cos(1.0));
  auto exact = exact_grid(h, 16, V, 0.05);
  bench::Metrics m = bench::compare(hits_from(exact, 16, {0, 0}), exact, h, V, 0.05);
  EXPECT_LT(m.max, 1e-3);
  EXPECT_EQ(m.wrong_surface, 0.0);
  EXPECT_EQ(m.fetches, 3.0);
  bench::Metrics s = bench::compare(hits_from(exact, 16, {2.0 / 32, 0}), exact, h, V, 0.05);  // two texels
  EXPECT_NEAR(s.mean, 2.0, 1e-3);
  EXPECT_NEAR(s.p95, 2.0, 1e-3);
  Image bad = hits_from(exact, 16, {0, 0});
  bad.at(3, 3, 0) = std::nanf("");
  EXPECT_NEAR(bench::compare(bad, exact, h, V, 0.05).non_finite, 1.0 / 256, 1e-9);
}

// The error in pixels (relief trace --texel-density): through the footprint of a pixel on a plane at T texels per
// pixel seen along V. Along the view a pixel spans T / cos(t) texels (foreshortened), across it T.
TEST(BenchMetrics, PixelErrorsFollowThePixelsFootprint) {
  Image hm(64, 32, 1);  // not square: a texel is 1/64 of u and 1/32 of v
  for (float& v : hm.pixels) v = 0.5f;
  HeightSampler h;
  h.image = &hm;
  const double t = 60.0 * M_PI / 180.0, az = 30.0 * M_PI / 180.0;
  glm::dvec3 V(std::sin(t) * std::cos(az), std::sin(t) * std::sin(az), std::cos(t));
  glm::dvec2 along(std::cos(az), std::sin(az)), across(-along.y, along.x), texel(1.0 / 64, 1.0 / 32);
  for (double T : {0.25, 1.0, 4.0}) {
    glm::dmat2 J = bench::plane_footprint(h, V, T);
    // 4 texels along the view: 4 cos(t) / T pixels; 4 texels across: 4 / T.
    EXPECT_NEAR(bench::pixels_of(J, 4.0 * along * texel), 4.0 * std::cos(t) / T, 1e-9) << T;
    EXPECT_NEAR(bench::pixels_of(J, 4.0 * across * texel), 4.0 / T, 1e-9) << T;
  }
  EXPECT_TRUE(std::isinf(bench::pixels_of(glm::dmat2(0.0), {1e-3, 0})));
  // compare() reports them beside the texels: a shift of two texels along u at azimuth 0, t = 60 deg.
  glm::dvec3 V0(std::sin(t), 0.0, std::cos(t));
  auto exact = exact_grid(h, 8, V0, 0.05);
  glm::dmat2 J = bench::plane_footprint(h, V0, 1.0);
  bench::Metrics m = bench::compare(hits_from(exact, 8, {2.0 / 64, 0}), exact, h, V0, 0.05, 1.0, &J);
  EXPECT_NEAR(m.mean, 2.0, 1e-3);
  EXPECT_NEAR(m.mean_px, 1.0, 1e-3);
  EXPECT_NEAR(m.max_px, 1.0, 1e-3);
}

TEST(BenchMetrics, AHitBehindARidgeIsOnAHiddenSurface) {
  // Floor at h = 0.2 with a tall wall (h = 1) between u = 0.40 and 0.45: a ray entering at u = 0.6 and
  // travelling toward -u hits the wall first; a hit on the floor beyond the wall is on a hidden surface.
  const int n = 200;
  Image hm(n, 1, 1);
  for (int x = 0; x < n; ++x) hm.at(x, 0, 0) = (x >= 80 && x < 90) ? 1.0f : 0.2f;
  HeightSampler h;
  h.image = &hm;
  h.wrap = "clamp";
  glm::dvec3 V(std::sin(1.3), 0.0, std::cos(1.3));  // toward +u: the ray moves toward -u
  ExactHit e = exact_hit(h, {0.6, 0.5}, V, 0.1);
  EXPECT_LT(e.uv.x, 0.46);
  EXPECT_GT(e.uv.x, 0.39);
  // Just past the hit the ray is inside the wall: no rise.
  EXPECT_FALSE(rises_above(h, {0.6, 0.5}, V, 0.1, e.d, e.d + 0.05));
  // Past the wall, down to the floor on the far side (d = 0.8):
  EXPECT_TRUE(rises_above(h, {0.6, 0.5}, V, 0.1, e.d, 0.8));
}

TEST(BenchMetrics, ARayThatMissedItsFirstSurfaceCountsOnceBeThatTheFloorOrAHiddenSurface) {
  // A wall (h = 1) between u = 0.40 and 0.45 on a floor at h = 0.2; one ray entering at u = 0.5, toward -u. It
  // hits the wall first (d* about 0.14); a stage that steps over the wall ends on the floor behind it (d = 0.8) or
  // runs to the end of the ray (d = 1, or 1 - 1e-5 after float rounding).
  const int w = 200;
  Image hm(w, 1, 1);
  for (int x = 0; x < w; ++x) hm.at(x, 0, 0) = (x >= 80 && x < 90) ? 1.0f : 0.2f;
  HeightSampler h;
  h.image = &hm;
  h.wrap = "clamp";
  const double depth = 0.1;
  glm::dvec3 V(std::sin(1.3), 0.0, std::cos(1.3));
  auto exact = exact_grid(h, 1, V, depth);
  ASSERT_LT(exact[0].d, 0.2);
  glm::dvec2 delta = depth * glm::dvec2(V.x, V.y) / V.z;
  auto hit_at = [&](double d) {
    Image img(1, 1, 4);
    glm::dvec2 uv = glm::dvec2(0.5, 0.5) - d * delta;
    img.at(0, 0, 0) = float(uv.x), img.at(0, 0, 1) = float(uv.y), img.at(0, 0, 2) = float(d), img.at(0, 0, 3) = 1.0f;
    return bench::compare(img, exact, h, V, depth);
  };
  for (double d : {1.0, 1.0 - 1e-5, 1.0 - 1.0 / 8192}) {  // the floor band: d >= 1 - 2^-12
    bench::Metrics m = hit_at(d);
    EXPECT_EQ(m.no_hit, 1.0) << d;
    EXPECT_EQ(m.wrong_surface, 0.0) << d;
    EXPECT_EQ(m.missed(), 1.0) << d;
  }
  bench::Metrics behind = hit_at(0.8);
  EXPECT_EQ(behind.wrong_surface, 1.0);
  EXPECT_EQ(behind.no_hit, 0.0);
  EXPECT_EQ(behind.missed(), 1.0);
  // On the wall, a little off along the ray: imprecise, not missed.
  bench::Metrics close = hit_at(exact[0].d + 0.001);
  EXPECT_EQ(close.missed(), 0.0);
  EXPECT_GT(close.max, 0.0);
}

TEST(BenchMetrics, ParetoKeepsOnlyUndominatedSettings) {
  std::vector<bench::Case> cases;
  auto add = [&](const char* m, double cost, double p95) {
    bench::Case c;
    c.setting.method = m;
    c.angle = 0;
    c.ms = cost;
    c.floor_ms = 1;
    c.metrics.p95 = p95;
    cases.push_back(c);
  };
  add("cheap_bad", 1, 10);
  add("mid", 2, 1);
  add("dominated", 3, 2);
  add("dear_good", 5, 0.1);
  auto sum = bench::summarize(cases);
  for (const auto& s : sum) EXPECT_EQ(s.pareto, s.setting.method != "dominated") << s.setting.method;
}
