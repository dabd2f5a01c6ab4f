#include "bake/bake.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <thread>

#include "core/util/raw_image.hpp"

namespace relief {

namespace fs = std::filesystem;

fs::path bake_cache_dir() {
  if (const char* e = std::getenv("RELIEF_CACHE_DIR"); e && *e) return e;
  if (const char* e = std::getenv("XDG_CACHE_HOME"); e && *e) return fs::path(e) / "relief";
  if (const char* e = std::getenv("HOME"); e && *e) return fs::path(e) / ".cache" / "relief";
  return fs::temp_directory_path() / "relief-cache";
}

namespace {

constexpr const char* kBakeVersion = "bakes-6";  // bump when a baker's output changes

struct Hash {
  uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  void add(const void* p, size_t n) {  // FNV-1a over 8-byte words (each folded down), then the remaining bytes
    const unsigned char* b = static_cast<const unsigned char*>(p);
    size_t i = 0;
    for (; i + 8 <= n; i += 8) {
      uint64_t w;
      std::memcpy(&w, b + i, 8);
      h = (h ^ w) * 1099511628211ull;
      h ^= h >> 32;  // a multiply only carries upward: fold the high bits down so every bit reaches every bit
    }
    for (; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  }
  void add(const std::string& s) { add(s.data(), s.size() + 1); }
  template <typename T> void value(T v) { add(&v, sizeof v); }
};

void parallel_rows(int rows, int threads, const std::function<void(int)>& f) {
  int t = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  t = std::min(t, std::max(1, rows));
  std::vector<std::thread> pool;
  for (int w = 0; w < t; ++w)
    pool.emplace_back([&, w] {
      for (int r = w; r < rows; r += t) f(r);
    });
  for (auto& th : pool) th.join();
}

// The mapped texel heights, computed once (wrapping by string per texel dominated the bakes' time).
struct Mapped {
  int W = 0, H = 0, mode = 0;
  std::vector<float> v;
  float at(int i, int j) const { return v[size_t(wrap_index(j, H, mode)) * W + wrap_index(i, W, mode)]; }
  // The maximum of cell (i, j)'s four corners (i, j in the map), which bounds its bilinear patch.
  float cell_max(int i, int j) const {
    if (i + 1 < W && j + 1 < H) {
      const float* r = &v[size_t(j) * W + i];
      return std::max(std::max(r[0], r[1]), std::max(r[W], r[W + 1]));
    }
    return std::max({at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
  }
  // The minimum likewise, which bounds it from below.
  float cell_min(int i, int j) const {
    if (i + 1 < W && j + 1 < H) {
      const float* r = &v[size_t(j) * W + i];
      return std::min(std::min(r[0], r[1]), std::min(r[W], r[W + 1]));
    }
    return std::min({at(i, j), at(i + 1, j), at(i, j + 1), at(i + 1, j + 1)});
  }
};

Mapped mapped_grid(const HeightSampler& s, int threads) {
  Mapped m;
  m.W = s.image->width;
  m.H = s.image->height;
  m.mode = wrap_mode(s.wrap);
  m.v.resize(size_t(m.W) * m.H);
  const int ch = std::min(s.channel, s.image->channels - 1), C = s.image->channels;
  parallel_rows(m.H, threads, [&](int j) {
    const float* src = &s.image->pixels[size_t(j) * m.W * C];
    for (int i = 0; i < m.W; ++i) {
      float t = src[size_t(i) * C + ch];
      if (s.invert) t = 1.0f - t;
      t = t * s.scale + s.bias;
      m.v[size_t(j) * m.W + i] = (t >= 0.0f) ? std::min(t, 1.0f) : 0.0f;  // NaN -> 0, as the shaders sanitize
    }
  });
  return m;
}

}  // namespace

PyramidLayout pyramid_layout(int W, int H) {
  PyramidLayout p{{W}, {H}, {1 + H}};
  while (p.w.back() > 1 || p.h.back() > 1) {
    p.row.push_back(p.row.back() + p.h.back());
    p.w.push_back((p.w.back() + 1) / 2);
    p.h.push_back((p.h.back() + 1) / 2);
  }
  return p;
}

namespace {

// The pyramid with `C` channels: R the maxima; with C = 2, G the minima (the texel rows hold the height in both).
template <int C>
Image pyramid(const HeightSampler& s, int threads) {
  const int W = s.image->width, H = s.image->height;
  const PyramidLayout layout = pyramid_layout(W, H);
  const std::vector<int>&lw = layout.w, &lh = layout.h;
  int levels = layout.levels();
  const Mapped m = mapped_grid(s, threads);
  Image out(std::max(W, 4), layout.rows(), C);
  const size_t row_floats = size_t(out.width) * C;
  out.at(0, 0, 0) = float(W);
  out.at(1, 0, 0) = float(H);
  out.at(2, 0, 0) = float(levels);
  // Rows 1..H: the texel heights; level 0: cell (i, j) between texel centres i..i+1, j..j+1 (wrapped), the
  // max (and min) of its four corners, which bound the bilinear patch (a bilinear function takes its extremes there).
  parallel_rows(H, threads, [&](int j) {
    float* texels = &out.pixels[size_t(1 + j) * row_floats];
    float* row0 = &out.pixels[size_t(layout.row[0] + j) * row_floats];
    const float* v = &m.v[size_t(j) * W];
    for (int i = 0; i < W; ++i) {
      texels[size_t(i) * C] = v[i];
      row0[size_t(i) * C] = m.cell_max(i, j);
      if constexpr (C == 2) {
        texels[size_t(i) * C + 1] = v[i];
        row0[size_t(i) * C + 1] = m.cell_min(i, j);
      }
    }
  });
  for (int l = 1; l < levels; ++l) {
    const int prev = layout.row[l - 1], off = layout.row[l], pw = lw[l - 1], ph = lh[l - 1];
    parallel_rows(lh[l], lh[l] >= 64 ? threads : 1, [&](int j) {
      const float* a = &out.pixels[size_t(prev + 2 * j) * row_floats];
      const float* b = 2 * j + 1 < ph ? a + row_floats : nullptr;
      float* o = &out.pixels[size_t(off + j) * row_floats];
      for (int i = 0; i < lw[l]; ++i) {
        const size_t x = size_t(2 * i) * C;
        const bool right = 2 * i + 1 < pw;
        float hi = a[x];
        if (right) hi = std::max(hi, a[x + C]);
        if (b) {
          hi = std::max(hi, b[x]);
          if (right) hi = std::max(hi, b[x + C]);
        }
        o[size_t(i) * C] = std::max(hi, 0.0f);
        if constexpr (C == 2) {
          float lo = a[x + 1];
          if (right) lo = std::min(lo, a[x + C + 1]);
          if (b) {
            lo = std::min(lo, b[x + 1]);
            if (right) lo = std::min(lo, b[x + C + 1]);
          }
          o[size_t(i) * C + 1] = std::max(lo, 0.0f);
        }
      }
    });
  }
  return out;
}

}  // namespace

Image bake_max_pyramid(const HeightSampler& s, int threads) { return pyramid<2>(s, threads); }

Image bake_distance_volume(const HeightSampler& s, int slices, int threads) {
  const int W = s.image->width, H = s.image->height, S = BakeKind::clamp_slices(slices);
  const size_t layer = size_t(W) * H;
  const int wrap_m = wrap_mode(s.wrap);
  auto wrap = [&](int i, int n) { return wrap_index(i, n, wrap_m); };
  // Cell maxima (the bilinear patch between texel centres takes its maximum at a corner).
  const Mapped mh = mapped_grid(s, threads);
  std::vector<float> cmax(layer);
  parallel_rows(H, threads, [&](int j) {
    for (int i = 0; i < W; ++i) cmax[size_t(j) * W + i] = mh.cell_max(i, j);
  });
  // Distance by repeated 3x3x3 dilation (exact for the Chebyshev metric): 0 where the relief reaches in.
  std::vector<uint8_t> dist(layer * S, uint8_t(kMaxDistance));
  std::vector<uint8_t> cur(layer * S, 0), next(layer * S, 0);
  for (int k = 0; k < S; ++k)
    for (size_t c = 0; c < layer; ++c)
      if (cmax[c] >= float(k) / S) {
        cur[size_t(k) * layer + c] = 1;
        dist[size_t(k) * layer + c] = 0;
      }
  for (int step = 1; step < kMaxDistance; ++step) {
    // Separable dilation: x, then y, then z (wrapped like the texture in x and y).
    auto pass = [&](const std::vector<uint8_t>& in, std::vector<uint8_t>& out, int axis) {
      parallel_rows(S * H, threads, [&](int row) {
        int k = row / H, j = row % H;
        for (int i = 0; i < W; ++i) {
          uint8_t m = in[size_t(k) * layer + size_t(j) * W + i];
          for (int o = -1; o <= 1 && !m; o += 2) {
            if (axis == 0) m = in[size_t(k) * layer + size_t(j) * W + wrap(i + o, W)];
            else if (axis == 1) m = in[size_t(k) * layer + size_t(wrap(j + o, H)) * W + i];
            else if (k + o >= 0 && k + o < S) m = in[size_t(k + o) * layer + size_t(j) * W + i];
          }
          out[size_t(k) * layer + size_t(j) * W + i] = m;
        }
      });
    };
    pass(cur, next, 0);
    pass(next, cur, 1);
    pass(cur, next, 2);
    cur.swap(next);
    bool grew = false;
    for (size_t v = 0; v < cur.size(); ++v)
      if (cur[v] && dist[v] == kMaxDistance) {
        dist[v] = uint8_t(step);
        grew = true;
      }
    if (!grew) break;
  }
  Image out(W, H * (S + 1), 1);
  for (size_t v = 0; v < layer * S; ++v) out.pixels[v] = float(dist[v]);
  std::copy(mh.v.begin(), mh.v.end(), out.pixels.begin() + layer * S);
  return out;
}

std::vector<uint8_t> pack_distance_volume(const Image& v, int slices) {
  const int W = v.width, H = v.height / (slices + 1), Q = packed_distance_layers(slices) - 1;
  const size_t layer = size_t(W) * H;
  std::vector<uint8_t> out(layer * (Q + 1) * 4, uint8_t(kMaxDistance));
  for (int k = 0; k < slices; ++k)
    for (size_t c = 0; c < layer; ++c)
      out[(size_t(k / 4) * layer + c) * 4 + k % 4] = uint8_t(std::clamp(v.pixels[size_t(k) * layer + c], 0.0f, 255.0f));
  for (size_t c = 0; c < layer; ++c) {
    uint32_t bits;
    std::memcpy(&bits, &v.pixels[size_t(slices) * layer + c], 4);
    for (int b = 0; b < 4; ++b) out[(size_t(Q) * layer + c) * 4 + b] = uint8_t(bits >> (8 * b));
  }
  return out;
}

Image unpack_distance_volume(const std::vector<uint8_t>& p, int W, int H, int slices) {
  const int Q = packed_distance_layers(slices) - 1;
  const size_t layer = size_t(W) * H;
  Image out(W, H * (slices + 1), 1);
  if (p.size() < layer * (Q + 1) * 4) return out;
  for (int k = 0; k < slices; ++k)
    for (size_t c = 0; c < layer; ++c) out.pixels[size_t(k) * layer + c] = float(p[(size_t(k / 4) * layer + c) * 4 + k % 4]);
  for (size_t c = 0; c < layer; ++c) {
    uint32_t bits = 0;
    for (int b = 0; b < 4; ++b) bits |= uint32_t(p[(size_t(Q) * layer + c) * 4 + b]) << (8 * b);
    std::memcpy(&out.pixels[size_t(slices) * layer + c], &bits, 4);
  }
  return out;
}

Image bake_cone_map(const HeightSampler& s, int threads) {
  const int W = s.image->width, H = s.image->height;
  Image pyr = pyramid<1>(s, threads);  // the maxima only
  const PyramidLayout layout = pyramid_layout(W, H);
  const std::vector<int>&lw = layout.w, &lh = layout.h, &row = layout.row;
  int levels = layout.levels();
  const bool repeat = s.wrap != "clamp" && s.wrap != "mirror";
  const Mapped m = mapped_grid(s, threads);
  const size_t PW = size_t(pyr.width);
  std::vector<const float*> level_rows(levels);  // each level's first node
  for (int l = 0; l < levels; ++l) level_rows[l] = &pyr.pixels[size_t(row[l]) * PW];
  Image out(W, H, 2);
  parallel_rows(H, threads, [&](int j) {
    struct Item { float bound; int level, x, y; };
    std::vector<Item> stack;
    // The cell that bounded the previous texel's cone (map cell and period): its bound for this texel is a
    // candidate of the same minimum, so starting from it only prunes sooner and changes no result.
    int wx = -1, wy = 0, wpx = 0, wpy = 0;
    for (int i = 0; i < W; ++i) {
      float ht = m.at(i, j);
      float best = kMaxCone;
      // The four cells touching texel t = (i, j): cells (i-1..i, j-1..j) in cell coordinates.
      for (int cj = j - 1; cj <= j; ++cj)
        for (int ci = i - 1; ci <= i; ++ci) {
          float h00 = m.at(ci, cj), h10 = m.at(ci + 1, cj), h01 = m.at(ci, cj + 1), h11 = m.at(ci + 1, cj + 1);
          // Local frame with t at the origin and the cell in the positive quadrant.
          bool fx = ci < i, fy = cj < j;  // t is the cell's right / top corner: mirror the axes
          float a00 = fx ? (fy ? h11 : h10) : (fy ? h01 : h00);
          float a10 = fx ? (fy ? h01 : h00) : (fy ? h11 : h10);
          float a01 = fx ? (fy ? h10 : h11) : (fy ? h00 : h01);
          float a11 = fx ? (fy ? h00 : h01) : (fy ? h10 : h11);
          float a = a10 - a00, b = a01 - a00, c = a00 - a10 - a01 + a11;
          float slope = std::sqrt(a * a + b * b) + std::max(c, 0.0f) * 0.70710678f;
          if (slope > 1e-9f) best = std::min(best, 1.0f / slope);
        }
      // Every other cell, through the pyramid: a node whose best case cannot beat `best` is skipped.
      auto node_bound = [&](int level, int x, int y, int period_x, int period_y) {
        // Node rectangle in texel-centre coordinates: cells [x0, x1) span [x0, x1] (centre i is at i).
        float x0 = float((x << level) + period_x * W), x1 = float(std::min((x + 1) << level, W) + period_x * W);
        float y0 = float((y << level) + period_y * H), y1 = float(std::min((y + 1) << level, H) + period_y * H);
        float dx = std::max({x0 - i, 0.0f, i - x1}), dy = std::max({y0 - j, 0.0f, j - y1});
        float dist = std::sqrt(dx * dx + dy * dy);
        float rise = pyr.at(x, row[level] + y, 0) - ht;
        if (rise <= 0.0f) return kMaxCone;
        return dist / rise;
      };
      if (wx >= 0) {
        int cx = wx + wpx * W, cy = wy + wpy * H;
        if (!((cx == i - 1 || cx == i) && (cy == j - 1 || cy == j))) best = std::min(best, node_bound(0, wx, wy, wpx, wpy));
      }
      // node_bound when it is below `limit` (else kMaxCone), without the square root for the nodes it rejects.
      auto node_bound_below = [&](int level, int x, int y, int period_x, int period_y, float limit) {
        float rise = level_rows[level][size_t(y) * PW + x] - ht;
        if (rise <= 0.0f) return kMaxCone;
        float x0 = float((x << level) + period_x * W), x1 = float(std::min((x + 1) << level, W) + period_x * W);
        float y0 = float((y << level) + period_y * H), y1 = float(std::min((y + 1) << level, H) + period_y * H);
        float dx = std::max({x0 - i, 0.0f, i - x1}), dy = std::max({y0 - j, 0.0f, j - y1});
        float d2 = dx * dx + dy * dy, lr = limit * rise;
        if (d2 > lr * lr * 1.0001f) return kMaxCone;  // clearly not below (the margin keeps rounding out of it)
        return std::sqrt(d2) / rise;
      };
      // Periods to consider: the map and, when it repeats, its 8 neighbours (cones capped at kMaxCone); the map
      // itself first, since the nearest cells, which bound the cone most, are there.
      static constexpr int kPeriods[9][2] = {{0, 0}, {-1, 0}, {1, 0}, {0, -1}, {0, 1}, {-1, -1}, {1, -1}, {-1, 1}, {1, 1}};
      for (int k = 0; k < (repeat ? 9 : 1); ++k) {
        const int px = kPeriods[k][0], py = kPeriods[k][1];
        stack.clear();
        float top_bound = node_bound(levels - 1, 0, 0, px, py);
        if (top_bound < best) stack.push_back({top_bound, levels - 1, 0, 0});
        while (!stack.empty()) {
          Item it = stack.back();
          stack.pop_back();
          if (it.bound >= best) continue;  // `best` shrank since it was pushed
          if (it.level == 0) {
            // A single cell: skip the four touching t (handled by their slopes above).
            int cx = it.x + px * W, cy = it.y + py * H;
            if ((cx == i - 1 || cx == i) && (cy == j - 1 || cy == j)) continue;
            best = it.bound;
            wx = it.x, wy = it.y, wpx = px, wpy = py;
            continue;
          }
          // The children that could still beat `best`, pushed so that the most promising is popped first.
          Item kids[4];
          int nk = 0;
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              int x = 2 * it.x + dx, y = 2 * it.y + dy;
              if (x >= lw[it.level - 1] || y >= lh[it.level - 1]) continue;
              float b = node_bound_below(it.level - 1, x, y, px, py, best);
              if (b < best) kids[nk++] = {b, it.level - 1, x, y};
            }
          for (int q = 1; q < nk; ++q)  // by bound, largest first: the smallest is pushed last
            for (int r = q; r > 0 && kids[r - 1].bound < kids[r].bound; --r) std::swap(kids[r - 1], kids[r]);
          for (int q = 0; q < nk; ++q) stack.push_back(kids[q]);
        }
      }
      // Outside a clamped map the edge heights extend: their cells are bounded like the edge cells, so the
      // nearest edge cell's bound holds; nothing more to add for clamp. Mirror maps repeat mirrored copies:
      // treat them like repeat's neighbours, conservatively, by capping at the distance to the map's edge.
      if (s.wrap == "mirror") {
        float edge = std::min({float(i) + 0.5f, float(W) - 0.5f - i, float(j) + 0.5f, float(H) - 0.5f - j});
        float top = pyr.at(0, row[levels - 1], 0) - ht;
        if (top > 0.0f) best = std::min(best, std::max(edge, 0.0f) / top);
      }
      // Beyond the 3 x 3 periods of a repeating map every point is a period or more away and at most 1 - h_t
      // higher: no cone may be wider than the period.
      if (repeat) best = std::min(best, float(std::min(W, H)));
      out.at(i, j, 0) = ht;
      out.at(i, j, 1) = best;
    }
  });
  return out;
}

Image bake_relaxed_cone_map(const HeightSampler& s, int threads) {
  const int W = s.image->width, H = s.image->height;
  Image cones = bake_cone_map(s, threads);
  Image out(W, H, 3);
  // The bilinear surface in texel-centre coordinates (centre of texel i at i), wrapped as the sampler does,
  // over the mapped heights computed once.
  const std::vector<float> m = mapped_grid(s, threads).v;
  const int mode = wrap_mode(s.wrap);
  auto at = [&](int i, int j) { return m[size_t(wrap_index(j, H, mode)) * W + wrap_index(i, W, mode)]; };
  auto surface = [&](float x, float y) {
    float fx = std::floor(x), fy = std::floor(y);
    int i = int(fx), j = int(fy);
    float u = x - fx, v = y - fy;
    float a = at(i, j), b = at(i + 1, j), c = at(i, j + 1), d = at(i + 1, j + 1);
    return (a * (1 - u) + b * u) * (1 - v) + (c * (1 - u) + d * u) * v;
  };
  constexpr int kDirections = 8;
  constexpr float kStep = 1.0f, kReach = float(kRelaxedReach);
  // No point of the map is higher than its maximum: g(l) <= (top - h_t) / l bounds how far to look.
  float top = 0.0f;
  for (float x : m) top = std::max(top, x);
  parallel_rows(H, threads, [&](int j) {
    for (int i = 0; i < W; ++i) {
      float ht = cones.at(i, j, 0), conservative = cones.at(i, j, 1);
      // Policarpo and Oliveira's criterion on the bilinear surface: along each apex ray (direction u, rise 1
      // per r texels) the part below the surface must be one piece starting at the apex. With
      // g(l) = (h(t + l u) - h_t) / l, a ray of slope 1/r is fine as long as no g(l_b) above 1/r follows a
      // smaller g(l_a) < 1/r: the relaxed slope in a direction is the largest g(l_b) that follows a smaller g.
      float worst = 0.0f;  // the largest such slope over all directions
      for (int k = 0; k < kDirections; ++k) {
        float ang = 6.2831853f * k / kDirections, ux = std::cos(ang), uy = std::sin(ang);
        float running_min = 1e30f;
        for (float l = kStep; l <= kReach; l += kStep) {
          if ((top - ht) / l <= worst) break;  // no point further away can rise steeper than `worst`
          float g = (surface(i + l * ux, j + l * uy) - ht) / l;
          if (g > running_min && g > worst) worst = g;
          running_min = std::min(running_min, g);
        }
      }
      float relaxed = worst > 1e-9f ? std::min(1.0f / worst, kMaxCone) : kMaxCone;
      out.at(i, j, 0) = ht;
      out.at(i, j, 1) = conservative;
      out.at(i, j, 2) = std::max(relaxed, conservative);
    }
  });
  return out;
}

bool bake(const BakeInfo& info, const HeightSampler& h, BakeResult* out, std::string* error, bool use_cache) {
  auto t0 = std::chrono::steady_clock::now();
  const BakeKind* kind = find_bake_kind(info.kind);
  if (!kind) {
    if (error) *error = "unknown bake kind " + info.kind + " (" + bake_kind_names() + ")";
    return false;
  }
  out->depth = kind->layers(info.slices);
  Hash k;
  k.add(kBakeVersion);
  k.add(info.kind);
  k.value(out->depth);
  k.add(h.wrap);
  k.value(h.image->width);
  k.value(h.image->height);
  k.value(h.image->channels);
  k.value(h.channel);
  k.value(h.invert);
  k.value(h.scale);
  k.value(h.bias);
  k.add(h.image->pixels.data(), h.image->pixels.size() * sizeof(float));
  char name[64];
  std::snprintf(name, sizeof name, "%s-%016llx.raw", info.kind.c_str(), static_cast<unsigned long long>(k.h));
  out->cache_path = bake_cache_dir() / name;
  std::error_code ec;
  if (use_cache && fs::exists(out->cache_path, ec)) {
    std::string err;
    if (auto img = load_raw(out->cache_path, &err)) {
      out->image = std::move(*img);
      out->from_cache = true;
      out->milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      return true;
    }
    // A damaged cache entry is rebuilt, not trusted.
  }
  switch (kind->id) {  // the CPU baker of each kind
    case BakeKind::MaxPyramid: out->image = bake_max_pyramid(h); break;
    case BakeKind::Distance3D: out->image = bake_distance_volume(h, info.slices); break;
    case BakeKind::ConeMap: out->image = bake_cone_map(h); break;
    case BakeKind::RelaxedCone: out->image = bake_relaxed_cone_map(h); break;
  }
  out->from_cache = false;
  out->milliseconds = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!use_cache) {
    out->cache_path.clear();
  } else {
    fs::create_directories(out->cache_path.parent_path(), ec);
    std::string err;
    if (!save_raw(out->cache_path, out->image, &err)) out->cache_path.clear();  // caching is best effort
  }
  return true;
}

}  // namespace relief
