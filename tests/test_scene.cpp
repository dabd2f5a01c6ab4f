// glTF scenes: the loader on good and bad files written by another writer (tests/scenes/make_scenes.py), the node
// hierarchy and cameras, flat normals, tangents from the file and generated ones (docs/SCENES.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <unistd.h>
#include <fstream>
#include <iterator>
#include <glm/gtc/matrix_transform.hpp>

#include "core/geometry/scene_raw.hpp"
#include "core/geometry/tangents.hpp"
#include "io/scene_io.hpp"
#include "scene_files.hpp"

namespace relief {
namespace {

using test::scene_file;

const SceneMesh* mesh_named(const Scene& s, const std::string& name) {
  for (const auto& m : s.meshes)
    if (m.name.find("\"" + name + "\"") != std::string::npos) return &m;
  return nullptr;
}
const SceneDraw* draw_of(const Scene& s, const std::string& node) {
  for (const auto& d : s.draws)
    if (d.node == node) return &d;
  return nullptr;
}

TEST(Scene, GltfWithAnExternalBufferAnEmbeddedOneAndGlbLoadAlike) {
  Scene a, b, c;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("room.gltf"), &a, &err)) << err;
  ASSERT_TRUE(load_scene(scene_file("room_embedded.gltf"), &b, &err)) << err;
  ASSERT_TRUE(load_scene(scene_file("room.glb"), &c, &err)) << err;
  EXPECT_EQ(a.meshes.size(), 5u);  // floor, wall (drawn twice), sphere, box, mirrored panel
  EXPECT_EQ(a.draws.size(), 6u);
  ASSERT_EQ(a.cameras.size(), 3u);
  EXPECT_NE(a.id, b.id);
  for (const Scene* o : {&b, &c}) {
    ASSERT_EQ(o->meshes.size(), a.meshes.size());
    ASSERT_EQ(o->cameras.size(), a.cameras.size());
    for (size_t i = 0; i < a.meshes.size(); ++i) {
      ASSERT_EQ(o->meshes[i].mesh.vertices.size(), a.meshes[i].mesh.vertices.size());
      EXPECT_EQ(o->meshes[i].mesh.indices, a.meshes[i].mesh.indices);
      for (size_t v = 0; v < a.meshes[i].mesh.vertices.size(); ++v)
        EXPECT_EQ(o->meshes[i].mesh.vertices[v].position, a.meshes[i].mesh.vertices[v].position);
    }
  }
  EXPECT_EQ(a.triangles(), 128 + 48 * 2 + 1024 + 12 + 16);
}

