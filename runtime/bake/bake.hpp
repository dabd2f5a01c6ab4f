// Bakers for the structures that precomputed-information stages trace through, with an on-disk cache
// keyed by the height map's content and every parameter that changes the result. Only the bakes that a
// reachable stage asks for (GeneratedShader::bakes) are ever made.
#pragma once
#include <filesystem>
#include <string>
#include <cstdint>
#include <vector>

#include "core/codegen/codegen.hpp"
#include "core/util/image.hpp"
#include "core/truth/reference.hpp"

namespace relief {

struct BakeResult {
  Image image;                    // the texture to upload (float, the kind's channels); 3D ones stack `depth` layers of height/depth rows
  int depth = 1;
  double milliseconds = 0;        // time spent: baking, or reading the cache
  bool from_cache = false;
  std::filesystem::path cache_path;
  size_t bytes() const { return image.pixels.size() * sizeof(float); }
};

// Where bakes are cached: $RELIEF_CACHE_DIR, else $XDG_CACHE_HOME/relief, else ~/.cache/relief.
std::filesystem::path bake_cache_dir();

// The max pyramid (see shaders/stages/pyramidal.glsl for the layout), two channels: row 0 a header (width,
// height, levels in R), rows 1..H the mapped texel heights (in R and G), then level L of ceil(W / 2^L) x
// ceil(H / 2^L) nodes, each the maximum (R) and the minimum (G) of the bilinear cells (between texel centres,
// wrapped as `wrap`) it covers. O(W H).
Image bake_max_pyramid(const HeightSampler& h, int threads = 0);
// The pyramid's levels for a W x H map: level l is w[l] x h[l] nodes (ceil-halving down to 1 x 1), stored from
// image row row[l] (after the header row and the H rows of texel heights).
struct PyramidLayout {
  std::vector<int> w, h, row;
  int levels() const { return int(w.size()); }
  int rows() const { return row.back() + h.back(); }
};
PyramidLayout pyramid_layout(int W, int H);

// The distance volume of `sphere`: W x H cells x `slices` height slices, each voxel the Chebyshev distance
// (in voxel indices, capped at kMaxDistance) to the nearest voxel the relief reaches into (a cell whose
// bilinear maximum is at or above the slice's bottom); then one more layer with the mapped texel heights.
// Returned as an Image of W x H * (slices + 1) (layers stacked). O(W H slices kMaxDistance).
inline constexpr int kMaxDistance = 16;
Image bake_distance_volume(const HeightSampler& h, int slices, int threads = 0);
// The volume's 8-bit form (BakeInfo::packed in core/codegen/codegen.hpp): RGBA8 texels, W x H x (ceil(slices / 4) + 1),
// slice k's distance in byte k % 4 of layer k / 4 (unused bytes of the last distance layer hold kMaxDistance),
// then a layer holding the bytes of each texel height's float, little endian. A quarter of the floats' memory,
// and the heights as exact as before. unpack_distance_volume gives back bake_distance_volume's image.
std::vector<uint8_t> pack_distance_volume(const Image& volume, int slices);
Image unpack_distance_volume(const std::vector<uint8_t>& packed, int width, int height, int slices);
inline int packed_distance_layers(int slices) { return (slices + 3) / 4 + 1; }

// The cone map of `cone`: for each texel t (its centre at height h_t on the surface), the cone ratio r_t
// (horizontal texels per unit of height) of the widest upward cone with its apex there that holds no point of
// the bilinear surface. Bounds per cell: for the four cells touching t, from the patch's slope at t
// (h - h_t <= rho (|grad| + max(c, 0) / sqrt 2) for a point rho texels away); for the others, their distance
// from t over their maximum height above h_t. Found by branch and bound over the max pyramid: Theta(N^2 log N)
// in practice. Returned as W x H x 2 (h_t, r_t), capped at kMaxCone.
inline constexpr float kMaxCone = 64.0f;
Image bake_cone_map(const HeightSampler& h, int threads = 0);

// The relaxed cone map of `relaxed_cone`: W x H x 3 (h_t, the conservative r_t above, and the relaxed ratio
// of Policarpo and Oliveira, on the bilinear surface: the widest cone whose apex rays each enter the surface
// at most once on their way down to the apex), sampled along 16 directions every half texel up to
// kRelaxedReach texels; never narrower than the conservative cone. The stage does not rely on it for
// correctness (see shaders/stages/relaxed_cone.glsl): it only decides how far a step may try to jump.
// O(W H) with a constant of 8 kRelaxedReach samples at most, plus the cone map.
inline constexpr int kRelaxedReach = 16;
Image bake_relaxed_cone_map(const HeightSampler& h, int threads = 0);
// Bakes `info` from the height node's mapping over `source` (the texture's image), through the cache.
bool bake(const BakeInfo& info, const HeightSampler& h, BakeResult* out, std::string* error, bool use_cache = true);

}  // namespace relief
