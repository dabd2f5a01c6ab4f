// Every parallax stage on the GPU (trace mode: the generated GLSL a material uses) against the CPU
// reference of the same formula, and at the numerical extremes (docs/CONVENTIONS.md): always finite, always done.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/truth/ground_truth.hpp"
#include "core/truth/reference.hpp"
#include "gl/context.hpp"
#include "gl/renderer.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {

class Stages : public test::GLTest {};

std::optional<Image> load(const fs::path& p, std::string* e) { return load_image(p, e); }

struct StageGraph {
  Graph g;
  int height = -1, stage = -1;
};

// texture -> height -> stage, plus an output so the material is complete.
StageGraph stage_graph(const std::string& stage, const fs::path& height_file, std::map<std::string, Value> params,
                       const std::string& wrap = "repeat") {
  test::Builder b;
  StageGraph s;
  int out = b.node("output"), shade = b.node("shade");
  b.link(shade, "color", out, "color");
  int tex = b.node("texture", {{"file", Value::tex(height_file.string())}, {"wrap", Value::e(wrap)}});
  s.height = b.node("height");
  s.stage = b.node(stage, std::move(params));
  b.link(tex, "tex", s.height, "map").link(s.height, "field", s.stage, "field");
  s.g = b.g;
  return s;
}

glm::vec3 view_vector(float theta_deg, float phi_deg) {
  float t = glm::radians(theta_deg), p = glm::radians(phi_deg);
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

fs::path temp_exr(const std::string& name, const Image& img) {
  fs::path p = fs::temp_directory_path() / ("relief-stage-" + std::to_string(::getpid()) + "-" + name + ".exr");
  std::string err;
  EXPECT_TRUE(save_exr(p, img, {}, &err)) << err;
  return p;
}

Image constant(int w, int h, float v) {
  Image img(w, h, 1);
  std::fill(img.pixels.begin(), img.pixels.end(), v);
  return img;
}

}  // namespace

TEST_F(Stages, GpuMatchesTheCpuReferenceOfTheSameFormula) {
  // Tolerance: hit uv within 0.05 texel of the CPU reference for 97% of entry points. The rest are where a
  // search decision flips on a float rounding difference between the GPU's filtering and the CPU's, which
  // moves the hit by up to a search step; the fetch counts agree on the same fraction.
  const int n = 48;
  for (const char* map : {"smooth_height.png", "stones_height.png", "steps_height.png"}) {
    std::string err;
    auto img = load_image(test::texture(map), &err);
    ASSERT_TRUE(img) << err;
    for (const auto& id : test::kParallaxStages) {
      if (!test::has_cpu_twin(id)) continue;
      StageGraph sg = stage_graph(id, test::texture(map), {{"depth", Value::f(0.05)}});
      gl::Tracer tracer(load);
      ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << id << ": " << err;
      HeightSampler H = HeightSampler::from_graph(sg.g, sg.height, &*img);
      for (float theta : {0.0f, 45.0f, 70.0f}) {
        glm::vec3 V = view_vector(theta, 30.0f);
        Image gpu;
        ASSERT_TRUE(tracer.run(n, V, &gpu, &err)) << err;
        int close = 0, same_fetches = 0;
        float worst = 0;
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            glm::vec2 uv0((i + 0.5f) / n, (j + 0.5f) / n);
            CpuHit cpu = cpu_stage(sg.g, sg.stage, H, uv0, V);
            glm::vec2 g(gpu.at(i, j, 0), gpu.at(i, j, 1));
            ASSERT_TRUE(std::isfinite(g.x) && std::isfinite(g.y) && std::isfinite(gpu.at(i, j, 2)));
            float texels = glm::length((g - cpu.uv) * glm::vec2(img->width, img->height));
            worst = std::max(worst, texels);
            close += texels <= 0.05f;
            same_fetches += int(gpu.at(i, j, 3)) == cpu.fetches;
          }
        EXPECT_GE(close, int(0.97 * n * n)) << id << " on " << map << " at " << theta << " deg; worst " << worst << " texels";
        EXPECT_GE(same_fetches, int(0.97 * n * n)) << id << " on " << map << " at " << theta << " deg (fetch counts)";
      }
    }
  }
}

