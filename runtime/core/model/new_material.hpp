// A new material from the user's own maps (relief new, the editor's File > New): no template baggage.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/model/graph.hpp"

namespace relief {

struct NewMaterialOptions {
  std::filesystem::path height;                 // the height map (required)
  std::optional<std::filesystem::path> normal;  // a tangent-space normal map; none: normals from the height
  std::optional<std::filesystem::path> albedo;  // a colour map; none: a grey base colour
  std::string method;                           // the displacement stage (any parallax stage, or vertex); empty:
                                                // default_new_method()
  double depth = 0.05;                          // uv units; the normal stage follows it
  std::string name;                             // the material's name; empty: from the height map's file name
};

// The stage a new material displaces with unless told: the embedded default material's.
std::string default_new_method();

// texture (height) -> height -> METHOD -> a normal stage (Registry::generated_normal_stage: of the normal map,
// or from the height) -> shade (colour map at the hit uv) -> output, laid out for the editor. Texture paths are written relative to `material_dir` (where the material
// will be saved) when they can be, else absolute. Returns nothing and says why for an unknown method or depth.
std::optional<Graph> new_material(const NewMaterialOptions& o, const std::filesystem::path& material_dir, std::string* error);

}  // namespace relief
