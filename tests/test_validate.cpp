// One test per invalid-graph class: each gives a clear message naming the node (and port), no crash.
#include <gtest/gtest.h>

#include <cmath>

#include "core/codegen/codegen.hpp"
#include "core/model/validate.hpp"
#include "helpers.hpp"

using namespace relief;

namespace {
Graph valid() { return test::make_material("pom", test::Normals::NormalMap); }

// Expects exactly the class `code` among the errors, on `node` (and `port`); returns the message.
std::string expect_error(const Graph& g, const std::string& code, int node, const std::string& port = "") {
  Diagnostics ds = validate(g, "m.json");
  for (const auto& d : ds)
    if (d.code == code && d.severity == Diagnostic::Severity::Error) {
      EXPECT_EQ(d.node, node) << format(d);
      if (!port.empty()) {
        EXPECT_EQ(d.port, port) << format(d);
      }
      std::string msg = format(d);
      EXPECT_EQ(msg.rfind("m.json: ", 0), 0u) << msg;
      if (node >= 0) {
        EXPECT_NE(msg.find("node " + std::to_string(node)), std::string::npos) << msg;
      }
      // Code generation refuses the graph too, with the same diagnostics.
      EXPECT_FALSE(generate(g, Target::GLSL450, "m.json").shader);
      return msg;
    }
  ADD_FAILURE() << "no " << code << " error; got " << ds.size() << " diagnostics"
                << (ds.empty() ? "" : ": " + format(ds[0]));
  return "";
}

int node_of_type(const Graph& g, const std::string& type) {
  for (const auto& n : g.nodes)
    if (n.type == type) return n.id;
  return -1;
}
}  // namespace

TEST(Validate, ValidGraphHasNoDiagnostics) {
  Diagnostics ds = validate(valid(), "m.json");
  EXPECT_TRUE(ds.empty()) << format(ds[0]);
}

TEST(Validate, UnknownNodeType) {
  Graph g = valid();
  g.nodes[2].type = "warp_drive";
  std::string msg = expect_error(g, "unknown-node-type", g.nodes[2].id);
  EXPECT_NE(msg.find("warp_drive"), std::string::npos);
  // It names the folders searched and how to add a stage (issue 29, part 3).
  EXPECT_NE(msg.find("stages (Relief's)"), std::string::npos) << msg;
  EXPECT_NE(msg.find("// @stage warp_drive"), std::string::npos) << msg;
  EXPECT_NE(msg.find("--stages DIR or RELIEF_STAGES"), std::string::npos) << msg;
}

TEST(Validate, MissingRequiredInput) {
  Graph g = valid();
  int pom = node_of_type(g, "pom");
  std::erase_if(g.links, [&](const Link& l) { return l.to.node == pom && l.to.port == "field"; });
  std::string msg = expect_error(g, "missing-input", pom, "field");
  EXPECT_NE(msg.find("heightfield"), std::string::npos) << msg;
}

TEST(Validate, TypeMismatch) {
  Graph g = valid();
  int pom = node_of_type(g, "pom");
  int tex = node_of_type(g, "texture");
  for (auto& l : g.links)
    if (l.to.node == pom && l.to.port == "field") l.from = {tex, "tex"};
  std::string msg = expect_error(g, "type-mismatch", pom, "field");
  EXPECT_NE(msg.find("expected heightfield"), std::string::npos) << msg;
  EXPECT_NE(msg.find("sampler2D"), std::string::npos) << msg;
}

TEST(Validate, Cycle) {
  test::Builder b;
  int out = b.node("output");
  int a = b.node("normal_map");
  int c = b.node("pom");
  b.link(c, "uv", a, "uv");
  b.link(a, "normal", c, "view");  // pom.view <- normal_map.normal: a loop through both nodes
  b.link(c, "uv", c, "uv");        // and a self-loop
  (void)out;
  Diagnostics ds = validate(b.g, "m.json");
  int cycles = 0;
  for (const auto& d : ds)
    if (d.code == "cycle") {
      ++cycles;
      EXPECT_NE(format(d).find("cycle"), std::string::npos);
    }
  EXPECT_GE(cycles, 1);
  // A cycle that feeds the output does not hang the walk.
  b.link(a, "normal", b.node("shade"), "normal");
  std::vector<int> order = reachable_post_order(b.g);
  EXPECT_LE(order.size(), b.g.nodes.size());
}

