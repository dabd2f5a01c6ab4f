// Tests on a real headless GL context (Mesa's llvmpipe in CI): the RAII layer, compile/link logs,
// timer queries, and renders checked for real properties of the picture.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <fstream>
#include <type_traits>

#include "core/model/material_io.hpp"
#include "gl/context.hpp"
#include "gl/gl.hpp"
#include "gl/renderer.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;
namespace fs = std::filesystem;

static_assert(!std::is_copy_constructible_v<gl::Texture> && !std::is_copy_assignable_v<gl::Texture>);
static_assert(!std::is_copy_constructible_v<gl::Program> && !std::is_copy_assignable_v<gl::Program>);
static_assert(std::is_nothrow_move_constructible_v<gl::Buffer> && std::is_nothrow_move_assignable_v<gl::Buffer>);
static_assert(std::is_nothrow_move_constructible_v<gl::Framebuffer> && std::is_nothrow_move_assignable_v<gl::Query>);

namespace {

class GL : public test::GLTest {};

gl::Renderer make_renderer() {
  return gl::Renderer([](const fs::path& p, std::string* e) { return load_image(p, e); });
}

Image render(gl::Renderer& r, const Graph& g, const gl::RenderOptions& opt) {
  std::string err;
  EXPECT_TRUE(r.set_material(g, "test", &err)) << err;
  Image img;
  EXPECT_TRUE(r.render(opt, &img, &err)) << err;
  return img;
}

// Mean absolute RGB difference over the pixels in [x0, x1) x [y0, y1) that both images cover.
double mean_diff(const Image& a, const Image& b, int x0, int x1, int y0, int y1, int* count = nullptr) {
  double sum = 0;
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      if (a.at(x, y, 3) < 0.999f || b.at(x, y, 3) < 0.999f) continue;
      for (int c = 0; c < 3; ++c) sum += std::fabs(a.at(x, y, c) - b.at(x, y, c));
      ++n;
    }
  if (count) *count = n;
  return n ? sum / (3.0 * n) : 0.0;
}

fs::path write_temp(const std::string& name, const Image& img) {
  fs::path p = fs::temp_directory_path() / ("relief-gl-" + std::to_string(::getpid()) + "-" + name);
  std::string err;
  EXPECT_TRUE(save_png(p, img, &err, 16)) << err;
  return p;
}

}  // namespace

TEST_F(GL, ContextIsOpenGL45Core) {
  GLint major = 0, minor = 0, profile = 0;
  glGetIntegerv(GL_MAJOR_VERSION, &major);
  glGetIntegerv(GL_MINOR_VERSION, &minor);
  glGetIntegerv(GL_CONTEXT_PROFILE_MASK, &profile);
  EXPECT_GE(major * 10 + minor, 45) << ctx_->version();
  EXPECT_TRUE(profile & GL_CONTEXT_CORE_PROFILE_BIT);
}

TEST_F(GL, ObjectsAreMoveOnlyAndFreeTheirNames) {
  gl::Texture a = gl::make_texture(GL_TEXTURE_2D);
  GLuint id = a.id();
  ASSERT_NE(id, 0u);
  EXPECT_TRUE(glIsTexture(id));
  gl::Texture b = std::move(a);
  EXPECT_EQ(a.id(), 0u);  // moved-from equals the "no object" state
  EXPECT_FALSE(a);
  EXPECT_EQ(b.id(), id);
  gl::Texture c;
  c = std::move(b);
  EXPECT_EQ(c.id(), id);
  c.reset();
  EXPECT_FALSE(glIsTexture(id));
  gl::Buffer buf = gl::make_buffer();
  GLuint bid = buf.id();
  { gl::Buffer gone = std::move(buf); }
  EXPECT_FALSE(glIsBuffer(bid));
}

TEST_F(GL, CompileAndLinkErrorsCarryTheDriversLog) {
  std::string log;
  auto bad = gl::compile_shader(GL_FRAGMENT_SHADER, "#version 450 core\nvoid main() { undeclared_name = 1.0; }\n", &log);
  EXPECT_FALSE(bad);
  EXPECT_NE(log.find("undeclared_name"), std::string::npos) << log;
  auto vs = gl::compile_shader(GL_VERTEX_SHADER, "#version 450 core\nout vec3 v_x;\nvoid main() { v_x = vec3(1); gl_Position = vec4(0); }\n", &log);
  auto fs = gl::compile_shader(GL_FRAGMENT_SHADER, "#version 450 core\nin vec4 v_x;\nout vec4 o;\nvoid main() { o = v_x; }\n", &log);
  ASSERT_TRUE(vs && fs) << log;
  auto prog = gl::link_program(*vs, *fs, &log);
  EXPECT_FALSE(prog);
  EXPECT_FALSE(log.empty());
}

