// The registry's library: the C++ node types, the stage files of shaders/stages/ and of the user stage folders,
// assembled into the current Registry (model/registry.hpp declares it; this part builds and reloads it).
#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>

#include "core/model/registry.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/util/paths.hpp"

namespace relief {

namespace fs = std::filesystem;

// Declared with NodeType (model/registry.hpp); its stage file's declaration is this part's.
const ParamDesc* NodeType::own_param(const std::string& name) const { return decl ? decl->param(name) : nullptr; }

namespace {

struct RegistryState {
  std::mutex mutex;
  int generation = -1;  // resource_generation() when the current registry was read
  std::optional<fs::path> beside;  // the stages/ folder of the material loaded last, among user_dirs
  std::vector<std::shared_ptr<const Registry>> all;  // every registry built; the last is current
  std::vector<fs::path> user_dirs;
  Diagnostics diagnostics;
};

RegistryState& state() {
  static RegistryState s;
  return s;
}

}  // namespace

// The C++ node types with the stage files of shaders/stages/ and of the user folders (built-in ones first, each
// by @order) among them, family by family.
std::shared_ptr<const Registry> build_registry(const std::vector<fs::path>& user_dirs, Diagnostics* diags) {
  auto r = std::make_shared<Registry>();
  Registry cpp;
  register_builtin_nodes(cpp);
  std::vector<std::pair<StageDecl, bool>> decls;
  // A stage file that does not load leaves its id unknown; remember why, for the messages about it.
  auto load = [&](const fs::path& f, bool user) {
    size_t before = diags->size();
    auto d = load_stage_file(f, user, diags);
    if (d) decls.push_back({*d, user});
    else if (diags->size() > before) {
      std::string text;
      std::ifstream in(f);
      for (std::string l; std::getline(in, l);) text += l + "\n";
      for (const auto& dir : read_header(text).directives)
        if (dir.key == "stage") r->broken_[dir.value] = format((*diags)[before]);
    }
  };
  for (const auto& f : stage_files_in(resource_dirs().shaders / "stages")) load(f, false);
  auto by_order = [](const auto& a, const auto& b) {
    return std::tie(a.first.order, a.first.id) < std::tie(b.first.order, b.first.id);
  };
  std::sort(decls.begin(), decls.end(), by_order);
  size_t builtin_count = decls.size();
  for (const auto& dir : user_dirs)
    for (const auto& f : stage_files_in(dir)) load(f, true);
  std::sort(decls.begin() + builtin_count, decls.end(), by_order);
  const NodeType dispatch = dispatch_node_type();
  // A built-in stage file's id is its own whatever the family added first: a user file of another family may not
  // take it (the families are added one after the other).
  std::map<std::string, fs::path> builtin_ids;
  for (size_t i = 0; i < builtin_count; ++i) builtin_ids.emplace(decls[i].first.id, decls[i].first.file);
  // The stage files of one family, then (after the parallax ones) the dispatch.
  auto add_stages = [&](Family family) {
    for (auto& [d, user] : decls) {
      if (d.family != family) continue;
      // Every id the C++ node types use is theirs, whether or not it was added yet (output, shade, ...).
      const NodeType* other = r->find(d.id) ? r->find(d.id) : cpp.find(d.id);
      if (!other && d.id == dispatch.id) other = &dispatch;
      auto builtin = builtin_ids.find(d.id);
      if (other || (user && builtin != builtin_ids.end())) {
        Diagnostic e;
        e.code = "stage-file";
        e.file = d.file.string();
        std::string by = other ? (other->source.empty() ? std::string("a built-in node type") : other->source.string())
                               : builtin->second.string();
        e.message = "stage id " + d.id + " is taken already (by " + by + "): left out";
        diags->push_back(e);
        continue;
      }
      r->add(node_type_from(d, user));
    }
    if (family == Family::Parallax) r->add(dispatch);
  };
  // Each family's stage files go before the first C++ node type of a later family, so that the families stay
  // together in the registry's order (sources, height, parallax, vertex, normal, shading, output).
  std::vector<Family> pending = {Family::Parallax, Family::Normal};
  auto place_before = [&](Family next) {
    while (!pending.empty() && pending.front() < next) {
      add_stages(pending.front());
      pending.erase(pending.begin());
    }
  };
  for (const auto& type : cpp.types()) {
    if (r->find(type->id)) continue;
    place_before(type->family);
    r->add(*type);
  }
  place_before(Family::Output);
  return r;
}

namespace {
std::shared_ptr<const Registry> build(const std::vector<fs::path>& user_dirs, Diagnostics* diags) {
  return build_registry(user_dirs, diags);
}

}  // namespace

const Registry& Registry::instance() {
  RegistryState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  // Built on first use, and again when the shaders/ folder in use changed (--shaders, set_resource_root).
  if (s.all.empty() || s.generation != resource_generation()) {
    s.diagnostics.clear();
    s.generation = resource_generation();
    s.all.push_back(build(s.user_dirs, &s.diagnostics));
  }
  return *s.all.back();
}

Diagnostics Registry::reload(const std::vector<fs::path>& user_dirs) {
  RegistryState& s = state();
  std::lock_guard<std::mutex> lock(s.mutex);
  s.user_dirs.clear();
  std::error_code ec;
  for (const auto& d : user_dirs) {
    fs::path a = fs::weakly_canonical(fs::absolute(d, ec), ec);
    if (std::find(s.user_dirs.begin(), s.user_dirs.end(), a) == s.user_dirs.end()) s.user_dirs.push_back(a);
  }
  s.diagnostics.clear();
  s.generation = resource_generation();
  s.all.push_back(build(s.user_dirs, &s.diagnostics));
  return s.diagnostics;
}

std::vector<fs::path> Registry::stage_dirs_from_environment() {
  std::vector<fs::path> out;
  const char* e = std::getenv("RELIEF_STAGES");
  if (!e || !*e) return out;
  std::string list = e;
  for (size_t a = 0, b; a <= list.size(); a = b + 1) {
    b = list.find(':', a);
    if (b == std::string::npos) b = list.size();
    if (b > a) out.push_back(list.substr(a, b - a));
  }
  return out;
}

Diagnostics Registry::reload() {
  std::vector<fs::path> dirs = user_dirs();
  return reload(dirs);
}

const std::vector<fs::path>& Registry::user_dirs() { return state().user_dirs; }

const Diagnostics& Registry::load_diagnostics() {
  instance();
  return state().diagnostics;
}

Diagnostics Registry::use_stages_beside(const fs::path& material) {
  // One material's folder at a time: the stages beside the material loaded before leave with it (the folders
  // given with --stages stay).
  RegistryState& st = state();
  auto dir = stages_beside(material);
  std::vector<fs::path> dirs = user_dirs();
  if (st.beside) std::erase(dirs, *st.beside);
  st.beside = dir;
  if (dir && std::find(dirs.begin(), dirs.end(), *dir) == dirs.end()) dirs.push_back(*dir);
  if (dirs != user_dirs()) reload(dirs);
  else instance();
  if (!dir) return {};
  Diagnostics out;
  for (const auto& d : load_diagnostics())
    if (fs::path(d.file).parent_path() == *dir) out.push_back(d);
  return out;
}

}  // namespace relief
