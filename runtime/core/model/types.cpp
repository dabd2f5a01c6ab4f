#include "core/model/types.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace relief {

namespace {
struct PortTypeName { PortType type; std::string_view name; std::string_view glsl; int components; };
constexpr PortTypeName kPortTypes[] = {
    {PortType::Float, "float", "float", 1},         {PortType::Vec2, "vec2", "vec2", 2},
    {PortType::Vec3, "vec3", "vec3", 3},            {PortType::Vec4, "vec4", "vec4", 4},
    {PortType::Sampler2D, "sampler2D", "sampler2D", 0}, {PortType::Sampler3D, "sampler3D", "sampler3D", 0},
    {PortType::HeightField, "heightfield", "", 0},
};
const PortTypeName& entry(PortType t) {
  for (const auto& e : kPortTypes)
    if (e.type == t) return e;
  return kPortTypes[0];
}
}  // namespace

std::string_view to_string(PortType t) { return entry(t).name; }
std::string_view glsl_type(PortType t) { return entry(t).glsl; }
int component_count(PortType t) { return entry(t).components; }
bool is_value_type(PortType t) { return entry(t).components > 0; }

std::optional<PortType> port_type_from_string(std::string_view s) {
  for (const auto& e : kPortTypes)
    if (e.name == s) return e.type;
  return std::nullopt;
}

std::string_view to_string(ParamKind k) {
  switch (k) {
    case ParamKind::Float: return "float";
    case ParamKind::Int: return "int";
    case ParamKind::Bool: return "bool";
    case ParamKind::Vec2: return "vec2";
    case ParamKind::Vec3: return "vec3";
    case ParamKind::Vec4: return "vec4";
    case ParamKind::Enum: return "enum";
    case ParamKind::Texture: return "texture";
  }
  return "?";
}

int component_count(ParamKind k) {
  switch (k) {
    case ParamKind::Float: case ParamKind::Int: case ParamKind::Bool: return 1;
    case ParamKind::Vec2: return 2;
    case ParamKind::Vec3: return 3;
    case ParamKind::Vec4: return 4;
    default: return 0;
  }
}

std::string glsl_float(double x) {
  if (!std::isfinite(x)) x = 0.0;  // validation rejects non-finite values before code generation
  float f = static_cast<float>(x);
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof buf, f);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string glsl_literal(const Value& v) {
  switch (v.kind) {
    case ParamKind::Float: return glsl_float(v.num[0]);
    case ParamKind::Int: return std::to_string(static_cast<long long>(std::llround(v.num[0])));
    case ParamKind::Bool: return v.num[0] != 0.0 ? "true" : "false";
    case ParamKind::Vec2: case ParamKind::Vec3: case ParamKind::Vec4: {
      int n = component_count(v.kind);
      std::string s = "vec" + std::to_string(n) + "(";
      for (int i = 0; i < n; ++i) s += (i ? ", " : "") + glsl_float(v.num[i]);
      return s + ")";
    }
    default: return "0";
  }
}

}  // namespace relief

namespace relief {

bool convertible(PortType from, PortType to) {
  if (from == to) return true;
  if (!is_value_type(from) || !is_value_type(to)) return false;
  if (from == PortType::Float) return true;                         // splat
  if (component_count(to) < component_count(from)) return true;     // truncate (.x, .xy, .xyz)
  return from == PortType::Vec3 && to == PortType::Vec4;            // w = 1
}

std::string convert_expr(const std::string& expr, PortType from, PortType to) {
  if (from == to) return expr;
  int n = component_count(to);
  if (from == PortType::Float) return n == 1 ? expr : std::string(glsl_type(to)) + "(" + expr + ")";
  if (n < component_count(from)) {
    static const char* kSwizzle[] = {"", ".x", ".xy", ".xyz"};
    return "(" + expr + ")" + kSwizzle[n];
  }
  return "vec4(" + expr + ", 1.0)";
}

}  // namespace relief
