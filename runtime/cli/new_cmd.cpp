// relief new: a working material from the user's own maps.
#include <cstdio>
#include <filesystem>

#include "cli/cli.hpp"
#include "core/material_io.hpp"
#include "core/new_material.hpp"
#include "core/validate.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

namespace {
const char* kNewHelp = R"(Usage: relief new --height IMAGE -o MATERIAL.json [--method ID] [--depth D] [--normal IMAGE]
                  [--albedo IMAGE] [--name TEXT] [--force]

Writes a working material from your own maps: texture -> height -> METHOD (default pom) -> a normal stage
(your normal map, or normals from the height with the same depth) -> shading (your colour map at the
displaced uv, or grey) -> output. Texture paths are written relative to the material's folder. The material
is validated before it is written; an existing file is kept unless --force is given. Exit codes as for every
command (relief --help).

Options: --depth D (uv units, default 0.05), --name TEXT (default: the height map's file name).
)";
}  // namespace

int cmd_new(const std::vector<std::string>& argv) {
  Args a;
  std::string err;
  if (!parse_args(argv, {"--height", "--normal", "--albedo", "--method", "--depth", "--name", "-o", "--output"}, &a, &err)) {
    std::fprintf(stderr, "relief new: %s\n", err.c_str());
    return kUsage;
  }
  if (a.has("-h") || a.has("--help")) {
    std::fputs(kNewHelp, stdout);
    return kOk;
  }
  for (const auto& f : a.flags)
    if (f != "--force") {
      std::fprintf(stderr, "relief new: unknown option '%s' (relief new --help)\n", f.c_str());
      return kUsage;
    }
  auto height = a.get("--height");
  auto out = a.get("-o") ? a.get("-o") : a.get("--output");
  if (!height || !out || !a.positional.empty()) {
    std::fprintf(stderr, "relief new: needs --height IMAGE -o MATERIAL.json (relief new --help)\n");
    return kUsage;
  }
  NewMaterialOptions o;
  o.height = *height;
  if (auto n = a.get("--normal")) o.normal = fs::path(*n);
  if (auto c = a.get("--albedo")) o.albedo = fs::path(*c);
  if (auto m = a.get("--method")) o.method = *m;
  if (auto n = a.get("--name")) o.name = *n;
  if (auto d = a.get("--depth"); d && !parse_number(*d, &o.depth)) {
    std::fprintf(stderr, "relief new: --depth %s: expected a number\n", d->c_str());
    return kUsage;
  }
  // Every map must be an image Relief reads (decoded here, so that a bad file is named now, not at render).
  for (const auto& [opt, p] : {std::pair<const char*, std::optional<fs::path>>{"--height", o.height}, {"--normal", o.normal},
                               {"--albedo", o.albedo}}) {
    if (!p) continue;
    if (!load_image(*p, &err)) {
      std::fprintf(stderr, "relief new: %s %s\n", opt, err.c_str());
      return kIoError;
    }
  }
  std::string w = quantisation_warning(o.height);
  if (!w.empty()) std::fprintf(stderr, "relief new: warning: %s: %s\n", o.height.c_str(), w.c_str());
  fs::path target = *out;
  std::error_code ec;
  if (fs::exists(target, ec) && !a.has("--force")) {
    std::fprintf(stderr, "relief new: %s exists; choose another name or pass --force to replace it\n", target.c_str());
    return kIoError;
  }
  fs::path dir = fs::absolute(target, ec).parent_path();
  auto g = new_material(o, dir, &err);
  if (!g) {
    std::fprintf(stderr, "relief new: %s\n", err.c_str());
    return kUsage;
  }
  // What will be written must load and validate as written, from the file's own folder (the same checks as
  // relief validate: untrusted-path rules included).
  LoadResult back = parse_material(serialize_material(*g), target.string(), dir);
  Diagnostics ds = back.diagnostics;
  if (back.graph) {
    back.graph->texture_root = library_root(dir);
    for (const auto& d : validate(*back.graph, target.string())) ds.push_back(d);
  }
  for (const auto& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
  if (int rc = exit_code_for(ds)) {
    if (rc == kInvalidMaterial)
      std::fprintf(stderr, "relief new: the material would not validate (a map outside %s? see docs/ROBUSTNESS.md)\n",
                   dir.c_str());
    return rc;
  }
  if (!save_material(*g, target, &err)) {
    std::fprintf(stderr, "relief new: %s\n", err.c_str());
    return kIoError;
  }
  std::printf("wrote %s (%s, depth %g, %zu nodes); try: relief render %s -o preview.png\n", target.c_str(),
              o.method.c_str(), o.depth, g->nodes.size(), target.c_str());
  return kOk;
}

}  // namespace relief::cli
