// Generates Relief's sample textures: procedural, tileable height maps chosen to show where each
// displacement family works and fails, the normal maps that match them, and a colour map for the default.
// Deterministic: the same binary writes the same files. Usage: relief-gen-assets OUT_DIR
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/image_io.hpp"

using relief::Image;

namespace {

constexpr double kPi = 3.14159265358979323846;

struct Rng {  // splitmix64: small, fast, reproducible everywhere
  uint64_t s;
  double next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return double((z ^ (z >> 31)) >> 11) * (1.0 / 9007199254740992.0);
  }
};

double smoothstep(double a, double b, double x) {
  double t = std::clamp((x - a) / (b - a), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Periodic value noise on a `cells`-sized lattice, fractal sum of `octaves`.
struct Noise {
  int cells;
  std::vector<double> lattice;
  Noise(int c, uint64_t seed) : cells(c), lattice(size_t(c) * c) {
    Rng r{seed};
    for (double& v : lattice) v = r.next();
  }
  double at(int i, int j, int c) const { return lattice[size_t(((j % c) + c) % c) * cells + ((i % c) + c) % c]; }
  double value(double u, double v, int c) const {  // u, v in [0,1), period c (c divides cells)
    double x = u * c, y = v * c;
    int i = int(std::floor(x)), j = int(std::floor(y));
    double fx = x - i, fy = y - j;
    fx = fx * fx * (3 - 2 * fx);
    fy = fy * fy * (3 - 2 * fy);
    int s = cells / c;
    auto L = [&](int a, int b) { return at(a * s, b * s, cells); };
    double a = L(i, j) + (L(i + 1, j) - L(i, j)) * fx;
    double b = L(i, j + 1) + (L(i + 1, j + 1) - L(i, j + 1)) * fx;
    return a + (b - a) * fy;
  }
  double fbm(double u, double v, int base, int octaves) const {
    double sum = 0, amp = 0.5, norm = 0;
    for (int o = 0, c = base; o < octaves && c <= cells; ++o, c *= 2, amp *= 0.5) {
      sum += amp * value(u, v, c);
      norm += amp;
    }
    return sum / norm;
  }
};

Image make(int w, int h, const std::function<double(double, double)>& f) {
  Image img(w, h, 1);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) img.at(x, y, 0) = float(std::clamp(f((x + 0.5) / w, (y + 0.5) / h), 0.0, 1.0));
  return img;
}

// Rounded cobblestones: periodic jittered Voronoi cells, each a dome, with mortar between.
struct Stones {
  int grid;
  std::vector<double> px, py, tint;
  Stones(int g, uint64_t seed) : grid(g) {
    Rng r{seed};
    for (int j = 0; j < g; ++j)
      for (int i = 0; i < g; ++i) {
        px.push_back((i + 0.2 + 0.6 * r.next()) / g);
        py.push_back((j + 0.2 + 0.6 * r.next()) / g);
        tint.push_back(r.next());
      }
  }
  // Distance to the cell border (F2 - F1) / 2 and the nearest cell's index.
  void query(double u, double v, double* border, int* cell) const {
    double f1 = 1e9, f2 = 1e9;
    int best = 0;
    int ci = int(u * grid), cj = int(v * grid);
    for (int dj = -2; dj <= 2; ++dj)
      for (int di = -2; di <= 2; ++di) {
        int i = ci + di, j = cj + dj;
        int wi = ((i % grid) + grid) % grid, wj = ((j % grid) + grid) % grid;
        double sx = px[wj * grid + wi] + std::floor(double(i) / grid);
        double sy = py[wj * grid + wi] + std::floor(double(j) / grid);
        double d = std::hypot(u - sx, v - sy);
        if (d < f1) {
          f2 = f1;
          f1 = d;
          best = wj * grid + wi;
        } else if (d < f2) {
          f2 = d;
        }
      }
    *border = (f2 - f1) * 0.5;
    *cell = best;
  }
};

// Tangent-space normal map (OpenGL convention, +y = +v) of height map `hm` for a relief `depth` uv
// units deep: n = normalize(-depth * dh/du, -depth * dh/dv, 1), central differences, wrapping.
Image normal_map(const Image& hm, double depth) {
  Image n(hm.width, hm.height, 3);
  for (int y = 0; y < hm.height; ++y)
    for (int x = 0; x < hm.width; ++x) {
      auto H = [&](int i, int j) {
        return double(hm.at((i + hm.width) % hm.width, (j + hm.height) % hm.height, 0));
      };
      double du = (H(x + 1, y) - H(x - 1, y)) * hm.width / 2.0;
      double dv = (H(x, y + 1) - H(x, y - 1)) * hm.height / 2.0;
      double nx = -depth * du, ny = -depth * dv, nz = 1.0;
      double len = std::sqrt(nx * nx + ny * ny + nz * nz);
      n.at(x, y, 0) = float(nx / len * 0.5 + 0.5);
      n.at(x, y, 1) = float(ny / len * 0.5 + 0.5);
      n.at(x, y, 2) = float(nz / len * 0.5 + 0.5);
    }
  return n;
}

// Periodic box blur, `passes` times (rounds the ridges a Voronoi distance field leaves on each stone).
void blur(Image& img, int radius, int passes) {
  for (int p = 0; p < passes; ++p)
    for (int axis = 0; axis < 2; ++axis) {
      Image out = img;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          double sum = 0;
          for (int k = -radius; k <= radius; ++k) {
            int xx = axis == 0 ? (x + k + img.width) % img.width : x;
            int yy = axis == 1 ? (y + k + img.height) % img.height : y;
            sum += img.at(xx, yy, 0);
          }
          out.at(x, y, 0) = float(sum / (2 * radius + 1));
        }
      img = out;
    }
}

