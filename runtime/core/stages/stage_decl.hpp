// Stage files: a parallax or normal stage declares itself in its own GLSL file, in a header of `// @key value` lines
// (the format is in docs/STAGES.md). This reads those headers, checks them (every problem names file and line),
// and turns a declaration into a registry entry whose emitter instantiates the file per node.
#pragma once
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/util/diagnostics.hpp"
#include "core/model/registry.hpp"

namespace relief {

// What one stage file declares. Placeholders in `call` and `defines` ($name) are expanded per node.
struct StageDecl {
  std::string id, title, doc, cost, failure;
  Family family = Family::Parallax;       // @family: parallax or normal
  int order = 1000;                       // registry (and listing) order; ties by id
  std::filesystem::path file;             // the declaring file, absolute
  std::string hash;                       // its content's hash (content_hash), recorded by materials that use it
  std::vector<std::string> files;         // include names in include order: its @uses, then the file itself
  std::vector<std::string> functions;     // every function those files define, renamed per node
  std::vector<ParamDesc> params;          // the stage's own parameters (the family adds the common ones)
  std::vector<PortDesc> inputs;           // @input: a parallax stage's extra optional ones, a normal stage's all but uv
  std::vector<std::pair<std::string, std::string>> defines;  // macro -> template (@define)
  // @define macros of one int parameter that a user stage's loops use as a bound (core/stages/loop_bounds.hpp):
  // macro -> the parameter's declared range, which the generated code clamps the macro to.
  std::map<std::string, std::pair<long, long>> loop_bounds;
  std::string call;                       // template of the hit-uv expression (@call)
  int call_line = 0;                      // the @call line in the file (the generated call's origin)
  struct Bake {
    std::string kind;                     // maxpyramid, distance3d, conemap, relaxedcone; empty: none
    std::string sampler_macro, wrap_macro;
    // distance3d: the stage's files read the volume's 8-bit form where `<sampler_macro>_PACKED` is 1 (they
    // name that macro); a stage that does not is given the float form.
    bool reads_packed = false;
  } bake;
  std::vector<BenchSetting> bench;
  std::vector<BenchSetting> fit;          // the settings `relief fit` tries (@fit; none: the @bench ones)
  const ParamDesc* param(const std::string& name) const;  // one of the stage's own parameters, or null
};

// The header of any GLSL file: the directives it holds, each with its line. Files without `@stage` may still
// declare `@functions` (shared helpers such as trace.glsl).
struct StageHeader {
  struct Directive {
    std::string key, value;
    int line = 0;
  };
  std::vector<Directive> directives;
  std::vector<std::string> functions;  // from @functions
  bool is_stage() const;
};
StageHeader read_header(const std::string& text);
// True for a header line (`// @key ...`): codegen leaves these out of the generated shaders.
bool is_header_line(const std::string& line);
// The part of a stage file the registry depends on: its header lines and the lines that open a top-level
// definition (a function's signature). An edit anywhere else (inside a function's body, a comment) changes only the
// generated code: the editor rebuilds without reloading the registry.
std::string declaration_of(const std::string& text);

// Parses and checks the stage file `file` (a path under shaders/, or in a user folder when `user`). Returns
// no declaration for a file without `@stage`; problems go to `diags` (and then no declaration either).
std::optional<StageDecl> load_stage_file(const std::filesystem::path& file, bool user, Diagnostics* diags);

// What every stage file's registry entry takes from its declaration whatever its family: id, family, title, doc,
// cost, failure mode, the file and the declaration itself.
NodeType declared_node_type(const StageDecl& d, bool user);
// The registry entry for a declaration, made by its family (parallax_family.cpp, normal_family.cpp): ports, the
// family's parameters around the stage's own, and the emitter.
NodeType node_type_from(const StageDecl& d, bool user);
// The per-pixel dispatch ("dispatch"): a parallax node whose Node::branches each run a stage for a band of view
// angles (steepest first), chosen by V.z in the shader.
NodeType dispatch_node_type();

// Every stage file of a folder, in name order (the folder need not exist).
std::vector<std::filesystem::path> stage_files_in(const std::filesystem::path& dir);

// How codegen names a shader file: relative to shaders/ when it lies there, else its absolute path.
std::string include_name(const std::filesystem::path& file);

}  // namespace relief
