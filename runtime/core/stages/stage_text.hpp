// The text of stage files, shared by the stage-file reader (stage_decl.cpp) and the family that instantiates
// stage files (parallax_family.cpp): words and names, GLSL function definitions, placeholders ($name), renamed
// identifiers and a @define's condition. Internal to core/stages/.
#pragma once
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/model/registry.hpp"

namespace relief::stage_text {

bool ident_char(char c);
std::string trim(const std::string& s);
std::vector<std::string> words(const std::string& s);
bool valid_id(const std::string& s);
bool valid_glsl_name(const std::string& s);
bool parse_num(const std::string& s, double* out);
bool read_text(const std::filesystem::path& p, std::string* out);
// Top-level function definitions of a GLSL file (name, line).
std::vector<std::pair<std::string, int>> defined_functions(const std::string& text);
// Renames whole identifiers of `names` in `s` with `rename`.
std::string rename_idents(const std::string& s, const std::vector<std::string>& names,
                          const std::function<std::string(const std::string&)>& rename);
// A depth in uv units (every depth parameter: parallax, normal and vertex stages): 0..10, the slider spanning
// 0..0.3 and validation warning above it.
ParamDesc depth_param(double def, std::string doc);
// The index of an enum parameter's value among its choices (0 when it is none of them).
int choice_index(const ParamDesc& p, const Value& v);
// A @define's optional condition: "TEMPLATE if NAME=VALUE".
struct Define {
  std::string tpl, cond_param, cond_value;
};
Define split_define(const std::string& value);
// Whether a parameter's value is the text of a @define's condition.
bool value_matches(const ParamDesc& p, const Value& v, const std::string& text);

// A parameter as a placeholder: an enum's choice index, a bool's 1 or 0, else `numeric()` (a uniform or a
// literal; called only then, as it may declare a uniform).
template <class Numeric>
std::string param_placeholder(const ParamDesc& p, const Value& v, const Numeric& numeric) {
  if (p.kind == ParamKind::Enum) return std::to_string(choice_index(p, v));
  if (p.kind == ParamKind::Bool) return v.num[0] != 0 ? "1" : "0";
  return numeric();
}

// A comparison placeholder, `$PARAM==VALUE`. Splits `name` into the parameter and the value; false when `name` is
// no comparison.
bool split_comparison(const std::string& name, std::string* param, std::string* value);

// One placeholder through `plain` (the family's lookup of $name), with comparisons: `$PARAM==VALUE` of an enum or
// bool parameter is decided now (the GLSL literal `true` or `false`); of anything else, the placeholder is expanded
// and compared in GLSL as written (`$max_steps==4` reads `32==4`, as it always did).
template <class Plain, class Param, class ValueOf>
bool expand_compared(const std::string& name, std::string* v, const Param& param, const ValueOf& value_of, const Plain& plain) {
  std::string p, cv;
  if (!split_comparison(name, &p, &cv)) return plain(name, v);
  const ParamDesc* pd = param(p);
  if (pd && (pd->kind == ParamKind::Enum || pd->kind == ParamKind::Bool)) {
    *v = value_matches(*pd, value_of(p), cv) ? "true" : "false";
    return true;
  }
  if (!plain(p, v)) return false;
  *v += "==" + cv;
  return true;
}

// Expands `$name` / `$in.name` / `$connected.name` / `$name==value` through `lookup`; returns false (and the bad
// name) when a placeholder is unknown.
template <class Lookup>
bool expand(const std::string& tpl, const Lookup& lookup, std::string* out, std::string* bad) {
  std::string r;
  for (size_t i = 0; i < tpl.size();) {
    if (tpl[i] != '$') {
      r += tpl[i++];
      continue;
    }
    size_t j = i + 1;
    while (j < tpl.size() && ident_char(tpl[j])) ++j;
    std::string name = tpl.substr(i + 1, j - i - 1);
    if ((name == "in" || name == "connected") && j < tpl.size() && tpl[j] == '.') {
      size_t k = j + 1;
      while (k < tpl.size() && ident_char(tpl[k])) ++k;
      name += tpl.substr(j, k - j);
      j = k;
    } else if (!name.empty() && tpl.compare(j, 2, "==") == 0) {
      size_t k = j + 2;
      while (k < tpl.size() && ident_char(tpl[k])) ++k;
      name += tpl.substr(j, k - j);
      j = k;
    }
    std::string v;
    if (name.empty() || !lookup(name, &v)) {
      if (bad) *bad = name;
      return false;
    }
    r += v;
    i = j;
  }
  *out = r;
  return true;
}

// The @define macros that apply (no condition, or its parameter has that value) and expand to something, each
// into `renames` (the macro's name to its text). `param` and `value_of` find a parameter and its value by name.
template <class Param, class ValueOf, class Lookup>
void expand_defines(const std::vector<std::pair<std::string, std::string>>& defines, const Param& param,
                    const ValueOf& value_of, const Lookup& lookup, std::map<std::string, std::string>* renames) {
  for (const auto& [macro, value] : defines) {
    Define def = split_define(value);
    if (!def.cond_param.empty()) {
      const ParamDesc* cp = param(def.cond_param);
      if (!cp || !value_matches(*cp, value_of(def.cond_param), def.cond_value)) continue;
    }
    std::string v;
    if (expand(def.tpl, lookup, &v, nullptr) && !v.empty()) (*renames)[macro] = v;
  }
}

// A @define macro that a user stage's loop is bounded by (StageDecl::loop_bounds) stays within its parameter's
// declared range in the generated code: a host that sets the uniform cannot raise the loop's bound.
inline void clamp_loop_bounds(const std::map<std::string, std::pair<long, long>>& bounds, std::map<std::string, std::string>* renames) {
  for (const auto& [macro, range] : bounds)
    if (auto it = renames->find(macro); it != renames->end())
      it->second = "clamp(" + it->second + ", " + std::to_string(range.first) + ", " + std::to_string(range.second) + ")";
}

// The texel helpers a stage's code may name (RELIEF_HEIGHT_FETCH, _SIZE, _LEVELS, _COORD; docs/STAGES.md,
// "Helpers") on the height field behind input `field_port`: when one of `files` names one, includes
// stages/height_texels.glsl for this node and adds the macros to `renames`; otherwise adds nothing, so the shader
// holds no helper it does not call. False (the generator reported why) when a helper is named but the input has no
// height field fed by a texture.
bool add_height_texels(EmitContext& e, const std::string& field_port, const std::vector<std::string>& files,
                       std::map<std::string, std::string>* renames);

}  // namespace relief::stage_text
