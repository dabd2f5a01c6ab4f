#include "core/truth/ground_truth.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

namespace relief {

namespace {


// A texel of the height node's mapping (affine maps commute with bilinear filtering).
double mapped_texel(const HeightSampler& s, int i, int j) {
  double t = s.texel(i, j);
  if (!std::isfinite(t)) t = 0.0;
  if (s.invert) t = 1.0 - t;
  return t * s.scale + s.bias;
}

// The bilinear height of the mapped texels at the ray's point uv0 - d * delta (tiling and offset applied).
double field_at(const HeightSampler& s, glm::dvec2 uv0, glm::dvec2 delta, double d) {
  glm::dvec2 size(s.image->width, s.image->height);
  glm::dvec2 p = ((uv0 - d * delta) * glm::dvec2(s.tiling) + glm::dvec2(s.offset)) * size - 0.5;
  double fx = std::floor(p.x), fy = std::floor(p.y);
  int i = int(fx), j = int(fy);
  double tx = p.x - fx, ty = p.y - fy;
  return (mapped_texel(s, i, j) * (1 - tx) + mapped_texel(s, i + 1, j) * tx) * (1 - ty) +
         (mapped_texel(s, i, j + 1) * (1 - tx) + mapped_texel(s, i + 1, j + 1) * tx) * ty;
}

// Smallest root of a d^2 + b d + c in [lo, hi], or NaN.
double first_root(double a, double b, double c, double lo, double hi) {
  double roots[2];
  int n = 0;
  double scale = std::max({std::fabs(a), std::fabs(b), std::fabs(c), 1e-300});
  if (std::fabs(a) <= 1e-12 * scale) {
    if (std::fabs(b) > 1e-300) roots[n++] = -c / b;
  } else {
    double disc = b * b - 4 * a * c;
    if (disc < 0 && disc > -1e-12 * b * b) disc = 0;  // a tangent touch
    if (disc >= 0) {
      double s = std::sqrt(disc);
      double q = -0.5 * (b + (b >= 0 ? s : -s));  // stable form
      roots[n++] = q / a;
      if (q != 0) roots[n++] = c / q;
    }
  }
  double best = std::numeric_limits<double>::quiet_NaN();
  const double eps = 1e-12;
  for (int k = 0; k < n; ++k)
    if (roots[k] >= lo - eps && roots[k] <= hi + eps && !(roots[k] >= best)) best = std::clamp(roots[k], lo, hi);
  return best;
}

}  // namespace

ExactHit exact_hit(const HeightSampler& s, glm::dvec2 uv0, glm::dvec3 V, double depth) {
  ExactHit hit;
  const double W = s.image->width, H = s.image->height;
  glm::dvec2 tiling(s.tiling), offset(s.offset);
  glm::dvec2 delta = depth * glm::dvec2(V.x, V.y) / std::max(V.z, kMinVz);
  // Texel-space position p(d) = p0 + d * dp, with texel centres at integers: p = st * size - 0.5.
  glm::dvec2 size(W, H);
  glm::dvec2 p0 = (uv0 * tiling + offset) * size - 0.5;
  glm::dvec2 dp = -(delta * tiling) * size;
  // Wrap the start into the first period (repeat) so far-away uvs keep their precision.
  int ci = int(std::floor(p0.x)), cj = int(std::floor(p0.y));
  int step_i = dp.x > 0 ? 1 : (dp.x < 0 ? -1 : 0), step_j = dp.y > 0 ? 1 : (dp.y < 0 ? -1 : 0);
  auto next_boundary = [](double p, int cell, int step, double dpv) {
    if (step == 0) return std::numeric_limits<double>::infinity();
    double b = step > 0 ? cell + 1.0 : double(cell);
    return (b - p) / dpv;
  };
  double t_x = next_boundary(p0.x, ci, step_i, dp.x), t_y = next_boundary(p0.y, cj, step_j, dp.y);
  double dt_x = step_i ? std::fabs(1.0 / dp.x) : std::numeric_limits<double>::infinity();
  double dt_y = step_j ? std::fabs(1.0 / dp.y) : std::numeric_limits<double>::infinity();
  double d_enter = 0.0;
  // The ray crosses at most |dp.x| + |dp.y| + 2 cells: the loop's bound.
  long max_cells = long(std::ceil(std::fabs(dp.x)) + std::ceil(std::fabs(dp.y))) + 2;
  for (long k = 0; k < max_cells && d_enter <= 1.0; ++k) {
    double d_exit = std::min({t_x, t_y, 1.0});
    ++hit.cells;
    // Bilinear patch of cell (ci, cj): h = c0 + c1 tx + c2 ty + c3 tx ty, tx/ty local, linear in d.
    double h00 = mapped_texel(s, ci, cj), h10 = mapped_texel(s, ci + 1, cj);
    double h01 = mapped_texel(s, ci, cj + 1), h11 = mapped_texel(s, ci + 1, cj + 1);
    double c0 = h00, c1 = h10 - h00, c2 = h01 - h00, c3 = h00 - h10 - h01 + h11;
    double tx0 = p0.x - ci, ty0 = p0.y - cj;  // local coordinates at d = 0 (may lie outside [0,1])
    // tx = tx0 + dp.x d, ty = ty0 + dp.y d; g(d) = h(d) + d - 1.
    double a = c3 * dp.x * dp.y;
    double b = c1 * dp.x + c2 * dp.y + c3 * (tx0 * dp.y + ty0 * dp.x) + 1.0;
    double c = c0 + c1 * tx0 + c2 * ty0 + c3 * tx0 * ty0 - 1.0;
    double g_enter = (a * d_enter + b) * d_enter + c;
    if (g_enter >= 0.0) {
      hit.d = d_enter;
      hit.uv = uv0 - d_enter * delta;
      return hit;
    }
    double r = first_root(a, b, c, d_enter, d_exit);
    if (std::isfinite(r)) {
      hit.d = r;
      hit.uv = uv0 - r * delta;
      return hit;
    }
    if (d_exit >= 1.0) break;
    if (t_x < t_y) {
      ci += step_i;
      d_enter = t_x;
      t_x += dt_x;
    } else {
      cj += step_j;
      d_enter = t_y;
      t_y += dt_y;
    }
  }
  // g(1) = h >= 0 for heights in [0, 1], so the ray ends on the floor at the latest.
  hit.d = 1.0;
  hit.uv = uv0 - delta;
  return hit;
}

ExactHit dense_hit(const HeightSampler& s, glm::dvec2 uv0, glm::dvec3 V, double depth, int per_texel) {
  glm::dvec2 delta = depth * glm::dvec2(V.x, V.y) / std::max(V.z, kMinVz);
  glm::dvec2 size(s.image->width, s.image->height);
  double texels = glm::length(delta * glm::dvec2(s.tiling) * size);
  long n = std::max<long>(64, long(std::ceil(texels * per_texel)));
  auto g = [&](double d) { return field_at(s, uv0, delta, d) + d - 1.0; };
  ExactHit hit;
  if (g(0.0) >= 0.0) {
    hit.d = 0.0;
    hit.uv = uv0;
    return hit;
  }
  double lo = 0.0, hi = 1.0;
  for (long k = 1; k <= n; ++k) {
    double d = double(k) / n;
    if (g(d) >= 0.0) {
      hi = d;
      break;
    }
    lo = d;
  }
  for (int k = 0; k < 30; ++k) {
    double mid = 0.5 * (lo + hi);
    (g(mid) >= 0.0 ? hi : lo) = mid;
  }
  hit.d = hi;
  hit.uv = uv0 - hi * delta;
  hit.cells = n + 30;
  return hit;
}

bool rises_above(const HeightSampler& s, glm::dvec2 uv0, glm::dvec3 V, double depth, double d_from, double d_to,
                 int per_texel) {
  if (!(d_to > d_from)) return false;
  glm::dvec2 delta = depth * glm::dvec2(V.x, V.y) / std::max(V.z, kMinVz);
  glm::dvec2 size(s.image->width, s.image->height);
  double texels = glm::length(delta * glm::dvec2(s.tiling) * size) * (d_to - d_from);
  long n = std::clamp<long>(long(std::ceil(texels * per_texel)), 8, 1 << 20);
  for (long k = 1; k < n; ++k) {
    double d = d_from + (d_to - d_from) * double(k) / n;
    if (field_at(s, uv0, delta, d) + d - 1.0 < -1e-3) return true;  // the ray is clearly above the surface again
  }
  return false;
}

std::vector<ExactHit> exact_rays(const HeightSampler& s, const std::vector<EntryRay>& rays, double depth, int threads) {
  std::vector<ExactHit> out(rays.size());
  int t = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  // Interleaved chunks: neighbouring rays cost alike (a grazing band of a scene, a grid row), so every thread gets
  // some of each.
  constexpr size_t kChunk = 64;
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      for (size_t c = size_t(w) * kChunk; c < rays.size(); c += size_t(t) * kChunk)
        for (size_t k = c; k < std::min(rays.size(), c + kChunk); ++k) out[k] = exact_hit(s, rays[k].uv0, rays[k].V, depth);
    });
  for (auto& th : pool) th.join();
  return out;
}

std::vector<ExactHit> exact_grid(const HeightSampler& s, int n, glm::dvec3 V, double depth, int threads, glm::dvec2 shift) {
  std::vector<EntryRay> rays(size_t(n) * n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) rays[size_t(j) * n + i] = {glm::dvec2((i + 0.5) / n, (j + 0.5) / n) + shift, V};
  return exact_rays(s, rays, depth, threads);
}

}  // namespace relief
