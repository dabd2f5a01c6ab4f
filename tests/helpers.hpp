// Helpers shared by the tests: building graphs in code, finding the source tree.
#pragma once
#include <cstdlib>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/model/graph.hpp"
#include "core/model/registry.hpp"
#include "core/truth/reference.hpp"

namespace relief::test {

// The sanitizer run (./quickstart.sh test, build-san) sets RELIEF_TEST_LIGHT: the heaviest GL sweeps then
// run a subset of their cases with the same assertions; the ordinary run covers them all.
inline bool light_run() {
  const char* e = std::getenv("RELIEF_TEST_LIGHT");
  return e && *e;
}

inline std::filesystem::path source_dir() { return std::filesystem::path(RELIEF_TEST_DIR).parent_path(); }
inline std::filesystem::path assets_dir() { return source_dir() / "assets"; }
inline std::filesystem::path texture(const std::string& name) { return assets_dir() / "textures" / name; }

struct Builder {
  Graph g;
  Builder() { g.base_dir = assets_dir() / "materials"; }
  int node(const std::string& type, std::map<std::string, Value> params = {}) {
    Node n;
    n.id = g.next_id();
    n.type = type;
    n.params = std::move(params);
    g.nodes.push_back(n);
    return n.id;
  }
  Builder& link(int from, const std::string& fp, int to, const std::string& tp) {
    g.links.push_back({{from, fp}, {to, tp}});
    return *this;
  }
};

// The stage families a material can combine: a parallax stage id ("" for none) and a normal stage.
enum class Normals { None, NormalMap, FromHeight, BumpScreen, BumpDifferences, ObjectMap };
// Every built-in parallax stage, from the registry (the stage files of shaders/stages/).
inline std::vector<std::string> parallax_stages() {
  std::vector<std::string> ids;
  for (const NodeType* t : Registry::instance().of_family(Family::Parallax))
    if (!t->user && t->single_stage()) ids.push_back(t->id);  // the dispatch runs these (test_fit.cpp)
  return ids;
}
inline const std::vector<std::string> kParallaxStages = parallax_stages();
// Stages whose C++ twin (runtime/core/truth/reference.cpp) mirrors them step for step; the others are checked
// against the exact intersection directly.
inline bool has_cpu_twin(const std::string& stage) {
  const NodeType* t = Registry::instance().find(stage);
  return t && has_cpu_reference(*t);
}
// Stages that trace a baked structure (their stage file's @bake).
inline bool is_baked(const std::string& stage) {
  const NodeType* t = Registry::instance().find(stage);
  return t && !t->bake.empty();
}

// texture -> height -> [parallax] -> [normal stage] -> shade -> output, with a colour map at the hit uv.
inline Graph make_material(const std::string& px, Normals nm, const std::string& height = "stones_height.png",
                           std::map<std::string, Value> stage_params = {}) {
  Builder b;
  int out = b.node("output");
  int shade = b.node("shade");
  b.link(shade, "color", out, "color");
  int htex = b.node("texture", {{"file", Value::tex("../textures/" + height)}});
  int h = b.node("height");
  b.link(htex, "tex", h, "map");
  std::string uv_node_port;
  int uv_node = -1;
  if (!px.empty()) {
    stage_params.emplace("depth", Value::f(0.06));
    uv_node = b.node(px, stage_params);
    uv_node_port = "uv";
    b.link(h, "field", uv_node, "field");
  }
  auto uv_into = [&](int n) {
    if (uv_node >= 0) b.link(uv_node, uv_node_port, n, "uv");
  };
  if (nm == Normals::NormalMap || nm == Normals::ObjectMap) {
    int ntex = b.node("texture", {{"file", Value::tex("../textures/stones_normal.png")}});
    int n = b.node(nm == Normals::ObjectMap ? "normal_map_object" : "normal_map");
    b.link(ntex, "tex", n, "map");
    uv_into(n);
    b.link(n, "normal", shade, "normal");
  } else if (nm == Normals::BumpScreen || nm == Normals::BumpDifferences) {
    int n = b.node("bump", {{"gradient", Value::e(nm == Normals::BumpScreen ? "screen_space" : "finite_difference")}});
    b.link(h, "field", n, "field");
    uv_into(n);
    b.link(n, "normal", shade, "normal");
  } else if (nm == Normals::FromHeight) {
    int n = b.node("normal_from_height", {{"depth", Value::f(0.06)}});
    b.link(h, "field", n, "field");
    uv_into(n);
    b.link(n, "normal", shade, "normal");
  }
  int ctex = b.node("texture", {{"file", Value::tex("../textures/stones_albedo.png")}});
  int smp = b.node("sample");
  b.link(ctex, "tex", smp, "map");
  uv_into(smp);
  b.link(smp, "rgb", shade, "albedo");
  return b.g;
}

}  // namespace relief::test
