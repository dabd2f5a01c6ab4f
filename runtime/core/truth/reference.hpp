// CPU references: the bilinear height field exactly as the GL sampler reads level 0 (texel centres at
// (i + 0.5) / N, the wrap mode), and each parallax stage's formula in C++, mirroring shaders/stages/ step
// for step in float arithmetic. The tests run every stage on the GPU against these.
#pragma once
#include <functional>
#include <glm/glm.hpp>
#include <string>

#include "core/model/graph.hpp"
#include "core/util/image.hpp"

namespace relief {

struct NodeType;

// Texel index i of a map n texels wide, wrapped as the sampler does: "repeat", "clamp" or "mirror".
int wrap_index(int i, int n, const std::string& wrap);
// The same with the mode parsed once (hot loops): 0 repeat, 1 clamp, 2 mirror.
int wrap_mode(const std::string& wrap);
int wrap_index(int i, int n, int mode);

struct HeightSampler {
  const Image* image = nullptr;
  int channel = 0;
  bool invert = false;
  float scale = 1.0f, bias = 0.0f;
  glm::vec2 tiling{1.0f}, offset{0.0f};
  std::string wrap = "repeat";  // repeat | clamp | mirror
  mutable int fetches = 0;      // counted like the shaders count them

  float texel(int i, int j) const;        // wrapped, one channel, raw
  float raw(glm::vec2 st) const;          // bilinear at texture coordinate st
  float operator()(glm::vec2 uv) const;   // the height node: channel, invert, scale, bias, sanitize
  glm::vec2 texel_size() const;           // one texel in the caller's uv units

  // The height node `height_node` of g (its parameters and its texture node's wrap) over `image`.
  static HeightSampler from_graph(const Graph& g, int height_node, const Image* image);
};

struct CpuHit {
  glm::vec2 uv{0.0f};
  float d = 0.0f;
  int fetches = 0;
};

// Whether a stage has a CPU twin here: a built-in stage whose id reference.cpp mirrors (never a user stage).
bool has_cpu_reference(const NodeType& t);

// Runs parallax stage node `stage` of g (normals from the height field for the slope stages) at entry uv0
// with tangent-space view vector V. A stage without a CPU twin returns a default hit (check has_cpu_reference).
CpuHit cpu_stage(const Graph& g, int stage, const HeightSampler& h, glm::vec2 uv0, glm::vec3 V);

}  // namespace relief
