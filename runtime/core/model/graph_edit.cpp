#include "core/model/graph_edit.hpp"

#include <algorithm>
#include <set>

#include "core/model/registry.hpp"
#include "core/model/rules.hpp"

namespace fs = std::filesystem;

namespace relief {

std::string node_name(const Graph& g, int id) {
  const Node* n = g.find(id);
  return "node " + std::to_string(id) + (n ? " (" + n->type + ")" : "");
}

namespace {

// The parameter values of n that differ from m's (effective values: a missing value is the default).
std::set<std::string> differing_params(const Graph& a, const Node& n, const Graph& b, const Node& m) {
  std::set<std::string> names, out;
  for (const auto& [k, v] : n.params) names.insert(k);
  for (const auto& [k, v] : m.params) names.insert(k);
  for (const auto& k : names) {
    const Value* x = a.param(n, k);
    const Value* y = b.param(m, k);
    if (!x || !y || !(*x == *y)) out.insert(k);
  }
  return out;
}

}  // namespace

bool can_link(const Graph& g, const Endpoint& from, const Endpoint& to, std::string* reason) {
  // The same rules as validation (rules.hpp), plus the cycle a new link would close.
  auto fail = [&](const std::string& why) {
    if (reason) *reason = why;
    return false;
  };
  if (auto problem = check_link(g, Link{from, to})) return fail(problem->message);
  if (closes_cycle(g, from, to)) return fail("the link would close a cycle through " + node_name(g, from.node));
  if (reason) reason->clear();
  return true;
}

ChangeKind classify_change(const Graph& before, const Graph& after, std::vector<LiveChange>* live) {
  if (live) live->clear();
  bool layout = before.name != after.name;
  if (before.nodes.size() != after.nodes.size() || before.links.size() != after.links.size()) return ChangeKind::Structural;
  for (const auto& l : after.links)
    if (std::find(before.links.begin(), before.links.end(), l) == before.links.end()) return ChangeKind::Structural;
  std::vector<LiveChange> changes;
  for (const auto& n : after.nodes) {
    const Node* m = before.find(n.id);
    if (!m || m->type != n.type || m->branches != n.branches) return ChangeKind::Structural;
    if (m->x != n.x || m->y != n.y || m->label != n.label) layout = true;
    const NodeType* t = Registry::instance().find(n.type);
    for (const auto& p : differing_params(before, *m, after, n)) {
      const ParamDesc* d = t ? t->param(p) : nullptr;
      if (!d || !d->live) return ChangeKind::Structural;
      const Value* v = after.param(n, p);
      const Value* was = before.param(*m, p);
      if (!d->uniform_for(v ? *v : d->def) || !d->uniform_for(was ? *was : d->def)) return ChangeKind::Structural;
      changes.push_back({n.id, p, v ? *v : d->def});
    }
  }
  if (!changes.empty()) {
    if (live) *live = std::move(changes);
    return ChangeKind::Live;
  }
  return layout ? ChangeKind::Layout : ChangeKind::None;
}

bool swap_node_type(Graph& g, int node, const std::string& type) {
  Node* n = g.find(node);
  const NodeType* t = Registry::instance().find(type);
  if (!n || !t) return false;
  n->type = type;
  if (!t->has_branches) n->branches.clear();
  std::erase_if(n->params, [&](const auto& kv) { return !t->param(kv.first) || t->param(kv.first)->kind != kv.second.kind; });
  return true;
}

void drop_links_into_missing_inputs(Graph& g, int node) {
  const Node* n = g.find(node);
  const NodeType* t = n ? Registry::instance().find(n->type) : nullptr;
  if (!t) return;
  std::erase_if(g.links, [&](const Link& l) { return l.to.node == node && !t->input(l.to.port); });
}

void rebase_textures(Graph& g, const fs::path& new_base) {
  for (auto& n : g.nodes)
    for (auto& [k, v] : n.params) {
      if (v.kind != ParamKind::Texture || v.str.empty()) continue;
      fs::path p(v.str);
      if (p.is_absolute()) continue;
      fs::path abs = g.resolve(v.str);
      fs::path rel = abs.lexically_relative(new_base.lexically_normal());
      if (!rel.empty()) v.str = rel.generic_string();
    }
  g.base_dir = new_base;
}

}  // namespace relief
