// The exact intersection of a view ray with the bilinear height field (docs/CONVENTIONS.md, "Ground truth"):
// a 2D DDA over the bilinear patches between texel centres, solving the quadratic of each patch for its
// first root. Double precision; multi-threaded over a grid of entry points.
#pragma once
#include <glm/glm.hpp>
#include <vector>

#include "core/model/conventions.hpp"  // kMinVz, view_vector, entry_shift
#include "core/truth/reference.hpp"

namespace relief {

struct ExactHit {
  glm::dvec2 uv{0.0};
  double d = 1.0;     // depth fraction of the first hit, in [0, 1]
  long cells = 0;     // patches visited (the cost of the exact method)
};

// The ray uv(d) = uv0 - d * depth * V.xy / V.z (V.z clamped to 1e-4 as the stages do), d in [0, 1]; the
// hit is the first d with d >= 1 - h(uv(d)), h the bilinear interpolation of the height node's mapped
// texels (channel, invert, scale, bias; tiling and offset) with the texture's wrap mode. Heights are
// assumed to lie in [0, 1] after the mapping (the stages' clamp is then a no-op); NaN texels read as 0.
ExactHit exact_hit(const HeightSampler& h, glm::dvec2 uv0, glm::dvec3 V, double depth);

// The same by dense linear search (samples per texel crossed >= `per_texel`) plus 30 bisection steps: the
// independent cross-check of exact_hit.
ExactHit dense_hit(const HeightSampler& h, glm::dvec2 uv0, glm::dvec3 V, double depth, int per_texel = 8);

// Whether the ray rises above the surface somewhere in (d_from, d_to): a hit at d_to then lies on a later,
// hidden surface rather than on the first one. Sampled at `per_texel` points per texel crossed.
bool rises_above(const HeightSampler& h, glm::dvec2 uv0, glm::dvec3 V, double depth, double d_from, double d_to,
                 int per_texel = 4);

// A ray's entry on the surface and its view vector (tangent space, toward the eye).
struct EntryRay {
  glm::dvec2 uv0{0.0};
  glm::dvec3 V{0.0, 0.0, 1.0};
};
// exact_hit for each ray, on `threads` threads (0: all cores), in the rays' order.
std::vector<ExactHit> exact_rays(const HeightSampler& h, const std::vector<EntryRay>& rays, double depth, int threads = 0);

// exact_hit for the grid uv0 = ((i + 0.5) / n, (j + 0.5) / n) + shift, row-major, on `threads` threads (0: all
// cores). The shift moves the rays' entry for a polygon below the top surface: entry_shift.
std::vector<ExactHit> exact_grid(const HeightSampler& h, int n, glm::dvec3 V, double depth, int threads = 0,
                                 glm::dvec2 shift = glm::dvec2(0.0));

}  // namespace relief
