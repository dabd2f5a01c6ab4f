#include "core/geometry/tangents.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <numeric>
#include <tuple>
#include <utility>
#include <array>

namespace relief {

namespace {

bool finite3(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }

glm::vec3 unit_or(const glm::vec3& v, const glm::vec3& fallback) {
  float len = glm::length(v);
  return finite3(v) && len > 1e-20f ? v / len : fallback;
}

// A key of a vertex's exact bits (position, normal, uv): welding compares values, not indices.
using WeldKey = std::array<uint32_t, 8>;
WeldKey weld_key(const Vertex& v) {
  float f[8] = {v.position.x, v.position.y, v.position.z, v.normal.x, v.normal.y, v.normal.z, v.uv.x, v.uv.y};
  WeldKey k;
  for (int i = 0; i < 8; ++i) {
    if (f[i] == 0.0f) f[i] = 0.0f;  // -0 and +0 are the same value
    std::memcpy(&k[i], &f[i], 4);
  }
  return k;
}

struct Triangle {
  uint32_t v[3];             // welded vertices
  glm::vec3 tangent{0.0f};   // unit dP/du, or zero where the triangle has no uv or no position area
  bool preserving = true;    // uv winding counter-clockwise
  bool degenerate = false;
};

// Union-find over the corners of one vertex's fan.
int find(std::vector<int>& parent, int i) {
  while (parent[i] != i) i = parent[i] = parent[parent[i]];
  return i;
}

}  // namespace

TangentReport generate_tangents(Mesh& m) {
  TangentReport r;
  // Drop triangles that index outside the vertices (a loader refuses them; this keeps the function total).
  std::vector<uint32_t> idx;
  idx.reserve(m.indices.size());
  for (size_t i = 0; i + 2 < m.indices.size(); i += 3) {
    uint32_t a = m.indices[i], b = m.indices[i + 1], c = m.indices[i + 2];
    if (a < m.vertices.size() && b < m.vertices.size() && c < m.vertices.size()) idx.insert(idx.end(), {a, b, c});
  }
  for (auto& v : m.vertices) v.normal = unit_or(v.normal, glm::vec3(0, 0, 1));

  // Weld.
  std::vector<Vertex> welded;
  std::vector<uint32_t> weld_of(m.vertices.size());
  {
    std::map<WeldKey, uint32_t> seen;
    for (size_t i = 0; i < m.vertices.size(); ++i) {
      auto [it, fresh] = seen.emplace(weld_key(m.vertices[i]), static_cast<uint32_t>(welded.size()));
      if (fresh) welded.push_back(m.vertices[i]);
      weld_of[i] = it->second;
    }
  }
  r.vertices_in = static_cast<long>(welded.size());

  // Per triangle: tangent direction and uv orientation.
  std::vector<Triangle> tris(idx.size() / 3);
  for (size_t t = 0; t < tris.size(); ++t) {
    Triangle& tr = tris[t];
    for (int k = 0; k < 3; ++k) tr.v[k] = weld_of[idx[3 * t + k]];
    const Vertex &a = welded[tr.v[0]], &b = welded[tr.v[1]], &c = welded[tr.v[2]];
    glm::vec3 d1 = b.position - a.position, d2 = c.position - a.position;
    glm::vec2 s1 = b.uv - a.uv, s2 = c.uv - a.uv;
    float area_uv = s1.x * s2.y - s1.y * s2.x;
    float area_pos = glm::length(glm::cross(d1, d2));
    glm::vec3 os = d1 * s2.y - d2 * s1.y;  // dP/du times the uv area's sign and size
    tr.preserving = area_uv > 0.0f;
    float len = glm::length(os);
    tr.degenerate = !std::isfinite(area_uv) || area_uv == 0.0f || !(area_pos > 0.0f) || !std::isfinite(area_pos) ||
                    !finite3(os) || !(len > 0.0f) || tr.v[0] == tr.v[1] || tr.v[1] == tr.v[2] || tr.v[0] == tr.v[2];
    if (!tr.degenerate) tr.tangent = os * ((tr.preserving ? 1.0f : -1.0f) / len);
    r.degenerate_triangles += tr.degenerate ? 1 : 0;
  }
  r.corners = static_cast<long>(idx.size());

  // The fan of each vertex: (triangle, corner) pairs.
  std::vector<uint32_t> fan_start(welded.size() + 1, 0), fan;
  for (const auto& tr : tris)
    for (uint32_t v : tr.v) ++fan_start[v + 1];
  std::partial_sum(fan_start.begin(), fan_start.end(), fan_start.begin());
  fan.resize(idx.size());
  {
    std::vector<uint32_t> fill(fan_start.begin(), fan_start.end() - 1);
    for (uint32_t t = 0; t < tris.size(); ++t)
      for (int k = 0; k < 3; ++k) fan[fill[tris[t].v[k]]++] = t * 3 + k;
  }

  std::vector<Vertex> out;
  out.reserve(welded.size());
  std::vector<uint32_t> corner_vertex(idx.size(), UINT32_MAX);
  std::vector<int> parent;
  for (uint32_t v = 0; v < welded.size(); ++v) {
    uint32_t begin = fan_start[v], end = fan_start[v + 1];
    int n = static_cast<int>(end - begin);
    if (n == 0) continue;  // unused by any triangle: dropped
    const glm::vec3 N = welded[v].normal;
    parent.resize(n);
    std::iota(parent.begin(), parent.end(), 0);
    // Two triangles of the fan are one group when they share an edge through v (the same welded vertex at its far
    // end) and the same uv orientation; degenerate ones join no group.
    auto other = [&](uint32_t corner, int step) { return tris[corner / 3].v[(corner % 3 + step) % 3]; };
    // (far vertex, orientation) -> the first fan corner seen with that edge: later ones join its group. Linear in
    // the fan's size, so a vertex shared by a huge fan stays cheap.
    std::map<std::pair<uint32_t, bool>, int> edge_owner;
    for (int i = 0; i < n; ++i) {
      uint32_t c = fan[begin + i];
      const Triangle& ti = tris[c / 3];
      if (ti.degenerate) continue;
      for (int step : {1, 2}) {
        auto [it, fresh] = edge_owner.emplace(std::make_pair(other(c, step), ti.preserving), i);
        if (!fresh) parent[find(parent, i)] = find(parent, it->second);
      }
    }
    // Each group's weighted sum, in the order its first corner appears.
    std::map<int, uint32_t> group_vertex;  // root -> output vertex
    std::map<int, glm::vec3> sum;
    std::vector<int> order;
    for (int i = 0; i < n; ++i) {
      uint32_t c = fan[begin + i];
      const Triangle& tr = tris[c / 3];
      if (tr.degenerate) continue;
      int root = find(parent, i);
      if (!sum.count(root)) order.push_back(root);
      glm::vec3 t = tr.tangent - N * glm::dot(N, tr.tangent);
      t = unit_or(t, glm::vec3(0.0f));
      // The triangle's angle at v, with both edges projected into the normal's plane.
      glm::vec3 e1 = welded[other(c, 1)].position - welded[v].position;
      glm::vec3 e2 = welded[other(c, 2)].position - welded[v].position;
      e1 = unit_or(e1 - N * glm::dot(N, e1), glm::vec3(0.0f));
      e2 = unit_or(e2 - N * glm::dot(N, e2), glm::vec3(0.0f));
      float angle = std::acos(std::clamp(glm::dot(e1, e2), -1.0f, 1.0f));
      sum[root] += t * angle;
    }
    uint32_t first = UINT32_MAX;
    for (int root : order) {
      Vertex vx = welded[v];
      const Triangle* any = nullptr;
      for (int i = 0; i < n && !any; ++i)
        if (!tris[fan[begin + i] / 3].degenerate && find(parent, i) == root) any = &tris[fan[begin + i] / 3];
      glm::vec3 t = sum[root];
      t = unit_or(t - N * glm::dot(N, t), any_orthogonal(N));
      vx.tangent = glm::vec4(t, any->preserving ? 1.0f : -1.0f);
      group_vertex[root] = static_cast<uint32_t>(out.size());
      if (first == UINT32_MAX) first = group_vertex[root];
      out.push_back(vx);
    }
    if (first == UINT32_MAX) {  // only triangles of no area here, which no pixel shows: the reference's default frame
      Vertex vx = welded[v];
      glm::vec3 x(1.0f, 0.0f, 0.0f);
      vx.tangent = glm::vec4(unit_or(x - N * glm::dot(N, x), any_orthogonal(N)), -1.0f);
      first = static_cast<uint32_t>(out.size());
      out.push_back(vx);
    }
    for (int i = 0; i < n; ++i) {
      uint32_t c = fan[begin + i];
      corner_vertex[c] = tris[c / 3].degenerate ? first : group_vertex[find(parent, i)];
    }
  }
  for (uint32_t c : corner_vertex) r.mirrored_corners += out[c].tangent.w < 0.0f ? 1 : 0;
  m.vertices = std::move(out);
  m.indices = std::move(corner_vertex);
  r.vertices_out = static_cast<long>(m.vertices.size());
  return r;
}

}  // namespace relief
