#include "core/geometry/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <glm/gtc/constants.hpp>

namespace relief {

namespace {
bool finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 safe_normal(const glm::vec3& n) {
  float len = glm::length(n);
  return (finite(n) && len > 1e-20f) ? n / len : glm::vec3(0, 0, 1);
}
}  // namespace

std::optional<MeshKind> mesh_kind_from_string(std::string_view s) {
  if (s == "plane") return MeshKind::Plane;
  if (s == "sphere") return MeshKind::Sphere;
  if (s == "cube") return MeshKind::Cube;
  if (s == "torus") return MeshKind::Torus;
  return std::nullopt;
}

std::string_view to_string(MeshKind k) {
  switch (k) {
    case MeshKind::Plane: return "plane";
    case MeshKind::Sphere: return "sphere";
    case MeshKind::Cube: return "cube";
    case MeshKind::Torus: return "torus";
  }
  return "?";
}

glm::vec3 any_orthogonal(const glm::vec3& n) {
  glm::vec3 a = std::fabs(n.z) < 0.999f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  return glm::normalize(glm::cross(a, n));
}

void compute_tangents(Mesh& m) {
  std::vector<glm::vec3> tan(m.vertices.size(), glm::vec3(0)), bit(m.vertices.size(), glm::vec3(0));
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    uint32_t ia = m.indices[i], ib = m.indices[i + 1], ic = m.indices[i + 2];
    if (ia >= m.vertices.size() || ib >= m.vertices.size() || ic >= m.vertices.size()) continue;
    const Vertex &a = m.vertices[ia], &b = m.vertices[ib], &c = m.vertices[ic];
    glm::vec3 e1 = b.position - a.position, e2 = c.position - a.position;
    glm::vec2 d1 = b.uv - a.uv, d2 = c.uv - a.uv;
    float det = d1.x * d2.y - d2.x * d1.y;
    // Zero UV area: the derivatives do not exist. Scale-aware threshold against the UV extents.
    float scale = std::max({std::fabs(d1.x * d2.y), std::fabs(d2.x * d1.y), 1e-30f});
    if (!std::isfinite(det) || std::fabs(det) <= 1e-6f * scale) continue;
    float r = 1.0f / det;
    glm::vec3 t = (e1 * d2.y - e2 * d1.y) * r;
    glm::vec3 bt = (e2 * d1.x - e1 * d2.x) * r;
    if (!finite(t) || !finite(bt)) continue;
    for (uint32_t v : {ia, ib, ic}) {
      tan[v] += t;
      bit[v] += bt;
    }
  }
  for (size_t v = 0; v < m.vertices.size(); ++v) {
    Vertex& vx = m.vertices[v];
    glm::vec3 n = safe_normal(vx.normal);
    vx.normal = n;
    glm::vec3 t = tan[v] - n * glm::dot(n, tan[v]);
    float len = glm::length(t);
    float tlen = glm::length(tan[v]);
    if (!finite(t) || len <= 1e-6f * std::max(tlen, 1e-30f) || len < 1e-20f) {
      t = any_orthogonal(n);
    } else {
      t /= len;
    }
    // Handedness: does B point along N x T or against it? Mirrored UVs flip it.
    float w = glm::dot(glm::cross(n, t), bit[v]) < 0.0f ? -1.0f : 1.0f;
    vx.tangent = glm::vec4(t, w);
  }
}

