// How each target spells the parts of a shader that differ between them: the version and precision preamble,
// uniforms (plain, or std140 blocks in sets for SPIR-V), varyings and samplers (with or without layout
// qualifiers), and the clip-depth convention. Code generation writes every declaration through one, and so does
// the export's shadow caster (runtime/export/package.cpp): a target's rules live here only.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "core/codegen/codegen.hpp"

namespace relief {

class Dialect {
 public:
  static const Dialect& of(Target t);
  Target target() const { return target_; }

  // "#version ..." and, for GLSL ES, the precision statements: the shader's first lines.
  std::vector<std::string> preamble() const;
  // Uniforms (type, name) of one group: plain uniforms, or for SPIR-V a std140 block `block` at (set, binding).
  std::vector<std::string> uniforms(const std::vector<std::pair<std::string, std::string>>& members, int set, int binding,
                                    const std::string& block) const;
  // Whether a group of uniforms is one block the two stages share (SPIR-V), so that each declares all of it.
  bool uniform_blocks() const { return target_ == Target::Vulkan; }
  // An interface variable between the stages: `dir` is "in" or "out"; GLSL ES 3.00 matches them by name.
  std::string varying(int location, const std::string& dir, const std::string& type, const std::string& name) const;
  // A sampler on texture unit `unit` (SPIR-V: set 1, binding unit + kFirstSamplerBinding; GLSL ES: no binding,
  // the host sets the uniform to its unit).
  std::string sampler(int unit, const std::string& type, const std::string& name) const;
  // A vertex attribute and the fragment colour output (the same on every target).
  std::string attribute(int location, const std::string& type, const std::string& name) const;
  std::string fragment_output(const std::string& name) const;
  // RELIEF_DEPTH_ZERO_TO_ONE: GL's [-1, 1] clip depth unless the host chose [0, 1]; a specialization constant
  // defaulting to Vulkan's [0, 1] for SPIR-V.
  std::string depth_convention() const;

 private:
  explicit Dialect(Target t) : target_(t) {}
  Target target_;
};

}  // namespace relief
