// Code generation: golden files, glslang on every pairing and target, pruning, the line map, no user
// text in GLSL, shaders/ edits reaching the output, and the manifest.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <cmath>
#include <set>

#include "core/util/atomic_file.hpp"
#include "core/codegen/codegen.hpp"
#include "core/model/graph_edit.hpp"
#include "core/codegen/interface.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/model/material_io.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "export/package.hpp"
#include "helpers.hpp"

using namespace relief;
using test::Normals;
namespace fs = std::filesystem;

namespace {

const Target kTargets[] = {Target::GLSL450, Target::GLES300, Target::Vulkan};

GeneratedShader gen(const Graph& g, Target t = Target::GLSL450) {
  CodegenResult r = generate(g, t, "test");
  if (!r.shader) {
    std::string msg;
    for (const auto& d : r.diagnostics) msg += format(d) + "\n";
    ADD_FAILURE() << "generation failed:\n" << msg;
    return {};
  }
  return *r.shader;
}

struct Named { std::string name; Graph graph; };

std::vector<Named> pairings() {
  std::vector<Named> out;
  const std::pair<std::string, const char*> px[] = {{"", "flat"}, {"pom", "pom"}};
  const std::pair<Normals, const char*> nm[] = {
      {Normals::None, "geometric"}, {Normals::NormalMap, "normal_map"}, {Normals::FromHeight, "normal_from_height"}};
  for (auto [p, pn] : px)
    for (auto [n, nn] : nm) out.push_back({std::string(pn) + "+" + nn, test::make_material(p, n)});
  LoadResult def = load_default_material();
  out.push_back({"default", *def.graph});
  // Vertex displacement with its uv through a texcoord node (tiling): the vertex shader samples the height.
  Graph vertex = *def.graph;
  swap_node_type(vertex, 6, "vertex");
  out.push_back({"default_vertex", vertex});
  return out;
}

std::string read(const fs::path& p) {
  std::string s, e;
  return read_file(p, &s, &e) ? s : std::string();
}

void copy_tree(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::create_directories(to);
  fs::copy(from, to, fs::copy_options::recursive);
}

// Points the generator at a private copy of shaders/ for one test.
struct ShaderCopy {
  fs::path dir;
  ShaderCopy() {
    dir = fs::temp_directory_path() / ("relief-shaders-" + std::to_string(::getpid()));
    copy_tree(test::source_dir() / "shaders", dir);
    set_shader_dir(dir);
  }
  ~ShaderCopy() {
    set_shader_dir(test::source_dir() / "shaders");
    fs::remove_all(dir);
  }
  void append(const std::string& rel, const std::string& text) {
    std::ofstream(dir / rel, std::ios::app) << text;
  }
  void replace(const std::string& rel, const std::string& from, const std::string& to) {
    std::string s = read(dir / rel);
    auto pos = s.find(from);
    ASSERT_NE(pos, std::string::npos) << from;
    s.replace(pos, from.size(), to);
    std::ofstream(dir / rel, std::ios::trunc) << s;
  }
};

}  // namespace

TEST(Codegen, GoldenFiles) {
  const bool update = std::getenv("RELIEF_UPDATE_GOLDEN") != nullptr;
  fs::path dir = test::source_dir() / "tests" / "golden";
  for (const auto& [name, graph] : pairings())
    for (Target t : kTargets) {
      GeneratedShader s = gen(graph, t);
      std::string base = name + "." + std::string(to_string(t));
      std::pair<std::string, const std::string*> files[] = {{base + ".vert", &s.vertex.text},
                                                            {base + ".frag", &s.fragment.text},
                                                            {base + ".json", nullptr}};
      std::string manifest = interface_json(s).dump(2) + "\n";  // the manifest's interface part (docs/EXPORT.md)
      for (auto& [file, text] : files) {
        const std::string& actual = text ? *text : manifest;
        if (update) {
          std::string err;
          ASSERT_TRUE(write_file_atomic(dir / file, actual, &err)) << err;
          continue;
        }
        EXPECT_EQ(read(dir / file), actual) << "golden file " << file
                                            << " differs; rerun with RELIEF_UPDATE_GOLDEN=1 if the change is intended";
      }
    }
}

