#include "core/util/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <optional>
#include <system_error>

namespace relief {

namespace fs = std::filesystem;

namespace {

std::optional<fs::path> g_shader_override, g_asset_override;

bool is_root(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p / "shaders" / "stages", ec) && fs::is_directory(p / "assets", ec);
}

std::optional<fs::path> search_up(fs::path p) {
  std::error_code ec;
  for (int i = 0; i < 16 && !p.empty(); ++i) {
    if (is_root(p)) return p;
    fs::path parent = p.parent_path();
    if (parent == p) break;
    p = parent;
  }
  return std::nullopt;
}

std::optional<fs::path> g_root_override;

fs::path find_root() {
  if (g_root_override) return *g_root_override;
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    if (auto r = search_up(exe.parent_path())) return *r;
    // An installed layout: PREFIX/bin/relief with PREFIX/share/relief/{shaders,assets}.
    fs::path installed = exe.parent_path().parent_path() / "share" / "relief";
    if (is_root(installed)) return installed;
  }
#ifdef RELIEF_SOURCE_DIR
  if (is_root(RELIEF_SOURCE_DIR)) return RELIEF_SOURCE_DIR;
#endif
  if (auto r = search_up(fs::current_path(ec))) return *r;
  return fs::current_path(ec);
}

ResourceDirs compute() {
  fs::path root = find_root();
  ResourceDirs d{root / "shaders", root / "assets"};
  if (const char* e = std::getenv("RELIEF_SHADERS"); e && *e) d.shaders = e;
  if (const char* e = std::getenv("RELIEF_ASSETS"); e && *e) d.assets = e;
  if (g_shader_override) d.shaders = *g_shader_override;
  if (g_asset_override) d.assets = *g_asset_override;
  return d;
}

int g_generation = 0;

ResourceDirs& cached() {
  static ResourceDirs d = compute();
  return d;
}

}  // namespace

const ResourceDirs& resource_dirs() { return cached(); }
int resource_generation() { return g_generation; }

void set_shader_dir(const fs::path& dir) {
  ++g_generation;
  g_shader_override = fs::absolute(dir);
  cached() = compute();
}

void set_resource_root(const fs::path& root) {
  ++g_generation;
  g_root_override = fs::absolute(root);
  cached() = compute();
}

void set_asset_dir(const fs::path& dir) {
  ++g_generation;
  g_asset_override = fs::absolute(dir);
  cached() = compute();
}

}  // namespace relief
