// The scene's pixels (bench/scene_stats): a plane seen head-on has the footprint the camera's geometry gives, and a
// plane seen from its edge has its view angle; the histograms count what they say.
#include <gtest/gtest.h>

#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

#include "bench/scene_stats.hpp"
#include "core/model/material_io.hpp"
#include "gl/renderer.hpp"
#include "gl_fixture.hpp"
#include "io/image_io.hpp"
#include "io/scene_io.hpp"
#include "scene_files.hpp"

namespace relief {
namespace {

class SceneStatsTest : public test::GLTest {};

using test::camera_at;
using test::plane_scene;  // the built-in plane, 2 x 2 world units, uv 0..1 over it

TEST_F(SceneStatsTest, APlaneSeenHeadOnHasTheFootprintOfItsPixels) {
  Scene s = plane_scene();
  const float dist = 3.0f, yfov = glm::radians(30.0f);
  const int w = 96, h = 96;
  bench::ScenePixels px;
  std::string err;
  ASSERT_TRUE(bench::scene_pixels(s, camera_at({0, 0, dist}, {0, 0, 0}, yfov), w, h, glm::vec2(256.0f), &px, &err)) << err;
  // One pixel at the image centre spans 2 dist tan(yfov / 2) / h world units; the plane has 0.5 uv per world unit.
  double want = 256.0 * 0.5 * 2.0 * dist * std::tan(yfov / 2.0) / h;
  size_t centre = size_t(h / 2) * w + w / 2;
  ASSERT_TRUE(std::isfinite(px.footprint[centre]));
  EXPECT_NEAR(px.footprint[centre], want, want * 0.01);
  EXPECT_NEAR(px.stretch[centre], want, want * 0.01);  // square pixels head-on: both axes alike
  EXPECT_LT(px.angle_deg[centre], 1.0f);
  // The plane covers a 2 x 2 square: 2 / (2 dist tan(15 deg)) of the image's height, all of it here (1.24 > 1).
  EXPECT_EQ(px.covered, long(w) * h);
  bench::SceneStats st = bench::summarize(px, "test");
  EXPECT_NEAR(st.coverage, 1.0, 1e-9);
  // The image's corners are atan(tan(15 deg) sqrt(2)) = 20.75 degrees off the axis: every pixel in the first five
  // bins (below 25 degrees), and some in the fifth.
  long low = 0;
  for (int b = 0; b < 5; ++b) low += st.angle.counts[b];
  EXPECT_EQ(low, st.covered);
  EXPECT_GT(st.angle.counts[4], 0);
  EXPECT_LT(st.angle_p95, 20.75);
  EXPECT_NEAR(st.footprint_p50, want, want * 0.05);
  EXPECT_EQ(st.minified, 1.0);  // 2.2 texels per pixel everywhere
  EXPECT_EQ(st.grazing_magnified, 0.0);
}

TEST_F(SceneStatsTest, AGrazingViewHasItsAngleAndAStretchedFootprint) {
  Scene s = plane_scene();
  // From 80 degrees off the normal, looking at the centre.
  float t = glm::radians(80.0f);
  glm::vec3 eye(0.0f, -3.0f * std::sin(t), 3.0f * std::cos(t));
  bench::ScenePixels px;
  std::string err;
  ASSERT_TRUE(bench::scene_pixels(s, camera_at(eye, {0, 0, 0}, glm::radians(20.0f)), 64, 64, glm::vec2(64.0f), &px, &err)) << err;
  size_t centre = size_t(32) * 64 + 32;
  ASSERT_TRUE(std::isfinite(px.angle_deg[centre]));
  EXPECT_NEAR(px.angle_deg[centre], 80.0f, 0.5f);
  // Foreshortened by 1 / cos(80 deg) along v: the long axis about 5.8 times the short one, the area's root 2.4 times.
  float shorter = px.footprint[centre] * px.footprint[centre] / px.stretch[centre];
  EXPECT_NEAR(px.stretch[centre] / shorter, 1.0f / std::cos(t), 0.3f);
  bench::SceneStats st = bench::summarize(px, "grazing");
  EXPECT_GT(st.coverage, 0.0);
  EXPECT_LT(st.coverage, 1.0);
  long total = 0;
  for (long c : st.angle.counts) total += c;
  EXPECT_EQ(total, st.covered);
  EXPECT_GE(st.angle_p50, 75.0);
}

TEST_F(SceneStatsTest, TheRenderCoversWhatTheStatisticsCountThroughEveryCamera) {
  // relief render --scene's path (RenderOptions::scene, use_scene_camera) against the statistics' own rasterisation:
  // the same pixels covered, through each of the room's cameras, and a camera turned away covers none.
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(test::scene_file("room.gltf"), &s, &err)) << err;
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  gl::Renderer r([](const std::filesystem::path& p, std::string* e) { return load_image(p, e); });
  ASSERT_TRUE(r.set_material(*def.graph, "default", &err)) << err;
  const int w = 96, h = 72;
  for (const auto& cam : s.cameras) {
    gl::RenderOptions opt;
    opt.width = w;
    opt.height = h;
    opt.samples = 1;
    opt.scene = &s;
    gl::use_scene_camera(opt, cam);
    Image img;
    ASSERT_TRUE(r.render(opt, &img, &err)) << err;
    long covered = 0;
    for (int i = 0; i < w * h; ++i) covered += img.pixels[size_t(i) * 4 + 3] > 0.5f;
    bench::ScenePixels px;
    ASSERT_TRUE(bench::scene_pixels(s, cam, w, h, glm::vec2(512.0f), &px, &err)) << err;
    EXPECT_GT(covered, w * h / 2) << cam.name;
    // The material's depth offset and silhouettes move a few edge pixels; the rest agree.
    EXPECT_NEAR(double(covered), double(px.covered), 0.03 * w * h) << cam.name;
  }
  SceneCamera away = s.cameras.front();
  away.world = away.world * glm::rotate(glm::mat4(1.0f), glm::radians(180.0f), glm::vec3(0, 1, 0));
  away.world[3] = glm::vec4(0.0f, -40.0f, 1.0f, 1.0f);  // outside the room, looking out
  bench::ScenePixels px;
  ASSERT_TRUE(bench::scene_pixels(s, away, w, h, glm::vec2(512.0f), &px, &err)) << err;
  EXPECT_EQ(px.covered, 0);
}

}  // namespace
}  // namespace relief