TEST(Validate, DanglingLink) {
  Graph g = valid();
  g.links.push_back({{999, "tex"}, {node_of_type(g, "height"), "uv"}});
  std::string msg = expect_error(g, "dangling-link", node_of_type(g, "height"), "uv");
  EXPECT_NE(msg.find("999"), std::string::npos) << msg;
  Graph g2 = valid();
  g2.links.push_back({{node_of_type(g2, "pom"), "nonexistent"}, {node_of_type(g2, "height"), "uv"}});
  msg = expect_error(g2, "dangling-link", node_of_type(g2, "pom"), "nonexistent");
  EXPECT_NE(msg.find("no output port"), std::string::npos) << msg;
}

TEST(Validate, DuplicateId) {
  Graph g = valid();
  Node dup = g.nodes[3];
  g.nodes.push_back(dup);
  std::string msg = expect_error(g, "duplicate-id", dup.id);
  EXPECT_NE(msg.find("duplicate"), std::string::npos);
}

TEST(Validate, OutOfRangeParameter) {
  Graph g = valid();
  int pom = node_of_type(g, "pom");
  g.find(pom)->params["max_steps"] = Value::i(100000);
  std::string msg = expect_error(g, "out-of-range", pom);
  EXPECT_NE(msg.find("max_steps"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[1, 256]"), std::string::npos) << msg;
  g.find(pom)->params["max_steps"] = Value::i(32);
  g.find(pom)->params["depth"] = Value::f(std::nan(""));
  msg = expect_error(g, "out-of-range", pom);
  EXPECT_NE(msg.find("finite"), std::string::npos) << msg;
  g.find(pom)->params["depth"] = Value::f(0.1);
  int nm = node_of_type(g, "normal_map");
  g.find(nm)->params["convention"] = Value::e("metal");
  msg = expect_error(g, "out-of-range", nm);
  EXPECT_NE(msg.find("opengl"), std::string::npos) << msg;
}

TEST(Validate, MissingTextureFile) {
  Graph g = valid();
  int tex = node_of_type(g, "texture");
  g.find(tex)->params["file"] = Value::tex("../textures/no_such_file.png");
  std::string msg = expect_error(g, "missing-texture", tex);
  EXPECT_NE(msg.find("no_such_file.png"), std::string::npos) << msg;
}

TEST(Validate, NoOutputNode) {
  Graph g = valid();
  std::erase_if(g.nodes, [](const Node& n) { return n.type == "output"; });
  expect_error(g, "no-output", -1);
}

TEST(Validate, UnreachableProblemsAreWarnings) {
  Graph g = valid();
  test::Builder b;
  b.g = g;
  b.node("pom");  // unconnected: its missing input is only a warning
  Diagnostics ds = validate(b.g, "m.json");
  ASSERT_EQ(ds.size(), 1u);
  EXPECT_EQ(ds[0].severity, Diagnostic::Severity::Warning);
  EXPECT_FALSE(has_errors(ds));
}

TEST(Validate, ADeepReliefIsAWarningNotAnError) {
  // depth up to 10 is valid (the range), but above the slider's 0.3 it is a warning saying what goes wrong.
  Graph g = valid();
  int pom = node_of_type(g, "pom");
  g.find(pom)->params["depth"] = Value::f(2.0);
  Diagnostics ds = validate(g, "m.json");
  EXPECT_FALSE(has_errors(ds));
  bool warned = false;
  for (const auto& d : ds) warned |= d.code == "unusual-value" && d.node == pom && d.message.find("noise") != std::string::npos;
  EXPECT_TRUE(warned);
  g.find(pom)->params["depth"] = Value::f(0.3);
  for (const auto& d : validate(g, "m.json")) EXPECT_NE(d.code, "unusual-value") << format(d);
  // The slider range is declared beside the valid range.
  const ParamDesc* p = Registry::instance().find("pom")->param("depth");
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p->soft_max, 0.3);
  EXPECT_EQ(p->max, 10.0);
}

TEST(Validate, NormalStagesFollowTheDisplacementDepthUnlessTold) {
  Graph g = test::make_material("pom", test::Normals::FromHeight);
  int pom = node_of_type(g, "pom"), nfh = node_of_type(g, "normal_from_height");
  CodegenResult r = generate(g, Target::GLSL450, "m.json");
  ASSERT_TRUE(r.shader);
  std::string follow = "relief_TBN, u_n" + std::to_string(pom) + "_depth,";
  EXPECT_NE(r.shader->fragment.text.find(follow), std::string::npos);
  g.find(nfh)->params["follow_depth"] = Value::b(false);
  r = generate(g, Target::GLSL450, "m.json");
  ASSERT_TRUE(r.shader);
  EXPECT_NE(r.shader->fragment.text.find("relief_TBN, u_n" + std::to_string(nfh) + "_depth,"), std::string::npos);
}
