// relief: the command-line front end. Each subcommand lives in commands.cpp; this file only dispatches.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cli/cli.hpp"
#include "core/model/material_io.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"
#include "core/model/validate.hpp"

namespace {

const char* kHelp = R"(relief - per-pixel displacement materials: generate, validate, export and render.

Usage: relief [--shaders DIR] [--assets DIR] [--stages DIR] COMMAND [ARGS...]

)";

const char* kHelpOptions = R"(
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
  7  relief bench --exact-check: an exact stage put a ray on a hidden surface (check.md names it)
)";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  // Global options may come before or after the command.
  std::vector<std::filesystem::path> stage_dirs = relief::Registry::stage_dirs_from_environment();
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
    std::string help = std::string(kHelp) + "Commands:\n";
    for (const auto& c : relief::cli::commands()) help += c.listing;
    help += kHelpOptions;  // begins with the blank line after the list
    std::fputs(help.c_str(), args.empty() ? stderr : stdout);
    return args.empty() ? relief::cli::kUsage : relief::cli::kOk;
  }
  return relief::cli::run_command(args[0], std::vector<std::string>(args.begin() + 1, args.end()));
}

namespace relief::cli {

const std::vector<Command>& commands() {
  static const std::vector<Command> kCommands = {new_command(),   render_command(), validate_command(), export_command(),
                                                 graph_command(), methods_command(), trace_command(),   bench_command(),
                                                 fit_command(),   bake_command(),   convert_normals_command(),
                                                 scene_command(),   scene_stats_command()};
  return kCommands;
}

int run_command(const std::string& name, const std::vector<std::string>& argv) {
  const Command* cmd = nullptr;
  std::vector<std::string> names;
  for (const auto& c : commands()) {
    names.push_back(c.name);
    if (name == c.name) cmd = &c;
  }
  if (!cmd) {
    std::fprintf(stderr, "relief: unknown command '%s'%s (relief --help lists them)\n", name.c_str(), did_you_mean(name, names).c_str());
    return kUsage;
  }
  Args a;
  std::string err;
  if (!parse_args(argv, cmd->valued, &a, &err)) {
    std::fprintf(stderr, "relief %s: %s (relief %s --help)\n", cmd->name, err.c_str(), cmd->name);
    return kUsage;
  }
  if (a.has("-h") || a.has("--help")) {
    std::fputs(cmd->help, stdout);
    return kOk;
  }
  if (!known_flags(a, cmd->flags, cmd->name)) return kUsage;
  return cmd->run(a, argv);
}

}  // namespace relief::cli
