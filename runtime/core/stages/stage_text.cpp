#include "core/stages/stage_text.hpp"

#include <cctype>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace relief::stage_text {

namespace fs = std::filesystem;

bool ident_char(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }

std::string trim(const std::string& s) {
  size_t a = s.find_first_not_of(" \t\r"), b = s.find_last_not_of(" \t\r");
  return a == std::string::npos ? std::string() : s.substr(a, b - a + 1);
}

std::vector<std::string> words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> w;
  for (std::string x; in >> x;) w.push_back(x);
  return w;
}

bool valid_id(const std::string& s) {
  if (s.empty() || !std::islower(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!(std::islower(static_cast<unsigned char>(c)) || std::isdigit(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

bool valid_glsl_name(const std::string& s) {
  if (s.empty() || std::isdigit(static_cast<unsigned char>(s[0]))) return false;
  for (char c : s)
    if (!ident_char(c)) return false;
  return true;
}

bool parse_num(const std::string& s, double* out) {
  if (s.empty()) return false;
  std::istringstream in(s);
  in.imbue(std::locale::classic());
  double v;
  if (!(in >> v) || !in.eof() || !std::isfinite(v)) return false;
  *out = v;
  return true;
}

bool read_text(const fs::path& p, std::string* out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  *out = s.str();
  return true;
}

// Top-level function definitions of a GLSL file: a line that starts (no indentation) with a type and a name
// followed by '('. Enough for stage files, which Relief's style writes that way; it is a check, not a parser.
std::vector<std::pair<std::string, int>> defined_functions(const std::string& text) {
  static const std::set<std::string> kTypes = {"void", "float", "int", "uint", "bool", "vec2", "vec3", "vec4",
                                               "ivec2", "ivec3", "ivec4", "mat2", "mat3", "mat4"};
  std::vector<std::pair<std::string, int>> out;
  std::istringstream in(text);
  std::string l;
  int no = 0;
  while (std::getline(in, l)) {
    ++no;
    if (l.empty() || !std::isalpha(static_cast<unsigned char>(l[0]))) continue;
    std::istringstream ls(l);
    std::string type, rest;
    ls >> type;
    if (!kTypes.count(type)) continue;
    std::getline(ls, rest);
    rest = trim(rest);
    size_t i = 0;
    while (i < rest.size() && ident_char(rest[i])) ++i;
    std::string name = rest.substr(0, i);
    std::string after = trim(rest.substr(i));
    if (!name.empty() && !after.empty() && after[0] == '(') out.push_back({name, no});
  }
  return out;
}

// Renames whole identifiers of `names` in `s` with `rename`.
std::string rename_idents(const std::string& s, const std::vector<std::string>& names,
                          const std::function<std::string(const std::string&)>& rename) {
  std::string r;
  for (size_t i = 0; i < s.size();) {
    if (ident_char(s[i]) && (i == 0 || !ident_char(s[i - 1]))) {
      size_t j = i;
      while (j < s.size() && ident_char(s[j])) ++j;
      std::string w = s.substr(i, j - i);
      r += std::find(names.begin(), names.end(), w) != names.end() ? rename(w) : w;
      i = j;
    } else {
      r += s[i++];
    }
  }
  return r;
}

ParamDesc depth_param(double def, std::string doc) {
  ParamDesc p;
  p.name = "depth";
  p.def = Value::f(def);
  p.min = 0.0;
  p.max = 10.0;
  p.soft_min = 0.0;
  p.soft_max = 0.3;
  p.above_soft =
      "deeper than 0.3 uv units (a third of the texture): most views see the rays skip across whole features, which "
      "renders as noise; real relief is usually 0.01-0.1";
  p.doc = std::move(doc);
  return p;
}

int choice_index(const ParamDesc& p, const Value& v) {
  for (size_t i = 0; i < p.choices.size(); ++i)
    if (p.choices[i] == v.str) return int(i);
  return 0;
}

Define split_define(const std::string& value) {
  Define d{value, "", ""};
  size_t at = value.rfind(" if ");
  if (at != std::string::npos) {
    std::string cond = trim(value.substr(at + 4));
    size_t eq = cond.find('=');
    if (eq != std::string::npos) {
      d.tpl = trim(value.substr(0, at));
      d.cond_param = trim(cond.substr(0, eq));
      d.cond_value = trim(cond.substr(eq + 1));
    }
  }
  return d;
}

bool split_comparison(const std::string& name, std::string* param, std::string* value) {
  size_t eq = name.find("==");
  if (eq == std::string::npos) return false;
  *param = name.substr(0, eq);
  *value = name.substr(eq + 2);
  return true;
}

bool value_matches(const ParamDesc& p, const Value& v, const std::string& text) {
  if (p.kind == ParamKind::Enum) return v.str == text;
  if (p.kind == ParamKind::Bool) return (v.num[0] != 0) == (text == "true" || text == "1");
  double x;
  return parse_num(text, &x) && v.num[0] == x;
}

bool add_height_texels(EmitContext& e, const std::string& field_port, const std::vector<std::string>& files,
                       std::map<std::string, std::string>* renames) {
  static const char* const kHelpers[][2] = {{"RELIEF_HEIGHT_FETCH", "relief_texels_fetch"},
                                            {"RELIEF_HEIGHT_SIZE", "relief_texels_size"},
                                            {"RELIEF_HEIGHT_LEVELS", "relief_texels_levels"},
                                            {"RELIEF_HEIGHT_COORD", "relief_texels_coord"}};
  bool named = false;
  for (const auto& f : files)
    for (const auto& h : kHelpers) named = named || e.file_mentions(f, h[0]);
  if (!named) return true;
  const EmitContext::HeightSource* hs = e.height_source(field_port);
  if (!hs) return false;
  std::map<std::string, std::string> own = {
      {"RELIEF_TEXELS_TEX", hs->sampler},
      {"RELIEF_TEXELS_CHANNEL", std::to_string(hs->channel)},
      {"RELIEF_TEXELS_INVERT", hs->invert ? "1" : "0"},
      {"RELIEF_TEXELS_SCALE", hs->scale},
      {"RELIEF_TEXELS_BIAS", hs->bias},
      {"RELIEF_TEXELS_TILING", hs->tiling},
      {"RELIEF_TEXELS_OFFSET", hs->offset},
      {"RELIEF_TEXELS_WRAP", hs->wrap == "clamp" ? "1" : hs->wrap == "mirror" ? "2" : "0"},
      {"RELIEF_TEXELS_WRAP_FN", e.local("relief_texels_wrap")}};
  for (const auto& h : kHelpers) {
    std::string fn = e.local(h[1]);
    own[std::string("RELIEF_TEXELS_") + (h[0] + 14) + "_FN"] = fn;  // RELIEF_HEIGHT_FETCH -> RELIEF_TEXELS_FETCH_FN
    (*renames)[h[0]] = fn;
  }
  e.include_instance(ShaderStage::Fragment, "stages/height_texels.glsl", own);
  return true;
}

}  // namespace relief::stage_text