// Every parallax stage alone and chained with every normal stage, with its options off, each on, and all on.
std::vector<Named> all_stage_graphs() {
  std::vector<Named> out = pairings();
  const std::pair<Normals, const char*> nm[] = {
      {Normals::None, "geometric"}, {Normals::NormalMap, "normal_map"}, {Normals::FromHeight, "normal_from_height"},
      {Normals::BumpScreen, "bump_screen"}, {Normals::BumpDifferences, "bump_differences"}, {Normals::ObjectMap, "object_map"}};
  const std::vector<std::pair<std::string, std::map<std::string, Value>>> options = {
      {"", {}},
      {"+hard_shadow", {{"self_shadow", Value::e("hard")}}},
      {"+soft_shadow", {{"self_shadow", Value::e("soft")}}},
      {"+depth_offset", {{"depth_offset", Value::b(true)}}},
      {"+clip", {{"silhouette_clip", Value::b(true)}}},
      {"+lod_fade", {{"lod_fade", Value::b(true)}}},
      {"+all", {{"self_shadow", Value::e("soft")}, {"depth_offset", Value::b(true)}, {"silhouette_clip", Value::b(true)},
                {"lod_fade", Value::b(true)}, {"reference_plane", Value::f(0.5)}}}};
  for (const auto& stage : test::kParallaxStages)
    for (auto [n, nn] : nm)
      for (const auto& [oname, params] : options) {
        Graph g = test::make_material(stage, n, "stones_height.png", params);
        if (!oname.empty()) {  // feed the shadow into the shading so that it generates code
          int st = -1, shade = -1;
          for (const auto& node : g.nodes) {
            if (node.type == stage) st = node.id;
            if (node.type == "shade") shade = node.id;
          }
          g.links.push_back({{st, "shadow"}, {shade, "shadow"}});
        }
        out.push_back({stage + "+" + nn + oname, g});
      }
  // The per-pixel dispatch with every option set: a branch without a bake and one of each baked kind.
  for (const auto& [oname, params] : options) {
    Graph g = test::make_material("dispatch", Normals::FromHeight, "stones_height.png", params);
    for (auto& node : g.nodes)
      if (node.type == "dispatch")
        node.branches = {{20, "pom", {{"min_steps", Value::i(4)}, {"max_steps", Value::i(4)}}},
                         {40, "relaxed_cone", {}},
                         {60, "sphere", {{"slices", Value::i(16)}}},
                         {70, "cone", {}},
                         {NAN, "pyramidal", {}}};
    out.push_back({"dispatch" + oname, g});
  }
  // Object-space vector displacement: the vertex shader samples the map itself; its uv through a texcoord node.
  test::Builder b;
  int vtex = b.node("texture", {{"file", Value::tex("../textures/stones_normal.png")}});
  int tc = b.node("texcoord", {{"tiling", Value::v2(2, 2)}});
  int vv = b.node("vertex_vector", {{"scale", Value::f(0.1)}, {"bias", Value::f(-0.05)}, {"resolution", Value::i(64)}});
  int ctex = b.node("texture", {{"file", Value::tex("../textures/stones_albedo.png")}});
  int smp = b.node("sample");
  int shade = b.node("shade");
  int outn = b.node("output");
  b.link(vtex, "tex", vv, "map").link(tc, "uv", vv, "uv").link(ctex, "tex", smp, "map").link(vv, "uv", smp, "uv");
  b.link(smp, "rgb", shade, "albedo").link(shade, "color", outn, "color");
  out.push_back({"vertex_vector", b.g});
  return out;
}