TEST_F(Stages, FetchCountsFollowTheCostModel) {
  // POM on a height map that is 0 everywhere: the ray reaches d = 1, so it takes n + 1 fetches with
  // n = round(mix(max_steps, min_steps, V.z)).
  fs::path p = temp_exr("zero", constant(16, 16, 0.0f));
  StageGraph sg = stage_graph("pom", p, {{"min_steps", Value::i(8)}, {"max_steps", Value::i(32)}});
  gl::Tracer tracer(load);
  std::string err;
  ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
  for (float theta : {0.0f, 60.0f, 85.0f}) {
    glm::vec3 V = view_vector(theta, 0.0f);
    Image out;
    ASSERT_TRUE(tracer.run(4, V, &out, &err));
    int expect = int(32 + (8 - 32) * V.z + 0.5f) + 1;
    EXPECT_EQ(int(out.at(1, 1, 3)), expect) << theta;
    EXPECT_NEAR(out.at(1, 1, 2), 1.0f, 1e-5f);
  }
  fs::remove(p);
}

TEST_F(Stages, ExtremesStayFiniteAndBounded) {
  struct Map { const char* name; Image img; };
  Image nan_map = constant(8, 8, 0.5f);
  for (int i = 0; i < 8; ++i) nan_map.at(i, i, 0) = std::nanf("");
  Image npot(317, 193, 1);
  for (int y = 0; y < 193; ++y)
    for (int x = 0; x < 317; ++x) npot.at(x, y, 0) = 0.5f + 0.5f * std::sin(x * 0.3f) * std::cos(y * 0.2f);
  Map maps[] = {{"all0", constant(16, 16, 0.0f)}, {"all1", constant(16, 16, 1.0f)}, {"nan", nan_map},
                {"1x1", constant(1, 1, 0.3f)}, {"317x193", npot}};
  const glm::vec3 views[] = {view_vector(89.0f, 20.0f), view_vector(89.9f, 200.0f), {1.0f, 0.0f, 0.0f},
                             glm::normalize(glm::vec3(0.6f, 0.3f, -0.5f)), {0.0f, 0.0f, 1.0f}};
  // Zero, negative and huge counts, as a slider could send them: set straight on the uniforms.
  const int counts[] = {0, -5, 100000};
  for (const auto& m : maps) {
    fs::path p = temp_exr(m.name, m.img);
    for (const auto& id : test::kParallaxStages)
      for (double depth : {0.0, 0.2, 10.0}) {
        StageGraph sg = stage_graph(id, p, {{"depth", Value::f(depth)}});
        gl::Tracer tracer(load);
        std::string err;
        ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << id << ": " << err;
        for (int c : counts) {
          for (const char* param : {"min_steps", "max_steps", "refine_steps", "iterations", "max_iterations"})
            tracer.set_param(sg.stage, param, Value::i(c));
          for (const glm::vec3& V : views)
            for (glm::vec2 offset : {glm::vec2(0.0f), glm::vec2(1000.25f, -2000.5f)}) {
              Image out;
              ASSERT_TRUE(tracer.run(8, V, &out, &err, offset)) << err;
              for (float v : out.pixels)
                ASSERT_TRUE(std::isfinite(v)) << id << " map " << m.name << " depth " << depth << " count " << c
                                              << " V (" << V.x << ", " << V.y << ", " << V.z << ")";
              for (int k = 0; k < 8 * 8; ++k) {
                float d = out.pixels[k * 4 + 2], fetches = out.pixels[k * 4 + 3];
                ASSERT_GE(d, 0.0f) << id;
                ASSERT_LE(d, 1.0f) << id;
                // The loop caps: 256 steps (5 fetches each at most), 8192 pyramid visits (4 fetches each).
                ASSERT_LE(fetches, !test::has_cpu_twin(id) ? 5.0f * 8192.0f + 16.0f : 5.0f * 257.0f) << id;
              }
            }
        }
      }
    fs::remove(p);
  }
}

