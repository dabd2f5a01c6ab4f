#include "core/stage_decl.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <fstream>
#include <set>
#include <sstream>

#include "core/paths.hpp"

namespace relief {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

const double kSoftDepth = 0.3;
const char* const kDeepWarning =
    "deeper than 0.3 uv units (a third of the texture): most views see the rays skip across whole features, which "
    "renders as noise; real relief is usually 0.01-0.1";

namespace {

// The parameters every parallax stage has: the frame (depth, reference plane) before the stage's own, the
// options around the trace after them.
std::vector<ParamDesc> frame_params_before() {
  std::vector<ParamDesc> v(2);
  v[0].name = "depth";
  v[0].def = Value::f(0.05);
  v[0].min = 0.0;
  v[0].max = 10.0;
  v[0].doc = "depth of the deepest point (h = 0) below the top, in uv units";
  v[0].soft_min = 0.0;
  v[0].soft_max = kSoftDepth;
  v[0].above_soft = kDeepWarning;
  v[1].name = "reference_plane";
  v[1].def = Value::f(1.0);
  v[1].doc = "height of the polygon: 1 = top surface (all relief below), 0.5 = mid; HEIGHT_BIAS = -reference * depth";
  return v;
}

std::vector<ParamDesc> frame_params_after() {
  auto f = [](const char* name, double def, double lo, double hi, const char* doc) {
    ParamDesc p;
    p.name = name;
    p.def = Value::f(def);
    p.min = lo;
    p.max = hi;
    p.doc = doc;
    return p;
  };
  auto b = [](const char* name, const char* doc) {
    ParamDesc p;
    p.name = name;
    p.kind = ParamKind::Bool;
    p.def = Value::b(false);
    p.live = false;
    p.doc = doc;
    return p;
  };
  std::vector<ParamDesc> v;
  ParamDesc shadow;
  shadow.name = "self_shadow";
  shadow.kind = ParamKind::Enum;
  shadow.choices = {"off", "hard", "soft"};
  shadow.def = Value::e("off");
  shadow.live = false;
  shadow.doc = "self-shadowing toward the light: off, hard, soft (Tatarchuk)";
  v.push_back(shadow);
  ParamDesc steps = f("shadow_steps", 16, 1, 256, "samples along the light ray");
  steps.kind = ParamKind::Int;
  steps.def = Value::i(16);
  v.push_back(steps);
  v.push_back(f("shadow_softness", 8.0, 0.0, 64.0, "soft shadows: penumbra sharpness"));
  v.push_back(b("depth_offset", "write gl_FragDepth from the hit (pixel depth offset)"));
  v.push_back(b("silhouette_clip", "discard pixels whose hit leaves [0,1]^2 (non-tiling meshes)"));
  v.push_back(b("lod_fade", "fade the displacement out beyond a mip level"));
  v.push_back(f("fade_start", 5.0, 0.0, 16.0, "mip level where the fade starts (HDRP: 5)"));
  v.push_back(f("fade_range", 1.0, 0.01, 8.0, "mip levels over which it fades out"));
  return v;
}

// The files around every parallax stage's trace (shaders/stages/), and what they define.
const char* const kFrameFiles[] = {"stages/trace.glsl", "stages/trace_lod_fade.glsl", "stages/trace_shadow.glsl",
                                   "stages/trace_depth_offset.glsl"};

// Placeholders a parallax stage's @call and @define may use besides its parameters.
const std::set<std::string>& frame_placeholders() {
  static const std::set<std::string> k = {"uv", "view", "start", "delta", "dx", "dy", "hit_d"};
  return k;
}

const std::set<std::string>& bake_kinds() {
  static const std::set<std::string> k = {"maxpyramid", "distance3d", "conemap", "relaxedcone"};
  return k;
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

// Expands `$name` / `$in.name` / `$connected.name` through `lookup`; returns false (and the bad name) when a
// placeholder is unknown.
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

int choice_index(const ParamDesc& p, const Value& v) {
  for (size_t i = 0; i < p.choices.size(); ++i)
    if (p.choices[i] == v.str) return int(i);
  return 0;
}

// A @define's optional condition: "TEMPLATE if NAME=VALUE".
struct Define {
  std::string tpl, cond_param, cond_value;
};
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

bool value_matches(const ParamDesc& p, const Value& v, const std::string& text) {
  if (p.kind == ParamKind::Enum) return v.str == text;
  if (p.kind == ParamKind::Bool) return (v.num[0] != 0) == (text == "true" || text == "1");
  double x;
  return parse_num(text, &x) && v.num[0] == x;
}

struct ParamTable {
  std::vector<ParamDesc> params;
  const ParamDesc* param(const std::string& name) const {
    for (const auto& p : params)
      if (p.name == name) return &p;
    return nullptr;
  }
};

// One stage traced by a parallax node: a plain stage node (branch null: its own parameters, live ones as
// uniforms) or one branch of a dispatch node (its parameters as literals).
struct TraceBranch {
  const StageDecl* decl = nullptr;
  const ParamTable* table = nullptr;  // the stage's parameters: common and its own
  const Branch* branch = nullptr;
  std::string suffix;                 // appended to the per-node function names ("" or "_b1")
};

// The trace of a parallax node: the frame (setup, options) once, then each branch's stage, chosen per pixel by
// V.z when there are several. Only the branches listed generate code; only their bakes are asked for.
void emit_trace(EmitContext& e, const std::vector<TraceBranch>& branches, const std::vector<std::string>& frame_functions,
                const ParamTable& common) {
  e.include_once("common/math.glsl");
  std::string field = e.in("field");
  const ParamDesc* shadow_p = common.param("self_shadow");
  int shadow = choice_index(*shadow_p, e.value("self_shadow"));
  bool lod_fade = e.value("lod_fade").num[0] != 0, depth_offset = e.value("depth_offset").num[0] != 0;
  std::map<std::string, std::string> base = {{"RELIEF_HEIGHT", field},
                                             {"RELIEF_HEIGHT_TEXEL", field + "_texel"},
                                             {"RELIEF_SELF_SHADOW", std::to_string(shadow)}};
  std::string p = "n" + std::to_string(e.node_id()) + "_";
  std::map<std::string, std::string> frame = {{"start", p + "start"}, {"delta", p + "delta"}, {"dx", p + "dx"},
                                              {"dy", p + "dy"}, {"hit_d", e.out("depth")}};
  for (const auto& f : frame_functions) base[f] = e.local(f);
  // Options are separate files, included only when on (include_instance defines only the names a file uses).
  e.include_instance("stages/trace.glsl", base);
  if (lod_fade) e.include_instance("stages/trace_lod_fade.glsl", base);
  if (shadow) e.include_instance("stages/trace_shadow.glsl", base);
  if (depth_offset) e.include_instance("stages/trace_depth_offset.glsl", base);

  // A branch's value of a parameter: its own setting (or the stage's default) for the stage's parameters, the
  // node's for the common ones.
  auto own = [](const TraceBranch& b, const std::string& name) -> const ParamDesc* {
    return b.branch ? b.decl->param(name) : nullptr;
  };
  auto value_of = [&](const TraceBranch& b, const std::string& name) -> Value {
    if (const ParamDesc* sp = own(b, name)) {
      auto it = b.branch->params.find(name);
      return it != b.branch->params.end() ? it->second : sp->def;
    }
    return e.value(name);
  };
  std::vector<std::string> calls;
  bool tiling_declared = false;
  for (const TraceBranch& b : branches) {
    const StageDecl& d = *b.decl;
    std::map<std::string, std::string> renames = base, local_frame = frame;
    auto lookup = [&](const std::string& name, std::string* v) {
      if (auto it = local_frame.find(name); it != local_frame.end()) {
        *v = it->second;
        return true;
      }
      if (name == "uv" || name == "view") {
        *v = e.in(name);
        return true;
      }
      // A dispatch node has none of a stage's extra inputs: its branches take the unconnected path.
      if (name.rfind("connected.", 0) == 0) {
        *v = !b.branch && e.connected(name.substr(10)) ? "1" : "0";
        return true;
      }
      if (name.rfind("in.", 0) == 0) {
        *v = !b.branch && e.connected(name.substr(3)) ? e.in(name.substr(3)) : "";
        return true;
      }
      const ParamDesc* pd = b.table->param(name);
      if (!pd) return false;
      Value val = value_of(b, name);
      if (pd->kind == ParamKind::Enum) *v = std::to_string(choice_index(*pd, val));
      else if (pd->kind == ParamKind::Bool) *v = val.num[0] != 0 ? "1" : "0";
      else *v = own(b, name) ? glsl_literal(val) : e.param(name);
      return true;
    };
    if (!d.bake.kind.empty()) {
      int slices = d.bake.kind == "distance3d" ? int(value_of(b, "slices").num[0]) : 0;
      EmitContext::BakeRef ref = e.bake(d.bake.kind, "field", slices, d.bake.reads_packed);
      e.include_once("common/patch.glsl");
      renames[d.bake.sampler_macro] = ref.sampler;
      renames[d.bake.wrap_macro] = ref.wrap == "clamp" ? "1" : ref.wrap == "mirror" ? "2" : "0";
      renames[d.bake.sampler_macro + "_PACKED"] = ref.packed ? "1" : "0";  // the distance volume's 8-bit form
      if (!tiling_declared) e.line("vec2 " + p + "tiling = " + ref.tiling + ", " + p + "offset = " + ref.offset + ";");
      tiling_declared = true;
      local_frame["tiling"] = p + "tiling";
      local_frame["offset"] = p + "offset";
    }
    for (const auto& [macro, value] : d.defines) {
      Define def = split_define(value);
      if (!def.cond_param.empty()) {
        const ParamDesc* cp = b.table->param(def.cond_param);
        if (!cp || !value_matches(*cp, value_of(b, def.cond_param), def.cond_value)) continue;
      }
      std::string v;
      if (expand(def.tpl, lookup, &v, nullptr) && !v.empty()) renames[macro] = v;
    }
    auto rename = [&](const std::string& f) { return e.local(f) + b.suffix; };
    for (const auto& f : d.functions) renames[f] = rename(f);
    for (const auto& f : d.files) e.include_instance(f, renames);
    std::string call;
    expand(rename_idents(d.call, d.functions, rename), lookup, &call, nullptr);
    calls.push_back(call);
  }

  std::string uv = e.in("uv"), view = e.in("view"), depth = e.param("depth"), ref = e.param("reference_plane");
  e.line("vec2 " + p + "start, " + p + "delta, " + p + "dx, " + p + "dy;");
  std::string depth_expr = depth;
  if (lod_fade) {
    // The fade needs the gradients the setup takes; take them here too (uniform control flow).
    depth_expr = p + "faded_depth";
    e.line("float " + depth_expr + " = " + depth + " * " + e.local("relief_lod_fade") + "(relief_uv_dx(" + uv +
           "), relief_uv_dy(" + uv + "), " + e.param("fade_start") + ", " + e.param("fade_range") + ");");
  }
  // The setup takes the uv gradients, so it runs before any branch (derivatives need uniform control flow).
  e.line(e.local("relief_trace_setup") + "(" + uv + ", " + view + ", " + depth_expr + ", " + ref + ", " + p + "start, " +
         p + "delta, " + p + "dx, " + p + "dy);");
  e.line("float " + e.out("depth") + ";");
  if (calls.size() == 1) {
    e.line("vec2 " + e.out("uv") + " = " + calls[0] + ";");
  } else {
    e.line("vec2 " + e.out("uv") + ";");
    for (size_t i = 0; i < calls.size(); ++i) {
      const Branch& br = *branches[i].branch;
      std::string head = i == 0 ? "if" : "else if";
      std::string what = "// " + br.method + (std::isfinite(br.max_angle) ? ", views within " + glsl_float(br.max_angle) + " deg of the normal" : ", the remaining views");
      if (i + 1 < calls.size())
        e.line(head + " (" + view + ".z >= " + glsl_float(std::cos(br.max_angle * M_PI / 180.0)) + ") {  " + what);
      else
        e.line("else {  " + what);
      e.line("    " + e.out("uv") + " = " + calls[i] + ";");
      e.line("}");
    }
  }
  if (depth_offset) {
    e.require(kNeedPosition | kNeedViewWS);
    // Taken before any discard: derivatives after a discard are undefined.
    e.line("float " + p + "world_per_uv = length(dFdx(v_pos_ws)) / max(length(" + p + "dx), 1e-20);");
  }
  if (e.value("silhouette_clip").num[0] != 0)
    e.line("if (any(lessThan(" + e.out("uv") + ", vec2(0.0))) || any(greaterThan(" + e.out("uv") + ", vec2(1.0)))) discard;");
  if (depth_offset)
    e.frag_depth(e.local("relief_hit_depth") + "(v_pos_ws, relief_V_ws, " + view + ".z, " + e.out("depth") + ", " + depth +
                 ", " + ref + ", " + p + "world_per_uv, u_view_proj)");
  if (shadow) {
    e.require(kNeedLightTS);
    e.line("float " + e.out("shadow") + " = " + e.local("relief_self_shadow") + "(" + e.out("uv") + ", " + e.out("depth") +
           ", relief_L_ts, " + depth + ", " + e.param("shadow_steps") + ", " + e.param("shadow_softness") + ", " + p +
           "dx, " + p + "dy);");
  } else if (e.used("shadow")) {
    e.line("float " + e.out("shadow") + " = 1.0;");
  }
}

// The functions of the files around the trace, from their own headers.
std::vector<std::string> frame_function_names() {
  std::vector<std::string> names;
  for (const char* f : kFrameFiles) {
    std::string text;
    if (read_text(resource_dirs().shaders / f, &text))
      for (const auto& fn : read_header(text).functions) names.push_back(fn);
  }
  return names;
}

// Where a @uses file is: next to a user stage file first, then in shaders/.
// Only a relative path without '..', and only a file that lies (links resolved) inside that folder: a stage
// file cannot make Relief read, paste into a shader and export a file from anywhere else.
std::optional<fs::path> resolve_use(const std::string& name, const fs::path& from, bool user) {
  fs::path n(name);
  if (n.empty() || n.is_absolute()) return std::nullopt;
  for (const auto& part : n)
    if (part == "..") return std::nullopt;
  std::error_code ec;
  auto inside = [&](const fs::path& root) -> std::optional<fs::path> {
    fs::path r = fs::weakly_canonical(root, ec), f = fs::weakly_canonical(root / n, ec);
    fs::path rel = f.lexically_relative(r);
    if (rel.empty() || *rel.begin() == ".." || !fs::is_regular_file(f, ec)) return std::nullopt;
    return f;
  };
  if (user)
    if (auto f = inside(from.parent_path())) return f;
  return inside(resource_dirs().shaders);
}

}  // namespace

bool is_header_line(const std::string& line) {
  size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos || line.compare(i, 2, "//") != 0) return false;
  i = line.find_first_not_of(" \t", i + 2);
  return i != std::string::npos && line[i] == '@' && i + 1 < line.size() && std::islower(static_cast<unsigned char>(line[i + 1]));
}

bool StageHeader::is_stage() const {
  for (const auto& d : directives)
    if (d.key == "stage") return true;
  return false;
}

StageHeader read_header(const std::string& text) {
  StageHeader h;
  std::istringstream in(text);
  std::string l;
  int no = 0;
  while (std::getline(in, l)) {
    ++no;
    if (!is_header_line(l)) continue;
    size_t at = l.find('@');
    size_t k = at + 1;
    while (k < l.size() && (ident_char(l[k]))) ++k;
    StageHeader::Directive d{l.substr(at + 1, k - at - 1), trim(l.substr(k)), no};
    if (d.key == "functions")
      for (const auto& w : words(d.value)) h.functions.push_back(w);
    h.directives.push_back(d);
  }
  return h;
}

std::string include_name(const fs::path& file) {
  std::error_code ec;
  fs::path shaders = fs::weakly_canonical(resource_dirs().shaders, ec);
  fs::path f = fs::weakly_canonical(file, ec);
  fs::path rel = f.lexically_relative(shaders);
  if (!rel.empty() && *rel.begin() != "..") return rel.generic_string();
  return f.string();
}

std::vector<fs::path> stage_files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
    if (it->path().extension() == ".glsl" && it->is_regular_file(ec)) out.push_back(it->path());
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<StageDecl> load_stage_file(const fs::path& file, bool user, Diagnostics* diags) {
  std::string text;
  std::error_code ec;
  fs::path abs = fs::weakly_canonical(fs::absolute(file, ec), ec);
  size_t errors_before = diags->size();
  auto error = [&](int line, const std::string& msg) {
    Diagnostic d;
    d.code = "stage-file";
    d.file = abs.string();
    d.line = line;
    d.message = msg;
    diags->push_back(d);
  };
  if (!read_text(abs, &text)) {
    error(0, "cannot read the stage file");
    return std::nullopt;
  }
  StageHeader h = read_header(text);
  if (!h.is_stage()) return std::nullopt;
  StageDecl d;
  d.file = abs;
  std::string family = "parallax";
  int stage_line = 0, family_line = 0;
  std::map<std::string, int> seen_once;
  std::vector<std::pair<std::string, int>> uses;
  std::vector<std::pair<std::string, int>> bench_lines, fit_lines;
  int call_line = 0;
  std::vector<std::pair<std::string, int>> define_lines;
  for (const auto& dir : h.directives) {
    const std::string& v = dir.value;
    static const std::set<std::string> kOnce = {"stage", "family", "order", "title", "call", "bake"};
    if (kOnce.count(dir.key)) {
      if (seen_once.count(dir.key)) {
        error(dir.line, "@" + dir.key + " given twice (first at line " + std::to_string(seen_once[dir.key]) + ")");
        continue;
      }
      seen_once[dir.key] = dir.line;
    }
    auto text_of = [&](std::string& field) { field += (field.empty() ? "" : " ") + v; };
    if (dir.key == "stage") {
      stage_line = dir.line;
      d.id = v;
      if (!valid_id(v)) error(dir.line, "@stage \"" + v + "\": an id is lower-case letters, digits and '_', starting with a letter");
    } else if (dir.key == "family") {
      family = v;
      family_line = dir.line;
    } else if (dir.key == "order") {
      double x;
      if (!parse_num(v, &x) || std::fabs(x) > 1e9) error(dir.line, "@order \"" + v + "\": expected a number (within +-1e9)");
      else d.order = int(x);
    } else if (dir.key == "title") {
      d.title = v;
    } else if (dir.key == "doc") {
      text_of(d.doc);
    } else if (dir.key == "cost") {
      text_of(d.cost);
    } else if (dir.key == "failure") {
      text_of(d.failure);
    } else if (dir.key == "uses") {
      uses.push_back({v, dir.line});
    } else if (dir.key == "functions") {
      for (const auto& w : words(v))
        if (!valid_glsl_name(w)) error(dir.line, "@functions: \"" + w + "\" is not a GLSL name");
    } else if (dir.key == "param") {
      // NAME KIND ... [-- doc]
      std::string spec = v, doc;
      if (size_t dd = v.find(" -- "); dd != std::string::npos) {
        spec = v.substr(0, dd);
        doc = trim(v.substr(dd + 4));
      }
      auto w = words(spec);
      if (w.size() < 2) {
        error(dir.line, "@param: expected NAME KIND ... (float|int NAME DEFAULT MIN MAX [structural], bool NAME DEFAULT, enum NAME a|b|c)");
        continue;
      }
      ParamDesc p;
      p.name = w[0];
      p.doc = doc;
      if (!valid_glsl_name(p.name)) error(dir.line, "@param " + p.name + ": not a valid name");
      const std::string& kind = w[1];
      if (kind == "float" || kind == "int") {
        double def, lo, hi;
        if (w.size() < 5 || !parse_num(w[2], &def) || !parse_num(w[3], &lo) || !parse_num(w[4], &hi)) {
          error(dir.line, "@param " + p.name + ": expected " + kind + " DEFAULT MIN MAX [structural]");
          continue;
        }
        p.kind = kind == "int" ? ParamKind::Int : ParamKind::Float;
        if (p.kind == ParamKind::Int && (def != std::floor(def) || lo != std::floor(lo) || hi != std::floor(hi)))
          error(dir.line, "@param " + p.name + ": an int parameter takes whole numbers");
        if (!(lo <= def && def <= hi)) error(dir.line, "@param " + p.name + ": default " + w[2] + " is outside [" + w[3] + ", " + w[4] + "]");
        if (p.kind == ParamKind::Int && (std::fabs(lo) > 1e9 || std::fabs(hi) > 1e9))
          error(dir.line, "@param " + p.name + ": an int parameter's range stays within +-1e9");
        p.def = p.kind == ParamKind::Int ? Value::i(int(std::clamp(def, -1e9, 1e9))) : Value::f(def);
        p.min = lo;
        p.max = hi;
        p.live = true;
        for (size_t i = 5; i < w.size(); ++i) {
          double a = 0, b = 0;
          size_t colon = w[i].find(':');
          if (w[i] == "structural") p.live = false;
          else if (w[i] == "live") p.live = true;
          else if (w[i].rfind("soft=", 0) == 0 && colon != std::string::npos && parse_num(w[i].substr(5, colon - 5), &a) &&
                   parse_num(w[i].substr(colon + 1), &b) && lo <= a && a < b && b <= hi) {
            p.soft_min = a;
            p.soft_max = b;
          } else {
            error(dir.line, "@param " + p.name + ": unknown flag \"" + w[i] + "\" (live, structural, or soft=LO:HI inside the range)");
          }
        }
      } else if (kind == "bool") {
        p.kind = ParamKind::Bool;
        p.live = false;
        if (w.size() != 3 || (w[2] != "true" && w[2] != "false")) {
          error(dir.line, "@param " + p.name + ": expected bool true|false");
          continue;
        }
        p.def = Value::b(w[2] == "true");
      } else if (kind == "enum") {
        p.kind = ParamKind::Enum;
        p.live = false;
        if (w.size() != 3) {
          error(dir.line, "@param " + p.name + ": expected enum CHOICE|CHOICE|... (the first is the default)");
          continue;
        }
        std::string c;
        std::istringstream cs(w[2]);
        while (std::getline(cs, c, '|'))
          if (!c.empty()) p.choices.push_back(c);
        if (p.choices.empty()) {
          error(dir.line, "@param " + p.name + ": an enum needs at least one choice");
          continue;
        }
        p.def = Value::e(p.choices.front());
      } else {
        error(dir.line, "@param " + p.name + ": unknown kind \"" + kind + "\" (float, int, bool or enum)");
        continue;
      }
      d.params.push_back(p);
    } else if (dir.key == "input") {
      std::string spec = v, doc;
      if (size_t dd = v.find(" -- "); dd != std::string::npos) {
        spec = v.substr(0, dd);
        doc = trim(v.substr(dd + 4));
      }
      auto w = words(spec);
      auto type = w.size() == 2 ? port_type_from_string(w[1]) : std::nullopt;
      if (!type || (*type != PortType::Sampler2D && !is_value_type(*type))) {
        error(dir.line, "@input: expected NAME TYPE (sampler2D, float, vec2, vec3 or vec4) [-- doc]");
        continue;
      }
      PortDesc port;
      port.name = w[0];
      port.type = *type;
      port.doc = doc;
      d.inputs.push_back(port);
    } else if (dir.key == "define") {
      auto w = words(v);
      if (w.size() < 2 || !valid_glsl_name(w[0])) {
        error(dir.line, "@define: expected MACRO TEMPLATE [if PARAM=VALUE]");
        continue;
      }
      d.defines.push_back({w[0], trim(v.substr(v.find(w[0]) + w[0].size()))});
      define_lines.push_back({w[0], dir.line});
    } else if (dir.key == "call") {
      d.call = v;
      call_line = dir.line;
    } else if (dir.key == "bake") {
      auto w = words(v);
      if (w.size() != 3 || !bake_kinds().count(w[0])) {
        error(dir.line, "@bake: expected KIND SAMPLER_MACRO WRAP_MACRO, KIND one of maxpyramid, distance3d, conemap, relaxedcone");
        continue;
      }
      d.bake = {w[0], w[1], w[2]};
    } else if (dir.key == "bench") {
      bench_lines.push_back({v, dir.line});
    } else if (dir.key == "fit") {
      fit_lines.push_back({v, dir.line});
    } else {
      error(dir.line, "unknown directive @" + dir.key +
                          " (stage, family, order, title, doc, cost, failure, uses, functions, param, input, define, call, bake, bench, fit)");
    }
  }
  if (!stage_line) return std::nullopt;
  if (family != "parallax")
    error(family_line, "@family " + family + ": stage files declare parallax stages (the other families are built in)");
  if (d.title.empty()) error(stage_line, "@title is missing");
  if (d.cost.empty()) error(stage_line, "@cost is missing (fetches per pixel as a function of the parameters)");
  if (d.failure.empty()) error(stage_line, "@failure is missing (the known failure mode and its guard)");
  if (d.call.empty()) error(stage_line, "@call is missing (the expression that returns the hit uv and sets $hit_d)");

  // The full parameter list, as the registry will hold it; names must be unique.
  NodeType probe = node_type_from(d, user);
  std::set<std::string> names;
  for (const auto& p : probe.params)
    if (!names.insert(p.name).second) error(stage_line, "parameter " + p.name + " is declared twice (or clashes with a common parallax parameter)");
  if (d.bake.kind == "distance3d") {
    const ParamDesc* s = probe.param("slices");
    if (!s || s->kind != ParamKind::Int || s->live) error(stage_line, "a distance3d bake needs a structural int parameter `slices`");
  }

  // Files: the @uses in order, then this file. Their functions, and a check that every function they define
  // is declared (two nodes of one stage would otherwise define the same function twice).
  std::vector<std::pair<fs::path, int>> files;
  for (const auto& [name, line] : uses) {
    auto p = resolve_use(name, abs, user);
    if (!p)
      error(line, "@uses " + name + ": no such file" + std::string(user ? " beside the stage file or" : "") + " in " +
                      resource_dirs().shaders.string() + " (a relative path without '..', inside that folder)");
    else files.push_back({*p, line});
  }
  files.push_back({abs, 0});
  std::set<std::string> declared;
  std::vector<std::pair<std::string, std::string>> defined;  // name, where
  for (const auto& [p, line] : files) {
    std::string t;
    if (p != abs && !read_text(p, &t)) {
      error(line, "cannot read " + p.string());
      continue;
    }
    const std::string& body = p == abs ? text : t;
    StageHeader fh = p == abs ? h : read_header(body);
    for (const auto& f : fh.functions)
      if (declared.insert(f).second) d.functions.push_back(f);
    for (const auto& [f, fl] : defined_functions(body)) defined.push_back({f, p.string() + ":" + std::to_string(fl)});
    if (d.bake.kind == "distance3d" && body.find(d.bake.sampler_macro + "_PACKED") != std::string::npos) d.bake.reads_packed = true;
    d.files.push_back(include_name(p));
  }
  for (const auto& [f, where] : defined)
    if (!declared.count(f))
      error(0, "function " + f + " (" + where + ") is not listed in @functions of its file: list it, so that each node gets its own copy");
  std::set<std::string> defined_names;
  for (const auto& [f, where] : defined) defined_names.insert(f);
  for (const auto& f : h.functions)
    if (!defined_names.count(f)) error(stage_line, "@functions names " + f + ", which none of the stage's files defines");

  // Placeholders.
  auto known = [&](const std::string& name, std::string* v) {
    *v = "x";
    if (frame_placeholders().count(name)) return true;
    if ((name == "tiling" || name == "offset") && !d.bake.kind.empty()) return true;
    for (const char* pre : {"in.", "connected."})
      if (name.rfind(pre, 0) == 0) {
        std::string port = name.substr(std::string(pre).size());
        for (const auto& in : d.inputs)
          if (in.name == port) return true;
        return false;
      }
    return probe.param(name) != nullptr;
  };
  std::string scratch, bad;
  if (!d.call.empty() && !expand(d.call, known, &scratch, &bad))
    error(call_line, "@call: unknown placeholder $" + bad + " (frame: $uv $view $start $delta $dx $dy $hit_d" +
                         std::string(d.bake.kind.empty() ? "" : " $tiling $offset") + ", a parameter, $in.PORT, $connected.PORT)");
  for (size_t i = 0; i < d.defines.size(); ++i) {
    Define def = split_define(d.defines[i].second);
    if (!expand(def.tpl, known, &scratch, &bad)) error(define_lines[i].second, "@define " + d.defines[i].first + ": unknown placeholder $" + bad);
    if (!def.cond_param.empty() && !probe.param(def.cond_param))
      error(define_lines[i].second, "@define " + d.defines[i].first + ": condition on unknown parameter " + def.cond_param);
  }

  // Bench settings: NAME=VALUE for the stage's parameters.
  for (const auto& [v, line, is_fit] : [&] {
         std::vector<std::tuple<std::string, int, bool>> all;
         for (const auto& [v, l] : bench_lines) all.push_back({v, l, false});
         for (const auto& [v, l] : fit_lines) all.push_back({v, l, true});
         return all;
       }()) {
    BenchSetting s;
    const char* key = is_fit ? "@fit" : "@bench";
    for (const auto& w : words(v)) {
      if (!is_fit && (w == "quick" || w == "full")) {  // only in that sweep (no tag: both)
        s.quick = w == "quick";
        s.full = w == "full";
        continue;
      }
      size_t eq = w.find('=');
      const ParamDesc* p = eq == std::string::npos ? nullptr : probe.param(w.substr(0, eq));
      if (!p) {
        error(line, std::string(key) + ": \"" + w + "\" is not NAME=VALUE for a parameter of this stage");
        continue;
      }
      std::string val = w.substr(eq + 1);
      double x;
      if (p->kind == ParamKind::Enum) {
        if (std::find(p->choices.begin(), p->choices.end(), val) == p->choices.end()) error(line, std::string(key) + ": " + w + ": not a choice of " + p->name);
        s.params[p->name] = Value::e(val);
      } else if (p->kind == ParamKind::Bool) {
        s.params[p->name] = Value::b(val == "true" || val == "1");
      } else if (parse_num(val, &x) && x >= p->min && x <= p->max) {
        s.params[p->name] = p->kind == ParamKind::Int ? Value::i(int(x)) : Value::f(x);
      } else {
        error(line, std::string(key) + ": " + w + ": expected a number in [" + glsl_float(p->min) + ", " + glsl_float(p->max) + "]");
      }
    }
    (is_fit ? d.fit : d.bench).push_back(s);
  }
  if (diags->size() > errors_before) return std::nullopt;
  return d;
}

NodeType node_type_from(const StageDecl& d, bool user) {
  NodeType t;
  t.id = d.id;
  t.family = d.family;
  t.title = d.title;
  t.doc = d.doc;
  t.source = d.file;
  t.user = user;
  t.bake = d.bake.kind;
  t.bench = d.bench;
  t.fit = d.fit;
  auto port = [](const char* name, PortType type, bool required, const char* fallback, const char* doc) {
    return PortDesc{name, type, required, fallback, doc};
  };
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "entry uv"),
              port("view", PortType::Vec3, false, "@view_ts", "tangent-space view vector (toward the eye)")};
  for (const auto& in : d.inputs) t.inputs.push_back(in);
  t.outputs = {port("uv", PortType::Vec2, false, "", "displaced uv (the hit)"),
               port("depth", PortType::Float, false, "", "hit depth fraction d in [0,1] (0 = top surface)"),
               port("shadow", PortType::Float, false, "", "1 lit, 0 in shadow (self_shadow on; else 1)")};
  t.params = frame_params_before();
  for (const auto& p : d.params) t.params.push_back(p);
  for (const auto& p : frame_params_after()) t.params.push_back(p);
  t.needs = kNeedViewTS;
  t.cost = d.cost + "; + shadow_steps with self_shadow";
  t.failure_mode = d.failure;
  auto decl = std::make_shared<const StageDecl>(d);
  t.decl = decl;
  std::vector<std::string> frame_functions = frame_function_names();
  auto table = std::make_shared<const ParamTable>(ParamTable{t.params});
  t.emit = [decl, frame_functions, table](EmitContext& e) {
    emit_trace(e, {TraceBranch{decl.get(), table.get(), nullptr, ""}}, frame_functions, *table);
  };
  return t;
}

