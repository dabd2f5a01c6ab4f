// An image in memory: float channels, rows in GL order (row 0 is v = 0, the bottom), so texel (i, j)
// has its centre at uv ((i + 0.5) / width, (j + 0.5) / height) on every path (GL, CPU ground truth).
#pragma once
#include <cstddef>
#include <vector>

namespace relief {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;  // width * height * channels

  Image() = default;
  Image(int w, int h, int c) : width(w), height(h), channels(c), pixels(size_t(w) * h * c, 0.0f) {}
  float& at(int x, int y, int c) { return pixels[(size_t(y) * width + x) * channels + c]; }
  float at(int x, int y, int c) const { return pixels[(size_t(y) * width + x) * channels + c]; }
  bool empty() const { return width <= 0 || height <= 0 || channels <= 0; }
};

}  // namespace relief
