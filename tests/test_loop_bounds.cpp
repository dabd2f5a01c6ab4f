// The loop check of user stage files (core/stages/loop_bounds.hpp): what it refuses, at which line, what it
// accepts, and that every shipped stage keeps the rule it enforces.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/stages/loop_bounds.hpp"
#include "core/util/paths.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {

stage_loops::Names names() {
  stage_loops::Names n;
  n.constants["CAP"] = 64;
  n.params["STEPS"] = {1, 256};
  return n;
}

std::vector<stage_loops::Problem> check(const std::string& body) { return stage_loops::check(body, names()); }

std::string text_of(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

TEST(StageLoops, RefusesLoopsItCannotBoundAtTheirLine) {
  struct Case {
    const char* glsl;
    int line;
    const char* says;
  };
  const Case cases[] = {
      {"float f(float h) {\n  while (h >= -1.0) h -= 0.001;\n  return h;\n}\n", 2, "`while` loop"},
      {"float f(float h) {\n  do { h *= 0.5; }\n  while (h > 0.0);\n  return h;\n}\n", 2, "`do` loop"},
      {"void f(int n) {\n  for (int i = 0; i < n; ++i) {}\n}\n", 2, "something other than a constant"},
      {"void f() {\n  for (;;) {}\n}\n", 2, "does not start with int I = A"},
      {"void f(int a) {\n  for (int i = a; i < 8; ++i) {}\n}\n", 2, "starts i at something other than a constant"},
      {"void f() {\n  for (int i = 0; i < 8; i += 0) {}\n}\n", 2, "positive constant"},
      {"void f() {\n  for (int i = 8; i > 0; --i) {}\n}\n", 2, "does not test i < B"},
      {"void f() {\n  for (int i = 0; i < 100000000; ++i) {}\n}\n", 2, "more than 65536"},
      {"void f() {\n  for (int i = 0; i < 2048; ++i)\n    for (int j = 0; j < 1024; ++j) {}\n}\n", 3, "2048 x 1024 times"},
      {"void f() {\n  for (int i = 0; i < 16; ++i) {\n    i = 0;\n  }\n}\n", 3, "assigns its variable i"},
      {"void f() {\n  for (int i = 0; i < 16; ++i) { i--; }\n}\n", 2, "assigns its variable i"},
      {"#define FOREVER for (;;)\nvoid f() { FOREVER {} }\n", 1, "does not start with int I = A"},
      {"void f() {\n  for (int i = -2147483647; i < 10; ++i) {}\n}\n", 2, "more than 65536"},
  };
  for (const auto& c : cases) {
    auto ps = check(c.glsl);
    ASSERT_FALSE(ps.empty()) << c.glsl;
    EXPECT_EQ(ps[0].line, c.line) << c.glsl;
    EXPECT_NE(ps[0].message.find(c.says), std::string::npos) << ps[0].message;
    bool how = ps[0].message.find("break") != std::string::npos || ps[0].message.find("lower the bound") != std::string::npos;
    EXPECT_TRUE(how) << "says how to write it: " << ps[0].message;
  }
}

TEST(StageLoops, AcceptsConstantBoundsAndParameterMacros) {
  const char* ok[] = {
      "void f(int n) { for (int i = 0; i < 16; ++i) { if (i >= n) break; } }",
      "void f() { for (int i = 1; i <= CAP; i++) {} }",
      "void f() { for (int i = 0; i < STEPS; i += 2) {} }",
      "void f() { for (int i = 0; 64 > i; ++i) {} }",
      "void f() { for (int i = 0; i < 1024; ++i) for (int j = 0; j < 1024; ++j) {} }",  // 2^20 in all
      "// while (true) in a comment\n/* do { } while */ void f() {}",
      "void f() { float whilst = 1.0, done = 2.0, format = 3.0; }",  // names that hold the keywords
      "void f() { for (int i = 0; i < 8; ++i) { int j = i; j += 1; } }",
  };
  for (const char* g : ok) EXPECT_TRUE(check(g).empty()) << g << ": " << check(g)[0].message;
  std::vector<std::string> used;
  stage_loops::check("void f() { for (int i = 0; i < STEPS; ++i) {} }", names(), &used);
  EXPECT_EQ(used, std::vector<std::string>{"STEPS"});  // the generator clamps it to [1, 256]
  std::map<std::string, long> consts;
  stage_loops::collect_constants("#define A 12\nconst int B = 7;\n#define C 1.5\n// #define D 9\n", &consts);
  EXPECT_EQ(consts.size(), 2u);
  EXPECT_EQ(consts["A"], 12);
  EXPECT_EQ(consts["B"], 7);
}

TEST(StageLoops, EveryShippedStageFileKeepsTheRule) {
  // Relief's own stages are trusted, yet they keep the rule user stages are held to: a constant bound and an
  // early break. The check would otherwise refuse what the documentation shows.
  fs::path shaders = resource_dirs().shaders;
  stage_loops::Names n;
  for (const char* dir : {"common", "stages"})
    for (const auto& e : fs::directory_iterator(shaders / dir)) stage_loops::collect_constants(text_of(e.path()), &n.constants);
  int files = 0;
  for (const char* dir : {"common", "stages"})
    for (const auto& e : fs::directory_iterator(shaders / dir)) {
      if (e.path().extension() != ".glsl") continue;
      for (const auto& p : stage_loops::check(text_of(e.path()), n)) ADD_FAILURE() << e.path() << ":" << p.line << ": " << p.message;
      ++files;
    }
  for (const auto& e : fs::directory_iterator(fs::path(RELIEF_TEST_DIR) / ".." / "examples" / "stages"))
    for (const auto& p : stage_loops::check(text_of(e.path()), n)) ADD_FAILURE() << e.path() << ":" << p.line << ": " << p.message;
  EXPECT_GT(files, 20);
}
