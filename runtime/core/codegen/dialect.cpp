#include "core/codegen/dialect.hpp"

namespace relief {

const Dialect& Dialect::of(Target t) {
  static const Dialect kGL(Target::GLSL450), kES(Target::GLES300), kVulkan(Target::Vulkan);
  return t == Target::GLES300 ? kES : t == Target::Vulkan ? kVulkan : kGL;
}

std::vector<std::string> Dialect::preamble() const {
  switch (target_) {
    case Target::GLES300:
      return {"#version 300 es", "precision highp float;", "precision highp int;", "precision highp sampler2D;",
              "precision highp sampler3D;"};
    case Target::Vulkan: return {"#version 450"};
    case Target::GLSL450: break;
  }
  return {"#version 450 core"};
}

std::vector<std::string> Dialect::uniforms(const std::vector<std::pair<std::string, std::string>>& members, int set,
                                           int binding, const std::string& block) const {
  std::vector<std::string> out;
  if (members.empty()) return out;
  if (target_ == Target::Vulkan) {
    // Bindings are unique across sets (docs/CODEGEN.md), so the module also links under GL_ARB_gl_spirv, which
    // ignores sets.
    out.push_back("layout(set = " + std::to_string(set) + ", binding = " + std::to_string(binding) + ", std140) uniform " +
                  block + " {");
    for (const auto& [type, name] : members) out.push_back("    " + type + " " + name + ";");
    out.push_back("};");
  } else {
    for (const auto& [type, name] : members) out.push_back("uniform " + type + " " + name + ";");
  }
  return out;
}

std::string Dialect::varying(int location, const std::string& dir, const std::string& type, const std::string& name) const {
  std::string layout = target_ == Target::GLES300 ? "" : "layout(location = " + std::to_string(location) + ") ";
  return layout + dir + " " + type + " " + name + ";";
}

std::string Dialect::sampler(int unit, const std::string& type, const std::string& name) const {
  std::string layout;
  if (target_ == Target::Vulkan) layout = "layout(set = 1, binding = " + std::to_string(unit + kFirstSamplerBinding) + ") ";
  else if (target_ == Target::GLSL450) layout = "layout(binding = " + std::to_string(unit) + ") ";
  return layout + "uniform " + type + " " + name + ";";
}

std::string Dialect::attribute(int location, const std::string& type, const std::string& name) const {
  return "layout(location = " + std::to_string(location) + ") in " + type + " " + name + ";";
}

std::string Dialect::fragment_output(const std::string& name) const { return "layout(location = 0) out vec4 " + name + ";"; }

std::string Dialect::depth_convention() const {
  if (target_ == Target::Vulkan)
    return "layout(constant_id = 0) const bool RELIEF_DEPTH_ZERO_TO_ONE = true;  // false under GL_ARB_gl_spirv without glClipControl";
  return "const bool RELIEF_DEPTH_ZERO_TO_ONE = false;  // true when the host uses glClipControl(..., GL_ZERO_TO_ONE)";
}

}  // namespace relief
