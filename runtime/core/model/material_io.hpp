// The material file: JSON with a top-level "format" version. See docs/MATERIAL_FORMAT.md.
#pragma once
#include <filesystem>
#include <optional>
#include <string>

#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"

namespace relief {

inline constexpr int kMaterialFormat = 2;  // what this build writes; older versions are upgraded on load

struct LoadResult {
  std::optional<Graph> graph;  // set when the file could be read as a material (it may still be invalid)
  Diagnostics diagnostics;
};

// `file_label` names the source in messages; `base_dir` is what texture paths are relative to.
LoadResult parse_material(const std::string& text, const std::string& file_label,
                          const std::filesystem::path& base_dir);
LoadResult load_material(const std::filesystem::path& path);

// Limits on what a material file may hold, each refused with a message naming the file.
inline constexpr size_t kMaxMaterialBytes = 16u << 20;  // 16 MiB
inline constexpr int kMaxJsonDepth = 64;                // nesting of arrays and objects
inline constexpr size_t kMaxNodes = 10000, kMaxLinks = 100000;

// Materials read from files may name textures only inside their library (below) or Relief's assets, unless
// this is on (the --trust-paths option of relief and relief-editor).
void set_trust_texture_paths(bool trust);
bool trust_texture_paths();
// The library a material in `material_dir` belongs to, inside which its texture paths may go (sibling folders
// included): the --root folder when the material lies in it; else the nearest folder at or above it holding a
// `.relief-library` file; else, for a material in a folder named `materials`, that folder's parent (the usual
// materials/ + textures/ layout); else the material's own folder. docs/ROBUSTNESS.md.
std::filesystem::path library_root(const std::filesystem::path& material_dir);
void set_library_root(const std::filesystem::path& root);  // the --root option; empty: none
std::optional<std::filesystem::path> library_root_option();  // what --root set, if anything
inline constexpr const char* kLibraryMarker = ".relief-library";
// The embedded default material, with textures resolved against the assets folder.
LoadResult load_default_material();

// Canonical text of a graph: fixed key order, two-space indent, trailing newline.
std::string serialize_material(const Graph& g);
bool save_material(const Graph& g, const std::filesystem::path& path, std::string* error);

}  // namespace relief