TEST(Scene, NodeTransformsMultiplyDownAndTheSceneTurnsToZUp) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("room.gltf"), &s, &err)) << err;
  // The ball: props (translation (0.5, 0, -1.5), 0.6 rad about y) then its own translation (0, 1, 0), scale 0.9.
  const SceneDraw* ball = draw_of(s, "ball");
  ASSERT_NE(ball, nullptr);
  glm::vec3 centre = glm::vec3(ball->model * glm::vec4(0, 0, 0, 1));
  // glTF (0.5, 1, -1.5) in Relief's z up: (x, -z, y).
  EXPECT_NEAR(centre.x, 0.5f, 1e-5f);
  EXPECT_NEAR(centre.y, 1.5f, 1e-5f);
  EXPECT_NEAR(centre.z, 1.0f, 1e-5f);
  glm::vec3 top = glm::vec3(ball->model * glm::vec4(0, 1, 0, 1));  // the sphere's north pole, scaled by 0.9
  EXPECT_NEAR(glm::length(top - centre), 0.9f, 1e-5f);
  EXPECT_NEAR(top.z - centre.z, 0.9f, 1e-5f);  // glTF's +y is Relief's +z
  // The floor faces +z; the left wall (the wall mesh turned to face glTF +x) faces +x.
  const SceneDraw* floor = draw_of(s, "floor");
  const SceneDraw* left = draw_of(s, "left_wall");
  ASSERT_TRUE(floor && left);
  glm::vec3 n0 = s.meshes[floor->mesh].mesh.vertices[0].normal;
  glm::vec3 nf = glm::normalize(glm::mat3(floor->model) * n0);
  EXPECT_NEAR(nf.z, 1.0f, 1e-5f);
  glm::vec3 nl = glm::normalize(glm::transpose(glm::inverse(glm::mat3(left->model))) * s.meshes[left->mesh].mesh.vertices[0].normal);
  EXPECT_NEAR(nl.x, 1.0f, 1e-5f);
  // The crate's matrix (column-major, non-uniform scale) is read as GL reads it: its translation column.
  const SceneDraw* crate = draw_of(s, "crate");
  ASSERT_NE(crate, nullptr);
  glm::mat4 props = glm::rotate(glm::translate(glm::mat4(1.0f), glm::vec3(0.5f, 0.0f, -1.5f)), 0.6f, glm::vec3(0, 1, 0));
  glm::vec3 want = glm::vec3(glm::rotate(glm::mat4(1.0f), glm::radians(90.0f), glm::vec3(1, 0, 0)) * props *
                             glm::vec4(-2.2f, 0.3f, 0.8f, 1.0f));
  glm::vec3 got = glm::vec3(crate->model * glm::vec4(0, 0, 0, 1));
  EXPECT_NEAR(glm::length(got - want), 0.0f, 1e-5f);
}

TEST(Scene, CamerasKeepTheirPlaceAimAndLens) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("room.gltf"), &s, &err)) << err;
  auto eye = s.camera("eye"), overview = s.camera("overview"), first = s.camera("");
  ASSERT_TRUE(eye && overview && first);
  EXPECT_EQ(first->name, "eye");
  EXPECT_FALSE(s.camera("nope").has_value());
  // Written at glTF (0.3, 1.7, 4.0) looking at (0, 0.8, -2): in Relief's frame (0.3, -4, 1.7) toward (0, 2, 0.8).
  EXPECT_NEAR(glm::length(eye->eye() - glm::vec3(0.3f, -4.0f, 1.7f)), 0.0f, 1e-5f);
  glm::vec3 fwd = -glm::vec3(eye->world[2]);
  glm::vec3 want = glm::normalize(glm::vec3(0.0f, 2.0f, 0.8f) - glm::vec3(0.3f, -4.0f, 1.7f));
  EXPECT_GT(glm::dot(fwd, want), 0.99999f);
  EXPECT_NEAR(eye->yfov, 0.9f, 1e-6f);
  EXPECT_FALSE(eye->aspect.has_value());
  ASSERT_TRUE(eye->zfar.has_value());
  EXPECT_NEAR(*overview->aspect, 16.0f / 9.0f, 1e-5f);
  EXPECT_FALSE(overview->zfar.has_value());  // infinite
  // The overview camera is placed by TRS (a quaternion): same aim as the matrix it was made from.
  glm::vec3 ofwd = -glm::vec3(overview->world[2]);
  glm::vec3 owant = glm::normalize(glm::vec3(0.0f, 1.0f, 0.0f) - glm::vec3(4.0f, -6.0f, 6.0f));
  EXPECT_GT(glm::dot(ofwd, owant), 0.9999f);
  // The projection maps the aim point to the centre of the image.
  glm::vec4 c = eye->projection(4.0f / 3.0f) * eye->view() * glm::vec4(glm::vec3(0.0f, 2.0f, 0.8f), 1.0f);
  EXPECT_NEAR(c.x / c.w, 0.0f, 1e-4f);
  EXPECT_NEAR(c.y / c.w, 0.0f, 1e-4f);
  // Without cameras: a framing camera that sees every vertex.
  Scene big;
  ASSERT_TRUE(load_scene(scene_file("big.glb"), &big, &err)) << err;
  ASSERT_TRUE(big.cameras.empty());
  auto fr = big.camera("");
  ASSERT_TRUE(fr.has_value());
  glm::mat4 vp = fr->projection(1.0f) * fr->view();
  for (const auto& v : big.meshes[0].mesh.vertices) {
    glm::vec4 p = vp * big.draws[0].model * glm::vec4(v.position, 1.0f);
    ASSERT_GT(p.w, 0.0f);
    ASSERT_LE(std::fabs(p.x / p.w), 1.0f);
    ASSERT_LE(std::fabs(p.y / p.w), 1.0f);
    ASSERT_LE(std::fabs(p.z / p.w), 1.0f);
  }
}