Mesh make_plane(int subdivisions, float size) {
  int n = std::max(1, subdivisions);
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      float u = float(i) / n, v = float(j) / n;
      Vertex vx;
      vx.position = {(u - 0.5f) * size, (v - 0.5f) * size, 0.0f};
      vx.normal = {0, 0, 1};
      vx.uv = {u, v};
      m.vertices.push_back(vx);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = j * (n + 1) + i, b = a + 1, c = a + (n + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  compute_tangents(m);
  return m;
}

Mesh make_sphere(int segments, int rings, float radius) {
  segments = std::max(3, segments);
  rings = std::max(2, rings);
  Mesh m;
  const float pi = glm::pi<float>();
  for (int j = 0; j <= rings; ++j) {
    float v = float(j) / rings, theta = v * pi;  // from the south pole (v = 0) to the north pole
    for (int i = 0; i <= segments; ++i) {
      float u = float(i) / segments, phi = u * 2.0f * pi;
      // Outward normal; u turns counter-clockwise about +z and v climbs north, so T x B points outward.
      glm::vec3 n{std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), -std::cos(theta)};
      Vertex vx;
      vx.normal = glm::normalize(n);
      vx.position = vx.normal * radius;
      vx.uv = {u, v};
      m.vertices.push_back(vx);
    }
  }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < segments; ++i) {
      uint32_t a = j * (segments + 1) + i, b = a + 1, c = a + (segments + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  compute_tangents(m);
  return m;
}

Mesh make_cube(float size, int subdivisions) {
  Mesh m;
  float h = size * 0.5f;
  int n = std::max(1, subdivisions);
  // Each face: normal, and the directions of +u and +v on it (right-handed: u x v = n).
  const glm::vec3 faces[6][3] = {
      {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},  {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}, {{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},
      {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
  };
  for (const auto& f : faces) {
    uint32_t base = static_cast<uint32_t>(m.vertices.size());
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        float u = float(i) / n, v = float(j) / n;
        Vertex vx;
        vx.normal = f[0];
        vx.position = (f[0] + f[1] * (2 * u - 1) + f[2] * (2 * v - 1)) * h;
        vx.uv = {u, v};
        m.vertices.push_back(vx);
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        uint32_t a = base + uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1) + 1, d = a + uint32_t(n + 1);
        m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
      }
  }
  compute_tangents(m);
  return m;
}

Mesh make_torus(int segments, int sides, float major, float minor) {
  segments = std::max(3, segments);
  sides = std::max(3, sides);
  Mesh m;
  const float tau = 2.0f * glm::pi<float>();
  for (int j = 0; j <= sides; ++j) {
    float v = float(j) / sides, b = v * tau;
    for (int i = 0; i <= segments; ++i) {
      float u = float(i) / segments, a = u * tau;
      glm::vec3 ring{std::cos(a), std::sin(a), 0.0f};
      Vertex vx;
      vx.normal = ring * std::cos(b) + glm::vec3(0, 0, 1) * std::sin(b);  // outward from the tube's centre
      vx.position = ring * major + vx.normal * minor;
      vx.uv = {u * 3.0f, v};  // three repeats around the long way keep texels roughly square
      m.vertices.push_back(vx);
    }
  }
  for (int j = 0; j < sides; ++j)
    for (int i = 0; i < segments; ++i) {
      uint32_t a = j * (segments + 1) + i, b = a + 1, c = a + (segments + 1), d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  compute_tangents(m);
  return m;
}

Mesh make_dense_mesh(MeshKind kind, int cells) {
  cells = std::clamp(cells, 1, 4096);
  switch (kind) {
    case MeshKind::Plane: return make_plane(cells);
    case MeshKind::Sphere: return make_sphere(std::max(3, cells), std::max(2, cells / 2));
    case MeshKind::Cube: return make_cube(1.6f, cells);
    case MeshKind::Torus: return make_torus(std::max(3, cells), std::max(3, cells / 3));  // its uv runs 3 x 1
  }
  return make_plane(cells);
}

float world_per_uv(const Mesh& m) {
  double world = 0, uv = 0;
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    const Vertex &a = m.vertices[m.indices[i]], &b = m.vertices[m.indices[i + 1]], &c = m.vertices[m.indices[i + 2]];
    world += glm::length(glm::cross(b.position - a.position, c.position - a.position));
    glm::vec2 e1 = b.uv - a.uv, e2 = c.uv - a.uv;
    uv += std::fabs(e1.x * e2.y - e1.y * e2.x);
  }
  return uv > 0 && world > 0 && std::isfinite(world / uv) ? float(std::sqrt(world / uv)) : 1.0f;
}

Mesh make_mesh(MeshKind kind, int detail) {
  switch (kind) {
    case MeshKind::Plane: return make_plane(std::max(1, detail / 8));
    case MeshKind::Sphere: return make_sphere(detail, detail / 2);
    case MeshKind::Cube: return make_cube();
    case MeshKind::Torus: return make_torus(detail * 3 / 2, detail * 3 / 4);
  }
  return make_plane();
}

}  // namespace relief