TEST_F(GL, TimerQueryMeasuresSomething) {
  gl::TimerQuery q;
  q.begin();
  glClear(GL_COLOR_BUFFER_BIT);
  q.end();
  double ms = q.milliseconds();
  EXPECT_GE(ms, 0.0);
  EXPECT_LT(ms, 10000.0);
}

TEST_F(GL, DefaultMaterialRendersFiniteAndCovered) {
  gl::Renderer r = make_renderer();
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  gl::RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  for (MeshKind mesh : {MeshKind::Plane, MeshKind::Sphere, MeshKind::Cube, MeshKind::Torus}) {
    opt.mesh = mesh;
    Image img = render(r, *def.graph, opt);
    ASSERT_EQ(img.width, 320);
    int covered = 0, black = 0, nonfinite = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        float a = img.at(x, y, 3);
        bool bad = false;
        for (int c = 0; c < 4; ++c) bad |= !std::isfinite(img.at(x, y, c));
        nonfinite += bad;
        if (a < 0.999f) continue;
        ++covered;
        if (img.at(x, y, 0) + img.at(x, y, 1) + img.at(x, y, 2) < 0.02f) ++black;
      }
    EXPECT_EQ(nonfinite, 0) << to_string(mesh);
    EXPECT_GT(covered, img.width * img.height / 10) << to_string(mesh);
    EXPECT_EQ(black, 0) << to_string(mesh) << ": black pixels where the mesh covers the image";
  }
}

TEST_F(GL, DisplacementAppearsWhereTheHeightMapSaysAndByTheRightAmount) {
  // Height 1 (the top surface: no displacement) for u < 0.5, 0.2 for u >= 0.5. The colour map is a ramp
  // colour = v, shown unlit, so displaced minus flat colour is the uv shift along v that POM applied.
  // Looking along +v from view angle t, POM's shift on a flat floor is (1 - h) * depth * tan(t).
  const int n = 128;
  Image height(n, n, 1), ramp(n, n, 3);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      height.at(x, y, 0) = x < n / 2 ? 1.0f : 0.2f;
      for (int k = 0; k < 3; ++k) ramp.at(x, y, k) = (y + 0.5f) / n;
    }
  fs::path hp = write_temp("half_height.png", height), cp = write_temp("ramp.png", ramp);
  const double depth = 0.1;
  // POM and vertex displacement (the real geometry, on a dense plane) must both show it.
  std::string stage = "pom";
  auto material = [&](double d) {
    test::Builder b;
    int out = b.node("output");
    int ht = b.node("texture", {{"file", Value::tex(hp.string())}, {"wrap", Value::e("clamp")}});
    int ct = b.node("texture", {{"file", Value::tex(cp.string())}, {"wrap", Value::e("clamp")}});
    std::map<std::string, Value> params = {{"depth", Value::f(d)}};
    if (stage == "pom") params["min_steps"] = Value::i(32);
    int h = b.node("height"), pom = b.node(stage, params), s = b.node("sample");
    b.link(ht, "tex", h, "map").link(h, "field", pom, "field").link(ct, "tex", s, "map").link(pom, "uv", s, "uv");
    b.link(s, "rgba", out, "color");
    return b.g;
  };
  gl::Renderer r = make_renderer();
  gl::RenderOptions opt;
  opt.width = 256;
  opt.height = 192;
  opt.samples = 1;
  opt.camera.distance = 9.0f;  // nearly orthographic: every pixel sees about the same V
  opt.camera.fov_deg = 10.0f;
  for (const char* which : {"pom", "vertex"}) {
  for (float angle : {0.0f, 50.0f}) {
    stage = which;
    opt.camera.view_angle_deg = angle;
    Image displaced = render(r, material(depth), opt);
    Image flat = render(r, material(0.0), opt);
    int nl = 0, nr = 0;
    int y0 = opt.height / 4, y1 = opt.height * 3 / 4;
    double left = mean_diff(displaced, flat, 0, opt.width * 2 / 5, y0, y1, &nl);
    double right = mean_diff(displaced, flat, opt.width * 3 / 5, opt.width, y0, y1, &nr);
    ASSERT_GT(nl, 500);
    ASSERT_GT(nr, 500);
    EXPECT_LT(left, 1e-3) << stage << ": height 1 must not move (view " << angle << ")";
    double expected = (1.0 - 0.2) * depth * std::tan(angle * M_PI / 180.0);
    // The camera's 10-degree field of view spreads the view angle by about +-5 degrees across the image.
    EXPECT_NEAR(right, expected, 0.2 * expected + 0.006) << stage << ": view " << angle;
    std::printf("%s at %g deg: shift %.4f (expected %.4f)\n", stage.c_str(), angle, right, expected);
  }
  }
  fs::remove(hp);
  fs::remove(cp);
}

