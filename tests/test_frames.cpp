// The two reference frames (docs/FRAMES.md): a tangent-space normal map converted to object space renders as the
// original where every texel belongs to one place of the mesh, and breaks where the lecture says object space
// breaks (repeated uvs, a deformed mesh); the per-vertex tangents are the surface's uv derivatives.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <vector>
#include <filesystem>

#include "core/geometry/frames.hpp"
#include "core/geometry/mesh.hpp"
#include "gl/renderer.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {

class Frames : public test::GLTest {};

// texture -> normal stage -> shade <- sample(albedo): the lighting shows the normals.
Graph normals_material(const std::string& stage, const fs::path& normal_file) {
  test::Builder b;
  int ntex = b.node("texture", {{"file", Value::tex(normal_file.string())}});
  int n = b.node(stage);
  int ctex = b.node("texture", {{"file", Value::tex("../textures/stones_albedo.png")}});
  int s = b.node("sample");
  int shade = b.node("shade", {{"specular", Value::f(0.3)}, {"shininess", Value::f(24.0)}});
  int out = b.node("output");
  b.link(ntex, "tex", n, "map").link(ctex, "tex", s, "map").link(n, "normal", shade, "normal");
  b.link(s, "rgb", shade, "albedo").link(shade, "color", out, "color");
  return b.g;
}

Image draw(gl::Renderer& r, const Graph& g, const gl::RenderOptions& opt) {
  std::string err;
  EXPECT_TRUE(r.set_material(g, "test", &err)) << err;
  Image img;
  EXPECT_TRUE(r.render(opt, &img, &err)) << err;
  return img;
}

// Mean absolute RGB difference (0..1) over the pixels both images cover fully.
double mean_diff(const Image& a, const Image& b) {
  double sum = 0;
  long n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      if (a.at(x, y, 3) < 0.999f || b.at(x, y, 3) < 0.999f) continue;
      for (int c = 0; c < 3; ++c) sum += std::fabs(a.at(x, y, c) - b.at(x, y, c));
      ++n;
    }
  return n ? sum / (3.0 * n) : 1.0;
}

struct Pair {
  Image tangent, object;
  NormalConversion stats;
};

Pair render_both(MeshKind kind, const Mesh* custom_for_render = nullptr, const Mesh* bake_mesh = nullptr) {
  std::string err;
  auto tangent_map = load_image(test::assets_dir() / "textures" / "stones_normal.png", &err);
  EXPECT_TRUE(tangent_map) << err;
  Mesh mesh = bake_mesh ? *bake_mesh : make_mesh(kind);
  Pair p;
  Image object_map;
  p.stats = convert_normal_map(*tangent_map, mesh, NormalSpace::Object, &object_map);
  fs::path file = fs::temp_directory_path() / ("relief-frames-" + std::to_string(::getpid()) + "-" +
                                               std::string(to_string(kind)) + (custom_for_render ? "-deformed" : "") + ".png");
  EXPECT_TRUE(save_png(file, object_map, &err, 16)) << err;
  gl::Renderer r([](const fs::path& f, std::string* e) { return load_image(f, e); });
  gl::RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  opt.mesh = kind;
  opt.custom_mesh = custom_for_render;
  opt.camera.distance = 3.2f;
  opt.camera.view_angle_deg = 50.0f;
  p.tangent = draw(r, normals_material("normal_map", "../textures/stones_normal.png"), opt);
  p.object = draw(r, normals_material("normal_map_object", file), opt);
  fs::remove(file);
  return p;
}

}  // namespace

// With RELIEF_FRAMES_PICTURES=DIR the renders are also written as one picture (docs/images/frames.png): a column
// per case, tangent space above, object space below.
void picture(const std::string& name, const Pair& p) {
  static std::vector<std::pair<std::string, Pair>> cells;
  const char* dir = std::getenv("RELIEF_FRAMES_PICTURES");
  if (!dir) return;
  cells.push_back({name, p});
  if (cells.size() < 4) return;
  int w = p.tangent.width, h = p.tangent.height;
  Image grid(w * 4, h * 2, 4);
  for (size_t c = 0; c < cells.size() && c < 4; ++c)
    for (int row = 0; row < 2; ++row) {
      Image img = row == 0 ? cells[c].second.object : cells[c].second.tangent;  // GL order: row 0 is the bottom
      gl::composite_over(img, glm::vec3(0.09f, 0.09f, 0.11f));
      for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
          for (int k = 0; k < 4; ++k) grid.at(int(c) * w + x, row * h + y, k) = img.at(x, y, k);
    }
  std::string err;
  EXPECT_TRUE(save_png(fs::path(dir) / "frames.png", grid, &err)) << err;
}