TEST_F(Stages, GrazingRendersOfEveryStageAreFinite) {
  // The acceptance case: an 89 degree view with depth 0.2, through the real preview path, on a
  // mesh with mirrored and degenerate tangent frames as well as the plane.
  Mesh odd = make_plane(8);
  for (size_t i = 0; i < odd.vertices.size(); ++i) {
    if (i % 3 == 0) odd.vertices[i].tangent = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);    // degenerate
    if (i % 3 == 1) odd.vertices[i].tangent = glm::vec4(0.0f, 0.0f, 1.0f, -1.0f);   // parallel to N, mirrored
  }
  gl::Renderer r(load);
  for (const auto& id : test::kParallaxStages)
    for (int variant = 0; variant < 6; ++variant) {
      // Variants 0-4: each normal stage with the options off; 5: the normal map with every option on.
      if (test::light_run() && variant != 0 && variant != 5) continue;
      bool options = variant == 5;
      const test::Normals normals[] = {test::Normals::None, test::Normals::NormalMap, test::Normals::FromHeight,
                                       test::Normals::BumpScreen, test::Normals::BumpDifferences, test::Normals::NormalMap};
      std::map<std::string, Value> params = {{"depth", Value::f(0.2)}};
      if (options) {
        params["self_shadow"] = Value::e("soft");
        params["depth_offset"] = Value::b(true);
        params["lod_fade"] = Value::b(true);
      }
      Graph g = test::make_material(id, normals[variant], "stones_height.png", params);
      std::string err;
      ASSERT_TRUE(r.set_material(g, "test", &err)) << id << ": " << err;
      for (const Mesh* mesh : {static_cast<const Mesh*>(nullptr), static_cast<const Mesh*>(&odd)}) {
        gl::RenderOptions opt;
        opt.width = 96;
        opt.height = 64;
        opt.camera.view_angle_deg = 89.0f;
        opt.camera.distance = 1.2f;
        opt.custom_mesh = mesh;
        Image img;
        ASSERT_TRUE(r.render(opt, &img, &err)) << err;
        int covered = 0;
        for (int k = 0; k < img.width * img.height; ++k) {
          for (int c = 0; c < 4; ++c) ASSERT_TRUE(std::isfinite(img.pixels[k * 4 + c])) << id;
          covered += img.pixels[k * 4 + 3] > 0.5f;
        }
        EXPECT_GT(covered, 0) << id;
      }
    }
}