TEST(Codegen, EveryPairingPassesGlslangOnEveryTarget) {
  for (const auto& [name, graph] : all_stage_graphs())
    for (Target t : kTargets) {
      GeneratedShader s = gen(graph, t);
      ShaderCheck c = check_shader(s);
      std::string msg;
      for (const auto& d : c.diagnostics) msg += format_with_context(d, s);
      EXPECT_TRUE(c.ok) << name << " / " << to_string(t) << ":\n" << msg;
      if (t == Target::Vulkan) {
        ASSERT_GE(c.spirv_vertex.size(), 5u);
        EXPECT_EQ(c.spirv_vertex[0], 0x07230203u);  // SPIR-V magic number
        EXPECT_EQ(c.spirv_fragment[0], 0x07230203u);
      }
    }
}

TEST(Codegen, EveryNodeTypeIsCoveredByTheCompiledGraphs) {
  std::set<std::string> seen;
  for (const auto& [name, graph] : all_stage_graphs())
    for (int id : gen(graph).nodes) seen.insert(graph.find(id)->type);
  for (const auto& t : Registry::instance().types()) EXPECT_TRUE(seen.count(t->id)) << t->id << " is never compiled";
}

TEST(Codegen, AnObjectSpaceNormalMapNeedsNoTangents) {
  // Flat (no parallax stage): nothing else needs the frame, so neither the attribute nor the varying is emitted.
  GeneratedShader flat = gen(test::make_material("", Normals::ObjectMap));
  for (const char* absent : {"a_tangent", "v_tangent_ws", "relief_TBN", "relief_tangent_frame"}) {
    EXPECT_EQ(flat.vertex.text.find(absent), std::string::npos) << absent;
    EXPECT_EQ(flat.fragment.text.find(absent), std::string::npos) << absent;
  }
  EXPECT_NE(flat.fragment.text.find("relief_normal_map_object(t_n"), std::string::npos);
  EXPECT_NE(flat.fragment.text.find("uniform mat3 u_normal_matrix"), std::string::npos);
  for (const auto& a : flat.attributes) EXPECT_NE(a.name, "a_tangent");
  // The tangent-space map needs them.
  GeneratedShader ts = gen(test::make_material("", Normals::NormalMap));
  EXPECT_NE(ts.vertex.text.find("a_tangent"), std::string::npos);
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    ShaderCheck c = check_shader(gen(test::make_material("pom", Normals::ObjectMap), t));
    EXPECT_TRUE(c.ok) << to_string(t);
  }
}

TEST(Codegen, IsDeterministic) {
  for (const auto& [name, graph] : pairings()) {
    EXPECT_EQ(gen(graph).fragment.text, gen(graph).fragment.text) << name;
    Graph shuffled = graph;
    std::reverse(shuffled.nodes.begin(), shuffled.nodes.end());
    std::reverse(shuffled.links.begin(), shuffled.links.end());
    EXPECT_EQ(gen(graph).fragment.text, gen(shuffled).fragment.text) << name << ": order of the file matters";
  }
}

TEST(Codegen, UnconnectedNodeLeavesCodeUnchanged) {
  for (Target t : kTargets) {
    Graph g = test::make_material("pom", Normals::NormalMap);
    GeneratedShader before = gen(g, t);
    test::Builder b;
    b.g = g;
    int extra_tex = b.node("texture", {{"file", Value::tex("../textures/spikes_height.png")}});
    int extra_h = b.node("height");
    int extra_nm = b.node("normal_from_height");
    b.link(extra_tex, "tex", extra_h, "map").link(extra_h, "field", extra_nm, "field");
    GeneratedShader after = gen(b.g, t);
    EXPECT_EQ(before.vertex.text, after.vertex.text);
    EXPECT_EQ(before.fragment.text, after.fragment.text);
    EXPECT_EQ(interface_json(before), interface_json(after));
  }
}