TEST_F(Frames, ConvertedToObjectSpaceRendersAsTheTangentSpaceOriginal) {
  for (MeshKind k : {MeshKind::Plane, MeshKind::Sphere}) {
    Pair p = render_both(k);
    if (k == MeshKind::Sphere) picture("sphere", p);
    EXPECT_EQ(p.stats.conflicted, 0) << to_string(k);
    double d = mean_diff(p.tangent, p.object);
    std::printf("%s: tangent-space map and its object-space conversion differ by %.3f/255\n", std::string(to_string(k)).c_str(), d * 255);
    EXPECT_LT(d, 1.0 / 255.0) << to_string(k) << ": mean difference " << d * 255 << "/255";
  }
}

TEST_F(Frames, ObjectSpaceBreaksOnRepeatedUvsAndDeformedMeshes) {
  // The cube's six faces and the torus's three repeats share texels: one object-space normal cannot serve them.
  for (MeshKind k : {MeshKind::Torus, MeshKind::Cube}) {
    Pair p = render_both(k);
    picture(std::string(to_string(k)), p);
    EXPECT_GT(p.stats.conflicted, p.stats.covered / 2) << to_string(k);
    double d = mean_diff(p.tangent, p.object);
    std::printf("%s: %ld of %ld texels conflicted; renders differ by %.3f/255\n", std::string(to_string(k)).c_str(), p.stats.conflicted,
                p.stats.covered, d * 255);
    EXPECT_GT(d, 4.0 / 255.0) << to_string(k) << ": mean difference " << d * 255 << "/255";
  }
  // A deformed sphere (squashed and twisted, normals and tangents recomputed): the tangent-space map follows the
  // surface, the object-space map, converted on the undeformed sphere, keeps the old normals.
  Mesh rest = make_mesh(MeshKind::Sphere), bent = rest;
  for (auto& v : bent.vertices) {
    float a = 0.9f * v.position.z;
    glm::vec3 q = v.position * glm::vec3(1.3f, 0.8f, 1.0f);
    v.position = {q.x * std::cos(a) - q.y * std::sin(a), q.x * std::sin(a) + q.y * std::cos(a), q.z};
  }
  for (auto& v : bent.vertices) v.normal = glm::vec3(0.0f);
  for (size_t i = 0; i + 2 < bent.indices.size(); i += 3) {
    Vertex &a = bent.vertices[bent.indices[i]], &b = bent.vertices[bent.indices[i + 1]], &c = bent.vertices[bent.indices[i + 2]];
    glm::vec3 n = glm::cross(b.position - a.position, c.position - a.position);
    a.normal += n;
    b.normal += n;
    c.normal += n;
  }
  compute_tangents(bent);  // normalises the normals, then the tangents from the new surface's uv derivatives
  Pair p = render_both(MeshKind::Sphere, &bent, &rest);
  picture("deformed", p);
  EXPECT_EQ(p.stats.conflicted, 0);
  double d = mean_diff(p.tangent, p.object);
  std::printf("deformed sphere: renders differ by %.3f/255\n", d * 255);
  EXPECT_GT(d, 4.0 / 255.0) << "deformed sphere: mean difference " << d * 255 << "/255";
}

TEST(FrameMath, VertexTangentsAreTheSurfacesUvDerivatives) {
  // On the sphere and the torus the analytic dP/du is known (u runs around z: along (-y, x, 0)). The per-vertex
  // tangents (area-weighted triangle derivatives, orthogonalised against N) follow it; on the uv seam (u at either
  // end) a vertex has triangles on one side only, and its tangent is the one-sided chord: half a segment off.
  auto worst_angle = [](const Mesh& m, float u_max, bool seam, float v_lo = 0.0f, float v_hi = 1.0f) {
    double worst = 0;
    for (const auto& v : m.vertices) {
      bool on_seam = v.uv.x < 1e-6f || v.uv.x > u_max - 1e-6f;
      if (on_seam != seam || v.uv.y < v_lo || v.uv.y > v_hi) continue;
      glm::vec3 a(-v.position.y, v.position.x, 0.0f);
      if (glm::length(a) < 1e-3f) continue;  // the poles: dP/du vanishes
      glm::vec3 expect = glm::normalize(a - v.normal * glm::dot(v.normal, a));
      worst = std::max(worst, double(glm::degrees(std::acos(std::clamp(glm::dot(expect, glm::vec3(v.tangent)), -1.0f, 1.0f)))));
    }
    return worst;
  };
  Mesh sphere = make_mesh(MeshKind::Sphere), torus = make_mesh(MeshKind::Torus);
  // The sphere's rings next to the poles (v within 1/16 of 0 or 1) are fans of thin triangles: reported apart.
  double si = worst_angle(sphere, 1.0f, false, 0.0625f, 0.9375f), ss = worst_angle(sphere, 1.0f, true, 0.0625f, 0.9375f);
  double sp = std::max(worst_angle(sphere, 1.0f, false, 0.0f, 0.0625f), worst_angle(sphere, 1.0f, false, 0.9375f, 1.0f));
  double ti = worst_angle(torus, 3.0f, false), ts = worst_angle(torus, 3.0f, true);
  std::printf("per-vertex tangent vs analytic dP/du: sphere %.4f deg inside, %.4f on the seam, %.4f near the poles; torus %.4f "
              "inside, %.4f on the seam\n", si, ss, sp, ti, ts);
  EXPECT_LT(si, 1.0);  // the chords of a 5.6 degree grid tilt the average a little (0.46 measured)
  EXPECT_LT(ti, 0.1);
  EXPECT_LT(sp, 2.0);
  EXPECT_LT(ss, 180.0 / 64 + 0.05);  // half of a 360/64 degree segment
  EXPECT_LT(ts, 180.0 / 96 + 0.05);
}

