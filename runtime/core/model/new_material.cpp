#include "core/model/new_material.hpp"

#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/util/suggest.hpp"

namespace relief {

namespace fs = std::filesystem;

std::string default_new_method() {
  LoadResult def = load_default_material();
  if (def.graph)
    for (const Node& n : def.graph->nodes)
      if (const NodeType* t = Registry::instance().find(n.type); t && t->family == Family::Parallax && t->single_stage())
        return t->id;
  return "";
}

std::optional<Graph> new_material(const NewMaterialOptions& in, const fs::path& material_dir, std::string* error) {
  NewMaterialOptions o = in;
  if (o.method.empty()) o.method = default_new_method();
  // The stages a material made from a height map can use: one method that displaces by a height field (its
  // `field` input); vector displacement reads a vector map instead, which a height map cannot give.
  auto from_height = [](const NodeType& t) {
    const PortDesc* f = t.input("field");
    return t.single_stage() && f && f->type == PortType::HeightField;
  };
  const NodeType* stage = Registry::instance().find(o.method);
  if (!stage || !from_height(*stage)) {
    std::string list;
    std::vector<std::string> ids;
    for (const auto& t : Registry::instance().types())
      if (from_height(*t)) {
        list += (list.empty() ? "" : ", ") + t->id;
        ids.push_back(t->id);
      }
    std::string what = !stage                  ? "not a displacement stage" + did_you_mean(o.method, ids)
                       : stage->single_stage() ? "displaces by a vector map, not a height field: build it in the editor"
                                               : "not a single displacement stage";
    if (error) *error = "--method " + o.method + ": " + what + " (relief new takes one of: " + list + ")";
    return std::nullopt;
  }
  const ParamDesc* dp = stage->param("depth");
  if (dp && (!(o.depth >= dp->min) || !(o.depth <= dp->max))) {
    if (error) *error = "--depth " + glsl_float(o.depth) + ": outside [" + glsl_float(dp->min) + ", " + glsl_float(dp->max) + "]";
    return std::nullopt;
  }
  std::error_code ec;
  fs::path dir = fs::weakly_canonical(fs::absolute(material_dir, ec), ec);
  auto rel = [&](const fs::path& p) {
    fs::path a = fs::weakly_canonical(fs::absolute(p, ec), ec);
    fs::path r = a.lexically_relative(dir);
    return (r.empty() ? a : r).generic_string();
  };
  Graph g;
  g.name = o.name.empty() ? o.height.stem().string() : o.name;
  int next = 1;
  auto node = [&](const std::string& type, const std::string& label, double x, double y, std::map<std::string, Value> params = {}) {
    Node n;
    n.id = next++;
    n.type = type;
    n.label = label;
    n.x = x;
    n.y = y;
    n.params = std::move(params);
    g.nodes.push_back(n);
    return n.id;
  };
  auto link = [&](int a, const char* ap, int b, const char* bp) { g.links.push_back({{a, ap}, {b, bp}}); };
  // Laid out so that no link runs under a node it does not join (the editor's expect_links_clear checks it): the
  // height fetch sits below the displacing stage, so its links to the normal stage pass beneath it.
  int htex = node("texture", "height map", 40, 40, {{"file", Value::tex(rel(o.height))}});
  int h = node("height", "", 240, 160);
  int s = node(o.method, "", 440, 40, {{"depth", Value::f(o.depth)}});
  link(htex, "tex", h, "map");
  link(h, "field", s, "field");
  int shade = node("shade", "", 880, 40);
  int out = node("output", "", 1080, 40);
  link(shade, "color", out, "color");
  const Registry::GeneratedNormal ns = Registry::instance().generated_normal_stage(o.normal.has_value());
  if (!ns.type) {
    if (error) *error = o.normal ? "no normal stage reads a tangent-space normal map" : "no normal stage reads a height field";
    return std::nullopt;
  }
  int normal;
  if (o.normal) {
    int ntex = node("texture", "normal map", 40, 220, {{"file", Value::tex(rel(*o.normal))}});
    normal = node(ns.type->id, "", 640, 220);
    link(ntex, "tex", normal, ns.input.c_str());
  } else {
    std::map<std::string, Value> p;
    if (ns.type->param("depth")) p["depth"] = Value::f(o.depth);
    normal = node(ns.type->id, "", 640, 220, p);
    link(h, "field", normal, ns.input.c_str());
  }
  link(s, "uv", normal, "uv");
  link(normal, "normal", shade, "normal");
  if (o.albedo) {
    int atex = node("texture", "colour map", 40, 360, {{"file", Value::tex(rel(*o.albedo))}});
    int smp = node("sample", "", 640, 360);
    link(atex, "tex", smp, "map");
    link(s, "uv", smp, "uv");
    link(smp, "rgb", shade, "albedo");
  }
  if (stage->output("shadow") && stage->param("self_shadow")) link(s, "shadow", shade, "shadow");
  g.base_dir = dir;
  return g;
}

}  // namespace relief