TEST(Codegen, OnlyWhatTheGraphUsesIsDeclared) {
  GeneratedShader flat = gen(test::make_material("", Normals::None));
  GeneratedShader nmap = gen(test::make_material("", Normals::NormalMap));
  GeneratedShader pom = gen(test::make_material("pom", Normals::NormalMap));
  // Removing the normal-perturbation stage removes the tangent attribute and the frame code.
  EXPECT_NE(nmap.vertex.text.find("a_tangent"), std::string::npos);
  EXPECT_EQ(flat.vertex.text.find("a_tangent"), std::string::npos);
  EXPECT_EQ(flat.fragment.text.find("relief_tangent_frame"), std::string::npos);
  EXPECT_EQ(flat.fragment.text.find("v_tangent_ws"), std::string::npos);
  for (const auto& a : flat.attributes) EXPECT_NE(a.name, "a_tangent");
  // No parallax stage: no POM code, no height sampler (the height node is unreachable), no camera-in-tangent-space.
  EXPECT_EQ(nmap.fragment.text.find("relief_pom"), std::string::npos);
  EXPECT_EQ(nmap.fragment.text.find("relief_V_ts"), std::string::npos);
  EXPECT_EQ(nmap.fragment.text.find("relief_height_n"), std::string::npos);
  EXPECT_EQ(nmap.samplers.size(), 2u);  // normal and colour maps only
  EXPECT_NE(pom.fragment.text.find("relief_pom_n"), std::string::npos);
  EXPECT_EQ(pom.samplers.size(), 3u);
  // Live parameters become uniforms; structural ones are literals.
  bool depth_uniform = false;
  for (const auto& u : pom.uniforms) depth_uniform |= u.param == "depth" && !u.scene;
  EXPECT_TRUE(depth_uniform);
  EXPECT_EQ(pom.fragment.text.find("u_n") == std::string::npos, false);
  EXPECT_EQ(pom.fragment.text.find("_convention"), std::string::npos);
}

TEST(Codegen, OptionsAreCompiledInOnlyWhenOn) {
  GeneratedShader off = gen(test::make_material("pom", Normals::NormalMap));
  for (const char* absent : {"relief_self_shadow_n", "gl_FragDepth", "discard", "log2", "relief_L_ts", "u_n4_shadow_steps"})
    EXPECT_EQ(off.fragment.text.find(absent), std::string::npos) << absent;
  GeneratedShader on = gen(test::make_material("pom", Normals::NormalMap, "stones_height.png",
                                               {{"self_shadow", Value::e("hard")}, {"depth_offset", Value::b(true)},
                                                {"silhouette_clip", Value::b(true)}, {"lod_fade", Value::b(true)}}));
  for (const char* present : {"gl_FragDepth = ", "discard;", "relief_lod_fade_n", "#define RELIEF_SELF_SHADOW 1"})
    EXPECT_NE(on.fragment.text.find(present), std::string::npos) << present;
  EXPECT_TRUE(on.writes_depth);
  EXPECT_FALSE(off.writes_depth);
}

// pyramidal's tolerance_px is live except at 0 (`literal_at=0`): a material at 0 gets the literal, so the footprint bound's
// code folds away (3-8% of the exact frame on an NVIDIA H100, docs/BENCHMARKS.md); any other value is a uniform, and a
// change to or from 0 regenerates.
TEST(Codegen, ALiveParametersCompiledInValueIsALiteral) {
  const ParamDesc* p = Registry::instance().find("pyramidal")->param("tolerance_px");
  ASSERT_TRUE(p && p->live && p->literal_at);
  EXPECT_EQ(*p->literal_at, 0.0);
  auto has_uniform = [](const GeneratedShader& s) {
    for (const auto& u : s.uniforms)
      if (u.param == "tolerance_px") return true;
    return false;
  };
  auto with = [](double t) { return test::make_material("pyramidal", Normals::NormalMap, "stones_height.png", {{"tolerance_px", Value::f(t)}}); };
  GeneratedShader exact = gen(with(0.0)), bounded = gen(with(0.5));
  EXPECT_FALSE(has_uniform(exact));
  EXPECT_EQ(exact.fragment.text.find("_tolerance_px"), std::string::npos);
  EXPECT_TRUE(has_uniform(bounded));
  EXPECT_NE(bounded.fragment.text.find("_tolerance_px;"), std::string::npos) << "a uniform's declaration";
  EXPECT_EQ(gen(test::make_material("pyramidal", Normals::NormalMap)).fragment.text, exact.fragment.text) << "the default is 0";
  std::vector<LiveChange> live;
  EXPECT_EQ(classify_change(with(0.25), with(0.5), &live), ChangeKind::Live);
  ASSERT_EQ(live.size(), 1u);
  EXPECT_EQ(live[0].param, "tolerance_px");
  EXPECT_EQ(classify_change(with(0.0), with(0.25)), ChangeKind::Structural);
  EXPECT_EQ(classify_change(with(0.5), with(0.0)), ChangeKind::Structural);
}

