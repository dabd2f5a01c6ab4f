// glslang, linked as a library, checks every generated shader before GL sees it, and compiles the
// Vulkan target to SPIR-V. Diagnostics map back to nodes through the generator's line map.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "core/codegen/codegen.hpp"

namespace relief {

struct ShaderDiagnostic {
  std::string severity;  // "error" or "warning"
  std::string stage;     // "vertex", "fragment" or "link"
  int line = 0;          // generated line, 0 when the message has none
  std::string message;
  int node = -1;         // node the line belongs to, -1 for generator code
  std::string file;      // shaders/ file and line, for included code
  int file_line = 0;
};

struct ShaderCheck {
  bool ok = false;
  std::vector<ShaderDiagnostic> diagnostics;
  std::vector<uint32_t> spirv_vertex, spirv_fragment;  // Target::Vulkan only
};

ShaderCheck check_shader(const GeneratedShader& s);

// HLSL (the export's cross-compiled target) through glslang's HLSL front end, as `glslangValidator -D -V -e main
// -S vert|frag` does: parsed, linked and turned into SPIR-V. Errors land in `diagnostics` (stage "vertex"/"fragment").
bool check_hlsl(const std::string& text, bool fragment, std::vector<ShaderDiagnostic>* diagnostics);

// Parses glslang's info log ("ERROR: <name>:<line>: '<token>' : <message>") for one stage.
std::vector<ShaderDiagnostic> parse_glslang_log(const std::string& log, const std::string& stage);

// "fragment:42: node 3 (stages/pom.glsl:17): message" followed by the offending line with context.
std::string format_with_context(const ShaderDiagnostic& d, const GeneratedShader& s, int context = 2);

}  // namespace relief