TEST_F(GL, BrokenMaterialKeepsThePreviousOneAndNamesTheNode) {
  gl::Renderer r = make_renderer();
  std::string err;
  Graph good = test::make_material("pom", test::Normals::NormalMap);
  ASSERT_TRUE(r.set_material(good, "good.json", &err)) << err;
  const std::string before = r.shader()->fragment.text;
  Graph bad = good;
  for (auto& n : bad.nodes)
    if (n.type == "texture") n.params["file"] = Value::tex("../textures/nope.png");
  EXPECT_FALSE(r.set_material(bad, "bad.json", &err));
  EXPECT_NE(err.find("bad.json"), std::string::npos) << err;
  EXPECT_NE(err.find("nope.png"), std::string::npos) << err;
  EXPECT_EQ(r.shader()->fragment.text, before);
  Image img;
  EXPECT_TRUE(r.render({}, &img, &err)) << err;
}

// A texture that exists but cannot be decoded fails in the image loader, after code generation: the build report
// names its node (the editor puts the error there), not only the message's text.
TEST_F(GL, AnUnreadableTextureIsReportedOnItsNode) {
  gl::Renderer r = make_renderer();
  std::string err;
  Graph g = test::make_material("pom", test::Normals::NormalMap);
  fs::path dir = fs::temp_directory_path() / ("relief_badtex_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::ofstream(dir / "garbage.png") << "not a png at all";
  int node = -1;
  for (auto& n : g.nodes)
    if (n.type == "texture" && node < 0) {
      n.params["file"] = Value::tex((dir / "garbage.png").string());
      node = n.id;
    }
  ASSERT_GE(node, 0);
  gl::BuildReport rep;
  EXPECT_FALSE(r.set_material(g, "garbage.json", &err, {}, &rep));
  EXPECT_EQ(rep.error_node, node) << err;
  EXPECT_NE(err.find("node " + std::to_string(node)), std::string::npos) << err;
  fs::remove_all(dir);
}

// Vertex displacement is the reference the per-pixel methods are compared against: on the plane it shows
// what the exact per-pixel tracer shows, and on the sphere it moves the silhouette, which no per-pixel method can.
TEST_F(GL, VertexDisplacementMatchesTheExactTracerAndMovesTheSilhouette) {
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  auto with = [&](const std::string& type) {
    Graph g = *def.graph;
    for (auto& n : g.nodes)
      if (n.type == "pom") {
        n.type = type;
        n.params = {{"depth", Value::f(0.06)}};
      }
    return g;
  };
  gl::Renderer r = make_renderer();
  gl::RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  opt.samples = 1;
  for (float angle : {0.0f, 45.0f, 65.0f}) {
    opt.camera.view_angle_deg = angle;
    Image v = render(r, with("vertex"), opt), p = render(r, with("pyramidal"), opt), flat = render(r, with("parallax"), opt);
    // The middle of the image (away from the plane's edges, where only the geometry moves).
    int n = 0;
    double d_exact = mean_diff(v, p, 100, 220, 80, 160, &n);
    ASSERT_GT(n, 5000);
    double d_flat = mean_diff(v, flat, 100, 220, 80, 160);
    std::printf("view %g: vertex vs pyramidal %.4f, vs parallax %.4f\n", angle, d_exact, d_flat);
    EXPECT_LT(d_exact, 0.03) << "view " << angle;
    if (angle > 0) {
      EXPECT_LT(d_exact, 0.5 * d_flat) << "the exact tracer is closer to the geometry than one-step parallax";
    }
  }
  opt.mesh = MeshKind::Sphere;
  opt.camera.view_angle_deg = 60.0f;
  auto coverage = [](const Image& img) {
    int c = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) c += img.at(x, y, 3) > 0.5f;
    return c;
  };
  int cv = coverage(render(r, with("vertex"), opt)), cp = coverage(render(r, with("pyramidal"), opt));
  std::printf("sphere coverage: vertex %d, pyramidal %d\n", cv, cp);
  EXPECT_LT(cv, cp) << "the displaced sphere is smaller: its surface moved inward";
  EXPECT_GT(cv, cp * 9 / 10);
  // Extremes: zero and huge depth, the coarsest and a fine grid, at a grazing view, on every mesh: finite.
  opt.camera.view_angle_deg = 89.0f;
  for (MeshKind mesh : {MeshKind::Plane, MeshKind::Sphere, MeshKind::Cube, MeshKind::Torus})
    for (double depth : {0.0, 10.0})
      for (int res : {8, 512}) {
        Graph g = with("vertex");
        g.find(6)->params = {{"depth", Value::f(depth)}, {"resolution", Value::i(res)}};
        opt.mesh = mesh;
        Image img = render(r, g, opt);
        int bad = 0;
        for (float x : img.pixels) bad += !std::isfinite(x);
        EXPECT_EQ(bad, 0) << to_string(mesh) << " depth " << depth << " resolution " << res;
      }
}

