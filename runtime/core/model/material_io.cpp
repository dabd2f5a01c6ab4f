#include "core/model/material_io.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>

#include <cmath>
#include <set>
#include <nlohmann/json.hpp>

#include "core/util/atomic_file.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"
#include "relief_embedded_default.hpp"

namespace relief {

using json = nlohmann::ordered_json;

namespace {

struct Reader {
  std::string file;
  Diagnostics* out;
  void error(const std::string& field, const std::string& msg, int node = -1, const std::string& type = {}) {
    Diagnostic d;
    d.code = "bad-file";
    d.file = file;
    d.node = node;
    d.node_type = type;
    d.field = field;
    d.message = msg;
    out->push_back(std::move(d));
  }
};

std::string json_kind(const json& j) {
  return std::string(j.type_name());
}

// Reads a parameter value from JSON, guided by the registry's kind when the node type is known.
std::optional<Value> read_value(const json& j, const ParamDesc* desc, std::string* why) {
  auto numbers = [&](int n, ParamKind kind) -> std::optional<Value> {
    if (!j.is_array() || static_cast<int>(j.size()) != n) {
      *why = "expected an array of " + std::to_string(n) + " numbers, got " + json_kind(j);
      return std::nullopt;
    }
    Value v;
    v.kind = kind;
    for (int i = 0; i < n; ++i) {
      if (!j[i].is_number()) {
        *why = "expected a number at index " + std::to_string(i) + ", got " + json_kind(j[i]);
        return std::nullopt;
      }
      v.num[i] = j[i].get<double>();
    }
    return v;
  };
  if (!desc) {  // unknown node type: keep what is there, validation reports the type
    if (j.is_boolean()) return Value::b(j.get<bool>());
    if (j.is_number_integer()) return Value::i(j.get<int>());
    if (j.is_number()) return Value::f(j.get<double>());
    if (j.is_string()) return Value::e(j.get<std::string>());
    if (j.is_array() && j.size() >= 2 && j.size() <= 4)
      return numbers(static_cast<int>(j.size()), ParamKind(int(ParamKind::Vec2) + int(j.size()) - 2));
    *why = "unsupported value of type " + json_kind(j);
    return std::nullopt;
  }
  switch (desc->kind) {
    case ParamKind::Float:
      if (!j.is_number()) break;
      return Value::f(j.get<double>());
    case ParamKind::Int:
      if (!j.is_number()) break;
      {
        double x = j.get<double>();
        if (!std::isfinite(x) || x != std::floor(x) || std::fabs(x) > 1e9) {
          *why = "expected a whole number";
          return std::nullopt;
        }
        return Value::i(static_cast<int>(x));
      }
    case ParamKind::Bool:
      if (!j.is_boolean()) break;
      return Value::b(j.get<bool>());
    case ParamKind::Vec2: return numbers(2, desc->kind);
    case ParamKind::Vec3: return numbers(3, desc->kind);
    case ParamKind::Vec4: return numbers(4, desc->kind);
    case ParamKind::Enum:
      if (!j.is_string()) break;
      return Value::e(j.get<std::string>());
    case ParamKind::Texture:
      if (!j.is_string()) break;
      return Value::tex(j.get<std::string>());
  }
  *why = "expected " + std::string(to_string(desc->kind)) + ", got " + json_kind(j);
  return std::nullopt;
}

json write_value(const Value& v) {
  switch (v.kind) {
    case ParamKind::Float: return v.num[0];
    case ParamKind::Int: return static_cast<long long>(std::llround(v.num[0]));
    case ParamKind::Bool: return v.num[0] != 0.0;
    case ParamKind::Vec2: case ParamKind::Vec3: case ParamKind::Vec4: {
      json a = json::array();
      for (int i = 0; i < component_count(v.kind); ++i) a.push_back(v.num[i]);
      return a;
    }
    case ParamKind::Enum: case ParamKind::Texture: return v.str;
  }
  return nullptr;
}

// Format 1 (the draft layout) wrote links as [from_node, "from_port", to_node, "to_port"] and node
// positions as {"x": .., "y": ..}. Upgrading rewrites them in place to the format 2 shapes.
void upgrade_1_to_2(json& doc) {
  if (doc.contains("links") && doc["links"].is_array()) {
    for (auto& l : doc["links"]) {
      if (l.is_array() && l.size() == 4)
        l = json{{"from", json::array({l[0], l[1]})}, {"to", json::array({l[2], l[3]})}};
    }
  }
  if (doc.contains("nodes") && doc["nodes"].is_array()) {
    for (auto& n : doc["nodes"]) {
      if (n.is_object() && n.contains("position") && n["position"].is_object()) {
        const json& p = n["position"];
        json pos = json::array({p.value("x", 0.0), p.value("y", 0.0)});
        json upgraded = json::object();
        for (auto it = n.begin(); it != n.end(); ++it) {
          if (it.key() == "position") upgraded["pos"] = pos;
          else upgraded[it.key()] = it.value();
        }
        n = upgraded;
      }
    }
  }
  doc["format"] = 2;
}

// A dispatch node's "branches": [{"min_texels": T, "max_angle": DEG, "method": ID, "params": {...}}, ..., {"method": ID}].
// Shapes are checked here; what the values mean (known stages, ranges, order) is validation's.
void read_branches(const json& j, const std::string& where, Node& n, Reader& r) {
  if (!j.is_array()) {
    r.error(where, "expected an array of branches, got " + json_kind(j), n.id, n.type);
    return;
  }
  const Registry& reg = Registry::instance();
  for (size_t i = 0; i < j.size(); ++i) {
    std::string w = where + "[" + std::to_string(i) + "]";
    const json& jb = j[i];
    if (!jb.is_object()) {
      r.error(w, "expected an object, got " + json_kind(jb), n.id, n.type);
      continue;
    }
    Branch b;
    bool ok = true;
    for (auto it = jb.begin(); it != jb.end(); ++it) {
      const std::string& k = it.key();
      if (k == "max_angle") {
        if (it->is_number()) b.max_angle = it->get<double>();
        else r.error(w + ".max_angle", "expected a number of degrees, got " + json_kind(*it), n.id, n.type), ok = false;
      } else if (k == "min_texels") {
        if (it->is_number()) b.min_texels = it->get<double>();
        else r.error(w + ".min_texels", "expected a number of texels per pixel, got " + json_kind(*it), n.id, n.type), ok = false;
      } else if (k == "method") {
        if (it->is_string()) b.method = it->get<std::string>();
        else r.error(w + ".method", "expected a stage id, got " + json_kind(*it), n.id, n.type), ok = false;
      } else if (k == "params") {
        if (!it->is_object()) {
          r.error(w + ".params", "expected an object, got " + json_kind(*it), n.id, n.type);
          ok = false;
          continue;
        }
        const NodeType* bt = reg.find(b.method.empty() && jb.contains("method") && jb["method"].is_string()
                                          ? jb["method"].get<std::string>() : b.method);
        for (auto p = it->begin(); p != it->end(); ++p) {
          const ParamDesc* desc = bt ? bt->param(p.key()) : nullptr;
          std::string why;
          auto v = read_value(*p, desc, &why);
          if (!v) r.error(w + ".params." + p.key(), "parameter \"" + p.key() + "\": " + why, n.id, n.type), ok = false;
          else b.params[p.key()] = *v;
        }
      } else {
        r.error(w + "." + k, "unknown field \"" + k + "\" (a branch has min_texels, max_angle, method and params)", n.id, n.type);
        ok = false;
      }
    }
    if (!jb.contains("method")) {
      r.error(w + ".method", "missing: which parallax stage this branch runs", n.id, n.type);
      ok = false;
    }
    if (ok) n.branches.push_back(std::move(b));
  }
}

std::optional<Endpoint> read_endpoint(const json& j) {
  if (!j.is_array() || j.size() != 2 || !j[0].is_number_integer() || !j[1].is_string()) return std::nullopt;
  return Endpoint{j[0].get<int>(), j[1].get<std::string>()};
}

}  // namespace

namespace {
bool g_trust_paths = false;

// The deepest nesting of arrays and objects in JSON text (strings skipped), without parsing it: the parser
// recurses, so depth is checked first.
int json_depth(const std::string& text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if (c == ']' || c == '}') --depth;
  }
  return deepest;
}
}  // namespace