const ParamDesc* StageDecl::param(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

NodeType dispatch_node_type() {
  NodeType t;
  t.id = "dispatch";
  t.family = Family::Parallax;
  t.has_branches = true;
  t.title = "Per-pixel dispatch by view angle";
  t.doc = "Runs a cheap stage where the view is steep and a more accurate one where it grazes: its branches (written by "
          "relief fit, or by hand) each name a parallax stage, its settings and the largest view angle it serves. Only "
          "the branches listed generate code, and only their bakes run.";
  t.cost = "the cost of the branch the pixel's view angle selects (one branch per pixel), plus one compare per branch";
  t.failure_mode = "each branch's own; a threshold set where the cheaper branch is already off shows as a seam";
  auto port = [](const char* name, PortType type, bool required, const char* fallback, const char* doc) {
    return PortDesc{name, type, required, fallback, doc};
  };
  t.inputs = {port("field", PortType::HeightField, true, "", "height field"),
              port("uv", PortType::Vec2, false, "@uv", "entry uv"),
              port("view", PortType::Vec3, false, "@view_ts", "tangent-space view vector (toward the eye)")};
  t.outputs = {port("uv", PortType::Vec2, false, "", "displaced uv (the hit)"),
               port("depth", PortType::Float, false, "", "hit depth fraction d in [0,1] (0 = top surface)"),
               port("shadow", PortType::Float, false, "", "1 lit, 0 in shadow (self_shadow on; else 1)")};
  t.params = frame_params_before();
  for (const auto& p : frame_params_after()) t.params.push_back(p);
  t.needs = kNeedViewTS;
  auto common = std::make_shared<const ParamTable>(ParamTable{t.params});
  std::vector<std::string> frame_functions = frame_function_names();
  t.emit = [common, frame_functions](EmitContext& e) {
    const Registry& reg = Registry::instance();
    std::vector<ParamTable> tables;
    tables.reserve(e.branches().size());
    std::vector<TraceBranch> branches;
    for (size_t i = 0; i < e.branches().size(); ++i) {
      const Branch& b = e.branches()[i];
      const NodeType* bt = reg.find(b.method);
      if (!bt || !bt->decl) continue;  // validation reported it
      tables.push_back(ParamTable{bt->params});
      branches.push_back({bt->decl.get(), &tables.back(), &b, "_b" + std::to_string(i)});
    }
    if (!branches.empty()) emit_trace(e, branches, frame_functions, *common);
  };
  return t;
}

}  // namespace relief
