#include "core/stages/stage_decl.hpp"

#include "core/model/bake_kind.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <fstream>
#include <set>
#include <sstream>

#include "core/stages/loop_bounds.hpp"
#include "core/stages/normal_family.hpp"
#include "core/stages/parallax_family.hpp"
#include "core/stages/stage_text.hpp"
#include "core/util/hash.hpp"
#include "core/util/paths.hpp"

namespace relief {

namespace fs = std::filesystem;

using namespace stage_text;

namespace {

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

std::string declaration_of(const std::string& text) {
  std::string out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    bool top_level = !l.empty() && !std::isspace(static_cast<unsigned char>(l[0])) && l[0] != '/' && l[0] != '}';
    if (is_header_line(l) || top_level) out += l + "\n";
  }
  return out;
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

namespace {

// Reading one stage file: the declaration as it is filled in, what the directives left for the checks after them,
// and the problems, each at its line.
struct StageReader {
  fs::path abs;
  bool user = false;
  Diagnostics* diags = nullptr;
  StageHeader h;
  std::string text;
  StageDecl d;
  std::string family = "parallax";
  int stage_line = 0, family_line = 0, call_line = 0;
  std::vector<std::pair<std::string, int>> uses, bench_lines, fit_lines, define_lines;
  std::vector<int> input_lines;