namespace {
std::optional<std::filesystem::path> g_library_root;

bool within(const std::filesystem::path& p, const std::filesystem::path& root) {
  auto rel = p.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}
}  // namespace

void set_library_root(const std::filesystem::path& root) {
  if (root.empty()) return g_library_root.reset();
  std::error_code ec;
  g_library_root = std::filesystem::weakly_canonical(std::filesystem::absolute(root, ec), ec);
}

std::optional<std::filesystem::path> library_root_option() { return g_library_root; }

std::filesystem::path library_root(const std::filesystem::path& material_dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(fs::absolute(material_dir, ec), ec);
  if (g_library_root && within(dir, *g_library_root)) return *g_library_root;
  // Never above the user's home folder or at the filesystem root, and never a folder others may write into (a
  // marker planted in /tmp by another user widens nothing).
  fs::path home;
  if (const char* h = std::getenv("HOME"); h && *h) home = fs::weakly_canonical(h, ec);
  auto usable = [&](const fs::path& p) {
    struct stat st {};
    if (p == p.root_path() || (!home.empty() && p == home) || ::stat(p.c_str(), &st) != 0) return false;
    return (st.st_mode & S_IWOTH) == 0 && st.st_uid == ::geteuid();
  };
  fs::path p = dir;
  for (int i = 0; i < 32 && !p.empty() && usable(p); ++i) {
    if (fs::is_regular_file(p / kLibraryMarker, ec)) return p;
    if (p.parent_path() == p || (!home.empty() && p.parent_path() == home)) break;
    p = p.parent_path();
  }
  // The usual layout: materials/ beside textures/ (both there; the parent neither / nor the home folder).
  if (dir.filename() == "materials" && usable(dir.parent_path()) && fs::is_directory(dir.parent_path() / "textures", ec))
    return dir.parent_path();
  return dir;
}

