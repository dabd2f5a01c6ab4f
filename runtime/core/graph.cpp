#include "core/graph.hpp"

#include <algorithm>

#include "core/registry.hpp"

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

}  // namespace relief
