// relief new: a working material from the user's own maps.
#include <cstdio>
#include <filesystem>

#include "cli/cli.hpp"
#include "core/util/atomic_file.hpp"
#include "core/model/material_io.hpp"
#include "core/model/new_material.hpp"
#include "core/model/validate.hpp"
#include "io/image_io.hpp"

namespace relief::cli {

namespace fs = std::filesystem;

namespace {
const char* kNewHelp = R"(Usage: relief new --height IMAGE -o MATERIAL.json [--method ID] [--depth D] [--normal IMAGE]
                  [--albedo IMAGE] [--name TEXT] [--force] [--copy-textures]

Writes a working material from your own maps: texture -> height -> METHOD (default: the embedded default
material's stage) -> a normal stage (your normal map, or normals from the height with the same depth) -> shading (your colour map at the
displaced uv, or grey) -> output. Texture paths are written relative to the material's folder. The material
is validated before it is written; an existing file is kept unless --force is given. Exit codes as for every
command (relief --help).

Options: --depth D (uv units, default 0.05), --name TEXT (default: the height map's file name), --copy-textures
(copy the maps into textures/ beside the material first, as the editor's Save as offers: the material then
reads only files inside its own library, whatever folder the maps came from).
)";
}  // namespace

int cmd_new(const Args& a, const std::vector<std::string>&) {
  std::string err;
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
  o.method = a.get("--method") ? *a.get("--method") : default_new_method();
  if (auto n = a.get("--name")) o.name = *n;
  if (auto d = a.get("--depth"); d && !parse_number(*d, &o.depth)) {
    std::fprintf(stderr, "relief new: --depth %s: expected a number\n", d->c_str());
    return kUsage;
  }
  // Every map must be an image Relief reads (decoded here, so that a bad file is named now, not at render).
  for (const auto& [opt, p] : {std::pair<const char*, std::optional<fs::path>>{"--height", o.height}, {"--normal", o.normal},
                               {"--albedo", o.albedo}}) {
    if (!p) continue;
    auto img = load_image(*p, &err);
    if (!img) {
      std::fprintf(stderr, "relief new: %s %s\n", opt, err.c_str());
      return kIoError;
    }
    // A normal map holds a vector per texel: a grey image there is a mistake (a height map given as --normal?).
    if (std::string(opt) == "--normal" && img->channels < 3) {
      std::fprintf(stderr, "relief new: --normal %s: a normal map needs three channels (it has %d); a height map goes to "
                   "--height\n", p->c_str(), img->channels);
      return kUsage;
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
  // --copy-textures: the maps are copied into textures/ beside the material (an equal file there is reused, another
  // of the same name gets a new one), and the material reads the copies. A failure later removes what was copied.
  std::vector<fs::path> copied;
  auto undo_copies = [&] {
    for (const auto& c : copied) fs::remove(c, ec);
  };
  if (a.has("--copy-textures")) {
    fs::path tdir = dir / "textures";
    std::vector<fs::path*> maps = {&o.height};
    if (o.normal) maps.push_back(&*o.normal);
    if (o.albedo) maps.push_back(&*o.albedo);
    fs::path lib = library_root(dir);
    for (fs::path* m : maps) {
      if (path_inside(*m, lib)) continue;  // inside the material's library already: it stays, as in the editor's offer
      bool written = false;
      fs::path dst = copy_into_folder(*m, tdir, &written, &err);
      if (dst.empty()) {
        std::fprintf(stderr, "relief new: %s\n", err.c_str());
        undo_copies();
        return kIoError;
      }
      if (written) copied.push_back(dst);
      *m = dst;
    }
  }
  auto g = new_material(o, dir, &err);
  if (!g) {
    std::fprintf(stderr, "relief new: %s\n", err.c_str());
    undo_copies();
    return kUsage;
  }
  // What will be written must load and validate as written, from the file's own folder (the same checks as
  // relief validate: untrusted-path rules included).
  LoadResult back = parse_material(serialize_material(*g), target.string(), dir);
  Diagnostics ds = back.diagnostics;
  if (back.graph) {
    if (!trust_texture_paths()) back.graph->texture_root = library_root(dir);  // as load_material does
    for (const auto& d : validate(*back.graph, target.string())) ds.push_back(d);
  }
  for (const auto& d : ds) std::fprintf(stderr, "%s\n", format(d).c_str());
  if (int rc = exit_code_for(ds)) {
    if (rc == kInvalidMaterial)
      std::fprintf(stderr, "relief new: the material would not validate (a map outside %s? --copy-textures copies the "
                   "maps beside it; see docs/ROBUSTNESS.md)\n", dir.c_str());
    undo_copies();
    return rc;
  }
  // Missing folders are made, as the editor's Save as makes them.
  fs::create_directories(dir, ec);
  if (ec) {
    std::fprintf(stderr, "relief new: %s: cannot create the folder: %s\n", dir.c_str(), ec.message().c_str());
    undo_copies();
    return kIoError;
  }
  if (!save_material(*g, target, &err)) {
    std::fprintf(stderr, "relief new: %s\n", err.c_str());
    undo_copies();
    return kIoError;
  }
  // The hint runs as given: with the path options this material needs, every argument quoted for the shell.
  std::string hint = "relief";
  if (trust_texture_paths()) hint += " --trust-paths";
  if (auto root = library_root_option()) hint += " --root " + shell_quote(root->string());
  hint += " render " + shell_quote(target.string()) + " -o preview.png";
  std::printf("wrote %s (%s, depth %g, %zu nodes); try: %s\n", target.c_str(), o.method.c_str(), o.depth, g->nodes.size(),
              hint.c_str());
  return kOk;
}

Command new_command() {
  return {"new",
          "  new --height IMG -o M.json     a working material from your own height map (and normal and colour maps)\n",
          kNewHelp,
          {"--height", "--normal", "--albedo", "--method", "--depth", "--name", "-o", "--output"},
          {"--force", "--copy-textures"},
          cmd_new};
}

}  // namespace relief::cli
