// The material file: parsing, canonical saving, byte-identical round trips, upgrades, atomic saves.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fstream>

#include "core/util/atomic_file.hpp"
#include "core/model/material_io.hpp"
#include "core/model/validate.hpp"
#include "helpers.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::string s, e;
  EXPECT_TRUE(read_file(p, &s, &e)) << e;
  return s;
}
fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("relief-test-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

TEST(Material, EveryShippedMaterialRoundTripsByteIdentical) {
  int count = 0;
  for (const auto& e : fs::directory_iterator(test::assets_dir() / "materials")) {
    if (e.path().extension() != ".json") continue;
    ++count;
    std::string text = slurp(e.path());
    LoadResult r = load_material(e.path());
    ASSERT_TRUE(r.graph) << e.path();
    EXPECT_TRUE(r.diagnostics.empty()) << format(r.diagnostics.front());
    EXPECT_EQ(serialize_material(*r.graph), text) << e.path() << " is not in canonical form";
  }
  EXPECT_GE(count, 1);
}

TEST(Material, SaveLoadSaveIsStable) {
  Graph g = test::make_material("pom", test::Normals::NormalMap);
  g.name = "round trip \"quoted\" \u00e9";
  g.nodes[1].label = "a label with\nnewline";
  g.nodes[2].x = 0.1;
  g.nodes[2].y = -1234.5678;
  std::string a = serialize_material(g);
  LoadResult r = parse_material(a, "mem", g.base_dir);
  ASSERT_TRUE(r.graph);
  ASSERT_TRUE(r.diagnostics.empty()) << format(r.diagnostics.front());
  EXPECT_EQ(serialize_material(*r.graph), a);
  EXPECT_EQ(r.graph->nodes[1].label, "a label with\nnewline");
  EXPECT_DOUBLE_EQ(r.graph->nodes[2].x, 0.1);
}

TEST(Material, EmbeddedDefaultIsTheShippedFile) {
  LoadResult r = load_default_material();
  ASSERT_TRUE(r.graph);
  EXPECT_EQ(serialize_material(*r.graph), slurp(test::assets_dir() / "materials" / "default.json"));
  // Texture paths resolve against the assets folder.
  const Node* tex = r.graph->find(1);
  ASSERT_TRUE(tex);
  EXPECT_TRUE(fs::exists(r.graph->resolve(tex->params.at("file").str)));
}

TEST(Material, Format1UpgradesOnLoad) {
  const char* v1 = R"({"format": 1, "nodes": [
      {"id": 1, "type": "shade", "position": {"x": 3, "y": 4}},
      {"id": 2, "type": "output"}],
    "links": [[1, "color", 2, "color"]]})";
  LoadResult r = parse_material(v1, "old.json", ".");
  ASSERT_TRUE(r.graph);
  EXPECT_TRUE(r.diagnostics.empty()) << format(r.diagnostics.front());
  ASSERT_EQ(r.graph->links.size(), 1u);
  EXPECT_EQ(r.graph->links[0].from, (Endpoint{1, "color"}));
  EXPECT_EQ(r.graph->links[0].to, (Endpoint{2, "color"}));
  EXPECT_DOUBLE_EQ(r.graph->find(1)->x, 3.0);
  EXPECT_NE(serialize_material(*r.graph).find("\"format\": 2"), std::string::npos);
}

TEST(Material, NewerFormatIsRefusedClearly) {
  LoadResult r = parse_material(R"({"format": 99, "nodes": []})", "future.json", ".");
  EXPECT_FALSE(r.graph);
  ASSERT_EQ(r.diagnostics.size(), 1u);
  std::string msg = format(r.diagnostics[0]);
  EXPECT_NE(msg.find("future.json"), std::string::npos);
  EXPECT_NE(msg.find("newer"), std::string::npos);
  EXPECT_NE(msg.find("99"), std::string::npos);
}

