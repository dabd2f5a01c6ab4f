// Where the tools find shaders/ and assets/, from any working directory.
#pragma once
#include <filesystem>
#include <string>

namespace relief {

struct ResourceDirs {
  std::filesystem::path shaders;  // holds stages/ and common/
  std::filesystem::path assets;   // holds textures/ and materials/
};

// Order: an explicit override (set_shader_dir, or RELIEF_SHADERS / RELIEF_ASSETS in the environment),
// then the first ancestor of the executable holding shaders/ and assets/, then the source tree this
// binary was built from, then the working directory and its ancestors.
const ResourceDirs& resource_dirs();
void set_shader_dir(const std::filesystem::path& dir);  // the --shaders option
void set_asset_dir(const std::filesystem::path& dir);

}  // namespace relief
