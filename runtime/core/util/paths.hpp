// Where the tools find shaders/ and assets/, from any working directory.
#pragma once
#include <filesystem>
#include <string>

namespace relief {

struct ResourceDirs {
  std::filesystem::path shaders;  // holds stages/ and common/
  std::filesystem::path assets;   // holds textures/ and materials/
};

// Order: an explicit override (set_shader_dir, or RELIEF_SHADERS / RELIEF_ASSETS in the environment), then
// set_resource_root, then the first ancestor of the executable holding shaders/ and assets/, then the installed
// layout beside the executable (../share/relief), then the source tree this binary was built from, then the
// working directory and its ancestors.
const ResourceDirs& resource_dirs();
void set_shader_dir(const std::filesystem::path& dir);  // the --shaders option
void set_asset_dir(const std::filesystem::path& dir);
// One folder holding both shaders/ and assets/ (an installation's share/relief). Programs built against an
// installed Relief get its location as RELIEF_DATA_DIR from the CMake package (docs/EMBEDDING.md); call this
// before anything else uses the registry or the stage files.
void set_resource_root(const std::filesystem::path& root);
// Bumped by every set_* call: what was read from the folders (the registry) is read again.
int resource_generation();

}  // namespace relief