TEST(Material, BadFilesNameTheFieldAndNode) {
  struct Case { const char* text; const char* expect; };
  Case cases[] = {
      {"{not json", "malformed JSON"},
      {"[]", "top level"},
      {R"({"nodes": []})", "format"},
      {R"({"format": 2})", "nodes"},
      {R"({"format": 2, "nodes": [{"type": "shade"}]})", "nodes[0].id"},
      {R"({"format": 2, "nodes": [{"id": 4, "type": "pom", "params": {"depth": "deep"}}]})", "depth"},
      {R"({"format": 2, "nodes": [{"id": 4, "type": "pom", "params": {"min_steps": 2.5}}]})", "whole number"},
      {R"({"format": 2, "nodes": [{"id": 4, "type": "pom", "params": {"bogus": 1}}]})", "bogus"},
      {R"({"format": 2, "nodes": [{"id": 4, "type": "pom", "colour": 1}]})", "colour"},
      {R"({"format": 2, "nodes": [], "extra": 1})", "extra"},
      {R"({"format": 2, "nodes": [], "links": [{"from": [1], "to": [2, "x"]}]})", "links[0]"},
  };
  for (const auto& c : cases) {
    LoadResult r = parse_material(c.text, "bad.json", ".");
    ASSERT_FALSE(r.diagnostics.empty()) << c.text;
    bool found = false;
    for (const auto& d : r.diagnostics) {
      std::string msg = format(d);
      EXPECT_EQ(msg.rfind("bad.json: ", 0), 0u) << msg;
      found |= msg.find(c.expect) != std::string::npos;
    }
    EXPECT_TRUE(found) << c.text << " -> " << format(r.diagnostics[0]);
  }
  // Parameter problems name the node.
  LoadResult r = parse_material(R"({"format": 2, "nodes": [{"id": 4, "type": "pom", "params": {"depth": "deep"}}]})",
                                "bad.json", ".");
  EXPECT_NE(format(r.diagnostics[0]).find("node 4 (pom)"), std::string::npos) << format(r.diagnostics[0]);
}

TEST(Material, MissingFileIsAnError) {
  LoadResult r = load_material("/nonexistent/relief/material.json");
  EXPECT_FALSE(r.graph);
  ASSERT_FALSE(r.diagnostics.empty());
  EXPECT_NE(format(r.diagnostics[0]).find("/nonexistent/relief/material.json"), std::string::npos);
}

TEST(AtomicFile, WritesAndReplaces) {
  fs::path d = temp_dir("atomic");
  fs::path f = d / "m.json";
  std::string err;
  ASSERT_TRUE(write_file_atomic(f, "one", &err)) << err;
  ASSERT_TRUE(write_file_atomic(f, "two", &err)) << err;
  EXPECT_EQ(slurp(f), "two");
  // No temporary files are left behind.
  int entries = 0;
  for (auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 1);
  fs::remove_all(d);
}

TEST(AtomicFile, FailedSaveLeavesThePreviousFileByteIdentical) {
  fs::path d = temp_dir("failsave");
  fs::path f = d / "m.json";
  std::string err;
  ASSERT_TRUE(write_file_atomic(f, "precious contents\n", &err));
  // The rename cannot replace a directory: the write fails after the data went to the temporary file.
  fs::create_directories(d / "dir.json");
  EXPECT_FALSE(write_file_atomic(d / "dir.json", "x", &err));
  EXPECT_NE(err.find("dir.json"), std::string::npos) << err;
  EXPECT_TRUE(fs::is_directory(d / "dir.json"));
  // The folder vanished before the save: nothing can be created, the error names the file.
  EXPECT_FALSE(write_file_atomic(d / "gone" / "m.json", "x", &err));
  EXPECT_NE(err.find("gone"), std::string::npos) << err;
  if (::geteuid() != 0) {  // root ignores permissions
    ::chmod(d.c_str(), 0555);
    EXPECT_FALSE(write_file_atomic(f, "new contents", &err));
    ::chmod(d.c_str(), 0755);
  }
  EXPECT_EQ(slurp(f), "precious contents\n");
  int entries = 0;
  for (auto& e : fs::directory_iterator(d)) (void)e, ++entries;
  EXPECT_EQ(entries, 2) << "a temporary file was left behind";
  fs::remove_all(d);
}

// A misspelt parameter or port inside a material is named with the closest one the node type has.
TEST(Material, MisspeltParameterAndPortSuggestTheRealOne) {
  LoadResult r = parse_material(R"({"format": 2, "nodes": [
      {"id": 1, "type": "texture", "params": {"file": "h.png"}},
      {"id": 2, "type": "height"},
      {"id": 3, "type": "pom", "params": {"depht": 0.05}},
      {"id": 4, "type": "shade"}, {"id": 5, "type": "output"}],
    "links": [{"from": [1, "tex"], "to": [2, "mapp"]}, {"from": [2, "field"], "to": [3, "field"]},
              {"from": [4, "color"], "to": [5, "color"]}]})",
                                "typo.json", ".");
  std::string all;
  for (const auto& d : r.diagnostics) all += format(d) + "\n";
  EXPECT_NE(all.find("has no parameter \"depht\" (did you mean depth?)"), std::string::npos) << all;
  ASSERT_TRUE(r.graph);
  std::string links;
  for (const auto& d : validate(*r.graph, "typo.json")) links += format(d) + "\n";
  EXPECT_NE(links.find("has no input port \"mapp\" (did you mean map?)"), std::string::npos) << links;
}
