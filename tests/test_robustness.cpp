// Untrusted materials and failing disks (docs/ROBUSTNESS.md): no material text reaches generated code, a
// material cannot make Relief read outside its folder or write anywhere, and a save that fails — the disk
// full, the process killed in the middle — leaves the previous file byte-identical.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <functional>
#include <set>

#include "core/util/atomic_file.hpp"
#include "core/codegen/codegen.hpp"
#include "export/package.hpp"
#include "core/model/material_io.hpp"
#include "core/model/validate.hpp"
#include "helpers.hpp"

using namespace relief;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("relief-robust-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::string s;
  read_file(p, &s, nullptr);
  return s;
}

std::set<std::string> listing(const fs::path& d) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(d)) out.insert(fs::relative(e.path(), d).string());
  return out;
}

// Runs `body` in a child process whose files may not grow past `limit` bytes; returns its wait status.
// With SIGXFSZ ignored a write past the limit fails with EFBIG (a full disk, as the writer sees it); with
// its default action the kernel kills the child in the middle of the write.
int with_file_size_limit(rlim_t limit, bool kill_on_exceed, const std::function<int()>& body) {
  pid_t pid = ::fork();
  if (pid == 0) {
    if (!kill_on_exceed) ::signal(SIGXFSZ, SIG_IGN);
    rlimit rl{limit, limit};
    ::setrlimit(RLIMIT_FSIZE, &rl);
    ::_exit(body());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

}  // namespace

TEST(Robustness, NoStringFromAMaterialReachesGeneratedCode) {
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  Graph g = *def.graph;
  const std::string evil = "*/ } void main() { discard; } /* \n#define RELIEF_STEP_CAP 1\n";
  g.name = "name" + evil;
  for (auto& n : g.nodes) n.label = "label" + evil;
  for (Target t : {Target::GLSL450, Target::GLES300, Target::Vulkan}) {
    CodegenResult r = generate(g, t, "<test>");
    ASSERT_TRUE(r.shader) << (r.diagnostics.empty() ? "" : format(r.diagnostics[0]));
    for (const std::string* code : {&r.shader->vertex.text, &r.shader->fragment.text}) {
      EXPECT_EQ(code->find("discard; } /*"), std::string::npos) << "a label or the name reached the GLSL";
      EXPECT_EQ(code->find("name*/"), std::string::npos);
      EXPECT_EQ(code->find("label*/"), std::string::npos);
      EXPECT_EQ(code->find("stones_height.png"), std::string::npos) << "texture paths stay out of the code";
    }
  }
  // A parameter's value reaches the code only as a number the generator printed: a string where a number
  // belongs is refused when the file is read.
  std::string text = serialize_material(*def.graph);
  std::string bad = text;
  bad.replace(bad.find("\"depth\": 0.06"), 13, "\"depth\": \"0.06); discard; (\"");
  LoadResult r = parse_material(bad, "evil.json", def.graph->base_dir);
  EXPECT_TRUE(has_errors(r.diagnostics));
  // Enum choices are checked against the registry's list, so no free text becomes a macro value.
  bad = text;
  bad.replace(bad.find("\"min_steps\": 8"), 14, "\"self_shadow\": \"hard\\n#define X\"");
  r = parse_material(bad, "evil.json", def.graph->base_dir);
  ASSERT_TRUE(r.graph);
  EXPECT_TRUE(has_errors(validate(*r.graph, "evil.json")));
}

TEST(Robustness, TexturePathsStayInsideTheMaterialsFolder) {
  fs::path d = temp_dir("paths");
  fs::create_directories(d / "mat" / "textures");
  fs::copy_file(test::texture("stones_height.png"), d / "mat" / "textures" / "h.png");
  fs::copy_file(test::texture("stones_height.png"), d / "outside.png");
  auto material = [&](const std::string& path) {
    std::string text = "{\"format\": 2, \"nodes\": [{\"id\": 1, \"type\": \"texture\", \"params\": {\"file\": \"" + path +
                       "\"}}, {\"id\": 2, \"type\": \"height\"}, {\"id\": 3, \"type\": \"output\"}], \"links\": [{\"from\": "
                       "[1, \"tex\"], \"to\": [2, \"map\"]}, {\"from\": [2, \"height\"], \"to\": [3, \"color\"]}]}";
    std::ofstream(d / "mat" / "m.json", std::ios::trunc) << text;
    LoadResult r = load_material(d / "mat" / "m.json");
    EXPECT_TRUE(r.graph);
    return validate(*r.graph, "m.json");
  };
  auto refused = [](const Diagnostics& ds) {
    for (const auto& x : ds)
      if (x.code == "untrusted-path" && x.node == 1 && x.field == "file") return true;
    return false;
  };
  EXPECT_FALSE(refused(material("textures/h.png")));
  EXPECT_FALSE(refused(material("./textures/../textures/h.png")));
  EXPECT_TRUE(refused(material("../outside.png")));
  EXPECT_TRUE(refused(material((d / "outside.png").string())));
  EXPECT_TRUE(refused(material("textures/../../outside.png")));
  fs::create_directory_symlink(d, d / "mat" / "link");
  EXPECT_TRUE(refused(material("link/outside.png"))) << "a symbolic link out of the folder is followed, then refused";
  // Relief's own assets are always readable (the shipped materials use ../textures/).
  EXPECT_FALSE(refused(material(fs::relative(test::texture("stones_height.png"), d / "mat").string())));
  set_trust_texture_paths(true);
  EXPECT_FALSE(refused(material("../outside.png")));
  set_trust_texture_paths(false);
  fs::remove_all(d);
}

TEST(Robustness, ALibraryRootAllowsSiblingFolders) {
  // materials/ beside textures/ works as shipped; another folder name needs a .relief-library marker (or --root);
  // nothing reaches outside the library either way.
  fs::path d = temp_dir("library");
  fs::create_directories(d / "lib" / "textures");
  fs::create_directories(d / "lib" / "materials");
  fs::create_directories(d / "lib" / "mats");
  fs::copy_file(test::texture("stones_height.png"), d / "lib" / "textures" / "h.png");
  fs::copy_file(test::texture("stones_height.png"), d / "outside.png");
  auto refused = [&](const fs::path& folder, const std::string& path) {
    std::string text = "{\"format\": 2, \"nodes\": [{\"id\": 1, \"type\": \"texture\", \"params\": {\"file\": \"" + path +
                       "\"}}, {\"id\": 2, \"type\": \"height\"}, {\"id\": 3, \"type\": \"output\"}], \"links\": [{\"from\": "
                       "[1, \"tex\"], \"to\": [2, \"map\"]}, {\"from\": [2, \"height\"], \"to\": [3, \"color\"]}]}";
    std::ofstream(folder / "m.json", std::ios::trunc) << text;
    LoadResult r = load_material(folder / "m.json");
    if (!r.graph) {
      ADD_FAILURE() << "the material did not load";
      return false;
    }
    for (const auto& x : validate(*r.graph, "m.json"))
      if (x.code == "untrusted-path") return true;
    return false;
  };
  EXPECT_FALSE(refused(d / "lib" / "materials", "../textures/h.png"));
  EXPECT_TRUE(refused(d / "lib" / "materials", "../../outside.png"));
  EXPECT_TRUE(refused(d / "lib" / "mats", "../textures/h.png"));
  std::ofstream(d / "lib" / kLibraryMarker) << "";
  EXPECT_FALSE(refused(d / "lib" / "mats", "../textures/h.png"));
  EXPECT_TRUE(refused(d / "lib" / "mats", "../../outside.png"));
  fs::remove(d / "lib" / kLibraryMarker);
  // A materials/ folder without textures/ beside it widens nothing; nor does a marker in a folder anyone may
  // write into.
  fs::remove_all(d / "lib" / "textures");
  fs::create_directories(d / "lib" / "maps");
  fs::copy_file(test::texture("stones_height.png"), d / "lib" / "maps" / "h.png");
  EXPECT_TRUE(refused(d / "lib" / "materials", "../maps/h.png"));
  std::ofstream(d / "lib" / kLibraryMarker) << "";
  fs::permissions(d / "lib", fs::perms::others_write, fs::perm_options::add);
  EXPECT_TRUE(refused(d / "lib" / "mats", "../maps/h.png"));
  fs::permissions(d / "lib", fs::perms::others_write, fs::perm_options::remove);
  EXPECT_FALSE(refused(d / "lib" / "mats", "../maps/h.png"));
  fs::remove(d / "lib" / kLibraryMarker);
  set_library_root(d);
  EXPECT_FALSE(refused(d / "lib" / "mats", "../../outside.png"));
  set_library_root({});
  EXPECT_TRUE(refused(d / "lib" / "mats", "../../outside.png"));
  fs::remove_all(d);
}

TEST(Robustness, AMaterialCannotMakeReliefWriteAnywhereElse) {
  fs::path d = temp_dir("writes");
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  Graph g = *def.graph;
  g.name = "../../../../tmp/relief-evil";
  for (auto& n : g.nodes) n.label = "/tmp/relief-evil-label";
  PackageOptions o;
  o.targets = {PackageTarget::GLSL450, PackageTarget::GLES300, PackageTarget::SPIRV};
  PackageResult r = export_package(g, "<test>", d / "out", o);
  for (const auto& e : r.errors) ADD_FAILURE() << e;
  ASSERT_TRUE(r.ok);
  // Exactly the files export names from its own arguments (its folder, the targets, the basename and the
  // textures' own file names), and nothing else anywhere under d.
  std::set<std::string> want = {"out"};
  for (const auto& f : r.files)
    for (fs::path p = fs::relative(f, d); !p.empty() && p != "out"; p = p.parent_path()) want.insert(p.generic_string());
  EXPECT_EQ(listing(d), want);
  EXPECT_TRUE(want.count("out/material.json"));
  EXPECT_TRUE(want.count("out/spirv/material.frag.spv"));
  for (const auto& w : want) EXPECT_EQ(w.find("evil"), std::string::npos) << w;
  EXPECT_FALSE(fs::exists("/tmp/relief-evil"));
  EXPECT_FALSE(fs::exists("/tmp/relief-evil-label"));
  fs::remove_all(d);
}

TEST(Robustness, ASaveThatFailsOnAFullDiskLeavesThePreviousFileByteIdentical) {
  fs::path d = temp_dir("full");
  fs::path f = d / "m.json";
  LoadResult def = load_default_material();
  ASSERT_TRUE(def.graph);
  std::string err;
  ASSERT_TRUE(save_material(*def.graph, f, &err)) << err;
  const std::string before = slurp(f);
  Graph bigger = *def.graph;
  bigger.name = std::string(100000, 'x');  // the save needs more room than the disk has left
  int status = with_file_size_limit(4096, false, [&] {
    std::string e;
    bool ok = save_material(bigger, f, &e);
    return !ok && e.find("m.json") != std::string::npos ? 0 : 1;
  });
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the save must fail and say which file";
  EXPECT_EQ(slurp(f), before);
  EXPECT_EQ(listing(d), std::set<std::string>{"m.json"}) << "the failed save cleaned up its temporary file";
  fs::remove_all(d);
}

TEST(Robustness, ASaveKilledInTheMiddleLeavesThePreviousFileByteIdentical) {
  fs::path d = temp_dir("killed");
  fs::path f = d / "m.json";
  std::string err;
  const std::string before(5000, 'p');
  ASSERT_TRUE(write_file_atomic(f, before, &err)) << err;
  // The kernel kills the writer (SIGXFSZ) when its file passes 64 KiB: in the middle of writing 1 MiB.
  int status = with_file_size_limit(65536, true, [&] { return write_file_atomic(f, std::string(1 << 20, 'n'), nullptr) ? 0 : 1; });
  ASSERT_TRUE(WIFSIGNALED(status)) << "the writer was expected to die mid-write";
  EXPECT_EQ(WTERMSIG(status), SIGXFSZ);
  EXPECT_EQ(slurp(f), before);
  // What a killed writer leaves: its hidden temporary file, never a damaged m.json.
  for (const auto& name : listing(d)) EXPECT_TRUE(name == "m.json" || name.rfind(".m.json.tmp-", 0) == 0) << name;
  fs::remove_all(d);
}
