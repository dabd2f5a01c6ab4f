#include "core/model/graph.hpp"

#include <algorithm>

#include "core/util/atomic_file.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"

namespace relief {

Node* Graph::find(int id) {
  for (auto& n : nodes)
    if (n.id == id) return &n;
  return nullptr;
}
const Node* Graph::find(int id) const { return const_cast<Graph*>(this)->find(id); }

int Graph::next_id() const {
  int m = 0;
  for (const auto& n : nodes) m = std::max(m, n.id);
  return m + 1;
}

const Link* Graph::link_into(const Endpoint& to) const {
  for (const auto& l : links)
    if (l.to == to) return &l;
  return nullptr;
}

const Value* Graph::param(const Node& n, const std::string& name) const {
  auto it = n.params.find(name);
  if (it != n.params.end()) return &it->second;
  const NodeType* t = Registry::instance().find(n.type);
  if (!t) return nullptr;
  const ParamDesc* p = t->param(name);
  return p ? &p->def : nullptr;
}

const Node* Graph::output() const {
  for (const auto& n : nodes)
    if (n.type == "output") return &n;
  return nullptr;
}

std::filesystem::path Graph::resolve(const std::string& texture_path) const {
  std::filesystem::path p(texture_path);
  if (p.is_absolute()) return p.lexically_normal();
  return (base_dir / p).lexically_normal();
}


bool Graph::texture_allowed(const std::string& texture_path, std::string* why) const {
  if (!texture_root) return true;
  std::filesystem::path p(texture_path);
  if (p.is_absolute()) {
    if (why) *why = "the absolute path " + texture_path + " is refused in a material read from a file (pass --trust-paths to allow)";
    return false;
  }
  std::filesystem::path resolved = resolve(texture_path);
  if (path_inside(resolved, *texture_root) || path_inside(resolved, resource_dirs().assets)) return true;
  if (why) *why = "the path " + texture_path + " leaves the material's folder " + texture_root->string() +
                  " (its library: the nearest folder with a .relief-library file, the parent of a materials/ folder, "
                  "or --root DIR; --trust-paths allows any path)";
  return false;
}

}  // namespace relief
