// User stages: a stage file in a user folder joins the registry and works like a built-in one (codegen with
// glslang, two instances in one material, a trace against the exact ground truth); broken stage files are
// reported with file and line and left out, the rest still load.
#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "core/codegen/codegen.hpp"
#include "core/codegen/glsl_check.hpp"
#include "core/truth/ground_truth.hpp"
#include "core/model/material_io.hpp"
#include "core/model/registry.hpp"
#include "core/model/validate.hpp"
#include "core/stages/stage_decl.hpp"
#include "core/util/hash.hpp"
#include "gl/renderer.hpp"
#include "gl_fixture.hpp"
#include "helpers.hpp"
#include "io/image_io.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {

fs::path example_stages() { return fs::path(RELIEF_TEST_DIR) / ".." / "examples" / "stages"; }

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("relief-user-stages-" + std::to_string(::getpid()) + "-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// The registry as the test found it, restored after each test.
class UserStages : public test::GLTest {
 protected:
  void TearDown() override { Registry::reload({}); }
};

// A minimal valid stage: one sample, like parallax, under another id.
std::string minimal_stage(const std::string& id) {
  return "// @stage " + id +
         "\n// @title A test stage\n// @cost 1 fetch\n// @failure none\n// @functions relief_" + id +
         "\n// @param gain float 1 0 2 -- scales the shift\n// @call relief_" + id +
         "($start, $delta, $gain, $dx, $dy, $hit_d)\n"
         "vec2 relief_" + id + "(vec2 start, vec2 delta, float gain, vec2 dx, vec2 dy, out float hit_d) {\n"
         "    hit_d = 1.0 - RELIEF_HEIGHT(start, dx, dy);\n"
         "    return start - gain * hit_d * delta;\n}\n";
}

Graph material_with(const std::string& stage, int count = 1) {
  Graph g = test::make_material(stage, test::Normals::FromHeight);
  for (int k = 1; k < count; ++k) {
    // A second instance of the stage, feeding nothing but generating code through a colour sample.
    int h = -1, s = -1;
    for (const Node& n : g.nodes) {
      if (n.type == "height") h = n.id;
      if (n.type == stage) s = n.id;
    }
    test::Builder b;
    b.g = g;
    int s2 = b.node(stage, {{"depth", Value::f(0.03)}});
    b.link(h, "field", s2, "field").link(s2, "uv", s, "uv");
    g = b.g;
  }
  return g;
}

}  // namespace

TEST_F(UserStages, TheExampleStageLoadsFromItsFolderAndIsMarkedAsAUserStage) {
  EXPECT_EQ(Registry::instance().find("interval"), nullptr);
  Diagnostics ds = Registry::reload({example_stages()});
  for (const auto& d : ds) ADD_FAILURE() << format(d);
  const NodeType* t = Registry::instance().find("interval");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->user);
  EXPECT_EQ(t->family, Family::Parallax);
  EXPECT_EQ(t->source.filename(), "interval.glsl");
  EXPECT_FALSE(has_cpu_reference(*t));
  ASSERT_NE(t->param("refine_steps"), nullptr);
  ASSERT_NE(t->param("depth"), nullptr);        // the family's common parameters
  ASSERT_NE(t->param("self_shadow"), nullptr);
  // The bench sweeps it with its declared setting.
  bool benched = false;
  for (const auto& s : bench::default_settings(true)) benched |= s.method == "interval" && s.params.count("refine_steps");
  EXPECT_TRUE(benched);
}

TEST_F(UserStages, AUserStageGeneratesValidCodeOnEveryTargetAlsoTwiceInOneMaterial) {
  ASSERT_TRUE(Registry::reload({example_stages()}).empty());
  for (int count : {1, 2}) {
    Graph g = material_with("interval", count);
    for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
      CodegenResult r = generate(g, t, "user.json");
      for (const auto& d : r.diagnostics) ADD_FAILURE() << format(d);
      ASSERT_TRUE(r.shader) << count;
      ShaderCheck c = check_shader(*r.shader);
      for (const auto& d : c.diagnostics) ADD_FAILURE() << d.stage << ":" << d.line << ": " << d.message;
      EXPECT_TRUE(c.ok);
      // The stage file's header is not code; its functions are renamed per node.
      EXPECT_EQ(r.shader->fragment.text.find("@stage"), std::string::npos);
      EXPECT_NE(r.shader->fragment.text.find("relief_interval_n"), std::string::npos);
    }
  }
}

