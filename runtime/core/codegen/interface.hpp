// What a generated shader expects from its host, as the export manifest writes it (docs/EXPORT.md, version 2): the
// vertex attributes, the scene's and the material's uniforms, the samplers and their bindings on every target. The
// one writer of those parts: `relief export` (runtime/export/package.cpp) adds to it the files, the samplers'
// images and bakes, and the reference scene.
#pragma once
#include <nlohmann/json.hpp>

#include "core/codegen/codegen.hpp"

namespace relief {

// A parameter value as JSON: a number, a bool, an array of numbers, or the enum/texture string.
nlohmann::ordered_json value_json(const Value& v);

// {"attributes", "scene_uniforms", "uniforms", "samplers", "writes_depth"} of `s`, each entry with what it means.
// Int ranges are integers; a sampler's entry is its name, type, node and `binding` (GL unit, SPIR-V set and
// binding, HLSL registers), for the package to add its image to.
nlohmann::ordered_json interface_json(const GeneratedShader& s);

}  // namespace relief
