// The export package (docs/EXPORT.md): everything a host program needs to draw a material, in one folder that
// works wherever it is moved. Shaders per target (GLSL 4.50, GLSL ES 3.00, SPIR-V with its Vulkan GLSL, HLSL
// cross-compiled from the SPIR-V, a three.js module), the displacement-only include and a shadow caster per GLSL
// target, the material's textures (copied), every baked structure as an EXR file, and the manifest that states
// every binding, format and convention, with the reference scene that reproduces `relief render`'s image.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

#include "core/util/diagnostics.hpp"
#include "core/model/graph.hpp"

namespace relief {

enum class PackageTarget { GLSL450, GLES300, SPIRV, HLSL, ThreeJS };
std::string_view to_string(PackageTarget t);
std::optional<PackageTarget> package_target_from_string(std::string_view s);  // glsl450 gles300 spirv hlsl threejs
std::vector<PackageTarget> all_package_targets();

inline constexpr int kManifestVersion = 2;

struct PackageOptions {
  std::vector<PackageTarget> targets = all_package_targets();
  std::string basename = "material";
  bool use_bake_cache = true;
};

struct PackageResult {
  bool ok = false;
  std::vector<std::filesystem::path> files;  // written files, the manifest last
  Diagnostics diagnostics;                   // graph problems
  std::vector<std::string> errors;           // shader, texture, bake and file errors, each naming its file
  bool io_error = false;                     // the failure was reading or writing a file (else a shader)
  std::vector<std::string> notes;            // what was baked or copied, for the command line
};

// Generates and checks every target first (glslang for GLSL and HLSL), reads and bakes what the samplers need,
// and only then writes `dir` (every file atomically). `file` labels messages and is recorded as the source.
PackageResult export_package(const Graph& g, const std::string& file, const std::filesystem::path& dir,
                             const PackageOptions& options = {});

}  // namespace relief