TEST_F(UserStages, AUserStageTracesCloseToTheExactIntersectionAndBeatsItsLinearSearch) {
  ASSERT_TRUE(Registry::reload({example_stages()}).empty());
  std::string err;
  auto img = load_image(test::texture("stones_height.png"), &err);
  ASSERT_TRUE(img) << err;
  auto loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  const int n = 48;
  glm::dvec3 V = view_vector(60, 30);
  double p95[2];
  int k = 0;
  for (const char* stage : {"interval", "linear"}) {
    test::Builder b;
    int out = b.node("output"), shade = b.node("shade");
    b.link(shade, "color", out, "color");
    int tex = b.node("texture", {{"file", Value::tex(test::texture("stones_height.png").string())}});
    int h = b.node("height");
    int s = b.node(stage, {{"depth", Value::f(0.05)}});
    b.link(tex, "tex", h, "map").link(h, "field", s, "field");
    bench::MaterialStage probe;
    ASSERT_TRUE(bench::find_material_stage(b.g, s, &probe, &err)) << err;
    EXPECT_EQ(probe.height_node, h);
    gl::Tracer tracer(loader);
    ASSERT_TRUE(tracer.set_stage(probe.graph, probe.stage, "test", &err)) << err;
    HeightSampler H = probe.sampler(*img);
    bench::Measurement m;
    ASSERT_TRUE(bench::measure(tracer, probe, H, n, V, &m, &err)) << err;
    EXPECT_EQ(m.metrics.non_finite, 0.0) << stage;
    p95[k++] = m.metrics.p95;
  }
  // Interval mapping refines the linear search's bracket: it must be closer to the exact hit than the
  // bracket's lower end that `linear` returns, and close in absolute terms.
  EXPECT_LT(p95[0], p95[1]);
  EXPECT_LT(p95[0], 0.5);
}

TEST_F(UserStages, BrokenStageFilesNameFileAndLineAndTheRestStillLoad) {
  fs::path dir = temp_dir("broken");
  write(dir / "good.glsl", minimal_stage("good_one"));
  write(dir / "unknown_directive.glsl", minimal_stage("bad_a") + "// @colour red\n");
  std::string no_call = minimal_stage("bad_b");
  no_call.erase(no_call.find("// @call"), no_call.find("\nvec2") - no_call.find("// @call") + 1);
  write(dir / "no_call.glsl", no_call);
  std::string placeholder = minimal_stage("bad_c");
  placeholder.replace(placeholder.find("$gain"), 5, "$gian");
  write(dir / "placeholder.glsl", placeholder);
  write(dir / "undeclared.glsl", minimal_stage("bad_d") + "float helper_not_listed(float x) {\n    return x;\n}\n");
  write(dir / "clash.glsl", minimal_stage("pom"));
  write(dir / "escape.glsl", minimal_stage("bad_f") + "// @uses ../../../../../../etc/passwd\n");
  write(dir / "absolute.glsl", minimal_stage("bad_g") + "// @uses /etc/passwd\n");
  write(dir / "clash_cpp.glsl", minimal_stage("output"));
  write(dir / "bad_param.glsl", minimal_stage("bad_e") + "// @param steps int 300 1 256 -- out of range\n");
  write(dir / "bad_literal.glsl", minimal_stage("bad_l") + "// @param spread float 0 0 4 literal_at=5 -- compiled in outside\n");
  write(dir / "not_a_stage.glsl", "// just a helper file, no @stage\nfloat x() { return 1.0; }\n");
  // Each directive's own message, with the value it refused quoted.
  std::string bad_id = minimal_stage("bad_h");
  bad_id.replace(bad_id.find("// @stage bad_h"), 15, "// @stage Bad-Id");
  write(dir / "bad_id.glsl", bad_id);
  write(dir / "bad_order.glsl", minimal_stage("bad_i") + "// @order soon\n");
  write(dir / "bad_functions.glsl", minimal_stage("bad_j") + "// @functions 9lives\n");
  write(dir / "twice.glsl", minimal_stage("bad_k") + "// @title Again\n");
  Diagnostics ds = Registry::reload({dir});
  auto find = [&](const std::string& file, const std::string& text) -> const Diagnostic* {
    for (const auto& d : ds)
      if (fs::path(d.file).filename() == file && format(d).find(text) != std::string::npos) return &d;
    return nullptr;
  };
  const Diagnostic* d = find("unknown_directive.glsl", "unknown directive @colour");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 12);  // after the 11 lines of the minimal stage
  EXPECT_NE(format(*d).find("unknown_directive.glsl:12:"), std::string::npos) << format(*d);
  d = find("no_call.glsl", "@call is missing");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 1);  // the @stage line
  d = find("placeholder.glsl", "unknown placeholder $gian");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 7);
  EXPECT_NE(find("undeclared.glsl", "helper_not_listed"), nullptr);
  EXPECT_NE(find("undeclared.glsl", "undeclared.glsl:12"), nullptr);
  EXPECT_NE(find("clash.glsl", "stage id pom is taken"), nullptr);
  EXPECT_NE(find("clash_cpp.glsl", "stage id output is taken"), nullptr);  // a C++ node type's id too
  EXPECT_NE(find("bad_param.glsl", "outside [1, 256]"), nullptr);
  EXPECT_NE(find("bad_literal.glsl", "\"literal_at=5\": the value compiled in must be a number in [0, 4]"), nullptr);
  EXPECT_NE(find("escape.glsl", "without '..'"), nullptr);  // @uses reads only inside its folder or shaders/
  EXPECT_NE(find("absolute.glsl", "without '..'"), nullptr);
  EXPECT_NE(find("bad_id.glsl", "@stage \"Bad-Id\": an id is lower-case letters"), nullptr);
  EXPECT_NE(find("bad_order.glsl", "@order \"soon\": expected a number"), nullptr);
  EXPECT_NE(find("bad_functions.glsl", "@functions: \"9lives\" is not a GLSL name"), nullptr);
  EXPECT_NE(find("twice.glsl", "@title given twice (first at line"), nullptr);
  for (const auto& x : ds) EXPECT_NE(fs::path(x.file).filename(), "not_a_stage.glsl") << format(x);
  // The good file and every built-in stage still load; the broken ones are left out.
  const Registry& reg = Registry::instance();
  EXPECT_NE(reg.find("good_one"), nullptr);
  EXPECT_NE(reg.find("pom"), nullptr);
  EXPECT_FALSE(reg.find("pom")->user);
  ASSERT_NE(reg.find("output"), nullptr);
  EXPECT_EQ(reg.find("output")->family, Family::Output);  // the built-in, not the stage file
  for (const char* bad : {"bad_a", "bad_b", "bad_c", "bad_d", "bad_e", "bad_f", "bad_g", "bad_i", "bad_j", "bad_k"})
    EXPECT_EQ(reg.find(bad), nullptr) << bad;
  fs::remove_all(dir);
}