TEST(Scene, FlatNormalsWhereTheFileHasNoneAndTangentsOrthogonalEverywhere) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("room.gltf"), &s, &err)) << err;
  const SceneMesh* box = mesh_named(s, "box");
  ASSERT_NE(box, nullptr);
  // Each triangle's three corners carry its face normal.
  for (size_t t = 0; t < box->mesh.indices.size(); t += 3) {
    const Vertex& a = box->mesh.vertices[box->mesh.indices[t]];
    const Vertex& b = box->mesh.vertices[box->mesh.indices[t + 1]];
    const Vertex& c = box->mesh.vertices[box->mesh.indices[t + 2]];
    glm::vec3 fn = glm::normalize(glm::cross(b.position - a.position, c.position - a.position));
    for (const Vertex* v : {&a, &b, &c}) EXPECT_GT(glm::dot(v->normal, fn), 0.99999f);
  }
  for (const auto& m : s.meshes)
    for (const auto& v : m.mesh.vertices) {
      ASSERT_NEAR(glm::length(glm::vec3(v.tangent)), 1.0f, 1e-4f) << m.name;
      ASSERT_NEAR(glm::dot(glm::vec3(v.tangent), v.normal), 0.0f, 1e-4f) << m.name;
      ASSERT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f) << m.name;
    }
}

TEST(Scene, AMirrorSeamSplitsItsVerticesAndFlipsTheHandedness) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("room.gltf"), &s, &err)) << err;
  const SceneMesh* panel = mesh_named(s, "mirrored_panel");
  ASSERT_NE(panel, nullptr);
  EXPECT_TRUE(panel->generated_tangents);
  // A 4 x 2 grid has 15 vertices; the middle column's 3 are shared by both halves, so they split: 18.
  EXPECT_EQ(panel->mesh.vertices.size(), 18u);
  for (size_t t = 0; t < panel->mesh.indices.size(); t += 3) {
    glm::vec3 centre(0.0f);
    for (int k = 0; k < 3; ++k) centre += panel->mesh.vertices[panel->mesh.indices[t + k]].position / 3.0f;
    float want = centre.x < 0.0f ? 1.0f : -1.0f;  // the right half's u runs backwards: mirrored
    for (int k = 0; k < 3; ++k) {
      const Vertex& v = panel->mesh.vertices[panel->mesh.indices[t + k]];
      EXPECT_EQ(v.tangent.w, want);
      // T along +u: +x on the left half, -x on the right.
      EXPECT_GT(v.tangent.x * want, 0.999f);
    }
  }
  // Upright surfaces keep w = +1 and T along +u: the floor's u runs along glTF +x, which stays +x.
  const SceneMesh* floor = mesh_named(s, "floor");
  for (const auto& v : floor->mesh.vertices) {
    EXPECT_EQ(v.tangent.w, 1.0f);
    EXPECT_GT(v.tangent.x, 0.999f);
  }
}