TEST(Codegen, EachNodeBlockOpensWithAMarker) {
  for (const auto& [name, graph] : all_stage_graphs()) {
    GeneratedShader s = gen(graph);
    for (int id : s.nodes) {
      std::string marker = "// node " + std::to_string(id) + ": " + graph.find(id)->type;
      EXPECT_NE(s.fragment.text.find(marker), std::string::npos) << name << ": " << marker;
    }
  }
}

TEST(Codegen, NoUserTextReachesTheShader) {
  Graph g = test::make_material("pom", Normals::NormalMap);
  const std::string evil = "EVIL*/ #error injected\n";
  g.name = evil;
  for (auto& n : g.nodes) n.label = evil + std::to_string(n.id);
  // A texture path with GLSL in it: the path is data for the loader, never code.
  test::Builder b;
  b.g = g;
  fs::path odd = fs::temp_directory_path() / ("relief #error x;" + std::to_string(::getpid()) + ".png");
  fs::copy_file(test::texture("stones_albedo.png"), odd, fs::copy_options::overwrite_existing);
  for (auto& n : b.g.nodes)
    if (n.type == "texture" && n.params["file"].str.find("albedo") != std::string::npos) n.params["file"] = Value::tex(odd.string());
  for (Target t : kTargets) {
    GeneratedShader s = gen(b.g, t);
    for (const std::string* text : {&s.vertex.text, &s.fragment.text}) {
      EXPECT_EQ(text->find("EVIL"), std::string::npos);
      EXPECT_EQ(text->find("#error"), std::string::npos);
      EXPECT_EQ(text->find("relief #"), std::string::npos);
    }
    EXPECT_TRUE(check_shader(s).ok);
  }
  fs::remove(odd);
}

TEST(Codegen, EditingAShaderFileChangesTheGeneratedCode) {
  Graph g = test::make_material("pom", Normals::NormalMap);
  std::string before = gen(g).fragment.text;
  ShaderCopy copy;
  copy.append("stages/pom.glsl", "// edited by the test\n");
  GeneratedShader after = gen(g);
  EXPECT_NE(after.fragment.text, before);
  EXPECT_NE(after.fragment.text.find("// edited by the test"), std::string::npos);
  EXPECT_NE(std::find(after.included_files.begin(), after.included_files.end(), "stages/pom.glsl"),
            after.included_files.end());
}

TEST(Codegen, CompilerErrorsMapBackToTheNode) {
  Graph g = test::make_material("pom", Normals::NormalMap);
  int pom = -1;
  for (const auto& n : g.nodes)
    if (n.type == "pom") pom = n.id;
  ShaderCopy copy;
  copy.replace("stages/linear.glsl", "float step_d = 1.0 / float(n);", "float step_d = 1.0 / float(n) + undeclared_thing;");
  for (Target t : kTargets) {
    GeneratedShader s = gen(g, t);
    ShaderCheck c = check_shader(s);
    ASSERT_FALSE(c.ok);
    bool mapped = false;
    for (const auto& d : c.diagnostics) {
      if (d.severity != "error" || d.message.find("undeclared_thing") == std::string::npos) continue;
      mapped = true;
      EXPECT_EQ(d.stage, "fragment");
      EXPECT_EQ(d.node, pom);
      EXPECT_EQ(d.file, "stages/linear.glsl");
      std::string text = format_with_context(d, s);
      EXPECT_NE(text.find("node " + std::to_string(pom)), std::string::npos) << text;
      EXPECT_NE(text.find(" > "), std::string::npos) << "no context marker:\n" << text;
      EXPECT_NE(text.find("undeclared_thing"), std::string::npos);
    }
    EXPECT_TRUE(mapped) << to_string(t);
  }
}

