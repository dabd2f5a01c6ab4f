#include "core/geometry/frames.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

namespace relief {

namespace {

// The fragment shader's frame (shaders/common/frame.glsl) from interpolated attributes.
glm::mat3 fragment_frame(glm::vec3 n, glm::vec4 t) {
  float l2 = glm::dot(n, n);
  glm::vec3 N = l2 > 1e-20f ? n / std::sqrt(l2) : glm::vec3(0, 0, 1);
  glm::vec3 T = glm::vec3(t) - N * glm::dot(N, glm::vec3(t));
  float t2 = glm::dot(T, T);
  if (t2 > 1e-12f) T /= std::sqrt(t2);
  else T = any_orthogonal(N);
  float w = t.w < 0.0f ? -1.0f : 1.0f;
  return glm::mat3(T, w * glm::cross(N, T), N);
}

glm::vec3 unit(glm::vec3 v, glm::vec3 fallback) {
  float l2 = glm::dot(v, v);
  return l2 > 1e-20f && std::isfinite(l2) ? v / std::sqrt(l2) : fallback;
}

}  // namespace

namespace {

// Rasterises the mesh's uv layout into a W x H image: every texel centre inside a triangle gets value(i, j, TBN) for
// the frame the fragment shader builds there. Several triangles on one texel: the last wins, and the texel counts as
// conflicted when the values disagree by more than `tolerance` (as directions, or as lengths relative to `scale`).
// Uncovered texels are filled from covered neighbours, ring by ring (16 rings), then with `neutral`.
template <class Value>
NormalConversion rasterise(int W, int H, const Mesh& mesh, Value value, bool directions, float scale, glm::vec3 neutral,
                           bool encode, Image* out) {
  NormalConversion stats;
  stats.texels = long(W) * H;
  *out = Image(W, H, 3);
  std::vector<unsigned char> state(size_t(W) * H, 0);  // 0 empty, 1 written, 2 conflicted
  std::vector<glm::vec3> vals(size_t(W) * H, glm::vec3(0.0f));
  auto write = [&](int i, int j, glm::vec3 n) {
    size_t p = size_t(j) * W + i;
    if (state[p]) {
      const glm::vec3& old = vals[p];
      bool differ = directions ? glm::dot(unit(old, n), unit(n, old)) < std::cos(glm::radians(1.0f))
                               : glm::length(old - n) > 0.02f * scale;
      if (state[p] == 1 && differ) {
        state[p] = 2;
        ++stats.conflicted;
      }
    } else {
      state[p] = 1;
      ++stats.covered;
    }
    vals[p] = n;
  };
  for (size_t t = 0; t + 2 < mesh.indices.size(); t += 3) {
    const Vertex* v[3] = {&mesh.vertices[mesh.indices[t]], &mesh.vertices[mesh.indices[t + 1]], &mesh.vertices[mesh.indices[t + 2]]};
    // Texel space: texel (i, j) is centred at ((i + 0.5) / W, (j + 0.5) / H).
    glm::vec2 p[3];
    for (int k = 0; k < 3; ++k) p[k] = v[k]->uv * glm::vec2(W, H) - 0.5f;
    float area = (p[1].x - p[0].x) * (p[2].y - p[0].y) - (p[2].x - p[0].x) * (p[1].y - p[0].y);
    if (!(std::fabs(area) > 1e-12f)) continue;  // no uv area: covers no texel
    int x0 = int(std::ceil(std::min({p[0].x, p[1].x, p[2].x}))), x1 = int(std::floor(std::max({p[0].x, p[1].x, p[2].x})));
    int y0 = int(std::ceil(std::min({p[0].y, p[1].y, p[2].y}))), y1 = int(std::floor(std::max({p[0].y, p[1].y, p[2].y})));
    if (x1 - x0 > 4 * W || y1 - y0 > 4 * H) continue;  // a triangle spanning many periods: not a layout
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const glm::vec2 q{float(x), float(y)};
        float b0 = ((p[1].x - q.x) * (p[2].y - q.y) - (p[2].x - q.x) * (p[1].y - q.y)) / area;
        float b1 = ((p[2].x - q.x) * (p[0].y - q.y) - (p[0].x - q.x) * (p[2].y - q.y)) / area;
        float b2 = 1.0f - b0 - b1;
        const float e = -1e-5f;
        if (b0 < e || b1 < e || b2 < e) continue;
        glm::vec3 n = b0 * v[0]->normal + b1 * v[1]->normal + b2 * v[2]->normal;
        glm::vec4 tg = b0 * v[0]->tangent + b1 * v[1]->tangent + b2 * v[2]->tangent;
        int i = ((x % W) + W) % W, j = ((y % H) + H) % H;  // the layout wraps as a repeating texture does
        write(i, j, value(i, j, fragment_frame(n, tg)));
      }
  }
  for (int pass = 0; pass < 16; ++pass) {
    std::vector<std::pair<size_t, glm::vec3>> fills;
    for (int j = 0; j < H; ++j)
      for (int i = 0; i < W; ++i) {
        size_t p = size_t(j) * W + i;
        if (state[p]) continue;
        glm::vec3 sum(0.0f);
        int n = 0;
        const int d[4][2] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
        for (const auto& o : d) {
          int ii = i + o[0], jj = j + o[1];
          if (ii < 0 || jj < 0 || ii >= W || jj >= H || !state[size_t(jj) * W + ii]) continue;
          sum += vals[size_t(jj) * W + ii];
          ++n;
        }
        if (n) fills.push_back({p, directions ? unit(sum, neutral) : sum / float(n)});
      }
    if (fills.empty()) break;
    for (const auto& [p, n] : fills) {
      state[p] = 1;
      ++stats.filled;
      vals[p] = n;
    }
  }
  for (size_t p = 0; p < state.size(); ++p) {
    glm::vec3 c = state[p] ? vals[p] : neutral;
    if (encode) c = c * 0.5f + 0.5f;
    for (int k = 0; k < 3; ++k) out->pixels[p * 3 + k] = c[k];
  }
  return stats;
}

}  // namespace

NormalConversion convert_normal_map(const Image& in, const Mesh& mesh, NormalSpace to, Image* out) {
  const int W = in.width;
  auto read = [&](int i, int j) {
    glm::vec3 c(0.5f, 0.5f, 1.0f);
    for (int k = 0; k < std::min(3, in.channels); ++k) c[k] = in.pixels[(size_t(j) * W + i) * in.channels + k];
    if (in.channels < 3) c = glm::vec3(c.x, c.x, c.x);
    return unit(c * 2.0f - 1.0f, glm::vec3(0, 0, 1));
  };
  auto value = [&](int i, int j, const glm::mat3& TBN) {
    glm::vec3 src = read(i, j);
    return to == NormalSpace::Object ? unit(TBN * src, TBN[2]) : unit(glm::transpose(TBN) * src, glm::vec3(0, 0, 1));
  };
  return rasterise(in.width, in.height, mesh, value, true, 1.0f, glm::vec3(0, 0, 1), true, out);
}

NormalConversion vector_displacement_from_height(const Image& height, const Mesh& mesh, float amplitude, Image* out) {
  const int W = height.width;
  auto value = [&](int i, int j, const glm::mat3& TBN) {
    float h = height.pixels[(size_t(j) * W + i) * height.channels];
    h = std::isfinite(h) ? std::clamp(h, 0.0f, 1.0f) : 0.0f;
    return -TBN[2] * ((1.0f - h) * amplitude);
  };
  return rasterise(height.width, height.height, mesh, value, false, std::max(std::fabs(amplitude), 1e-6f), glm::vec3(0.0f), false, out);
}

}  // namespace relief
