// The exact ray / bilinear-height-field intersection: analytic cases, the dense-search cross-check, and
// convergence of the search stages' CPU references toward it.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "core/truth/ground_truth.hpp"
#include "core/util/paths.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;

namespace {
glm::dvec3 view(double theta_deg, double phi_deg) {
  double t = theta_deg * M_PI / 180, p = phi_deg * M_PI / 180;
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}
HeightSampler sampler(const Image& img, const std::string& wrap = "repeat") {
  HeightSampler s;
  s.image = &img;
  s.wrap = wrap;
  return s;
}
}  // namespace

TEST(GroundTruth, ConstantHeightHitsAtOneMinusH) {
  Image img(8, 8, 1);
  std::fill(img.pixels.begin(), img.pixels.end(), 0.3f);
  HeightSampler s = sampler(img);
  for (double theta : {0.0, 45.0, 80.0, 89.0}) {
    ExactHit h = exact_hit(s, {0.4, 0.6}, view(theta, 30), 0.1);
    EXPECT_NEAR(h.d, 0.7, 1e-6) << theta;
  }
}

TEST(GroundTruth, RampMatchesTheAnalyticRoot) {
  // h(u) = u across texel centres (linear, so bilinear is exact): with V along +u the ray is
  // u(d) = u0 - d k, k = depth * tan(theta); hit where d = 1 - (u0 - d k)  =>  d = (1 - u0) / (1 - k).
  const int n = 64;
  Image img(n, n, 1);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) img.at(x, y, 0) = float((x + 0.5) / n);
  HeightSampler s = sampler(img, "clamp");
  double depth = 0.2, theta = 60.0, u0 = 0.7;
  double k = depth * std::tan(theta * M_PI / 180);
  ExactHit h = exact_hit(s, {u0, 0.5}, view(theta, 0), depth);
  EXPECT_NEAR(h.d, (1 - u0) / (1 - k), 1e-4);
}

TEST(GroundTruth, AgreesWithDenseSearchOnShippedMaps) {
  for (const char* map : {"smooth_height.png", "spikes_height.png", "steps_height.png", "noise_height.png", "npot_height.png"}) {
    std::string err;
    auto img = load_image(test::texture(map), &err);
    ASSERT_TRUE(img) << err;
    for (const char* wrap : {"repeat", "clamp"}) {
      HeightSampler s = sampler(*img, wrap);
      for (double theta : {0.0, 30.0, 60.0, 80.0, 85.0, 89.0}) {
        int agree = 0, total = 0;
        double worst = 0;
        for (int j = 0; j < 16; ++j)
          for (int i = 0; i < 16; ++i) {
            glm::dvec2 uv0((i + 0.5) / 16, (j + 0.5) / 16);
            glm::dvec3 V = view(theta, 17 + 23 * i);
            ExactHit e = exact_hit(s, uv0, V, 0.05), d = dense_hit(s, uv0, V, 0.05, 16);
            double texels = glm::length((e.uv - d.uv) * glm::dvec2(img->width, img->height));
            worst = std::max(worst, texels);
            agree += texels < 0.01;
            ++total;
          }
        // The dense search can step over a sliver thinner than 1/16 texel that the exact method finds.
        EXPECT_GE(agree, total - 2) << map << " " << wrap << " " << theta << ": worst " << worst << " texels";
      }
    }
  }
}