TEST(Scene, TangentsFromTheFileAreKeptAndStripsBecomeTriangles) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("tangents.gltf"), &s, &err)) << err;
  const SceneMesh* sphere = mesh_named(s, "sphere");
  ASSERT_NE(sphere, nullptr);
  EXPECT_FALSE(sphere->generated_tangents);
  for (const auto& v : sphere->mesh.vertices) {
    glm::vec3 p = v.position;
    if (std::fabs(p.x) + std::fabs(p.z) < 1e-3f) continue;  // the poles (the file writes +x there)
    glm::vec3 want = glm::normalize(glm::vec3(p.z, 0.0f, -p.x));
    ASSERT_GT(glm::dot(glm::vec3(v.tangent), want), 0.9999f);
    ASSERT_EQ(v.tangent.w, 1.0f);  // the file's w
  }
  // The floor mesh's second primitive: a strip of 6 vertices is 4 triangles, all wound to face glTF +y.
  const SceneMesh* strip = nullptr;
  for (const auto& m : s.meshes)
    if (m.name.find("\"floor\" (0), primitive 1") != std::string::npos) strip = &m;
  ASSERT_NE(strip, nullptr);
  ASSERT_EQ(strip->mesh.indices.size(), 12u);
  for (size_t t = 0; t < 12; t += 3) {
    const auto& vs = strip->mesh.vertices;
    const auto& ix = strip->mesh.indices;
    glm::vec3 fn = glm::cross(vs[ix[t + 1]].position - vs[ix[t]].position, vs[ix[t + 2]].position - vs[ix[t]].position);
    EXPECT_GT(fn.y, 0.0f) << "triangle " << t / 3;
  }
}

TEST(Scene, AMirroringNodeKeepsTheBitangentTheImageOfTheFilesOne) {
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(scene_file("tangents.gltf"), &s, &err)) << err;
  const SceneDraw* plain = draw_of(s, "panel");
  const SceneDraw* mirrored = draw_of(s, "panel_mirrored");
  ASSERT_TRUE(plain && mirrored);
  ASSERT_NE(plain->mesh, mirrored->mesh);  // its own copy
  const Mesh& a = s.meshes[plain->mesh].mesh;
  const Mesh& b = s.meshes[mirrored->mesh].mesh;
  EXPECT_NE(s.meshes[mirrored->mesh].name.find("mirrored by its node"), std::string::npos);
  ASSERT_EQ(a.vertices.size(), b.vertices.size());
  EXPECT_LT(glm::determinant(glm::mat3(mirrored->model)), 0.0f);
  glm::mat3 m(mirrored->model), nm = glm::transpose(glm::inverse(m));
  for (size_t i = 0; i < a.vertices.size(); ++i) {
    const Vertex &va = a.vertices[i], &vb = b.vertices[i];
    EXPECT_EQ(vb.tangent.w, -va.tangent.w);
    // The frame the shader builds for the mirrored draw: its bitangent is the image of the file's bitangent.
    glm::vec3 n = glm::normalize(nm * vb.normal), t = glm::normalize(m * glm::vec3(vb.tangent));
    glm::vec3 bit = vb.tangent.w * glm::cross(n, t);
    glm::vec3 want = glm::normalize(m * (va.tangent.w * glm::cross(va.normal, glm::vec3(va.tangent))));
    ASSERT_GT(glm::dot(bit, want), 0.999f) << "vertex " << i;
  }
}

TEST(Scene, HostileOffsetsAndSharedNodesAreRefused) {
  // An accessor offset near 2^64 (a sum would wrap past the buffer's start), and a node listed twice as a child.
  std::string good = scene_file("room_embedded.gltf");
  std::string text;
  {
    std::ifstream in(good);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& body) {
    std::string path = (test::scene_dir() / name).string();
    std::ofstream(path) << body;
    return path;
  };
  std::string wrap = text;
  size_t at = wrap.find("\"componentType\"");
  ASSERT_NE(at, std::string::npos);
  wrap.insert(at, "\"byteOffset\": 18446744073709551604, ");
  Scene s;
  std::string err;
  EXPECT_FALSE(load_scene(write("bad_offset.gltf", wrap), &s, &err));
  EXPECT_NE(err.find("bad_offset.gltf"), std::string::npos) << err;
  std::string twice = text;
  at = twice.find("\"children\": [");
  ASSERT_NE(at, std::string::npos);
  twice.insert(at + std::string("\"children\": [").size(), "1, ");
  EXPECT_FALSE(load_scene(write("bad_twice.gltf", twice), &s, &err));
  EXPECT_NE(err.find("is reached twice"), std::string::npos) << err;
}