TEST(Codegen, MissingShaderFileIsAClearError) {
  // A file the generator includes (the frame around every parallax stage) is gone: the error names it and
  // the node that needed it.
  {
    ShaderCopy copy;
    fs::remove(copy.dir / "stages" / "trace.glsl");
    CodegenResult r = generate(test::make_material("pom", Normals::None), Target::GLSL450, "m.json");
    EXPECT_FALSE(r.shader);
    bool found = false;
    for (const auto& d : r.diagnostics) found |= format(d).find("trace.glsl") != std::string::npos && d.node >= 0;
    EXPECT_TRUE(found);
  }
  // A stage's own file is gone (pom.glsl uses linear.glsl; removing that leaves pom out of the registry): the
  // unknown type's message says which file did not load, and why.
  {
    ShaderCopy copy;
    fs::remove(copy.dir / "stages" / "linear.glsl");
    CodegenResult r = generate(test::make_material("pom", Normals::None), Target::GLSL450, "m.json");
    EXPECT_FALSE(r.shader);
    bool found = false;
    for (const auto& d : r.diagnostics)
      found |= d.code == "unknown-node-type" && format(d).find("pom.glsl") != std::string::npos &&
               format(d).find("linear.glsl") != std::string::npos;
    EXPECT_TRUE(found);
  }
}

TEST(Codegen, ManifestListsUniformsSamplersAttributes) {
  GeneratedShader s = gen(test::make_material("pom", Normals::NormalMap), Target::Vulkan);
  std::string m = interface_json(s).dump(2);
  for (const char* key : {"\"uniforms\"", "\"samplers\"", "\"attributes\"", "\"a_tangent\"", "\"range\"", "\"default\"",
                          "\"meaning\"", "\"binding\"", "\"spirv_binding\"", "\"hlsl_texture\""})
    EXPECT_NE(m.find(key), std::string::npos) << key << " missing from\n" << m;
  // An int parameter's range is written in integers (pom's steps), a float's as written.
  bool int_range = false;
  const auto interface = interface_json(s);
  for (const auto& u : interface["uniforms"])
    if (u["param"] == "max_steps") int_range = u["range"][0].is_number_integer() && u["range"][1] == 256;
  EXPECT_TRUE(int_range) << m;
}

TEST(Export, TheWholeManifestOfTheDefaultMaterialIsGolden) {
  // The v2 manifest as `relief export` writes it (the one manifest writer), for every target.
  const bool update = std::getenv("RELIEF_UPDATE_GOLDEN") != nullptr;
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  fs::path out = fs::temp_directory_path() / ("relief-golden-manifest-" + std::to_string(::getpid()));
  fs::remove_all(out);
  PackageResult r = export_package(*def.graph, "assets/materials/default.json", out);
  for (const auto& e : r.errors) ADD_FAILURE() << e;
  ASSERT_TRUE(r.ok);
  std::string manifest = read(out / "material.json");
  fs::path golden = test::source_dir() / "tests" / "golden" / "default.manifest.json";
  if (update) {
    std::string err;
    ASSERT_TRUE(write_file_atomic(golden, manifest, &err)) << err;
  } else {
    EXPECT_EQ(read(golden), manifest) << "rerun with RELIEF_UPDATE_GOLDEN=1 if the change is intended";
  }
  fs::remove_all(out);
}

TEST(Codegen, SpirvBindingsAreUniqueAcrossSets) {
  // GL_ARB_gl_spirv ignores sets: the two blocks and each sampler need a binding of their own.
  GeneratedShader s = gen(test::make_material("pyramidal", Normals::NormalMap), Target::Vulkan);
  const std::string& f = s.fragment.text;
  std::set<int> bindings;
  int count = 0;
  for (size_t p = f.find("binding = "); p != std::string::npos; p = f.find("binding = ", p + 1), ++count)
    bindings.insert(std::atoi(f.c_str() + p + 10));
  EXPECT_EQ(count, int(bindings.size())) << "a binding is used twice:\n" << f.substr(0, 2000);
  ASSERT_GE(s.samplers.size(), 2u);  // the height map and the baked pyramid
  EXPECT_EQ(bindings.size(), 2 + s.samplers.size());
  EXPECT_TRUE(bindings.count(kSceneBlockBinding) && bindings.count(kMaterialBlockBinding) && bindings.count(kFirstSamplerBinding));
}