void set_trust_texture_paths(bool trust) { g_trust_paths = trust; }
bool trust_texture_paths() { return g_trust_paths; }

// One entry of "nodes": its id, type, label, position, parameters (each checked against the type's) and branches.
static std::optional<Node> read_node(const json& jn, const std::string& where, Reader& r) {
  const Registry& reg = Registry::instance();
  if (!jn.is_object()) {
    r.error(where, "expected an object, got " + json_kind(jn));
    return std::nullopt;
  }
  Node n;
  if (!jn.contains("id") || !jn["id"].is_number_integer()) {
    r.error(where + ".id", "missing or non-integer node id");
    return std::nullopt;
  }
  long long id = jn["id"].get<long long>();
  if (id < 1 || id > 1000000000) {
    r.error(where + ".id", "node id " + std::to_string(id) + " out of range [1, 1000000000]");
    return std::nullopt;
  }
  n.id = static_cast<int>(id);
  if (!jn.contains("type") || !jn["type"].is_string()) {
    r.error(where + ".type", "missing or non-string node type", n.id);
    return std::nullopt;
  }
  n.type = jn["type"].get<std::string>();
  for (auto it = jn.begin(); it != jn.end(); ++it) {
    const std::string& k = it.key();
    if (k == "id" || k == "type") continue;
    if (k == "label") {
      if (it->is_string()) n.label = it->get<std::string>();
      else r.error(where + ".label", "expected a string, got " + json_kind(*it), n.id, n.type);
    } else if (k == "pos") {
      if (it->is_array() && it->size() == 2 && (*it)[0].is_number() && (*it)[1].is_number()) {
        n.x = (*it)[0].get<double>();
        n.y = (*it)[1].get<double>();
      } else {
        r.error(where + ".pos", "expected [x, y], got " + it->dump(), n.id, n.type);
      }
    } else if (k == "params") {
      if (!it->is_object()) {
        r.error(where + ".params", "expected an object, got " + json_kind(*it), n.id, n.type);
        continue;
      }
      const NodeType* type = reg.find(n.type);
      for (auto p = it->begin(); p != it->end(); ++p) {
        const ParamDesc* desc = type ? type->param(p.key()) : nullptr;
        if (type && !desc) {
          std::vector<std::string> names;
          for (const auto& d : type->params) names.push_back(d.name);
          r.error(where + ".params." + p.key(),
                  "node type \"" + n.type + "\" has no parameter \"" + p.key() + "\"" + did_you_mean(p.key(), names), n.id,
                  n.type);
          continue;
        }
        std::string why;
        auto v = read_value(*p, desc, &why);
        if (!v) r.error(where + ".params." + p.key(), "parameter \"" + p.key() + "\": " + why, n.id, n.type);
        else n.params[p.key()] = *v;
      }
    } else if (k == "branches") {
      read_branches(*it, where + ".branches", n, r);
    } else {
      r.error(where + "." + k, "unknown field \"" + k + "\"", n.id, n.type);
    }
  }
  return n;
}

namespace {
// "stages": {"TYPE": {"file": "...", "hash": "fnv1a64:..."}}: the user stage files the material was saved with.
void read_stage_records(const json& js, Graph* g, Reader& r) {
  if (!js.is_object()) {
    r.error("stages", "expected an object of stage types, got " + json_kind(js));
    return;
  }
  for (auto it = js.begin(); it != js.end(); ++it) {
    const json& v = it.value();
    if (!v.is_object() || !v.contains("file") || !v["file"].is_string() || !v.contains("hash") || !v["hash"].is_string() || v.size() != 2) {
      r.error("stages." + it.key(), "expected {\"file\": \"...\", \"hash\": \"...\"}, got " + v.dump());
      continue;
    }
    g->stages[it.key()] = {v["file"].get<std::string>(), v["hash"].get<std::string>()};
  }
}
}  // namespace