TEST(Scene, BadScenesNameTheFileAndWhatIsWrong) {
  struct Case {
    const char* file;
    const char* says;
  } cases[] = {
      {"bad_missing_buffer.gltf", "nowhere.bin"},
      {"bad_lines.gltf", "mesh \"floor\" (0), primitive 0: is made of lines"},
      {"bad_no_uv.gltf", "mesh \"floor\" (0), primitive 0: has no TEXCOORD_0"},
      {"bad_huge_count.gltf", "over the limit"},
      {"bad_nan_position.gltf", "mesh \"floor\" (0), primitive 0: POSITION 2 is not finite"},
      {"bad_index_range.gltf", "mesh \"floor\" (0), primitive 0: index 5 is 4000, past the 81 vertices"},
      {"bad_cycle.gltf", "cycle"},
      {"bad_not_gltf.gltf", "not a readable glTF 2.0 file"},
      {"bad_short_buffer.gltf", "not a readable glTF 2.0 file"},
      {"no_such_file.gltf", "cannot open"},
  };
  for (const auto& c : cases) {
    Scene s;
    s.file = "untouched";
    std::string err;
    EXPECT_FALSE(load_scene(scene_file(c.file), &s, &err)) << c.file;
    EXPECT_NE(err.find(c.file), std::string::npos) << err;
    EXPECT_NE(err.find(c.says), std::string::npos) << err;
    EXPECT_EQ(s.file, "untouched");  // nothing is half-loaded
  }
  // A limit on the scene's triangles: the room has 1276, its largest primitive 1024.
  Scene s;
  std::string err;
  SceneLimits lim;
  lim.max_triangles = 1100;
  EXPECT_FALSE(load_scene(scene_file("room.gltf"), &s, &err, lim));
  EXPECT_NE(err.find("the scene would have more than 1100"), std::string::npos) << err;
}

