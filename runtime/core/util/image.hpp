// An image in memory: float channels, rows in GL order (row 0 is v = 0, the bottom), so texel (i, j)
// has its centre at uv ((i + 0.5) / width, (j + 0.5) / height) on every path (GL, CPU ground truth).
#pragma once
#include <cstddef>
#include <vector>

namespace relief {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width * height * channels
  // The precision the image is stored and sampled in: 8 or 16 (unsigned normalised integers, as a PNG holds them),
  // 32 (float: OpenEXR, HDR, and every image made in memory). The renderer uploads it in that format, which is
  // what the export's manifest states (gl_internal_format), so that Relief samples what a host samples.
  int bits = 32;

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.0f) {}
  float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
  bool empty() const { return width <= 0 || height <= 0 || channels <= 0; }
};

}  // namespace relief
