#include "core/model/bake_kind.hpp"

namespace relief {

const std::vector<BakeKind>& bake_kinds() {
  static const std::vector<BakeKind> kKinds = {
      {BakeKind::MaxPyramid, "maxpyramid", false, true, 2,
       "max(W, 4) texels wide for a W x H map, two channels; row 0, texels 0..2: W, H and the number of "
       "levels (in R; G 0); rows 1..H: the mapped heights (texel (i, j) at (i, 1 + j), in R and G); then the "
       "levels l = 0, 1, ... stacked upward from row 1 + H, each w_l x h_l nodes at columns 0..w_l - 1, with "
       "w_0 = W, h_0 = H and w_l+1 = ceil(w_l / 2), h_l+1 = ceil(h_l / 2) down to 1 x 1; node (x, y) of level "
       "0 holds the maximum (R) and the minimum (G) of the four mapped heights at texels (x, y) .. (x + 1, y + 1) "
       "(wrapped), a node of level l + 1 the maximum (R) of its (up to) four children's maxima and the minimum (G) "
       "of their minima"},
      {BakeKind::Distance3D, "distance3d", true, false, 1,
       "a 3D texture of W x H x (slices + 1) layers stacked along the rows (after the flip, layer k is "
       "rows k*H .. k*H + H - 1): layers 0..slices-1 the Chebyshev distance in voxels (capped at 16) "
       "to the relief, the last layer the mapped heights"},
      {BakeKind::ConeMap, "conemap", false, true, 2,
       "per texel: R the mapped height, G the cone ratio (texels per unit of height), B unused (0)"},
      {BakeKind::RelaxedCone, "relaxedcone", false, true, 3,
       "per texel: R the mapped height, G the conservative cone ratio, B the relaxed ratio"},
  };
  return kKinds;
}

const BakeKind* find_bake_kind(std::string_view name) {
  for (const auto& k : bake_kinds())
    if (name == k.name) return &k;
  return nullptr;
}

std::string bake_kind_names() {
  std::string out;
  for (const auto& k : bake_kinds()) out += std::string(out.empty() ? "" : ", ") + k.name;
  return out;
}

}  // namespace relief