TEST_F(Stages, ErrorsStayWithinEachMethodsDocumentedBound) {
  // The bounds of docs/STAGES.md, against the exact intersection:
  //  - on flat maps (all 0, all 1, constant, 1x1): parallax, slope, iterative, pom and secant are exact
  //    (0.05 texel); linear is within one step, relief within a step / 2^refine, binary within the ray's
  //    length / 2^refine; offset-limited is off by exactly (1 - h) depth |V.xy| (1/V.z - 1);
  //  - on a non-flat 317x193 map, linear, pom and relief stay within one linear step along the ray (in
  //    texels) plus 0.05 wherever they did not land on a hidden surface.
  Image npot(317, 193, 1);
  for (int y = 0; y < 193; ++y)
    for (int x = 0; x < 317; ++x) npot.at(x, y, 0) = 0.5f + 0.4f * std::sin(x * 0.05f) * std::cos(y * 0.07f);
  struct Map { const char* name; Image img; bool flat; };
  Map maps[] = {{"all0", constant(16, 16, 0.0f), true}, {"all1", constant(16, 16, 1.0f), true},
                {"half", constant(24, 9, 0.5f), true}, {"1x1", constant(1, 1, 0.3f), true}, {"317x193", npot, false}};
  const int n = 24;
  for (const auto& m : maps) {
    fs::path p = temp_exr(std::string("bound-") + m.name, m.img);
    HeightSampler H;
    H.image = &m.img;
    for (const auto& id : test::kParallaxStages) {
      bool searched = id == "linear" || id == "pom" || id == "relief" || !test::has_cpu_twin(id);
      if (!m.flat && !searched) continue;
      for (double depth : {0.05, 0.2}) {
        StageGraph sg = stage_graph(id, p, {{"depth", Value::f(depth)}});
        gl::Tracer tracer(load);
        std::string err;
        ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
        for (float theta : {0.0f, 45.0f, 80.0f, 89.0f, 89.9f}) {
          glm::vec3 V = view_vector(theta, 35.0f);
          Image out;
          ASSERT_TRUE(tracer.run(n, V, &out, &err));
          auto exact = exact_grid(H, n, glm::dvec3(V), depth);
          float vz = std::max(V.z, 1e-4f);
          int steps = int(32 + (8 - 32) * std::clamp(V.z, 0.0f, 1.0f) + 0.5f);  // the default min/max steps
          double step_texels = glm::length(glm::dvec2(V.x, V.y) * depth / double(vz) / double(steps) *
                                           glm::dvec2(m.img.width, m.img.height));
          for (int k = 0; k < n * n; ++k) {
            glm::dvec2 uv(out.pixels[k * 4], out.pixels[k * 4 + 1]);
            const ExactHit& e = exact[k];
            double texels = glm::length((uv - e.uv) * glm::dvec2(m.img.width, m.img.height));
            glm::dvec2 uv0((k % n + 0.5) / n, (k / n + 0.5) / n);
            if (m.flat) {
              // Precision of float uvs far along a grazing ray: relative 1e-5 of the distance travelled.
              double slack = 1e-5 * glm::length((uv0 - e.uv) * glm::dvec2(m.img.width, m.img.height));
              double ray_texels = step_texels * steps;
              double bound = 0.05 + slack;
              if (id == "linear") bound += step_texels;             // the first sample below: one step
              if (id == "relief") bound += step_texels / 64.0;      // one step halved 6 times
              if (id == "binary") bound += ray_texels / 256.0;      // the whole ray halved 8 times
              if (id == "parallax_offset_limited") {
                // By design it drops the 1/V.z: its error on a flat floor at height h is exactly
                // (1 - h) * depth * |V.xy| * (1/V.z - 1).
                double h = m.img.pixels[0];
                bound += (1 - h) * depth * glm::length(glm::dvec2(V.x, V.y) * glm::dvec2(m.img.width, m.img.height)) *
                         (1.0 / vz - 1.0);
              }
              ASSERT_LE(texels, bound) << id << " on " << m.name << " at " << theta << " depth " << depth;
            } else if (!rises_above(H, uv0, glm::dvec3(V), depth, e.d, out.pixels[k * 4 + 2])) {
              ASSERT_LE(texels, step_texels + 0.05) << id << " at " << theta << " depth " << depth;
            }
          }
        }
      }
    }
    fs::remove(p);
  }
}

TEST_F(Stages, PrecomputedStagesMatchTheExactIntersection) {
  // Issue 5's bar: within 0.05 texel of the exact intersection of the bilinear height field for 99% of
  // entry points, none on a hidden surface (never past the first intersection), on every shipped height
  // map at 0, 45, 80 and 89 degrees, for every wrap mode.
  const int n = test::light_run() ? 32 : 64;
  for (const char* map : {"stones_height.png", "smooth_height.png", "spikes_height.png", "steps_height.png",
                          "noise_height.png", "npot_height.png"}) {
    std::string err;
    auto img = load_image(test::texture(map), &err);
    ASSERT_TRUE(img) << err;
    if (test::light_run() && std::string(map) != "stones_height.png" && std::string(map) != "npot_height.png") continue;
    for (const auto& stage : test::kParallaxStages)
    if (test::is_baked(stage))
    for (const char* wrap : {"repeat", "clamp", "mirror"}) {
      StageGraph sg = stage_graph(stage, test::texture(map), {{"depth", Value::f(0.05)}}, wrap);
      gl::Tracer tracer(load);
      ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
      HeightSampler H = HeightSampler::from_graph(sg.g, sg.height, &*img);
      for (float theta : {0.0f, 45.0f, 80.0f, 89.0f}) {
        glm::vec3 V = view_vector(theta, 30.0f);
        Image out;
        ASSERT_TRUE(tracer.run(n, V, &out, &err)) << err;
        auto exact = exact_grid(H, n, glm::dvec3(V), 0.05);
        int close = 0, hidden = 0;
        for (int k = 0; k < n * n; ++k) {
          glm::dvec2 uv(out.pixels[k * 4], out.pixels[k * 4 + 1]), uv0((k % n + 0.5) / n, (k / n + 0.5) / n);
          double texels = glm::length((uv - exact[k].uv) * glm::dvec2(img->width, img->height));
          close += texels <= 0.05;
          hidden += out.pixels[k * 4 + 2] > exact[k].d && rises_above(H, uv0, glm::dvec3(V), 0.05, exact[k].d, out.pixels[k * 4 + 2]);
        }
        EXPECT_GE(close, int(0.99 * n * n)) << stage << " " << map << " " << wrap << " " << theta;
        EXPECT_EQ(hidden, 0) << stage << " " << map << " " << wrap << " " << theta;
      }
    }
  }
}

