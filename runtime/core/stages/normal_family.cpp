// The normal family: what every normal stage file gets around its own declaration (the uv input, the normal
// output, the followed depth of a height-field stage, the frame's placeholders) and the emitter that instantiates
// a stage file per node. The stage files themselves are read by stage_decl.cpp.
#include "core/stages/normal_family.hpp"

#include <memory>

#include "core/stages/stage_decl.hpp"
#include "core/stages/stage_text.hpp"

namespace relief {

using namespace stage_text;

namespace {

// What each frame placeholder stands for in the generated shader, and what it needs there.
struct FramePlaceholder {
  const char* name;
  const char* glsl;
  unsigned needs;
};
constexpr FramePlaceholder kFrame[] = {
    {"tbn", "relief_TBN", kNeedTangent},              // mat3: world-space tangent, bitangent, normal
    {"geometric_normal", "relief_N", kNeedNormal},     // vec3: the interpolated world-space normal
    {"normal_matrix", "u_normal_matrix", kNeedNormal},  // mat3: model to world for normals
};

const PortDesc* height_input(const StageDecl& d) {
  for (const auto& in : d.inputs)
    if (in.type == PortType::HeightField) return &in;
  return nullptr;
}

// The frame a stage's templates name: the needs of its node type.
unsigned needs_of(const StageDecl& d) {
  unsigned needs = 0;
  auto scan = [&](const std::string& name, std::string* v) {
    for (const auto& f : kFrame)
      if (name == f.name) needs |= f.needs;
    *v = "";
    return true;
  };
  std::string scratch;
  expand(d.call, scan, &scratch, nullptr);
  for (const auto& [macro, tpl] : d.defines) expand(split_define(tpl).tpl, scan, &scratch, nullptr);
  return needs;
}

// A normal stage's depth: the displacing stage's on the same height field (so normals and displacement agree
// when the depth is edited), unless follow_depth is off or nothing displaces it.
std::string followed_depth(EmitContext& e, const std::string& field_port) {
  if (e.value("follow_depth").num[0] != 0) {
    std::string d = e.displacement_depth(field_port);
    if (!d.empty()) return d;
  }
  return e.param("depth");
}

void emit_normal(EmitContext& e, const StageDecl& d, const NodeType& t) {
  e.include_once(ShaderStage::Fragment, "common/math.glsl");
  const PortDesc* field = height_input(d);
  std::map<std::string, std::string> renames;
  if (field) {
    renames["RELIEF_HEIGHT"] = e.in(field->name);
    renames["RELIEF_HEIGHT_TEXEL"] = e.in(field->name) + "_texel";
    if (!add_height_texels(e, field->name, d.files, &renames)) return;
  }
  auto plain = [&](const std::string& name, std::string* v) {
    for (const auto& f : kFrame)
      if (name == f.name) {
        *v = f.glsl;
        return true;
      }
    if (name == "uv") {
      *v = e.in("uv");
      return true;
    }
    if (name == "depth" && field) {
      *v = followed_depth(e, field->name);
      return true;
    }
    if (name.rfind("connected.", 0) == 0) {
      *v = e.connected(name.substr(10)) ? "1" : "0";
      return true;
    }
    if (name.rfind("in.", 0) == 0) {
      *v = e.connected(name.substr(3)) ? e.in(name.substr(3)) : "";
      return true;
    }
    const ParamDesc* pd = t.param(name);
    if (!pd) return false;
    *v = param_placeholder(*pd, e.value(name), [&] { return e.param(name); });
    return true;
  };
  auto param = [&](const std::string& n) { return t.param(n); };
  auto value = [&](const std::string& n) { return e.value(n); };
  auto lookup = [&](const std::string& name, std::string* v) { return expand_compared(name, v, param, value, plain); };
  expand_defines(d.defines, param, value, lookup, &renames);
  clamp_loop_bounds(d.loop_bounds, &renames);
  // Files that depend on nothing per node (no height field, no macro) are shared by every node of the stage and
  // keep their functions' names; the others are instantiated per node, their functions renamed.
  std::string call;
  if (renames.empty()) {
    for (const auto& f : d.files) e.include_once(ShaderStage::Fragment, f);
    expand(d.call, lookup, &call, nullptr);
  } else {
    auto rename = [&](const std::string& f) { return e.local(f); };
    for (const auto& f : d.functions) renames[f] = rename(f);
    for (const auto& f : d.files) e.include_instance(ShaderStage::Fragment, f, renames);
    expand(rename_idents(d.call, d.functions, rename), lookup, &call, nullptr);
  }
  // Its origin is the @call line: glslang's errors on the call (a wrong argument count) name the stage file's line.
  e.line_from(ShaderStage::Fragment, "vec3 " + e.out("normal") + " = " + call + ";", d.files.back(), d.call_line);
}

}  // namespace

const std::set<std::string>& normal_placeholders() {
  static const std::set<std::string> k = [] {
    std::set<std::string> s = {"uv", "depth"};
    for (const auto& f : kFrame) s.insert(f.name);
    return s;
  }();
  return k;
}

NodeType normal_node_type(const StageDecl& d, bool user) {
  NodeType t = declared_node_type(d, user);
  t.inputs = d.inputs;
  t.inputs.push_back({"uv", PortType::Vec2, false, "@uv", "where to evaluate (the displaced uv)"});
  t.outputs = {{"normal", PortType::Vec3, false, "", "world-space normal"}};
  if (height_input(d)) {
    ParamDesc follow;
    follow.name = "follow_depth";
    follow.kind = ParamKind::Bool;
    follow.def = Value::b(true);
    follow.live = false;
    follow.doc = "use the depth of the stage that displaces the same height field (off: `depth`)";
    t.params = {follow, depth_param(0.05, "height range in uv units, when follow_depth is off or nothing displaces")};
  }
  for (const auto& p : d.params) t.params.push_back(p);
  t.needs = needs_of(d);
  auto self = std::make_shared<const NodeType>(t);  // the declaration and the parameter table the emitter reads
  t.emit = [self](EmitContext& e) { emit_normal(e, *self->decl, *self); };
  return t;
}

}  // namespace relief