TEST_F(UserStages, AStagesFolderBesideTheMaterialIsSearched) {
  fs::path dir = temp_dir("beside");
  fs::create_directories(dir / "stages");
  write(dir / "stages" / "mine.glsl", minimal_stage("mine"));
  fs::copy_file(test::texture("stones_height.png"), dir / "h.png");
  write(dir / "m.json", R"({"format": 2, "name": "m",
    "nodes": [{"id": 1, "type": "texture", "params": {"file": "h.png"}}, {"id": 2, "type": "height"},
              {"id": 3, "type": "mine", "params": {"gain": 0.5}}, {"id": 4, "type": "shade"}, {"id": 5, "type": "output"},
              {"id": 6, "type": "normal_from_height"}],
    "links": [{"from": [1, "tex"], "to": [2, "map"]}, {"from": [2, "field"], "to": [3, "field"]},
              {"from": [2, "field"], "to": [6, "field"]}, {"from": [3, "uv"], "to": [6, "uv"]},
              {"from": [6, "normal"], "to": [4, "normal"]}, {"from": [4, "color"], "to": [5, "color"]}]})");
  LoadResult r = load_material(dir / "m.json");
  for (const auto& d : r.diagnostics) ADD_FAILURE() << format(d);
  ASSERT_TRUE(r.graph);
  const NodeType* t = Registry::instance().find("mine");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->user);
  CodegenResult g = generate(*r.graph, Target::GLSL450, (dir / "m.json").string());
  ASSERT_TRUE(g.shader);
  EXPECT_NE(g.shader->fragment.text.find("relief_mine_n3("), std::string::npos);  // the user stage generates code
  EXPECT_TRUE(check_shader(*g.shader).ok);
  // Loading a material from another folder takes this folder's stages away again.
  LoadResult other = load_default_material();
  EXPECT_TRUE(other.graph);
  fs::path elsewhere = temp_dir("beside-other");
  fs::copy_file(dir / "m.json", elsewhere / "m.json");
  LoadResult moved = load_material(elsewhere / "m.json");
  EXPECT_EQ(Registry::instance().find("mine"), nullptr);
  fs::remove_all(elsewhere);
  fs::remove_all(dir);
}

TEST_F(UserStages, EveryBuiltInStageIsDeclaredByItsFile) {
  // No parallax or normal stage is written in C++: each comes from a file under shaders/stages/ that names it.
  std::vector<const NodeType*> stages = Registry::instance().of_family(Family::Parallax);
  for (const NodeType* t : Registry::instance().of_family(Family::Normal)) stages.push_back(t);
  EXPECT_GE(Registry::instance().of_family(Family::Normal).size(), 4u);  // normal_map, object-space, from height, bump
  for (const NodeType* t : stages) {
    if (t->has_branches) continue;  // the dispatch (C++) runs stage files' stages
    ASSERT_FALSE(t->source.empty()) << t->id;
    EXPECT_TRUE(t->decl) << t->id;
    std::ifstream in(t->source);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    EXPECT_NE(text.find("// @stage " + t->id + "\n"), std::string::npos) << t->source;
  }
  EXPECT_TRUE(Registry::load_diagnostics().empty());
}

