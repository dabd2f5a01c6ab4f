#include "core/registry.hpp"

#include <stdexcept>

namespace relief {

const std::vector<Builtin>& builtins() {
  static const std::vector<Builtin> kBuiltins = {
      {"@uv", "relief_uv", kNeedUV},
      {"@normal", "relief_N", kNeedNormal},
      {"@view_ts", "relief_V_ts", kNeedViewTS},
  };
  return kBuiltins;
}

const PortDesc* NodeType::input(const std::string& name) const {
  for (const auto& p : inputs)
    if (p.name == name) return &p;
  return nullptr;
}
const PortDesc* NodeType::output(const std::string& name) const {
  for (const auto& p : outputs)
    if (p.name == name) return &p;
  return nullptr;
}
const ParamDesc* NodeType::param(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

const Registry& Registry::instance() {
  static const Registry kRegistry = [] {
    Registry r;
    register_builtin_nodes(r);
    return r;
  }();
  return kRegistry;
}

const NodeType* Registry::find(const std::string& id) const {
  for (const auto& t : types_)
    if (t->id == id) return t.get();
  return nullptr;
}

void Registry::add(NodeType t) {
  if (find(t.id)) throw std::logic_error("node type registered twice: " + t.id);  // programmer error
  types_.push_back(std::make_unique<NodeType>(std::move(t)));
}

}  // namespace relief