TEST_F(Stages, ExactStagesAreWatertightOnTheThinMaps) {
  // Issue 28: single-texel spikes (some meeting at a corner) and one-texel walls at every orientation. A float
  // trace used to round away a contact the double-precision ground truth has, a ray that only touches a spike's
  // corner, and walk on to a hidden surface: texels at 89 deg, azimuth 30, 128^2 rays, depth 0.05 held one such
  // ray for pyramidal and for sphere on llvmpipe (this test failed on those stage files). The conservative tests (common/patch.glsl) take such a contact: no
  // ray may end on a hidden surface or on the floor past one, and 99% stay within 0.05 texel.
  struct View { float theta, azimuth; int n; };
  const std::vector<View> views = {{89.0f, 30.0f, 128}, {79.5f, 45.0f, 48}, {85.0f, 75.0f, 48}, {60.0f, 0.0f, 48}};
  for (const char* map : {"texels_height.png", "walls_height.png"}) {
    std::string err;
    auto img = load_image(test::texture(map), &err);
    ASSERT_TRUE(img) << err;
    for (const auto& stage : test::kParallaxStages) {
      if (!test::is_baked(stage)) continue;
      StageGraph sg = stage_graph(stage, test::texture(map), {{"depth", Value::f(0.05)}});
      gl::Tracer tracer(load);
      ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
      HeightSampler H = HeightSampler::from_graph(sg.g, sg.height, &*img);
      for (const View& v : views) {
        if (test::light_run() && v.n < 128 && std::string(map) == "walls_height.png") continue;
        glm::dvec3 V = view_vector(double(v.theta), double(v.azimuth));
        Image out;
        ASSERT_TRUE(tracer.run(v.n, glm::vec3(V), &out, &err)) << err;
        auto exact = exact_grid(H, v.n, V, 0.05);
        int close = 0, missed = 0, n = v.n;
        for (int k = 0; k < n * n; ++k) {
          glm::dvec2 uv(out.pixels[k * 4], out.pixels[k * 4 + 1]), uv0((k % n + 0.5) / n, (k / n + 0.5) / n);
          double texels = glm::length((uv - exact[k].uv) * glm::dvec2(img->width, img->height));
          close += texels <= 0.05;
          missed += texels > 1.0 && out.pixels[k * 4 + 2] > exact[k].d &&
                    rises_above(H, uv0, V, 0.05, exact[k].d, out.pixels[k * 4 + 2]);
        }
        EXPECT_GE(close, int(0.99 * n * n)) << stage << " " << map << " " << v.theta << " " << v.azimuth;
        EXPECT_EQ(missed, 0) << stage << " " << map << " " << v.theta << " " << v.azimuth;
      }
    }
  }
}