TEST_F(UserStages, ANormalStageIsOneFileAndShadesLikeTheBuiltInOneItRefines) {
  // examples/stages/sobel_normal.glsl: a normal stage a newcomer writes as one file (docs/STAGES.md shows it).
  ASSERT_TRUE(Registry::reload({example_stages()}).empty());
  const NodeType* t = Registry::instance().find("sobel_normal");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->user);
  EXPECT_EQ(t->family, Family::Normal);
  // The family's ports and, for a height-field stage, its follow_depth and depth before the stage's own.
  ASSERT_EQ(t->inputs.size(), 2u);
  EXPECT_EQ(t->inputs[0].type, PortType::HeightField);
  EXPECT_TRUE(t->inputs[0].required);
  EXPECT_EQ(t->inputs[1].name, "uv");
  ASSERT_EQ(t->outputs.size(), 1u);
  EXPECT_EQ(t->outputs[0].name, "normal");
  ASSERT_EQ(t->params.size(), 3u);
  EXPECT_EQ(t->params[0].name, "follow_depth");
  EXPECT_EQ(t->params[1].name, "depth");
  EXPECT_EQ(t->params[2].name, "strength");
  EXPECT_TRUE(t->needs & kNeedTangent);  // from $tbn in its @call

  auto with = [](const std::string& normal_stage) {
    Graph g = test::make_material("pom", test::Normals::FromHeight);
    for (Node& n : g.nodes)
      if (n.type == "normal_from_height") n.type = normal_stage;
    return g;
  };
  Graph g = with("sobel_normal");
  int pom = -1;
  for (const Node& n : g.nodes)
    if (n.type == "pom") pom = n.id;
  for (Target target : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult r = generate(g, target, "user.json");
    for (const auto& d : r.diagnostics) ADD_FAILURE() << format(d);
    ASSERT_TRUE(r.shader);
    ShaderCheck c = check_shader(*r.shader);
    for (const auto& d : c.diagnostics) ADD_FAILURE() << d.stage << ":" << d.line << ": " << d.message;
    EXPECT_TRUE(c.ok);
    const std::string& f = r.shader->fragment.text;
    EXPECT_EQ(f.find("@stage"), std::string::npos);
    // follow_depth (on): the normals take the displacing pom's depth, not the stage's own.
    size_t call = f.find("= relief_sobel_normal_n");
    ASSERT_NE(call, std::string::npos);
    std::string line = f.substr(call, f.find('\n', call) - call);
    if (target != Target::Vulkan) {  // Vulkan reads the material block's member under the same name
      EXPECT_NE(line.find("u_n" + std::to_string(pom) + "_depth"), std::string::npos) << line;
    }
  }

  // Shaded, it is central differences smoothed: much closer to normal_from_height than to no normal stage.
  gl::Renderer r([](const fs::path& p, std::string* e) { return load_image(p, e); });
  gl::RenderOptions opt;
  opt.width = 160;
  opt.height = 120;
  opt.samples = 1;
  auto render = [&](const Graph& m) {
    std::string err;
    Image img;
    EXPECT_TRUE(r.set_material(m, "test", &err)) << err;
    EXPECT_TRUE(r.render(opt, &img, &err)) << err;
    return img;
  };
  Image sobel = render(g), central = render(with("normal_from_height"));
  Graph flat = with("normal_from_height");
  flat.links.erase(std::remove_if(flat.links.begin(), flat.links.end(), [](const Link& l) { return l.to.port == "normal"; }),
                   flat.links.end());
  Image geometric = render(flat);
  auto diff = [](const Image& a, const Image& b) {
    double sum = 0;
    for (int y = 0; y < a.height; ++y)
      for (int x = 0; x < a.width; ++x)
        for (int c = 0; c < 3; ++c) sum += std::fabs(a.at(x, y, c) - b.at(x, y, c));
    return sum / (3.0 * a.width * a.height);
  };
  double to_central = diff(sobel, central), to_geometric = diff(geometric, central);
  std::printf("sobel_normal vs normal_from_height %.4f, geometric normal vs normal_from_height %.4f\n", to_central,
              to_geometric);
  EXPECT_GT(to_geometric, 0.01);
  EXPECT_LT(to_central, 0.25 * to_geometric);
}