TEST(Codegen, IncludeModeIsTheDisplacementAsAFunction) {
  Graph g = test::make_material("pom", Normals::NormalMap, "stones_height.png",
                                {{"self_shadow", Value::e("soft")}, {"depth_offset", Value::b(true)}});
  int stage = -1;
  for (const auto& n : g.nodes)
    if (n.type == "pom") stage = n.id;
  ASSERT_GE(stage, 0);
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenOptions o;
    o.include_node = stage;
    CodegenResult r = generate(g, t, "test", o);
    ASSERT_TRUE(r.shader) << to_string(t);
    const std::string& inc = r.shader->fragment.text;
    EXPECT_TRUE(r.shader->vertex.text.empty());
    EXPECT_EQ(inc.find("\n#version"), std::string::npos) << to_string(t);
    EXPECT_NE(inc.rfind("#version", 0), 0u) << to_string(t);
    for (const char* absent : {"void main", "o_color", "v_pos_ws", "u_camera_pos", "normal_map", "gl_FragDepth ="})
      EXPECT_EQ(inc.find(absent), std::string::npos) << to_string(t) << ": " << absent;
    for (const char* present : {"ReliefDisplacement relief_displace(vec2 uv, vec3 view_ts, vec3 light_ts, vec2 uv_dx, vec2 uv_dy)",
                                "relief_self_shadow_n", "relief_result.offset", "RELIEF_DEPTH_ZERO_TO_ONE", "relief_tangent_frame"})
      EXPECT_NE(inc.find(present), std::string::npos) << to_string(t) << ": " << present;
    // A host's fragment shader around it compiles (every target).
    GeneratedShader host;
    host.target = t;
    std::string version = t == Target::GLES300 ? "#version 300 es\nprecision highp float;\nprecision highp sampler3D;\n"
                          : t == Target::Vulkan ? "#version 450\n" : "#version 450 core\n";
    host.vertex.text = version + "void main() { gl_Position = vec4(0.0); }\n";
    host.fragment.text = version + inc + "layout(location = 0) out vec4 o;\nvoid main() {\n"
                         "    ReliefDisplacement r = relief_displace(vec2(0.5), vec3(0.0, 0.6, 0.8), vec3(0.0, 0.0, 1.0), dFdx(vec2(0.5)), vec2(0.0));\n"
                         "    o = vec4(r.uv, r.depth + r.offset, r.shadow);\n}\n";
    ShaderCheck c = check_shader(host);
    std::string log;
    for (const auto& d : c.diagnostics) log += d.message + "\n";
    EXPECT_TRUE(c.ok) << to_string(t) << ":\n" << log;
  }
  // Only a parallax stage has a per-pixel displacement to give.
  for (const auto& n : g.nodes)
    if (n.type == "shade") {
      CodegenOptions o;
      o.include_node = n.id;
      EXPECT_FALSE(generate(g, Target::GLSL450, "test", o).shader);
    }
}

TEST(Glslang, ParsesInfoLogLines) {
  auto ds = parse_glslang_log("ERROR: fragment:12: 'foo' : undeclared identifier\n"
                              "WARNING: fragment:3: something\n"
                              "ERROR: 1 compilation errors.  No code generated.\n",
                              "fragment");
  ASSERT_EQ(ds.size(), 2u);
  EXPECT_EQ(ds[0].line, 12);
  EXPECT_EQ(ds[0].severity, "error");
  EXPECT_EQ(ds[0].message, "'foo' : undeclared identifier");
  EXPECT_EQ(ds[1].severity, "warning");
}