  void error(int line, const std::string& msg) {
    Diagnostic e;
    e.code = "stage-file";
    e.file = abs.string();
    e.line = line;
    e.message = msg;
    diags->push_back(e);
  }
};

// A directive's words before " -- ", and the doc after it.
std::vector<std::string> spec_and_doc(const std::string& v, std::string* doc) {
  size_t dd = v.find(" -- ");
  *doc = dd == std::string::npos ? "" : trim(v.substr(dd + 4));
  return words(dd == std::string::npos ? v : v.substr(0, dd));
}

// NAME KIND ... [-- doc]
void read_param(StageReader& r, const std::string& v, int line) {
  StageDecl& d = r.d;
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  std::string doc;
  auto w = spec_and_doc(v, &doc);
  if (w.size() < 2) {
    error(line, "@param: expected NAME KIND ... (float|int NAME DEFAULT MIN MAX [structural], bool NAME DEFAULT, enum NAME a|b|c)");
    return;
  }
  ParamDesc p;
  p.name = w[0];
  p.doc = doc;
  if (!valid_glsl_name(p.name)) error(line, "@param " + p.name + ": not a valid name");
  const std::string& kind = w[1];
  if (kind == "float" || kind == "int") {
    double def, lo, hi;
    if (w.size() < 5 || !parse_num(w[2], &def) || !parse_num(w[3], &lo) || !parse_num(w[4], &hi)) {
      error(line, "@param " + p.name + ": expected " + kind + " DEFAULT MIN MAX [structural]");
      return;
    }
    p.kind = kind == "int" ? ParamKind::Int : ParamKind::Float;
    if (p.kind == ParamKind::Int && (def != std::floor(def) || lo != std::floor(lo) || hi != std::floor(hi)))
      error(line, "@param " + p.name + ": an int parameter takes whole numbers");
    if (!(lo <= def && def <= hi)) error(line, "@param " + p.name + ": default " + w[2] + " is outside [" + w[3] + ", " + w[4] + "]");
    if (p.kind == ParamKind::Int && (std::fabs(lo) > 1e9 || std::fabs(hi) > 1e9))
      error(line, "@param " + p.name + ": an int parameter's range stays within +-1e9");
    p.def = p.kind == ParamKind::Int ? Value::i(int(std::clamp(def, -1e9, 1e9))) : Value::f(def);
    p.min = lo;
    p.max = hi;
    p.live = true;
    for (size_t i = 5; i < w.size(); ++i) {
      double a = 0, b = 0;
      size_t colon = w[i].find(':');
      if (w[i] == "structural") p.live = false;
      else if (w[i] == "live") p.live = true;
      else if (w[i].rfind("literal_at=", 0) == 0) {
        if (parse_num(w[i].substr(11), &a) && lo <= a && a <= hi && (p.kind == ParamKind::Float || a == std::floor(a)))
          p.literal_at = a;
        else
          error(line, "@param " + p.name + ": \"" + w[i] + "\": the value compiled in must be a " +
                          (p.kind == ParamKind::Int ? "whole number" : "number") + " in [" + w[3] + ", " + w[4] + "]");
      }
      else if (w[i].rfind("soft=", 0) == 0 && colon != std::string::npos && parse_num(w[i].substr(5, colon - 5), &a) &&
               parse_num(w[i].substr(colon + 1), &b) && lo <= a && a < b && b <= hi) {
        p.soft_min = a;
        p.soft_max = b;
      } else {
        error(line, "@param " + p.name + ": unknown flag \"" + w[i] + "\" (live, structural, literal_at=V or soft=LO:HI inside the range)");
      }
    }
  } else if (kind == "bool") {
    p.kind = ParamKind::Bool;
    p.live = false;
    if (w.size() != 3 || (w[2] != "true" && w[2] != "false")) {
      error(line, "@param " + p.name + ": expected bool true|false");
      return;
    }
    p.def = Value::b(w[2] == "true");
  } else if (kind == "enum") {
    p.kind = ParamKind::Enum;
    p.live = false;
    if (w.size() != 3) {
      error(line, "@param " + p.name + ": expected enum CHOICE|CHOICE|... (the first is the default)");
      return;
    }
    std::string c;
    std::istringstream cs(w[2]);
    while (std::getline(cs, c, '|'))
      if (!c.empty()) p.choices.push_back(c);
    if (p.choices.empty()) {
      error(line, "@param " + p.name + ": an enum needs at least one choice");
      return;
    }
    p.def = Value::e(p.choices.front());
  } else {
    error(line, "@param " + p.name + ": unknown kind \"" + kind + "\" (float, int, bool or enum)");
    return;
  }
  d.params.push_back(p);
}

// NAME TYPE [required] [-- doc]
void read_input(StageReader& r, const std::string& v, int line) {
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  std::string doc;
  auto w = spec_and_doc(v, &doc);
  bool required = w.size() == 3 && w[2] == "required";
  auto type = w.size() == 2 || required ? port_type_from_string(w[1]) : std::nullopt;
  if (!type || (*type != PortType::Sampler2D && *type != PortType::HeightField && !is_value_type(*type))) {
    error(line, "@input: expected NAME TYPE [required] (TYPE sampler2D, heightfield, float, vec2, vec3 or vec4) [-- doc]");
    return;
  }
  if (!valid_glsl_name(w[0])) error(line, "@input " + w[0] + ": not a valid name");
  PortDesc port;
  port.name = w[0];
  port.type = *type;
  port.required = required;
  port.doc = doc;
  r.d.inputs.push_back(port);
  r.input_lines.push_back(line);
}

void read_define(StageReader& r, const std::string& v, int line) {
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  auto w = words(v);
  if (w.size() < 2 || !valid_glsl_name(w[0])) {
    error(line, "@define: expected MACRO TEMPLATE [if PARAM=VALUE]");
    return;
  }
  r.d.defines.push_back({w[0], trim(v.substr(v.find(w[0]) + w[0].size()))});
  r.define_lines.push_back({w[0], line});
}

void read_bake(StageReader& r, const std::string& v, int line) {
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  auto w = words(v);
  if (w.size() != 3 || !find_bake_kind(w[0])) {
    error(line, "@bake: expected KIND SAMPLER_MACRO WRAP_MACRO, KIND one of " + bake_kind_names());
    return;
  }
  r.d.bake = {w[0], w[1], w[2]};
}

// The directives of a stage file's header, in the order the format lists them (docs/STAGES.md): whether one may be
// given only once, and what reads it.
struct DirectiveRule {
  const char* key;
  bool once;
  void (*read)(StageReader&, const std::string& value, int line);
};
void append(std::string& field, const std::string& v) { field += (field.empty() ? "" : " ") + v; }
const std::vector<DirectiveRule>& directive_rules() {
  static const std::vector<DirectiveRule> kRules = {
      {"stage", true, [](StageReader& r, const std::string& v, int line) {
         r.stage_line = line;
         r.d.id = v;
         if (!valid_id(v)) r.error(line, "@stage \"" + v + "\": an id is lower-case letters, digits and '_', starting with a letter");
       }},
      {"family", true, [](StageReader& r, const std::string& v, int line) {
         r.family = v;
         r.family_line = line;
         if (auto f = family_from_string(v)) r.d.family = *f;  // check_family says which ones a file may declare
       }},
      {"order", true, [](StageReader& r, const std::string& v, int line) {
         double x;
         if (!parse_num(v, &x) || std::fabs(x) > 1e9) r.error(line, "@order \"" + v + "\": expected a number (within +-1e9)");
         else r.d.order = int(x);
       }},
      {"title", true, [](StageReader& r, const std::string& v, int) { r.d.title = v; }},
      {"doc", false, [](StageReader& r, const std::string& v, int) { append(r.d.doc, v); }},
      {"cost", false, [](StageReader& r, const std::string& v, int) { append(r.d.cost, v); }},
      {"failure", false, [](StageReader& r, const std::string& v, int) { append(r.d.failure, v); }},
      {"uses", false, [](StageReader& r, const std::string& v, int line) { r.uses.push_back({v, line}); }},
      {"functions", false, [](StageReader& r, const std::string& v, int line) {
         for (const auto& w : words(v))
           if (!valid_glsl_name(w)) r.error(line, "@functions: \"" + w + "\" is not a GLSL name");
       }},
      {"param", false, read_param},
      {"input", false, read_input},
      {"define", false, read_define},
      {"call", true, [](StageReader& r, const std::string& v, int line) {
         r.d.call = v;
         r.call_line = line;
         r.d.call_line = line;
       }},
      {"bake", true, read_bake},
      {"bench", false, [](StageReader& r, const std::string& v, int line) { r.bench_lines.push_back({v, line}); }},
      {"fit", false, [](StageReader& r, const std::string& v, int line) { r.fit_lines.push_back({v, line}); }},
  };
  return kRules;
}

void read_directives(StageReader& r) {
  std::map<std::string, int> seen_once;
  std::string all;
  for (const auto& rule : directive_rules()) all += std::string(all.empty() ? "" : ", ") + rule.key;
  for (const auto& dir : r.h.directives) {
    const DirectiveRule* rule = nullptr;
    for (const auto& x : directive_rules())
      if (dir.key == x.key) rule = &x;
    if (!rule) {
      r.error(dir.line, "unknown directive @" + dir.key + " (" + all + ")");
      continue;
    }
    if (rule->once) {
      if (seen_once.count(dir.key)) {
        r.error(dir.line, "@" + dir.key + " given twice (first at line " + std::to_string(seen_once[dir.key]) + ")");
        continue;
      }
      seen_once[dir.key] = dir.line;
    }
    rule->read(r, dir.value, dir.line);
  }
}

// The families a stage file may declare, and what each allows besides the common directives.
void check_family(StageReader& r) {
  StageDecl& d = r.d;
  auto family = family_from_string(r.family);
  if (!family || (*family != Family::Parallax && *family != Family::Normal)) {
    r.error(r.family_line, "@family " + r.family + ": stage files declare parallax or normal stages (the other families are built in)");
    return;
  }
  d.family = *family;
  int height_inputs = 0;
  for (size_t i = 0; i < d.inputs.size(); ++i) {
    const PortDesc& in = d.inputs[i];
    int line = i < r.input_lines.size() ? r.input_lines[i] : r.stage_line;
    if (d.family == Family::Parallax && (in.type == PortType::HeightField || in.required))
      r.error(line, "@input " + in.name + ": a parallax stage's extra inputs are optional values or textures (the height field is the family's `field`)");
    if (d.family == Family::Normal && in.type == PortType::HeightField && !in.required)
      r.error(line, "@input " + in.name + ": a height-field input is required (the stage reads it; say `required`)");
    if (in.type == PortType::HeightField && ++height_inputs > 1)
      r.error(line, "@input " + in.name + ": a normal stage takes at most one height field");
    if (in.name == "uv" || (d.family == Family::Parallax && (in.name == "field" || in.name == "view")))
      r.error(line, "@input " + in.name + ": the family has a port of that name already");
  }
  if (d.family == Family::Normal) {
    if (!d.bake.kind.empty()) r.error(r.stage_line, "@bake: a normal stage samples what its inputs give it (bakes are for parallax stages)");
    if (!r.bench_lines.empty() || !r.fit_lines.empty())
      r.error((r.bench_lines.empty() ? r.fit_lines : r.bench_lines).front().second,
              "@bench and @fit sweep parallax stages (the bench and the fit measure displacement)");
  }
}

// What every stage file must declare, and the full parameter list as the registry will hold it.
void check_declaration(StageReader& r, const NodeType& probe) {
  const StageDecl& d = r.d;
  int stage_line = r.stage_line;
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  check_family(r);
  if (d.title.empty()) error(stage_line, "@title is missing");
  if (d.cost.empty()) error(stage_line, "@cost is missing (fetches per pixel as a function of the parameters)");
  if (d.failure.empty()) error(stage_line, "@failure is missing (the known failure mode and its guard)");
  if (d.call.empty())
    error(stage_line, d.family == Family::Normal ? "@call is missing (the expression that returns the world-space normal)"
                                                 : "@call is missing (the expression that returns the hit uv and sets $hit_d)");
  // Names must be unique.
  std::set<std::string> names;
  for (const auto& p : probe.params)
    if (!names.insert(p.name).second) error(stage_line, "parameter " + p.name + " is declared twice (or clashes with a parameter of the " + r.family + " family)");
  if (const BakeKind* bk = find_bake_kind(d.bake.kind); bk && bk->volume) {
    const ParamDesc* s = probe.param("slices");
    if (!s || s->kind != ParamKind::Int || s->live)
      error(stage_line, std::string("a ") + bk->name + " bake needs a structural int parameter `slices`");
  }
}

// A user stage's loops (its own file and the @uses files beside it; shaders/ files are Relief's): each bounded by
// a constant or a parameter's declared range (core/stages/loop_bounds.hpp). A problem in a @uses file names that file.
void check_loops(StageReader& r, const std::vector<std::pair<fs::path, int>>& files) {
  if (!r.user) return;
  const fs::path shaders = fs::weakly_canonical(resource_dirs().shaders);
  auto inside_shaders = [&](const fs::path& p) {
    auto rel = p.lexically_relative(shaders);
    return !rel.empty() && *rel.begin() != "..";
  };
  stage_loops::Names names;
  std::error_code ec;
  for (auto it = fs::directory_iterator(shaders / "common", ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::string t;
    if (it->path().extension() == ".glsl" && read_text(it->path(), &t)) stage_loops::collect_constants(t, &names.constants);
  }
  std::vector<std::pair<fs::path, std::string>> texts;
  for (const auto& [p, line] : files) {
    std::string t;
    if (p == r.abs) t = r.text;
    else if (!read_text(p, &t)) continue;
    stage_loops::collect_constants(t, &names.constants);
    if (p == r.abs || !inside_shaders(p)) texts.push_back({p, t});
  }
  for (const auto& [macro, value] : r.d.defines) {
    std::string tpl = trim(split_define(value).tpl);
    const ParamDesc* pd = tpl.size() > 1 && tpl[0] == '$' ? r.d.param(tpl.substr(1)) : nullptr;
    if (pd && pd->kind == ParamKind::Int) names.params[macro] = {long(pd->min), long(pd->max)};
  }
  for (const auto& [p, t] : texts) {
    std::vector<std::string> used;
    for (const auto& pr : stage_loops::check(t, names, &used)) {
      Diagnostic e;
      e.code = "stage-file";
      e.file = p.string();
      e.line = pr.line;
      e.message = pr.message;
      r.diags->push_back(e);
    }
    for (const auto& m : used) r.d.loop_bounds[m] = names.params[m];
  }
}

void read_files(StageReader& r) {
  StageDecl& d = r.d;
  const fs::path& abs = r.abs;
  const std::string& text = r.text;
  const StageHeader& h = r.h;
  int stage_line = r.stage_line;
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  // Files: the @uses in order, then this file. Their functions, and a check that every function they define
  // is declared (two nodes of one stage would otherwise define the same function twice).
  std::vector<std::pair<fs::path, int>> files;
  for (const auto& [name, line] : r.uses) {
    auto p = resolve_use(name, abs, r.user);
    if (!p)
      error(line, "@uses " + name + ": no such file" + std::string(r.user ? " beside the stage file or" : "") + " in " +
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
    const BakeKind* bk = find_bake_kind(d.bake.kind);
    if (bk && bk->volume && body.find(d.bake.sampler_macro + "_PACKED") != std::string::npos) d.bake.reads_packed = true;
    d.files.push_back(include_name(p));
  }
  check_loops(r, files);
  for (const auto& [f, where] : defined)
    if (!declared.count(f))
      error(0, "function " + f + " (" + where + ") is not listed in @functions of its file: list it, so that each node gets its own copy");
  std::set<std::string> defined_names;
  for (const auto& [f, where] : defined) defined_names.insert(f);
  for (const auto& f : h.functions)
    if (!defined_names.count(f)) error(stage_line, "@functions names " + f + ", which none of the stage's files defines");

}

void check_placeholders(StageReader& r, const NodeType& probe) {
  const StageDecl& d = r.d;
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  const auto& define_lines = r.define_lines;
  int call_line = r.call_line;
  bool normal = d.family == Family::Normal;
  bool has_field = false;
  for (const auto& in : d.inputs) has_field |= in.type == PortType::HeightField;
  std::string why;  // what is wrong with a comparison placeholder
  auto plain = [&](const std::string& name, std::string* v) {
    *v = "x";
    if (normal ? normal_placeholders().count(name) && (name != "depth" || has_field) : parallax_placeholders().count(name) > 0)
      return true;
    if (!normal && (name == "tiling" || name == "offset") && !d.bake.kind.empty()) return true;
    for (const char* pre : {"in.", "connected."})
      if (name.rfind(pre, 0) == 0) {
        std::string port = name.substr(std::string(pre).size());
        for (const auto& in : d.inputs)
          if (in.name == port) return true;
        return false;
      }
    return probe.param(name) != nullptr;
  };
  // $PARAM==VALUE: an enum's choice or a bool's true/false is checked here; anything else is compared in GLSL.
  auto known = [&](const std::string& name, std::string* v) {
    std::string param, value;
    if (split_comparison(name, &param, &value)) {
      const ParamDesc* p = probe.param(param);
      if (p && (p->kind == ParamKind::Enum || p->kind == ParamKind::Bool)) {
        bool ok = p->kind == ParamKind::Bool ? value == "true" || value == "false"
                                             : std::find(p->choices.begin(), p->choices.end(), value) != p->choices.end();
        if (!ok) why = " (" + value + " is not a value of " + param + ")";
        *v = "x";
        return ok;
      }
      return plain(param, v);
    }
    return plain(name, v);
  };
  std::string frame = normal ? std::string("$uv $tbn $geometric_normal $normal_matrix") + (has_field ? " $depth" : "")
                             : "$uv $view $start $delta $dx $dy $hit_d" + std::string(d.bake.kind.empty() ? "" : " $tiling $offset");
  std::string scratch, bad;
  if (!d.call.empty() && !expand(d.call, known, &scratch, &bad))
    error(call_line, "@call: unknown placeholder $" + bad + why + " (frame: " + frame +
                         ", a parameter, $in.PORT, $connected.PORT, $PARAM==VALUE)");
  for (size_t i = 0; i < d.defines.size(); ++i) {
    Define def = split_define(d.defines[i].second);
    why.clear();
    if (!expand(def.tpl, known, &scratch, &bad)) error(define_lines[i].second, "@define " + d.defines[i].first + ": unknown placeholder $" + bad + why);
    if (!def.cond_param.empty() && !probe.param(def.cond_param))
      error(define_lines[i].second, "@define " + d.defines[i].first + ": condition on unknown parameter " + def.cond_param);
  }
}

// Bench and fit settings: NAME=VALUE for the stage's parameters.
void read_settings(StageReader& r, const NodeType& probe) {
  StageDecl& d = r.d;
  auto error = [&](int l, const std::string& m) { r.error(l, m); };
  const auto& bench_lines = r.bench_lines;
  const auto& fit_lines = r.fit_lines;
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
      if (!is_fit && w == "sweep") {  // also in the map-size sweep
        s.sweep = true;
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
}

}  // namespace

std::optional<StageDecl> load_stage_file(const fs::path& file, bool user, Diagnostics* diags) {
  std::error_code ec;
  StageReader r;
  r.abs = fs::weakly_canonical(fs::absolute(file, ec), ec);
  r.user = user;
  r.diags = diags;
  size_t errors_before = diags->size();
  if (!read_text(r.abs, &r.text)) {
    r.error(0, "cannot read the stage file");
    return std::nullopt;
  }
  r.h = read_header(r.text);
  if (!r.h.is_stage()) return std::nullopt;
  r.d.file = r.abs;
  r.d.hash = content_hash(r.text);
  read_directives(r);
  if (!r.stage_line) return std::nullopt;
  NodeType probe = node_type_from(r.d, user);
  check_declaration(r, probe);
  read_files(r);
  check_placeholders(r, probe);
  read_settings(r, probe);
  if (diags->size() > errors_before) return std::nullopt;
  return r.d;
}

NodeType declared_node_type(const StageDecl& d, bool user) {
  NodeType t;
  t.id = d.id;
  t.family = d.family;
  t.title = d.title;
  t.doc = d.doc;
  t.cost = d.cost;
  t.failure_mode = d.failure;
  t.source = d.file;
  t.source_hash = d.hash;
  t.user = user;
  t.decl = std::make_shared<const StageDecl>(d);
  return t;
}

NodeType node_type_from(const StageDecl& d, bool user) {
  return d.family == Family::Normal ? normal_node_type(d, user) : parallax_node_type(d, user);
}

const ParamDesc* StageDecl::param(const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return &p;
  return nullptr;
}

}  // namespace relief