LoadResult parse_material(const std::string& text, const std::string& file_label,
                          const std::filesystem::path& base_dir) {
  LoadResult result;
  Reader r{file_label, &result.diagnostics};
  if (text.size() > kMaxMaterialBytes) {
    r.error("", "the file is " + std::to_string(text.size()) + " bytes; materials are limited to " +
                    std::to_string(kMaxMaterialBytes) + " bytes");
    return result;
  }
  if (int depth = json_depth(text); depth > kMaxJsonDepth) {
    r.error("", "JSON nested " + std::to_string(depth) + " levels deep; materials are limited to " +
                    std::to_string(kMaxJsonDepth));
    return result;
  }
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {  // syntax errors, and numbers too large for a double (1e999)
    r.error("", std::string("malformed JSON: ") + e.what());
    return result;
  }
  if (!doc.is_object()) {
    r.error("", "expected a JSON object at the top level, got " + json_kind(doc));
    return result;
  }
  if (!doc.contains("format") || !doc["format"].is_number_integer()) {
    r.error("format", "missing or non-integer \"format\" version (this build writes " +
                          std::to_string(kMaterialFormat) + ")");
    return result;
  }
  int format = doc["format"].get<int>();
  if (format > kMaterialFormat) {
    r.error("format", "format " + std::to_string(format) + " is newer than this build of Relief supports (" +
                          std::to_string(kMaterialFormat) + "); update Relief to open it");
    return result;
  }
  if (format < 1) {
    r.error("format", "format " + std::to_string(format) + " is not a Relief material format");
    return result;
  }
  if (format == 1) upgrade_1_to_2(doc);

  static const char* kTopFields[] = {"format", "name", "nodes", "links", "stages"};
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    bool known = false;
    for (const char* f : kTopFields) known |= it.key() == f;
    if (!known) r.error(it.key(), "unknown field \"" + it.key() + "\"");
  }

  Graph g;
  g.base_dir = base_dir;
  if (doc.contains("name")) {
    if (doc["name"].is_string()) g.name = doc["name"].get<std::string>();
    else r.error("name", "expected a string, got " + json_kind(doc["name"]));
  }
  if (!doc.contains("nodes") || !doc["nodes"].is_array()) {
    r.error("nodes", "missing \"nodes\" array");
    return result;
  }
  if (doc["nodes"].size() > kMaxNodes) {
    r.error("nodes", std::to_string(doc["nodes"].size()) + " nodes; materials are limited to " + std::to_string(kMaxNodes));
    return result;
  }
  if (doc.contains("links") && doc["links"].is_array() && doc["links"].size() > kMaxLinks) {
    r.error("links", std::to_string(doc["links"].size()) + " links; materials are limited to " + std::to_string(kMaxLinks));
    return result;
  }
  size_t index = 0;
  for (const json& jn : doc["nodes"]) {
    if (auto n = read_node(jn, "nodes[" + std::to_string(index++) + "]", r)) g.nodes.push_back(std::move(*n));
  }
  if (doc.contains("links")) {
    if (!doc["links"].is_array()) {
      r.error("links", "expected an array, got " + json_kind(doc["links"]));
    } else {
      index = 0;
      for (const json& jl : doc["links"]) {
        std::string where = "links[" + std::to_string(index++) + "]";
        std::optional<Endpoint> from, to;
        if (jl.is_object() && jl.size() == 2 && jl.contains("from") && jl.contains("to")) {
          from = read_endpoint(jl["from"]);
          to = read_endpoint(jl["to"]);
        }
        if (!from || !to) {
          r.error(where, "expected {\"from\": [node, \"port\"], \"to\": [node, \"port\"]}, got " + jl.dump());
          continue;
        }
        g.links.push_back({*from, *to});
      }
    }
  }
  if (doc.contains("stages")) read_stage_records(doc["stages"], &g, r);
  result.graph = std::move(g);
  return result;
}