TEST_F(UserStages, BrokenNormalStageFilesNameFileAndLine) {
  fs::path dir = temp_dir("broken-normal");
  auto stage = [](const std::string& id, const std::string& extra, const std::string& call) {
    return "// @stage " + id + "\n// @family normal\n// @title T\n// @cost 1 fetch\n// @failure none\n"
           "// @functions relief_" + id + "\n// @input map sampler2D required -- normals\n"
           "// @param flip enum no|yes -- flips green\n" + extra + "// @call " + call + "\n"
           "vec3 relief_" + id + "(sampler2D t, vec2 uv, mat3 TBN, bool flip) {\n"
           "    vec3 n = texture(t, uv).xyz * 2.0 - 1.0;\n    if (flip) n.y = -n.y;\n    return TBN * n;\n}\n";
  };
  const std::string good_call = "relief_$ID($in.map, $uv, $tbn, $flip==yes)";
  auto with_id = [](std::string call, const std::string& id) { return call.replace(call.find("$ID"), 3, id); };
  write(dir / "good.glsl", stage("good_normal", "", with_id(good_call, "good_normal")));
  write(dir / "hit.glsl", stage("bad_n1", "", "relief_bad_n1($in.map, $start, $tbn, $flip==yes)"));
  write(dir / "choice.glsl", stage("bad_n2", "", "relief_bad_n2($in.map, $uv, $tbn, $flip==maybe)"));
  write(dir / "depth.glsl", stage("bad_n3", "", "relief_bad_n3($in.map, $uv * $depth, $tbn, $flip==yes)"));
  write(dir / "bake.glsl", stage("bad_n4", "// @bake maxpyramid A B\n", with_id(good_call, "bad_n4")));
  write(dir / "bench.glsl", stage("bad_n5", "// @bench flip=yes\n", with_id(good_call, "bad_n5")));
  std::string family = stage("bad_n6", "", with_id(good_call, "bad_n6"));
  family.replace(family.find("@family normal"), 14, "@family shade");
  write(dir / "family.glsl", family);
  write(dir / "uv.glsl", stage("bad_n7", "// @input uv vec2 -- again\n", with_id(good_call, "bad_n7")));
  // A user file of another family cannot take a built-in stage file's id (bump is a normal stage file).
  write(dir / "takes_bump.glsl", minimal_stage("bump"));
  // A height field a normal stage reads must be linked.
  std::string optional_field = stage("bad_n8", "// @input field heightfield -- h\n", with_id(good_call, "bad_n8"));
  write(dir / "optional_field.glsl", optional_field);
  // A number compared in a template is GLSL's comparison, as it always was (no enum or bool involved).
  std::string numeric = minimal_stage("numeric_cmp");
  numeric.replace(numeric.find("$gain,"), 6, "float($gain==1.0),");
  write(dir / "numeric.glsl", numeric);
  Diagnostics ds = Registry::reload({dir});
  auto find = [&](const std::string& file, const std::string& text) -> const Diagnostic* {
    for (const auto& d : ds)
      if (fs::path(d.file).filename() == file && format(d).find(text) != std::string::npos) return &d;
    return nullptr;
  };
  const Diagnostic* d = find("hit.glsl", "unknown placeholder $start");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 9);  // the @call line
  EXPECT_NE(format(*d).find("$tbn $geometric_normal $normal_matrix"), std::string::npos) << format(*d);
  EXPECT_NE(find("choice.glsl", "maybe is not a value of flip"), nullptr);
  EXPECT_NE(find("depth.glsl", "unknown placeholder $depth"), nullptr);  // only a height-field stage has one
  EXPECT_NE(find("bake.glsl", "@bake: a normal stage"), nullptr);
  EXPECT_NE(find("bench.glsl", "@bench and @fit sweep parallax stages"), nullptr);
  EXPECT_NE(find("family.glsl", "@family shade: stage files declare parallax or normal stages"), nullptr);
  EXPECT_NE(find("uv.glsl", "@input uv: the family has a port of that name"), nullptr);
  EXPECT_NE(find("takes_bump.glsl", "stage id bump is taken"), nullptr);
  EXPECT_NE(find("optional_field.glsl", "a height-field input is required"), nullptr);
  for (const auto& x : ds) EXPECT_NE(fs::path(x.file).filename(), "numeric.glsl") << format(x);
  const Registry& reg = Registry::instance();
  const NodeType* good = reg.find("good_normal");
  ASSERT_NE(good, nullptr);
  EXPECT_EQ(good->family, Family::Normal);
  EXPECT_EQ(good->param("depth"), nullptr);  // no height field: no followed depth
  for (const char* bad : {"bad_n1", "bad_n2", "bad_n3", "bad_n4", "bad_n5", "bad_n6", "bad_n7", "bad_n8"}) EXPECT_EQ(reg.find(bad), nullptr) << bad;
  ASSERT_NE(reg.find("bump"), nullptr);
  EXPECT_EQ(reg.find("bump")->family, Family::Normal);  // still the built-in stage file
  EXPECT_FALSE(reg.find("bump")->user);
  ASSERT_NE(reg.find("numeric_cmp"), nullptr);
  // The good one generates valid code: the comparison is a GLSL bool, the file shared (no per-node macros).
  Graph g = test::make_material("pom", test::Normals::NormalMap);
  for (Node& n : g.nodes)
    if (n.type == "normal_map") {
      n.type = "good_normal";
      n.params = {{"flip", Value::e("yes")}};
    }
  CodegenResult r = generate(g, Target::GLSL450, "user.json");
  for (const auto& x : r.diagnostics) ADD_FAILURE() << format(x);
  ASSERT_TRUE(r.shader);
  EXPECT_NE(r.shader->fragment.text.find("relief_good_normal(t_n"), std::string::npos);
  EXPECT_NE(r.shader->fragment.text.find(", relief_TBN, true);"), std::string::npos);
  EXPECT_TRUE(check_shader(*r.shader).ok);
  fs::remove_all(dir);
}

