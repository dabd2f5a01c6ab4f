// Embedding Relief's core: load a material, generate GLSL 4.50, print the fragment shader.
//   relief-embed-print [MATERIAL.json]
#include <cstdio>

#include <relief/core/codegen/codegen.hpp>
#include <relief/core/model/material_io.hpp>
#include <relief/core/util/paths.hpp>
#include <relief/core/model/validate.hpp>

int main(int argc, char** argv) {
#ifdef RELIEF_DATA_DIR
  relief::set_resource_root(RELIEF_DATA_DIR);  // the installation's shaders/ and assets/
#endif
  relief::LoadResult r = argc > 1 ? relief::load_material(argv[1]) : relief::load_default_material();
  for (const auto& d : r.diagnostics) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (!r.graph) return 1;
  relief::CodegenResult gen = relief::generate(*r.graph, relief::Target::GLSL450, argc > 1 ? argv[1] : "<embedded default>");
  for (const auto& d : gen.diagnostics) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (!gen.shader) return 1;
  std::fputs(gen.shader->fragment.text.c_str(), stdout);
  return 0;
}