LoadResult load_material(const std::filesystem::path& path) {
  auto refuse = [&](const char* code, const std::string& message) {
    LoadResult r;
    Diagnostic d;
    d.code = code;
    d.file = path.string();
    d.message = message;
    r.diagnostics.push_back(d);
    return r;
  };
  std::string text, error;
  std::error_code ec;
  if (auto size = std::filesystem::file_size(path, ec); !ec && size > kMaxMaterialBytes)
    return refuse("too-large", "the file is " + std::to_string(size) + " bytes; materials are limited to " +
                                   std::to_string(kMaxMaterialBytes) + " bytes");
  if (std::filesystem::exists(path, ec) && !std::filesystem::is_regular_file(path, ec))
    return refuse("bad-file", "not a regular file (a folder?)");
  if (!read_file(path, &text, &error)) return refuse("bad-file", "cannot read the material file");
  std::filesystem::path base = path.parent_path();
  if (base.empty()) base = ".";
  base = std::filesystem::absolute(base).lexically_normal();
  // User stages in a `stages/` folder beside the material join the registry before the graph is read.
  Diagnostics stage_problems = Registry::use_stages_beside(path);
  LoadResult r = parse_material(text, path.string(), base);
  for (auto& d : stage_problems) {
    d.severity = Diagnostic::Severity::Warning;  // the material may not use the broken stage
    r.diagnostics.insert(r.diagnostics.begin(), d);
  }
  if (r.graph && !g_trust_paths) r.graph->texture_root = library_root(base);
  return r;
}

LoadResult load_default_material() {
  std::filesystem::path base = resource_dirs().assets / "materials";
  return parse_material(kEmbeddedDefaultMaterial, "<embedded default>", base);
}

std::string serialize_material(const Graph& g) {
  json doc = json::object();
  doc["format"] = kMaterialFormat;
  if (!g.name.empty()) doc["name"] = g.name;
  json nodes = json::array();
  const Registry& reg = Registry::instance();
  for (const Node& n : g.nodes) {
    json jn = json::object();
    jn["id"] = n.id;
    jn["type"] = n.type;
    if (!n.label.empty()) jn["label"] = n.label;
    jn["pos"] = json::array({n.x, n.y});
    if (!n.params.empty()) {
      json params = json::object();
      // Registry order first (stable and readable), then anything else in name order.
      const NodeType* t = reg.find(n.type);
      if (t)
        for (const ParamDesc& p : t->params) {
          auto it = n.params.find(p.name);
          if (it != n.params.end()) params[p.name] = write_value(it->second);
        }
      for (const auto& [name, v] : n.params)
        if (!t || !t->param(name)) params[name] = write_value(v);
      jn["params"] = params;
    }
    if (!n.branches.empty()) {
      json branches = json::array();
      for (const Branch& b : n.branches) {
        json jb = json::object();
        if (std::isfinite(b.min_texels)) jb["min_texels"] = b.min_texels;
        if (std::isfinite(b.max_angle)) jb["max_angle"] = b.max_angle;
        jb["method"] = b.method;
        const NodeType* bt = reg.find(b.method);
        json params = json::object();
        if (bt)
          for (const ParamDesc& p : bt->params)
            if (auto it = b.params.find(p.name); it != b.params.end()) params[p.name] = write_value(it->second);
        for (const auto& [name, v] : b.params)
          if (!bt || !bt->param(name)) params[name] = write_value(v);
        if (!params.empty()) jb["params"] = params;
        branches.push_back(jb);
      }
      jn["branches"] = branches;
    }
    nodes.push_back(jn);
  }
  doc["nodes"] = nodes;
  json links = json::array();
  for (const Link& l : g.links)
    links.push_back(json{{"from", json::array({l.from.node, l.from.port})}, {"to", json::array({l.to.node, l.to.port})}});
  doc["links"] = links;
  // The user stage files its nodes use (a dispatch's branches too), as loaded now; a type no stage file declares
  // keeps what the material recorded for it.
  std::set<std::string> used;
  for (const Node& n : g.nodes) {
    used.insert(n.type);
    for (const Branch& b : n.branches) used.insert(b.method);
  }
  json stages = json::object();
  for (const auto& type : used) {
    const NodeType* t = reg.find(type);
    if (t && t->user && !t->source_hash.empty()) {
      std::filesystem::path rel = g.base_dir.empty() ? std::filesystem::path() : t->source.lexically_relative(g.base_dir);
      bool inside = !rel.empty() && *rel.begin() != "..";
      stages[type] = json{{"file", inside ? rel.generic_string() : t->source.generic_string()}, {"hash", t->source_hash}};
    } else if (auto it = g.stages.find(type); !t && it != g.stages.end()) {
      stages[type] = json{{"file", it->second.file}, {"hash", it->second.hash}};
    }
  }
  if (!stages.empty()) doc["stages"] = stages;
  return doc.dump(2) + "\n";
}

bool save_material(const Graph& g, const std::filesystem::path& path, std::string* error) {
  return write_file_atomic(path, serialize_material(g), error);
}

}  // namespace relief
