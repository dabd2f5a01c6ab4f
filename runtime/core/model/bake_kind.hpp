// The structures a stage can trace (`@bake KIND` in its file, docs/STAGES.md), in one table: what code generation
// declares for each, the depth rule, what the bakers make and how the export describes it. The CPU bakers
// (bake/bake.cpp) and the GPU bakers (gl/gpu_bake.cpp) dispatch on BakeKind::id; nothing compares kind names.
#pragma once
#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

struct BakeKind {
  enum Id { MaxPyramid, Distance3D, ConeMap, RelaxedCone };
  Id id;
  const char* name;        // as stage files and the export's manifests write it: "maxpyramid", ...
  bool volume;             // a 3D texture of slices + 1 layers, read with a sampler3D; else one 2D layer
  bool needs_pyramid;      // the GPU baker builds the max pyramid first (the cone maps reduce it)
  int channels;            // of the baked image
  const char* layout;      // the texel layout, in words (the export manifest's baked.layout)
  // The depth rule: layers of the baked image for a stage's `slices`.
  int layers(int slices) const { return volume ? clamp_slices(slices) + 1 : 1; }
  static int clamp_slices(int slices) { return std::clamp(slices, 1, 256); }
};

// Every kind, in the order the format lists them.
const std::vector<BakeKind>& bake_kinds();
// The kind of that name, or null.
const BakeKind* find_bake_kind(std::string_view name);
// "maxpyramid, distance3d, conemap, relaxedcone": for messages.
std::string bake_kind_names();

}  // namespace relief