// A user stage cannot make a loop unbounded (issue 29, part 4): a `while` loop and a loop with a bound computed at
// run time are refused at their lines; a loop bounded by a parameter's @define runs at most the parameter's
// declared maximum (the trace's own fetch count), and the generated code clamps the bound to the declared range, so
// that a host setting the uniform past it cannot raise it (Relief itself refuses such a value).
TEST_F(UserStages, AUserStageCannotMakeALoopUnbounded) {
  fs::path dir = temp_dir("loops");
  auto stage = [](const std::string& id, const std::string& loop) {
    return "// @stage " + id + "\n// @title Loops\n// @cost n fetches\n// @failure none\n// @functions relief_" + id +
           "\n// @param steps int 8 1 64 -- fetches\n// @define RELIEF_" + id + "_STEPS $steps\n// @call relief_" + id +
           "($start, $delta, $dx, $dy, $hit_d)\n"
           "vec2 relief_" + id + "(vec2 start, vec2 delta, vec2 dx, vec2 dy, out float hit_d) {\n"
           "    float h = 0.0;\n" + loop +
           "    hit_d = 1.0 - h;\n"
           "    return start - hit_d * delta;\n}\n";
  };
  write(dir / "hostile.glsl", stage("hostile", "    while (h >= -1.0) h -= RELIEF_HEIGHT(start, dx, dy);\n"));
  write(dir / "runtime_bound.glsl", stage("runtime_bound", "    int n = int(RELIEF_HEIGHT(start, dx, dy) * 1e9);\n"
                                                           "    for (int i = 0; i < n; ++i) h += 1e-9;\n"));
  write(dir / "bounded.glsl", stage("bounded", "    for (int i = 0; i < RELIEF_bounded_STEPS; ++i) h = max(h, RELIEF_HEIGHT(start - 0.01 * float(i) * delta, dx, dy));\n"));
  Diagnostics ds = Registry::reload({dir});
  auto at = [&](const std::string& file) -> const Diagnostic* {
    for (const auto& d : ds)
      if (fs::path(d.file).filename() == file) return &d;
    return nullptr;
  };
  const Diagnostic* d = at("hostile.glsl");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 11);
  EXPECT_NE(format(*d).find("hostile.glsl:11: ") , std::string::npos) << format(*d);
  EXPECT_NE(d->message.find("`while` loop"), std::string::npos) << d->message;
  d = at("runtime_bound.glsl");
  ASSERT_NE(d, nullptr);
  EXPECT_EQ(d->line, 12);
  EXPECT_EQ(at("bounded.glsl"), nullptr) << format(*at("bounded.glsl"));
  const Registry& reg = Registry::instance();
  EXPECT_EQ(reg.find("hostile"), nullptr);
  EXPECT_EQ(reg.find("runtime_bound"), nullptr);
  ASSERT_NE(reg.find("bounded"), nullptr);

  // The bound is the parameter's declared range, in the generated code too.
  Graph g = test::make_material("bounded", test::Normals::FromHeight);
  CodegenResult r = generate(g, Target::GLSL450, "loops.json");
  ASSERT_TRUE(r.shader);
  EXPECT_NE(r.shader->fragment.text.find(", 1, 64)"), std::string::npos) << "no clamp of the loop's bound";
  EXPECT_TRUE(check_shader(*r.shader).ok);

  // Traced at the declared maximum it fetches 64 times; a value past it is refused before any shader runs.
  std::string err;
  auto img = load_image(test::texture("stones_height.png"), &err);
  ASSERT_TRUE(img) << err;
  auto loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  for (int steps : {64, 100000}) {
    SCOPED_TRACE(steps);
    test::Builder b;
    int out = b.node("output"), shade = b.node("shade");
    b.link(shade, "color", out, "color");
    int tex = b.node("texture", {{"file", Value::tex(test::texture("stones_height.png").string())}});
    int h = b.node("height");
    int s = b.node("bounded", {{"depth", Value::f(0.05)}, {"steps", Value::i(steps)}});
    b.link(tex, "tex", h, "map").link(h, "field", s, "field");
    bench::MaterialStage probe;
    ASSERT_TRUE(bench::find_material_stage(b.g, s, &probe, &err)) << err;
    gl::Tracer tracer(loader);
    bool built = tracer.set_stage(probe.graph, probe.stage, "test", &err, false);
    if (steps > 64) {
      EXPECT_FALSE(built);
      EXPECT_NE(err.find("parameter steps: 100000 is outside [1, 64]"), std::string::npos) << err;
      continue;
    }
    ASSERT_TRUE(built) << err;
    bench::Measurement m;
    ASSERT_TRUE(bench::measure(tracer, probe, probe.sampler(*img), 8, view_vector(60, 30), &m, &err)) << err;
    EXPECT_LE(m.metrics.fetches, 64.0 + 1e-9) << "steps " << steps;
    EXPECT_GE(m.metrics.fetches, 64.0 - 1e-9) << "steps " << steps;
  }
  fs::remove_all(dir);
}

// A @call that does not fit its function (a wrong argument count) loads (the header cannot know), and glslang's
// error names the stage file's @call line, not only a generated line (issue 29, part 3).
TEST_F(UserStages, ACallErrorNamesTheStageFilesCallLine) {
  fs::path dir = temp_dir("call-arity");
  std::string text = minimal_stage("arity");
  text.replace(text.find("($start, $delta, $gain, $dx, $dy, $hit_d)"), 41, "($start, $delta, $dx, $dy, $hit_d)");
  write(dir / "arity.glsl", text);
  ASSERT_TRUE(Registry::reload({dir}).empty());
  Graph g = test::make_material("arity", test::Normals::FromHeight);
  CodegenResult r = generate(g, Target::GLSL450, "arity.json");
  ASSERT_TRUE(r.shader);
  ShaderCheck c = check_shader(*r.shader);
  EXPECT_FALSE(c.ok);
  bool named = false;
  for (const auto& d : c.diagnostics) {
    if (d.severity != "error") continue;
    named |= fs::path(d.file).filename() == "arity.glsl" && d.file_line == 7;  // the @call line
    EXPECT_NE(format_with_context(d, *r.shader).find("arity.glsl:7"), std::string::npos) << format_with_context(d, *r.shader);
  }
  EXPECT_TRUE(named) << "no error named arity.glsl:7";
  fs::remove_all(dir);
}

