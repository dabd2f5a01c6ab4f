// Basic vocabulary of the material model: port types, parameter kinds and values.
#pragma once
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace relief {

// Types a port can carry. HeightField is a height function uv -> h in [0,1] (1 = top surface); it is
// how a height-fetch stage hands its sampling code to the stages that march through it.
enum class PortType { Float, Vec2, Vec3, Vec4, Sampler2D, Sampler3D, HeightField };

std::string_view to_string(PortType t);
std::optional<PortType> port_type_from_string(std::string_view s);
std::string_view glsl_type(PortType t);  // "" for HeightField (not a GLSL value)
int component_count(PortType t);          // 1..4 for value types, 0 otherwise
bool is_value_type(PortType t);

enum class ParamKind { Float, Int, Bool, Vec2, Vec3, Vec4, Enum, Texture };
std::string_view to_string(ParamKind k);
int component_count(ParamKind k);  // numbers held by a value of this kind (0 for Enum/Texture)

// A parameter value. Numeric kinds use num[0..n); Enum and Texture use str.
struct Value {
  ParamKind kind = ParamKind::Float;
  std::array<double, 4> num{0, 0, 0, 0};
  std::string str;

  static Value f(double x) { return {ParamKind::Float, {x, 0, 0, 0}, {}}; }
  static Value i(int x) { return {ParamKind::Int, {double(x), 0, 0, 0}, {}}; }
  static Value b(bool x) { return {ParamKind::Bool, {x ? 1.0 : 0.0, 0, 0, 0}, {}}; }
  static Value v2(double x, double y) { return {ParamKind::Vec2, {x, y, 0, 0}, {}}; }
  static Value v3(double x, double y, double z) { return {ParamKind::Vec3, {x, y, z, 0}, {}}; }
  static Value v4(double x, double y, double z, double w) { return {ParamKind::Vec4, {x, y, z, w}, {}}; }
  static Value e(std::string s) { return {ParamKind::Enum, {}, std::move(s)}; }
  static Value tex(std::string path) { return {ParamKind::Texture, {}, std::move(path)}; }

  bool operator==(const Value& o) const { return kind == o.kind && num == o.num && str == o.str; }
};

// A GLSL literal for a numeric value ("1.0", "vec2(0.5, 1.0)", "3", "true"). Finite values only.
std::string glsl_literal(const Value& v);
// Shortest decimal text that reads back to the same double, always with a '.' or exponent.
std::string glsl_float(double x);

}  // namespace relief

namespace relief {
// The one implicit conversion table: float splats to vectors, vectors truncate, vec3 -> vec4 adds w = 1.
// Samplers and height fields convert to nothing but themselves.
bool convertible(PortType from, PortType to);
std::string convert_expr(const std::string& expr, PortType from, PortType to);
}  // namespace relief