TEST(GroundTruth, LinearAndPomErrorsShrinkAsStepsGrow) {
  std::string err;
  auto img = load_image(test::texture("stones_height.png"), &err);
  ASSERT_TRUE(img) << err;
  for (const char* stage : {"linear", "pom"}) {
    double previous = 1e9;
    for (int steps : {4, 16, 64, 256}) {
      test::Builder b;
      int tex = b.node("texture", {{"file", Value::tex("x")}});
      int h = b.node("height");
      int st = b.node(stage, {{"depth", Value::f(0.05)}, {"min_steps", Value::i(steps)}, {"max_steps", Value::i(steps)}});
      b.link(tex, "tex", h, "map").link(h, "field", st, "field");
      HeightSampler s = HeightSampler::from_graph(b.g, h, &*img);
      double sum = 0;
      int n = 0;
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i) {
          glm::dvec2 uv0((i + 0.5) / 24, (j + 0.5) / 24);
          glm::dvec3 V = view(70, 40);
          CpuHit c = cpu_stage(b.g, st, s, glm::vec2(uv0), glm::vec3(V));
          ExactHit e = exact_hit(s, uv0, V, 0.05);
          sum += glm::length((glm::dvec2(c.uv) - e.uv) * 512.0);
          ++n;
        }
      double mean = sum / n;
      EXPECT_LT(mean, previous) << stage << " " << steps << " steps";
      previous = mean;
    }
    // At 70 degrees the ray crosses ~70 texels: 256 linear steps are ~0.27 texel apart, so the linear
    // search is off by about half a step; POM's segment intersection is far closer.
    EXPECT_LT(previous, std::string(stage) == "pom" ? 0.02 : 0.2) << stage << " at 256 steps";
  }
}

TEST(GroundTruth, GridIsThreadedAndDeterministic) {
  std::string err;
  auto img = load_image(test::texture("noise_height.png"), &err);
  ASSERT_TRUE(img);
  HeightSampler s = sampler(*img);
  auto a = exact_grid(s, 32, view(60, 10), 0.05, 1), b = exact_grid(s, 32, view(60, 10), 0.05, 4);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].d, b[k].d);
}

// The conventions' constants are written once in C++ (core/model/conventions.hpp) and once in GLSL
// (shaders/common/math.glsl): the two must say the same.
TEST(Conventions, GlslConstantsMatchTheCore) {
  std::ifstream in(resource_dirs().shaders / "common" / "math.glsl");
  ASSERT_TRUE(in) << "shaders/common/math.glsl";
  std::map<std::string, std::string> defines;
  for (std::string line; std::getline(in, line);) {
    std::istringstream s(line);
    std::string hash, name, value;
    if (s >> hash >> name >> value && hash == "#define") defines[name] = value;
  }
  ASSERT_TRUE(defines.count("RELIEF_STEP_CAP"));
  ASSERT_TRUE(defines.count("RELIEF_MIN_VZ"));
  EXPECT_EQ(std::stoi(defines["RELIEF_STEP_CAP"]), kStepCap);
  EXPECT_DOUBLE_EQ(std::stod(defines["RELIEF_MIN_VZ"]), kMinVz);
}

TEST(Conventions, ViewVectorAndEntryShift) {
  // Head-on is +z; 90 deg at azimuth 0 is +x, at azimuth 90 +y; always unit length.
  EXPECT_NEAR(glm::length(view_vector(0, 0) - glm::dvec3(0, 0, 1)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(view_vector(90, 0) - glm::dvec3(1, 0, 0)), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(view_vector(90, 90) - glm::dvec3(0, 1, 0)), 0.0, 1e-12);
  for (double t : {10.0, 45.0, 89.0})
    for (double p : {-90.0, 30.0, 200.0}) EXPECT_NEAR(glm::length(view_vector(t, p)), 1.0, 1e-12);
  // A polygon at the top surface enters where it is; one at reference r enters (1 - r) * depth * V.xy / V.z away,
  // the same displacement the exact ray takes to descend by (1 - r) * depth.
  glm::dvec3 V = view_vector(60, 30);
  EXPECT_EQ(entry_shift(V, 0.1, 1.0), glm::dvec2(0.0));
  glm::dvec2 s = entry_shift(V, 0.1, 0.5);
  EXPECT_NEAR(s.x, 0.5 * 0.1 * V.x / V.z, 1e-15);
  EXPECT_NEAR(s.y, 0.5 * 0.1 * V.y / V.z, 1e-15);
  // Grazing rays are clamped at kMinVz, as the stages clamp them.
  glm::dvec2 g = entry_shift(glm::dvec3(1, 0, 0), 0.1, 0.0);
  EXPECT_NEAR(g.x, 0.1 / kMinVz, 1e-6);
}