// A material records the user stage files it uses (path and content hash), so that a stage missing or changed
// since it was saved is reported as such (issue 29, part 3).
TEST_F(UserStages, AMaterialRecordsItsUserStagesAndSaysWhenOneIsMissingOrChanged) {
  fs::path dir = temp_dir("records");
  fs::create_directories(dir / "stages");
  write(dir / "stages" / "rec.glsl", minimal_stage("rec_stage"));
  ASSERT_TRUE(Registry::reload({dir / "stages"}).empty());
  Graph g = test::make_material("rec_stage", test::Normals::FromHeight);
  g.base_dir = dir;
  std::string text = serialize_material(g);
  auto j = nlohmann::json::parse(text);
  ASSERT_TRUE(j.contains("stages")) << text;
  EXPECT_EQ(j["stages"].size(), 1u) << "only user stages are recorded";
  EXPECT_EQ(j["stages"]["rec_stage"]["file"], "stages/rec.glsl");
  EXPECT_EQ(j["stages"]["rec_stage"]["hash"], content_hash(minimal_stage("rec_stage")));
  LoadResult lr = parse_material(text, "m.json", dir);
  ASSERT_TRUE(lr.graph);
  EXPECT_EQ(serialize_material(*lr.graph), text);  // it round-trips
  auto has = [](const Diagnostics& ds, const std::string& code, const std::string& text, Diagnostic::Severity sev) {
    for (const auto& d : ds)
      if (d.code == code && d.severity == sev && d.message.find(text) != std::string::npos) return true;
    return false;
  };
  EXPECT_FALSE(has(validate(*lr.graph, "m.json"), "stage-changed", "", Diagnostic::Severity::Warning));

  // Changed since: a warning that names both.
  write(dir / "stages" / "rec.glsl", minimal_stage("rec_stage") + "// edited after the save\n");
  ASSERT_TRUE(Registry::reload({dir / "stages"}).empty());
  Diagnostics ds = validate(*lr.graph, "m.json");
  EXPECT_TRUE(has(ds, "stage-changed", "differs from the one this material was saved with (stages/rec.glsl, fnv1a64:",
                  Diagnostic::Severity::Warning)) << (ds.empty() ? "" : format(ds[0]));

  // Missing: an error that says the material was saved with it, and where stages are looked for.
  Registry::reload({});
  ds = validate(*lr.graph, "m.json");
  EXPECT_TRUE(has(ds, "unknown-node-type", "the user stage \"rec_stage\" this material was saved with (stages/rec.glsl) is not loaded",
                  Diagnostic::Severity::Error)) << (ds.empty() ? "" : format(ds[0]));
  EXPECT_TRUE(has(ds, "unknown-node-type", "--stages DIR or RELIEF_STAGES", Diagnostic::Severity::Error));
  // Saved again without the stage loaded, the record stays.
  EXPECT_NE(serialize_material(*lr.graph).find("\"rec_stage\": {"), std::string::npos);
  fs::remove_all(dir);
}

// The texel helpers of docs/STAGES.md ("Helpers"): one texel of a level at an integer coordinate (wrapped as the
// texture wraps), a level's size, the level count and where a uv falls in a level's texels, each used by a test
// stage and checked against the image and its mips computed here; a material that names none of them has no
// helper code (issue 29, part 3).
TEST_F(UserStages, TheTexelHelpersFetchOneTexelOfALevelWrappedAsTheTexture) {
  fs::path dir = temp_dir("texels");
  write(dir / "texels.glsl",
        "// @stage texels\n// @title Texel helpers\n// @cost 1 fetch\n// @failure none\n// @functions relief_texels_test\n"
        "// @param level int 0 0 15 -- the mip level read\n"
        "// @param shift int 0 -64 64 -- texels added to x before the fetch\n"
        "// @call relief_texels_test($uv, $level, $shift, $hit_d)\n"
        "vec2 relief_texels_test(vec2 uv, int level, int shift, out float hit_d) {\n"
        "    ivec2 t = ivec2(floor(RELIEF_HEIGHT_COORD(uv, level))) + ivec2(shift, 0);\n"
        "    hit_d = 1.0 - RELIEF_HEIGHT_FETCH(t, level);\n"
        "    ivec2 s = RELIEF_HEIGHT_SIZE(level);\n"
        "    return vec2(float(s.x) + 1000.0 * float(RELIEF_HEIGHT_LEVELS()), float(s.y));\n"
        "}\n");
  ASSERT_TRUE(Registry::reload({dir}).empty());

  // An 8x4 map of distinct heights and its mips, 2x2 means down to 1x1 (what glGenerateMipmap makes of floats).
  std::vector<Image> mips{Image(8, 4, 1)};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) mips[0].at(x, y, 0) = float(1 + x + 8 * y) / 64.0f;
  while (mips.back().width > 1 || mips.back().height > 1) {
    const Image& a = mips.back();
    Image b(std::max(1, a.width / 2), std::max(1, a.height / 2), 1);
    for (int y = 0; y < b.height; ++y)
      for (int x = 0; x < b.width; ++x) {
        double sum = 0;
        int n = 0;
        for (int dy = 0; dy < 2; ++dy)
          for (int dx = 0; dx < 2; ++dx)
            if (2 * x + dx < a.width && 2 * y + dy < a.height) sum += a.at(2 * x + dx, 2 * y + dy, 0), ++n;
        b.at(x, y, 0) = float(sum / n);
      }
    mips.push_back(b);
  }
  ASSERT_EQ(mips.size(), 4u);
  fs::path map = dir / "map.exr";
  std::string err;
  ASSERT_TRUE(save_exr(map, mips[0], {}, &err)) << err;
  auto loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  // Where texel t of a level of size n lands under each wrap (GL's rules).
  auto wrapped = [](int t, int n, const std::string& wrap) {
    if (wrap == "clamp") return std::clamp(t, 0, n - 1);
    int period = wrap == "mirror" ? 2 * n : n;
    int r = ((t % period) + period) % period;
    return r < n ? r : period - 1 - r;
  };
  const int n = 8;
  for (const std::string wrap : {"repeat", "clamp", "mirror"})
    for (int level : {0, 1, 3})
      for (int shift : {0, -3, 11}) {
        SCOPED_TRACE(wrap + ", level " + std::to_string(level) + ", shift " + std::to_string(shift));
        test::Builder b;
        int out = b.node("output"), shade = b.node("shade");
        b.link(shade, "color", out, "color");
        int tex = b.node("texture", {{"file", Value::tex(map.string())}, {"wrap", Value::e(wrap)}});
        int h = b.node("height");
        int s = b.node("texels", {{"level", Value::i(level)}, {"shift", Value::i(shift)}});
        b.link(tex, "tex", h, "map").link(h, "field", s, "field");
        gl::Tracer tracer(loader);
        ASSERT_TRUE(tracer.set_stage(b.g, s, "test", &err)) << err;
        Image hits;
        ASSERT_TRUE(tracer.run(n, glm::vec3(0, 0, 1), &hits, &err)) << err;
        const Image& m = mips[size_t(level)];
        for (int j = 0; j < n; ++j)
          for (int i = 0; i < n; ++i) {
            double u = (i + 0.5) / n, v = (j + 0.5) / n;
            int tx = wrapped(int(std::floor(u * m.width)) + shift, m.width, wrap), ty = int(std::floor(v * m.height));
            ASSERT_NEAR(1.0 - hits.at(i, j, 2), m.at(tx, ty, 0), 1e-6) << "entry " << i << "," << j;
            ASSERT_EQ(hits.at(i, j, 0), float(m.width + 1000 * 4));  // the level's size and the level count
            ASSERT_EQ(hits.at(i, j, 1), float(m.height));
            ASSERT_EQ(hits.at(i, j, 3), 1.0f);  // one fetch, counted
          }
      }

  // In a material, the generated code holds the helpers and is valid on every target.
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult r = generate(test::make_material("texels", test::Normals::FromHeight), t, "texels.json");
    for (const auto& d : r.diagnostics) ADD_FAILURE() << format(d);
    ASSERT_TRUE(r.shader);
    EXPECT_NE(r.shader->fragment.text.find("relief_texels_fetch_n"), std::string::npos);
    ShaderCheck c = check_shader(*r.shader);
    for (const auto& d : c.diagnostics) ADD_FAILURE() << d.stage << ":" << d.line << ": " << d.message;
    EXPECT_TRUE(c.ok);
  }
  // A material whose stages name no helper generates none.
  Graph plain = test::make_material("pom", test::Normals::FromHeight);
  CodegenResult r = generate(plain, Target::GLSL450, "pom.json");
  ASSERT_TRUE(r.shader);
  EXPECT_EQ(r.shader->fragment.text.find("relief_texels"), std::string::npos);
  fs::remove_all(dir);
}