TEST_F(Stages, ExactStagesTakeAContactAtTheEntryBesideAPlateausEdge) {
  // A 32^2 map with a plateau at height 1 over texels 8..23 on a floor at 0. A ray entering on the plateau's edge
  // texel centre meets the surface at its entry (d = 0). The corner cone of the floor texel beside it is as wide as
  // the slope between them, so it touched the entry on its boundary and `cone` and `relaxed_cone` moved the ray away
  // over the slope to the floor (16 of 1024 rays at 20 degrees, azimuth 180: "no hit", 1.16 texels off).
  Image img(32, 32, 1);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i) img.pixels[j * 32 + i] = (i >= 8 && i <= 23 && j >= 8 && j <= 23) ? 1.0f : 0.0f;
  fs::path file = temp_exr("plateau32", img);
  for (const auto& stage : test::kParallaxStages) {
    if (!test::is_baked(stage)) continue;
    std::string err;
    StageGraph sg = stage_graph(stage, file, {{"depth", Value::f(0.1)}});
    gl::Tracer tracer(load);
    ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
    HeightSampler H = HeightSampler::from_graph(sg.g, sg.height, &img);
    for (float azimuth : {180.0f, 0.0f, 90.0f}) {
      const int n = 32;
      glm::dvec3 V = view_vector(20.0f, azimuth);
      Image out;
      ASSERT_TRUE(tracer.run(n, glm::vec3(V), &out, &err)) << err;
      auto exact = exact_grid(H, n, V, 0.1);
      int at_entry = 0, off = 0;
      for (int k = 0; k < n * n; ++k) {
        glm::dvec2 uv(out.pixels[k * 4], out.pixels[k * 4 + 1]);
        double texels = glm::length((uv - exact[k].uv) * 32.0);
        at_entry += exact[k].d == 0.0;
        if (texels > 0.05) ++off;
      }
      EXPECT_GT(at_entry, 0) << "the map has rays that meet the surface at their entry";
      EXPECT_EQ(off, 0) << stage << " azimuth " << azimuth;
    }
  }
  fs::remove(file);
}

TEST_F(Stages, ExactStagesTraceRaysEnteringOnThePeriodsEdge) {
  // Under repeat the precomputed stages fold the entry point into the map's period, p0 - floor(p0 / size) * size in
  // texel-centre coordinates; for a p0 just below 0 float rounds that to size itself, one cell past the map. The height
  // node's offset of -2^-26 puts the first column and row of a 32^2 grid on a 32^2 map there: p0 = -2^-21, which
  // folds to exactly 32.0. Every ray must still find the exact first intersection, whichever way it goes.
  Image img(32, 32, 1);
  for (int j = 0; j < 32; ++j)
    for (int i = 0; i < 32; ++i) img.pixels[j * 32 + i] = float((i * 7 + j * 13) % 11) / 11.0f;  // below 1: no contact at an entry
  fs::path file = temp_exr("period32", img);
  const double o = -std::ldexp(1.0, -26);
  for (const auto& stage : test::kParallaxStages) {
    if (!test::is_baked(stage)) continue;
    std::string err;
    StageGraph sg = stage_graph(stage, file, {{"depth", Value::f(0.05)}});
    sg.g.find(sg.height)->params["offset"] = Value::v2(o, o);
    gl::Tracer tracer(load);
    ASSERT_TRUE(tracer.set_stage(sg.g, sg.stage, "test", &err)) << err;
    HeightSampler H = HeightSampler::from_graph(sg.g, sg.height, &img);
    for (float azimuth : {0.0f, 180.0f, 225.0f}) {
      const int n = 32;
      glm::dvec3 V = view_vector(60.0f, azimuth);
      Image out;
      ASSERT_TRUE(tracer.run(n, glm::vec3(V), &out, &err)) << err;
      auto exact = exact_grid(H, n, V, 0.05);
      int off = 0, edge_off = 0;
      for (int k = 0; k < n * n; ++k) {
        glm::dvec2 uv(out.pixels[k * 4], out.pixels[k * 4 + 1]);
        if (glm::length((uv - exact[k].uv) * 32.0) <= 0.05) continue;
        ++off;
        edge_off += k % n == 0 || k / n == 0;
      }
      EXPECT_EQ(off, 0) << stage << " azimuth " << azimuth << ": " << edge_off << " of them entering on the edge";
    }
  }
  fs::remove(file);
}
