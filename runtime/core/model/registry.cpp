#include "core/model/registry.hpp"

#include <algorithm>
#include <stdexcept>


namespace relief {

namespace fs = std::filesystem;

std::string_view to_string(Family f) {
  switch (f) {
    case Family::Source: return "source";
    case Family::Height: return "height";
    case Family::Parallax: return "parallax";
    case Family::Displacement: return "displacement";
    case Family::Normal: return "normal";
    case Family::Shading: return "shading";
    case Family::Output: return "output";
  }
  return "?";
}

std::optional<Family> family_from_string(std::string_view s) {
  for (Family f : {Family::Source, Family::Height, Family::Parallax, Family::Displacement, Family::Normal,
                   Family::Shading, Family::Output})
    if (to_string(f) == s) return f;
  return std::nullopt;
}

std::vector<const NodeType*> Registry::of_family(Family f) const {
  std::vector<const NodeType*> out;
  for (const auto& t : types_)
    if (t->family == f) out.push_back(t.get());
  return out;
}

Registry::GeneratedNormal Registry::generated_normal_stage(bool from_map) const {
  const PortType want = from_map ? PortType::Sampler2D : PortType::HeightField;
  for (const NodeType* t : of_family(Family::Normal)) {
    const PortDesc* reads = nullptr;
    int required = 0;  // one required input, the one a generated material links
    for (const auto& in : t->inputs) {
      if (in.required && in.type == want) reads = &in;
      required += in.required;
    }
    if (reads && required == 1 && (!from_map || (t->needs & kNeedTangent))) return {t, reads->name};
  }
  return {};
}

std::optional<fs::path> stages_beside(const fs::path& material) {
  std::error_code ec;
  if (material.empty()) return std::nullopt;
  fs::path dir = fs::absolute(material, ec).parent_path() / "stages";
  if (fs::is_directory(dir, ec)) return fs::weakly_canonical(dir, ec);
  return std::nullopt;
}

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