TEST_F(GL, StructuralRebuildsReuseTheHeightMapAndItsBakeUntilTheFileChanges) {
  // The renderer's CPU half (prepare_material) keeps decoded images and baked structures: a structural edit that
  // leaves the height data alone reads no file and bakes nothing; a new height file is read and baked again.
  std::string err;
  auto stones = load_image(test::texture("stones_height.png"), &err);
  ASSERT_TRUE(stones) << err;
  fs::path height = write_temp("reuse-height.png", *stones);
  test::Builder b;
  int out = b.node("output"), shade = b.node("shade");
  b.link(shade, "color", out, "color");
  int tex = b.node("texture", {{"file", Value::tex(height.string())}});
  int h = b.node("height");
  int p = b.node("pyramidal", {{"depth", Value::f(0.05)}});
  int nfh = b.node("normal_from_height");
  b.link(tex, "tex", h, "map").link(h, "field", p, "field").link(h, "field", nfh, "field").link(p, "uv", nfh, "uv");
  b.link(nfh, "normal", shade, "normal");
  gl::Renderer r = make_renderer();
  ASSERT_TRUE(r.set_material(b.g, "test", &err)) << err;
  int reads = r.prepare_cache().image_reads, bakes = r.prepare_cache().bakes_run;
  EXPECT_EQ(bakes, 1);
  EXPECT_GE(reads, 1);
  // Structural edits: self-shadowing on, then another normal stage; the height map and its bake are reused.
  b.g.find(p)->params["self_shadow"] = Value::e("hard");
  ASSERT_TRUE(r.set_material(b.g, "test", &err)) << err;
  b.g.find(nfh)->type = "bump";
  ASSERT_TRUE(r.set_material(b.g, "test", &err)) << err;
  EXPECT_EQ(r.prepare_cache().image_reads, reads);
  EXPECT_EQ(r.prepare_cache().bakes_run, bakes);
  // A parameter the bake reads (the height node's invert) bakes again, from the cached image.
  b.g.find(h)->params["invert"] = Value::b(true);
  ASSERT_TRUE(r.set_material(b.g, "test", &err)) << err;
  EXPECT_EQ(r.prepare_cache().image_reads, reads);
  EXPECT_EQ(r.prepare_cache().bakes_run, bakes + 1);
  // A new height file (another size, so its signature differs even within one clock tick): read and baked.
  Image small(64, 48, 1);
  for (size_t i = 0; i < small.pixels.size(); ++i) small.pixels[i] = float(i % 7) / 7.0f;
  write_temp("reuse-height.png", small);
  ASSERT_TRUE(r.set_material(b.g, "test", &err)) << err;
  EXPECT_EQ(r.prepare_cache().image_reads, reads + 1);
  EXPECT_EQ(r.prepare_cache().bakes_run, bakes + 2);
  fs::remove(height);
}
