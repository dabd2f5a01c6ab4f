// Tangent frames: orthonormal, right-handed where UVs are, flipped where UVs are mirrored, finite for
// degenerate input.
#include <gtest/gtest.h>

#include <cmath>

#include "core/geometry/mesh.hpp"

using namespace relief;

namespace {
bool finite(const glm::vec4& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) && std::isfinite(v.w);
}
void expect_frame_ok(const Vertex& v, const char* what) {
  ASSERT_TRUE(finite(v.tangent)) << what;
  glm::vec3 t(v.tangent);
  EXPECT_NEAR(glm::length(t), 1.0f, 1e-4f) << what;
  EXPECT_NEAR(glm::length(v.normal), 1.0f, 1e-4f) << what;
  EXPECT_NEAR(glm::dot(t, v.normal), 0.0f, 1e-4f) << what;
  EXPECT_TRUE(v.tangent.w == 1.0f || v.tangent.w == -1.0f) << what;
}
Mesh triangle(glm::vec2 a, glm::vec2 b, glm::vec2 c) {
  Mesh m;
  m.vertices.resize(3);
  m.vertices[0].position = {0, 0, 0};
  m.vertices[1].position = {1, 0, 0};
  m.vertices[2].position = {0, 1, 0};
  m.vertices[0].uv = a;
  m.vertices[1].uv = b;
  m.vertices[2].uv = c;
  for (auto& v : m.vertices) v.normal = {0, 0, 1};
  m.indices = {0, 1, 2};
  compute_tangents(m);
  return m;
}
}  // namespace

TEST(Mesh, EveryShapeHasOrthonormalFinitFrames) {
  for (MeshKind k : {MeshKind::Plane, MeshKind::Sphere, MeshKind::Cube, MeshKind::Torus}) {
    Mesh m = make_mesh(k);
    ASSERT_FALSE(m.vertices.empty());
    ASSERT_EQ(m.indices.size() % 3, 0u);
    for (uint32_t i : m.indices) ASSERT_LT(i, m.vertices.size());
    for (const auto& v : m.vertices) expect_frame_ok(v, std::string(to_string(k)).c_str());
  }
}

TEST(Mesh, TangentFollowsUAndBitangentFollowsV) {
  // T = ds/du, B = ds/dv = w (N x T): on each shape, B from the frame matches the direction of +v.
  for (MeshKind k : {MeshKind::Plane, MeshKind::Cube, MeshKind::Sphere, MeshKind::Torus}) {
    Mesh m = make_mesh(k);
    int checked = 0;
    for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
      const Vertex &a = m.vertices[m.indices[i]], &b = m.vertices[m.indices[i + 1]], &c = m.vertices[m.indices[i + 2]];
      glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
      float det = d1.x * d2.y - d2.x * d1.y;
      if (std::fabs(det) < 1e-8f) continue;
      glm::vec3 e1 = b.position - a.position, e2 = c.position - a.position;
      glm::vec3 dsdu = (e1 * d2.y - e2 * d1.y) / det, dsdv = (e2 * d1.x - e1 * d2.x) / det;
      glm::vec3 t(a.tangent);
      glm::vec3 bt = a.tangent.w * glm::cross(a.normal, t);
      if (glm::length(dsdu) < 1e-6f || glm::length(dsdv) < 1e-6f) continue;
      EXPECT_GT(glm::dot(t, glm::normalize(dsdu)), 0.5f) << to_string(k);
      EXPECT_GT(glm::dot(bt, glm::normalize(dsdv)), 0.5f) << to_string(k);
      // The geometric normal points the same way as the vertex normal (outward, counter-clockwise).
      EXPECT_GT(glm::dot(glm::cross(e1, e2), a.normal), 0.0f) << to_string(k);
      ++checked;
    }
    EXPECT_GT(checked, 0);
  }
}

TEST(Mesh, PlaneFrameIsTheIdentity) {
  Mesh m = make_plane(1);
  for (const auto& v : m.vertices) {
    EXPECT_NEAR(v.tangent.x, 1.0f, 1e-6f);
    EXPECT_EQ(v.tangent.w, 1.0f);
    EXPECT_NEAR(v.normal.z, 1.0f, 1e-6f);
  }
}

TEST(Mesh, MirroredUVsFlipHandedness) {
  Mesh normal = triangle({0, 0}, {1, 0}, {0, 1});
  Mesh mirrored = triangle({1, 0}, {0, 0}, {1, 1});  // u runs backwards
  for (const auto& v : normal.vertices) EXPECT_EQ(v.tangent.w, 1.0f);
  for (const auto& v : mirrored.vertices) {
    expect_frame_ok(v, "mirrored");
    EXPECT_EQ(v.tangent.w, -1.0f);
    EXPECT_NEAR(v.tangent.x, -1.0f, 1e-5f);  // T = ds/du points along -x
  }
}

TEST(Mesh, DegenerateInputStaysFinite) {
  // Zero UV area, collinear UVs, zero-area triangle, NaN normal, zero normal.
  Mesh zero_uv = triangle({0.5f, 0.5f}, {0.5f, 0.5f}, {0.5f, 0.5f});
  for (const auto& v : zero_uv.vertices) expect_frame_ok(v, "zero uv area");
  Mesh line_uv = triangle({0, 0}, {1, 1}, {2, 2});
  for (const auto& v : line_uv.vertices) expect_frame_ok(v, "collinear uv");
  Mesh m;
  m.vertices.resize(3);
  for (auto& v : m.vertices) v.position = {1, 1, 1};  // zero-area triangle
  m.vertices[0].normal = {NAN, 0, 0};
  m.vertices[1].normal = {0, 0, 0};
  m.vertices[2].normal = {0, 0, 5};
  m.vertices[1].uv = {1, 0};
  m.vertices[2].uv = {0, 1};
  m.indices = {0, 1, 2, 0, 1, 7};  // an out-of-range index is ignored
  compute_tangents(m);
  for (const auto& v : m.vertices) expect_frame_ok(v, "degenerate triangle");
  // A tangent parallel to the normal: the frame falls back to one around N.
  Mesh side = triangle({0, 0}, {1, 0}, {0, 1});
  for (auto& v : side.vertices) v.normal = {1, 0, 0};
  compute_tangents(side);
  for (const auto& v : side.vertices) expect_frame_ok(v, "T parallel to N");
}