namespace {

// texture -> (height ->) vertex stage; its uv -> sample(albedo) -> shade: the geometry moves, the shading follows it.
Graph displaced_material(bool vector, const fs::path& map, int resolution) {
  test::Builder b;
  int tex = b.node("texture", {{"file", Value::tex(map.string())}});
  int stage;
  if (vector) {
    stage = b.node("vertex_vector", {{"resolution", Value::i(resolution)}});
    b.link(tex, "tex", stage, "map");
  } else {
    int h = b.node("height");
    stage = b.node("vertex", {{"depth", Value::f(0.05)}, {"resolution", Value::i(resolution)}});
    b.link(tex, "tex", h, "map").link(h, "field", stage, "field");
  }
  int ctex = b.node("texture", {{"file", Value::tex("../textures/stones_albedo.png")}});
  int s = b.node("sample");
  int shade = b.node("shade");
  int out = b.node("output");
  b.link(ctex, "tex", s, "map").link(stage, "uv", s, "uv").link(s, "rgb", shade, "albedo").link(shade, "color", out, "color");
  return b.g;
}

}  // namespace

TEST_F(Frames, VectorDisplacementMatchesHeightAlongTheNormalUntilUvsRepeat) {
  // The object-space vector map equivalent to the height map moved along the normals: the same surface on the
  // sphere; on the torus (three uv repeats) one texel's offset belongs to three places, and the surface tears.
  const int resolution = 128;
  std::string err;
  auto height = load_image(test::assets_dir() / "textures" / "stones_height.png", &err);
  ASSERT_TRUE(height) << err;
  for (MeshKind k : {MeshKind::Sphere, MeshKind::Torus}) {
    Mesh dense = make_dense_mesh(k, resolution);
    Image vec;
    NormalConversion s = vector_displacement_from_height(*height, dense, 0.05f * world_per_uv(dense), &vec);
    fs::path file = fs::temp_directory_path() / ("relief-vector-" + std::to_string(::getpid()) + "-" + std::string(to_string(k)) + ".exr");
    ASSERT_TRUE(save_exr(file, vec, {"R", "G", "B"}, &err)) << err;
    gl::Renderer r([](const fs::path& f, std::string* e) { return load_image(f, e); });
    gl::RenderOptions opt;
    opt.width = 320;
    opt.height = 240;
    opt.mesh = k;
    opt.camera.distance = 3.2f;
    opt.camera.view_angle_deg = 50.0f;
    Image along_normal = draw(r, displaced_material(false, "../textures/stones_height.png", resolution), opt);
    Image vector = draw(r, displaced_material(true, file, resolution), opt);
    fs::remove(file);
    if (const char* dir = std::getenv("RELIEF_FRAMES_PICTURES"); dir && k == MeshKind::Torus) {
      Image pair(opt.width * 2, opt.height, 4);  // left: height along the normal; right: object-space vectors
      for (int side = 0; side < 2; ++side) {
        Image img = side == 0 ? along_normal : vector;
        gl::composite_over(img, glm::vec3(0.09f, 0.09f, 0.11f));
        for (int y = 0; y < opt.height; ++y)
          for (int x = 0; x < opt.width; ++x)
            for (int c = 0; c < 4; ++c) pair.at(side * opt.width + x, y, c) = img.at(x, y, c);
      }
      EXPECT_TRUE(save_png(fs::path(dir) / "frames_vector.png", pair, &err)) << err;
    }
    double d = mean_diff(along_normal, vector);
    std::printf("%s: vector displacement vs height along the normal: %.3f/255 (%ld of %ld texels conflicted)\n",
                std::string(to_string(k)).c_str(), d * 255, s.conflicted, s.covered);
    if (k == MeshKind::Sphere) {
      EXPECT_EQ(s.conflicted, 0);
      EXPECT_LT(d, 1.0 / 255.0) << "sphere";
    } else {
      EXPECT_GT(s.conflicted, s.covered / 2);
      EXPECT_GT(d, 4.0 / 255.0) << "torus";
    }
  }
}
