#include "bench/scene_trace.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/model/conventions.hpp"
#include "gl/renderer.hpp"

namespace relief::bench {

bool traced(const ScenePixels& px, size_t i) {
  if (!px.covered_mask[i] || !(px.rays[i].view.z > 0.0f)) return false;
  const PixelRay& r = px.rays[i];
  double det = double(r.dx.x) * r.dy.y - double(r.dx.y) * r.dy.x;
  return std::isfinite(det) && det != 0.0;
}

Image ray_image(const ScenePixels& px) {
  Image rays(3 * px.width, px.height, 4);
  for (int y = 0; y < px.height; ++y)
    for (int x = 0; x < px.width; ++x) {
      size_t i = size_t(y) * px.width + x;
      if (!px.covered_mask[i]) continue;  // zeros: a head-on ray at uv 0, traced and ignored
      const PixelRay& r = px.rays[i];
      const float values[3][4] = {{r.uv.x, r.uv.y, 0.0f, 0.0f}, {r.view.x, r.view.y, r.view.z, 0.0f}, {r.dx.x, r.dx.y, r.dy.x, r.dy.y}};
      for (int k = 0; k < 3; ++k)
        for (int c = 0; c < 4; ++c) rays.at(3 * x + k, y, c) = values[k][c];
    }
  return rays;
}

bool trace_scene(gl::Tracer& tracer, const MaterialStage& s, const HeightSampler& h, const ScenePixels& px, SceneTrace* out,
                 std::string* error, const std::vector<ExactHit>* given_exact) {
  SceneTrace t;
  t.width = px.width;
  t.height = px.height;
  t.covered = px.covered;
  if (!tracer.run_rays(ray_image(px), &t.hits, error)) return false;
  // The ground truth for the same rays, entering on the surface it reads (shifted for the stage's reference plane).
  const size_t count = size_t(px.width) * px.height;
  std::vector<EntryRay> rays;
  std::vector<size_t> index;
  rays.reserve(size_t(px.covered));
  index.reserve(size_t(px.covered));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  t.kind.assign(count, MetricsTally::Kind(0));
  for (size_t i = 0; i < count; ++i) {
    if (!px.covered_mask[i]) continue;
    if (!traced(px, i)) {
      bool behind = !(px.rays[i].view.z > 0.0f);
      t.kind[i] = behind ? MetricsTally::Kind::Behind : MetricsTally::Kind::Flat;
      ++(behind ? t.behind : t.flat);
      continue;
    }
    glm::dvec3 V = glm::dvec3(px.rays[i].view);
    double len = glm::length(V);
    V = len > 0 ? V / len : glm::dvec3(0, 0, 1);
    rays.push_back({glm::dvec2(px.rays[i].uv) + entry_shift(V, s.depth, s.reference), V});
    index.push_back(i);
  }
  std::vector<ExactHit> exact;
  if (given_exact && given_exact->size() == count) {
    exact.reserve(index.size());
    for (size_t i : index) exact.push_back((*given_exact)[i]);
  } else {
    exact = exact_rays(h, rays, s.depth);
  }
  t.error_px.assign(count, nan);
  t.error_texels.assign(count, nan);
  t.exact.assign(count, ExactHit{});
  MetricsTally tally;
  for (size_t k = 0; k < rays.size(); ++k) {
    size_t i = index[k];
    int x = int(i % px.width), y = int(i / px.width);
    const PixelRay& r = px.rays[i];
    const glm::dmat2 footprint(glm::dvec2(r.dx), glm::dvec2(r.dy));
    MetricsTally::Ray v = tally.add({t.hits.at(x, y, 0), t.hits.at(x, y, 1)}, t.hits.at(x, y, 2), t.hits.at(x, y, 3), exact[k], h,
                                    rays[k].uv0, rays[k].V, s.depth, &footprint, true);
    t.kind[i] = v.kind;
    t.hidden += v.kind == MetricsTally::Kind::Hidden;
    t.no_hit += v.kind == MetricsTally::Kind::NoHit;
    t.early += v.kind == MetricsTally::Kind::Early;
    t.non_finite += v.kind == MetricsTally::Kind::NonFinite;
    t.error_px[i] = float(v.pixels);
    t.error_texels[i] = float(v.texels);
    t.exact[i] = exact[k];
    if (std::isfinite(v.pixels) && (t.worst < 0 || v.pixels > t.error_px[size_t(t.worst)])) t.worst = long(i);
  }
  t.metrics = tally.finish();
  *out = std::move(t);
  return true;
}

Image error_image(const SceneTrace& t) {
  Image img(t.width, t.height, 3);
  for (size_t i = 0; i < t.kind.size(); ++i) {
    float* rgb = &img.pixels[3 * i];
    float c[3] = {0.12f, 0.12f, 0.12f};
    switch (t.kind[i]) {
      case MetricsTally::Kind::Hidden: c[0] = 1.0f, c[1] = 0.0f, c[2] = 1.0f; break;
      case MetricsTally::Kind::NoHit: c[0] = 0.0f, c[1] = 1.0f, c[2] = 1.0f; break;
      case MetricsTally::Kind::NonFinite: c[0] = c[1] = c[2] = 1.0f; break;
      case MetricsTally::Kind::Behind:
      case MetricsTally::Kind::Flat: c[0] = c[1] = c[2] = 0.4f; break;
      case MetricsTally::Kind::Ok:
      case MetricsTally::Kind::Early: heat_color(t.error_px[i], c); break;
      default: break;
    }
    for (int k = 0; k < 3; ++k) rgb[k] = c[k];
  }
  return img;
}

glm::vec3 branch_color(size_t b) {
  static const float palette[8][3] = {{0.90f, 0.60f, 0.00f}, {0.35f, 0.70f, 0.90f}, {0.00f, 0.60f, 0.50f}, {0.95f, 0.90f, 0.25f},
                                      {0.00f, 0.45f, 0.70f}, {0.80f, 0.40f, 0.00f}, {0.80f, 0.60f, 0.70f}, {0.60f, 0.60f, 0.60f}};
  return glm::vec3(palette[b % 8][0], palette[b % 8][1], palette[b % 8][2]);
}

void branch_map(const std::vector<Branch>& branches, const ScenePixels& px, Image* img, std::vector<double>* shares) {
  shares->assign(branches.size(), 0.0);
  *img = Image(px.width, px.height, 3);
  if (branches.empty()) return;  // nothing to colour: every pixel black
  long covered = 0;
  for (size_t i = 0; i < px.rays.size(); ++i) {
    float* rgb = &img->pixels[3 * i];
    rgb[0] = rgb[1] = rgb[2] = 0.12f;
    if (!px.covered_mask[i]) continue;
    size_t b = 0;
    for (; b + 1 < branches.size(); ++b) {
      const Branch& br = branches[b];
      bool texels_ok = std::isnan(br.min_texels) || px.footprint[i] >= br.min_texels;
      bool angle_ok = !std::isfinite(br.max_angle) || px.rays[i].view.z >= std::cos(br.max_angle * M_PI / 180.0);
      if (texels_ok && angle_ok) break;
    }
    (*shares)[b] += 1;
    ++covered;
    const glm::vec3 c = branch_color(b);
    for (int k = 0; k < 3; ++k) rgb[k] = c[k];
  }
  for (double& x : *shares) x /= double(std::max(1L, covered));
}

}  // namespace relief::bench
