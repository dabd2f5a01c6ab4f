// Export: validated shaders for a target, written with the usual stage extensions beside a manifest.
#pragma once
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/codegen/codegen.hpp"
#include "core/codegen/glsl_check.hpp"

namespace relief {

struct ExportResult {
  bool ok = false;
  std::vector<std::filesystem::path> files;  // written files, manifest last
  Diagnostics diagnostics;                   // graph problems
  std::vector<std::string> errors;           // shader and file errors, formatted with context
};

// A parameter value as JSON: a number, a bool, an array of numbers, or the enum/texture string.
nlohmann::ordered_json value_json(const Value& v);

// The manifest: every uniform (name, type, default, range), sampler (with its texture), attribute.
std::string manifest_json(const GeneratedShader& s, const std::string& basename);

// Generates, checks with glslang and writes `<dir>/<basename>.vert|.frag` (and `.vert.spv|.frag.spv` for
// SPIR-V) plus `<basename>.json`. Every file is written atomically; nothing is written if a check fails.
ExportResult export_material(const Graph& g, const std::string& file, Target target,
                             const std::filesystem::path& dir, const std::string& basename);

}  // namespace relief
