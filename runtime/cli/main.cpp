// relief: the command-line front end. Each subcommand lives in commands.cpp; this file only dispatches.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "core/material_io.hpp"
#include "core/paths.hpp"
#include "core/registry.hpp"
#include "core/suggest.hpp"
#include "core/validate.hpp"

namespace {

const char* kHelp = R"(relief - per-pixel displacement materials: generate, validate, export and render.

Usage: relief [--shaders DIR] [--assets DIR] [--stages DIR] COMMAND [ARGS...]

Commands:
  new --height IMG -o M.json     a working material from your own height map (and normal and colour maps)
  render [MATERIAL] -o OUT.png   render a material headlessly (the embedded default when none is given)
  validate MATERIAL              check a material; prints one line per problem
  export [MATERIAL] -o DIR       a self-contained package: shaders for glsl450, gles300, spirv, hlsl, threejs,
                                 textures, bakes and the manifest (docs/EXPORT.md)
  graph MATERIAL [--dot]         print the graph (as text, or Graphviz dot)
  methods                        list every node type with its parameters, cost and failure mode
  trace --height IMG --method ID -o hits.exr
                                 run one stage (or the exact ground truth) for a grid of entry points
  trace --material M.json        the same for a material's own displacement, as generated
  bench [--quick] [--out DIR]    sweep methods x parameters x height maps x view angles: error and cost
                                 (--material M.json or --height IMG: on your height field)
  fit MATERIAL --view-angles MIN:MAX --budget TEXELS [-o FITTED.json]
                                 the cheapest stage, or per-pixel dispatch by view angle, within the budget
  bake MATERIAL                  run every bake the material's stages need; print time, memory, cache path
  convert-normals IN --to object|tangent --mesh KIND -o OUT
                                 a normal map from one reference frame to the other over a mesh's uvs

Global options:
  --shaders DIR   use this copy of shaders/ (default: found beside the executable or the source tree;
                  also RELIEF_SHADERS)
  --assets DIR    use this copy of assets/ (also RELIEF_ASSETS)
  --stages DIR    a folder of user stage files (*.glsl with a `// @stage` header, docs/STAGES.md); repeatable.
                  A `stages/` folder beside a material is searched too. Also RELIEF_STAGES (':'-separated)
  --trust-paths   let materials read textures anywhere (absolute paths, '..' out of their library); without
                  it such paths are refused (exit 1), Relief's own assets folder excepted
  --root DIR      the library root: materials below DIR may read textures anywhere inside it (default: the
                  nearest folder with a .relief-library file, the parent of a materials/ folder, or the
                  material's own folder)
  -h, --help      this text; `relief COMMAND --help` documents each command
  --version       the version

Exit codes:
  0  success
  1  the material is malformed or invalid (messages name the file, node and port)
  2  bad command-line arguments
  3  a file could not be read or written
  4  no headless OpenGL context (install libegl-mesa0 libgl1-mesa-dri, or a GPU driver)
  5  a generated shader was rejected by glslang or the driver
  6  relief fit: no setting meets the budget at some view angle (the message names the best reachable)
)";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // Global options may come before or after the command.
  std::vector<std::filesystem::path> stage_dirs;
  if (const char* e = std::getenv("RELIEF_STAGES"); e && *e) {
    std::string list = e;
    for (size_t a = 0, b; a <= list.size(); a = b + 1) {
      b = list.find(':', a);
      if (b == std::string::npos) b = list.size();
      if (b > a) stage_dirs.push_back(list.substr(a, b - a));
    }
  }
 for (size_t i = 0; i < args.size();) {
    if (args[i] == "--trust-paths") {
      relief::set_trust_texture_paths(true);
      args.erase(args.begin() + i);
      continue;
    }
    if (args[i] == "--root") {
      if (i + 1 >= args.size()) {
        std::fprintf(stderr, "relief: --root needs a folder\n");
        return relief::cli::kUsage;
      }
      relief::set_library_root(args[i + 1]);
      args.erase(args.begin() + i, args.begin() + i + 2);
      continue;
    }
    if ((args[i] == "--shaders" || args[i] == "--assets" || args[i] == "--stages") && i + 1 < args.size()) {
      if (args[i] == "--shaders") relief::set_shader_dir(args[i + 1]);
      else if (args[i] == "--stages") stage_dirs.push_back(args[i + 1]);
      else relief::set_asset_dir(args[i + 1]);
      args.erase(args.begin() + i, args.begin() + i + 2);
    } else if (args[i] == "--shaders" || args[i] == "--assets" || args[i] == "--stages") {
      std::fprintf(stderr, "relief: %s needs a folder\n", args[i].c_str());
      return relief::cli::kUsage;
    } else {
      ++i;
    }
  }
  for (const auto& d : stage_dirs) {
    std::error_code ec;
    if (!std::filesystem::is_directory(d, ec)) {
      std::fprintf(stderr, "relief: --stages %s: not a folder\n", d.c_str());
      return relief::cli::kUsage;
    }
  }
  // The registry with the user's stage folders; a stage file with a problem is reported and left out.
  for (const auto& d : relief::Registry::reload(stage_dirs)) std::fprintf(stderr, "%s\n", relief::format(d).c_str());
  if (!args.empty() && (args[0] == "--version" || args[0] == "version")) {
    std::printf("relief %s\n", RELIEF_VERSION);
    return relief::cli::kOk;
  }
  if (args.empty() || args[0] == "-h" || args[0] == "--help" || args[0] == "help") {
    std::fputs(kHelp, args.empty() ? stderr : stdout);
    return args.empty() ? relief::cli::kUsage : relief::cli::kOk;
  }
  std::string cmd = args[0];
  std::vector<std::string> rest(args.begin() + 1, args.end());
  if (cmd == "new") return relief::cli::cmd_new(rest);
  if (cmd == "render") return relief::cli::cmd_render(rest);
  if (cmd == "validate") return relief::cli::cmd_validate(rest);
  if (cmd == "export") return relief::cli::cmd_export(rest);
  if (cmd == "graph") return relief::cli::cmd_graph(rest);
  if (cmd == "methods") return relief::cli::cmd_methods(rest);
  if (cmd == "trace") return relief::cli::cmd_trace(rest);
  if (cmd == "bench") return relief::cli::cmd_bench(rest);
  if (cmd == "bake") return relief::cli::cmd_bake(rest);
  if (cmd == "fit") return relief::cli::cmd_fit(rest);
  if (cmd == "convert-normals") return relief::cli::cmd_convert_normals(rest);
  std::fprintf(stderr, "relief: unknown command '%s'%s (relief --help lists them)\n", cmd.c_str(),
               relief::did_you_mean(cmd, {"new", "render", "validate", "export", "graph", "methods", "trace", "bench", "bake", "fit", "convert-normals"}).c_str());
  return relief::cli::kUsage;
}