bool write(const std::filesystem::path& dir, const std::string& name, const Image& img, int bits) {
  std::string err;
  auto path = dir / name;
  if (!relief::save_png(path, img, &err, bits)) {
    std::fprintf(stderr, "relief-gen-assets: %s\n", err.c_str());
    return false;
  }
  std::printf("wrote %s (%dx%d, %d channel%s, %d-bit)\n", path.c_str(), img.width, img.height, img.channels,
              img.channels > 1 ? "s" : "", bits);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "Usage: relief-gen-assets OUT_DIR\n");
    return 2;
  }
  std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  Noise noise(64, 7);
  bool ok = true;

  // stones: the default material. Domes 0.35..1 high with soft mortar at 0.05; colour varies per stone.
  {
    const int size = 512;
    Stones st(6, 11);
    Image h(size, size, 1), albedo(size, size, 3);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        double u = (x + 0.5) / size, v = (y + 0.5) / size, border;
        int cell;
        st.query(u, v, &border, &cell);
        double r = std::clamp(border / 0.055, 0.0, 1.0);
        double dome = std::sqrt(1.0 - (1.0 - r) * (1.0 - r));
        double top = 0.7 + 0.3 * st.tint[cell];
        double grain = noise.fbm(u, v, 8, 4) - 0.5;
        double hv = 0.05 + (top - 0.05) * dome + 0.06 * grain * dome;
        h.at(x, y, 0) = float(std::clamp(hv, 0.0, 1.0));
        double t = st.tint[cell], m = smoothstep(0.0, 0.25, r);
        double base[3] = {0.52 + 0.18 * t, 0.46 + 0.12 * t, 0.38 + 0.06 * t};
        double mortar[3] = {0.22, 0.21, 0.2};
        for (int c = 0; c < 3; ++c)
          albedo.at(x, y, c) = float(std::clamp((mortar[c] + (base[c] - mortar[c]) * m) * (0.85 + 0.3 * grain), 0.0, 1.0));
      }
    blur(h, 3, 2);
    ok &= write(dir, "stones_height.png", h, 16);
    ok &= write(dir, "stones_normal.png", normal_map(h, 0.06), 8);
    ok &= write(dir, "stones_albedo.png", albedo, 8);
  }
  // smooth: low-frequency sines, no slope discontinuities (where single-sample parallax looks right).
  {
    Image h = make(256, 256, [&](double u, double v) {
      return 0.5 + 0.25 * std::sin(2 * kPi * 2 * u) * std::cos(2 * kPi * 2 * v) + 0.2 * (noise.fbm(u, v, 2, 3) - 0.5);
    });
    ok &= write(dir, "smooth_height.png", h, 16);
    ok &= write(dir, "smooth_normal.png", normal_map(h, 0.05), 8);
  }
  // spikes: thin cones on a flat floor; features narrower than a search step (linear search misses them).
  {
    Rng r{23};
    std::vector<double> sx, sy, sh;
    for (int i = 0; i < 40; ++i) {
      sx.push_back(r.next());
      sy.push_back(r.next());
      sh.push_back(0.6 + 0.4 * r.next());
    }
    Image h = make(256, 256, [&](double u, double v) {
      double best = 0.0;
      for (size_t i = 0; i < sx.size(); ++i) {
        double dx = std::remainder(u - sx[i], 1.0), dy = std::remainder(v - sy[i], 1.0);
        double d = std::hypot(dx, dy);
        best = std::max(best, sh[i] * std::max(0.0, 1.0 - d / 0.012));
      }
      return best;
    });
    ok &= write(dir, "spikes_height.png", h, 16);
    ok &= write(dir, "spikes_normal.png", normal_map(h, 0.05), 8);
  }
  // steps: terraced blocks with vertical walls (binary/secant searches can land on a hidden layer).
  {
    Image h = make(256, 256, [&](double u, double v) {
      int bx = int(u * 8), by = int(v * 8);
      double level = std::floor(4.0 * noise.value((bx + 0.5) / 8.0, (by + 0.5) / 8.0, 8) + 0.5) / 4.0;
      return 0.1 + 0.9 * level;
    });
    ok &= write(dir, "steps_height.png", h, 16);
    ok &= write(dir, "steps_normal.png", normal_map(h, 0.05), 8);
  }
  // noise: fractal value noise, all frequencies.
  {
    Image h = make(256, 256, [&](double u, double v) { return noise.fbm(u, v, 4, 5); });
    ok &= write(dir, "noise_height.png", h, 16);
    ok &= write(dir, "noise_normal.png", normal_map(h, 0.05), 8);
  }
  // texels: single-texel spikes on a flat floor, some touching at a corner: the sharpest feature a height map
  // holds, where a float trace can slip past a spike's corner that the exact (double) intersection hits.
  {
    const int size = 256;
    Rng r{31};
    Image h = make(size, size, [](double, double) { return 0.05; });
    for (int i = 0; i < 900; ++i) {
      int x = int(r.next() * size) % size, y = int(r.next() * size) % size;
      float top = float(0.3 + 0.7 * r.next());
      h.at(x, y, 0) = top;
      if (i % 5 == 0) h.at((x + 1) % size, (y + 1) % size, 0) = top;  // a diagonal pair: two spikes meeting at a corner
    }
    ok &= write(dir, "texels_height.png", h, 16);
    ok &= write(dir, "texels_normal.png", normal_map(h, 0.05), 8);
  }
  // walls: one-texel-wide walls at every orientation (0 to 165 degrees in steps of 15, two walls each), drawn
  // one texel per step along the major axis, so slanted walls join diagonally: rays can pass between two
  // texels that touch at a corner only where the bilinear saddle between them is low enough.
  {
    const int size = 256;
    Rng r{37};
    Image h = make(size, size, [](double, double) { return 0.05; });
    for (int k = 0; k < 24; ++k) {
      double a = kPi * (k / 2) / 12.0, cx = r.next() * size, cy = r.next() * size, len = 60 + 80 * r.next();
      float top = float(0.5 + 0.5 * r.next());
      double dx = std::cos(a), dy = std::sin(a), major = std::max(std::abs(dx), std::abs(dy));
      int n = int(len * major);
      for (int s = -n / 2; s <= n / 2; ++s) {
        int x = int(std::floor(cx + s * dx / major)), y = int(std::floor(cy + s * dy / major));
        h.at(((x % size) + size) % size, ((y % size) + size) % size, 0) = top;
      }
    }
    ok &= write(dir, "walls_height.png", h, 16);
    ok &= write(dir, "walls_normal.png", normal_map(h, 0.05), 8);
  }
  // bricks: 512^2 running-bond bricks with vertical edges, 3-texel mortar joints and a few chips of single texels:
  // a sharp-edged user map at 16 bits, for the watertight check of the exact stages (docs/FITTING.md).
  {
    const int size = 512, bw = 64, bh = 32, joint = 3;
    Rng r{41};
    std::vector<double> top(size_t(size / bw) * (size / bh));
    for (double& t : top) t = 0.7 + 0.25 * r.next();
    Image h(size, size, 1);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        int row = y / bh, xs = (x + (row % 2) * (bw / 2)) % size;
        bool mortar = (y % bh) < joint || (xs % bw) < joint;
        h.at(x, y, 0) = float(mortar ? 0.1 : top[size_t(row) * (size / bw) + xs / bw]);
      }
    for (int i = 0; i < 400; ++i) {  // chips: single texels knocked down, or left standing in a joint
      int x = int(r.next() * size) % size, y = int(r.next() * size) % size;
      h.at(x, y, 0) = h.at(x, y, 0) > 0.5f ? 0.35f : 0.6f;
    }
    ok &= write(dir, "bricks_height.png", h, 16);
  }
  // npot: 317 x 193, smooth rings with a step: non-power-of-two sizes and odd aspect.
  {
    Image h = make(317, 193, [&](double u, double v) {
      double d = std::hypot(u - 0.5, (v - 0.5) * 193.0 / 317.0);
      return 0.5 + 0.35 * std::cos(2 * kPi * 6 * d) * (d < 0.3 ? 1.0 : 0.4);
    });
    ok &= write(dir, "npot_height.png", h, 16);
    ok &= write(dir, "npot_normal.png", normal_map(h, 0.05), 8);
  }
  return ok ? 0 : 1;
}