TEST(Scene, TheRawFileHoldsTheSceneAsLoadedAndRefusesADamagedOne) {
  // What relief-gpu-bench --scene reads: every vertex, index, draw and camera as loaded, bit for bit.
  Scene s;
  std::string err;
  ASSERT_TRUE(load_scene(test::scene_file("room.gltf"), &s, &err)) << err;
  auto dir = std::filesystem::temp_directory_path() / ("relief-raw-scene-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto path = dir / "room.rscene";
  ASSERT_TRUE(save_raw_scene(path, s, &err)) << err;
  Scene r;
  ASSERT_TRUE(load_raw_scene(path, &r, &err)) << err;
  ASSERT_EQ(r.meshes.size(), s.meshes.size());
  for (size_t m = 0; m < s.meshes.size(); ++m) {
    EXPECT_EQ(r.meshes[m].name, s.meshes[m].name);
    ASSERT_EQ(r.meshes[m].mesh.vertices.size(), s.meshes[m].mesh.vertices.size());
    EXPECT_EQ(r.meshes[m].mesh.indices, s.meshes[m].mesh.indices);
    EXPECT_EQ(std::memcmp(r.meshes[m].mesh.vertices.data(), s.meshes[m].mesh.vertices.data(),
                          s.meshes[m].mesh.vertices.size() * sizeof(Vertex)), 0);
  }
  ASSERT_EQ(r.draws.size(), s.draws.size());
  for (size_t d = 0; d < s.draws.size(); ++d) {
    EXPECT_EQ(r.draws[d].mesh, s.draws[d].mesh);
    EXPECT_EQ(r.draws[d].node, s.draws[d].node);
    EXPECT_EQ(r.draws[d].model, s.draws[d].model);
  }
  ASSERT_EQ(r.cameras.size(), s.cameras.size());
  for (size_t c = 0; c < s.cameras.size(); ++c) {
    EXPECT_EQ(r.cameras[c].name, s.cameras[c].name);
    EXPECT_EQ(r.cameras[c].world, s.cameras[c].world);
    EXPECT_EQ(r.cameras[c].yfov, s.cameras[c].yfov);
    EXPECT_EQ(r.cameras[c].aspect, s.cameras[c].aspect);
    EXPECT_EQ(r.cameras[c].zfar, s.cameras[c].zfar);
  }
  EXPECT_NE(r.id, s.id);  // a renderer uploads it as a scene of its own
  // Cut short, or not one: refused, the file named.
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  for (size_t keep : {bytes.size() - 1, bytes.size() / 2, size_t(20)}) {
    std::ofstream(dir / "cut.rscene", std::ios::binary) << bytes.substr(0, keep);
    Scene bad;
    EXPECT_FALSE(load_raw_scene(dir / "cut.rscene", &bad, &err)) << keep;
    EXPECT_NE(err.find("cut.rscene"), std::string::npos) << err;
  }
  // A camera no loader would take (a field of view of 0), and a count past what the file holds.
  {
    Scene b = s;
    b.cameras[0].yfov = 0.0f;
    ASSERT_TRUE(save_raw_scene(dir / "lens.rscene", b, &err)) << err;
    Scene bad;
    EXPECT_FALSE(load_raw_scene(dir / "lens.rscene", &bad, &err));
    EXPECT_NE(err.find("lens.rscene"), std::string::npos) << err;
    std::string huge = bytes;
    const uint32_t lots = 0xFFFFFFF0u;
    huge.replace(14, 4, reinterpret_cast<const char*>(&lots), 4);  // the mesh count, right after the header line
    std::ofstream(dir / "huge.rscene", std::ios::binary) << huge;
    EXPECT_FALSE(load_raw_scene(dir / "huge.rscene", &bad, &err));
  }
  std::ofstream(dir / "other.rscene") << "RELIEFRAW 1\n";
  Scene bad;
  EXPECT_FALSE(load_raw_scene(dir / "other.rscene", &bad, &err));
  EXPECT_NE(err.find("not a raw scene"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

TEST(Tangents, DegenerateAndUnusedVerticesStayFinite) {
  Mesh m;
  Vertex v;
  // A fan: two good triangles, one with no uv area, one with no position area, and an unused vertex.
  v.position = {0, 0, 0}; v.uv = {0, 0}; m.vertices.push_back(v);
  v.position = {1, 0, 0}; v.uv = {1, 0}; m.vertices.push_back(v);
  v.position = {0, 1, 0}; v.uv = {0, 1}; m.vertices.push_back(v);
  v.position = {-1, 0, 0}; v.uv = {0, 1}; m.vertices.push_back(v);   // uv equal to vertex 2's
  v.position = {0, 1, 0}; v.uv = {0.5f, 1}; m.vertices.push_back(v); // position equal to vertex 2's
  v.position = {5, 5, 5}; v.normal = {0, 0, 0}; m.vertices.push_back(v);  // unused, zero normal
  m.indices = {0, 1, 2, 0, 2, 3, 2, 0, 4, 3, 2, 2};
  TangentReport r = generate_tangents(m);
  EXPECT_EQ(r.corners, 12);
  EXPECT_EQ(r.degenerate_triangles, 3);
  for (uint32_t i : m.indices) {
    const Vertex& o = m.vertices[i];
    ASSERT_TRUE(std::isfinite(o.tangent.x) && std::isfinite(o.tangent.y) && std::isfinite(o.tangent.z));
    EXPECT_NEAR(glm::length(glm::vec3(o.tangent)), 1.0f, 1e-5f);
    EXPECT_NEAR(glm::dot(glm::vec3(o.tangent), o.normal), 0.0f, 1e-5f);
  }
  EXPECT_GT(m.vertices[m.indices[0]].tangent.x, 0.999f);  // the good triangle's dP/du
}

}  // namespace
}  // namespace relief