// The `relief` stage's end (the line through the last bracket's ends) against Bevy's rule (the last bracket's
// midpoint, tests/stages/bevy_relief.glsl) at equal fetches, on every bench map, where the linear search
// brackets the first crossing (30-80 deg at the default 8/32 steps; docs/BENCHMARKS.md has 0-89 deg) (issue 29,
// part 7).
TEST_F(UserStages, TheReliefStageEndsCloserThanBevysMidpointAtEqualFetches) {
  ASSERT_TRUE(Registry::reload({fs::path(RELIEF_TEST_DIR) / "stages"}).empty());
  auto loader = [](const fs::path& p, std::string* e) { return load_image(p, e); };
  std::string err;
  for (const char* map : {"smooth", "spikes", "steps", "noise", "npot"}) {
    fs::path file = test::texture(std::string(map) + "_height.png");
    auto img = load_image(file, &err);
    ASSERT_TRUE(img) << err;
    for (double angle : {30.0, 60.0, 80.0}) {
      bench::Metrics m[2];
      int k = 0;
      for (const char* stage : {"relief", "bevy_relief"}) {
        test::Builder b;
        int out = b.node("output"), shade = b.node("shade");
        b.link(shade, "color", out, "color");
        int tex = b.node("texture", {{"file", Value::tex(file.string())}});
        int h = b.node("height");
        int s = b.node(stage, {{"depth", Value::f(0.05)}});
        b.link(tex, "tex", h, "map").link(h, "field", s, "field");
        bench::MaterialStage probe;
        ASSERT_TRUE(bench::find_material_stage(b.g, s, &probe, &err)) << err;
        gl::Tracer tracer(loader);
        ASSERT_TRUE(tracer.set_stage(probe.graph, probe.stage, "test", &err)) << err;
        bench::Measurement mm;
        ASSERT_TRUE(bench::measure(tracer, probe, probe.sampler(*img), 32, view_vector(angle, 30), &mm, &err)) << err;
        m[k++] = mm.metrics;
      }
      SCOPED_TRACE(std::string(map) + " at " + std::to_string(angle) + " deg");
      EXPECT_NEAR(m[0].fetches, m[1].fetches, 1e-9);  // equal fetches
      EXPECT_LE(m[0].p95, m[1].p95);
      EXPECT_LE(m[0].mean, m[1].mean);
      if (m[1].p95 > 1e-3) {
        EXPECT_LT(m[0].p95, 0.5 * m[1].p95);  // not merely equal where Bevy's end is off
      }
    }
  }
}
