// The editor's model without a window: every graph edit, undo/redo, merging of drags, link refusal,
// change classification, copy/paste, save/save-as, crash-recovery files, and the file watcher.
#include <gtest/gtest.h>

#include <functional>
#include <unistd.h>

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <fstream>
#include <thread>

#include "core/util/atomic_file.hpp"
#include "core/edit/document.hpp"
#include "core/model/material_io.hpp"
#include "core/model/validate.hpp"
#include "core/edit/watch.hpp"
#include "helpers.hpp"

using namespace relief;
namespace fs = std::filesystem;
using namespace std::chrono_literals;

namespace {

fs::path temp_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("relief-doc-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

Document default_doc() {
  LoadResult r = load_default_material();
  EXPECT_TRUE(r.graph);
  Document d;
  d.reset(*r.graph, {});
  return d;
}

std::string slurp(const fs::path& p) {
  std::string s;
  read_file(p, &s, nullptr);
  return s;
}

// Waits until the watcher reports something (or a timeout).
std::vector<FileChange> wait_changes(FileWatcher& w, std::chrono::milliseconds timeout = 2000ms) {
  auto end = std::chrono::steady_clock::now() + timeout;
  std::vector<FileChange> all;
  while (std::chrono::steady_clock::now() < end) {
    auto c = w.take();
    all.insert(all.end(), c.begin(), c.end());
    if (!all.empty()) {
      // Let anything else that is pending settle too.
      std::this_thread::sleep_for(150ms);
      auto more = w.take();
      all.insert(all.end(), more.begin(), more.end());
      return all;
    }
    std::this_thread::sleep_for(5ms);
  }
  return all;
}

}  // namespace

TEST(Document, EveryEditIsOneUndoStepAndUndoRestoresTheGraphExactly) {
  Document d = default_doc();
  const std::string original = serialize_material(d.graph());
  EXPECT_FALSE(d.dirty());
  int id = d.add_node("pom", 100, 100);
  ASSERT_GT(id, 0);
  EXPECT_TRUE(d.dirty());
  ASSERT_TRUE(d.connect({5, "field"}, {id, "field"}));
  ASSERT_TRUE(d.set_param(id, "depth", Value::f(0.1)));
  ASSERT_TRUE(d.move_nodes({id}, 10, 20));
  ASSERT_TRUE(d.set_label(id, "second pom"));
  d.end_merge();
  ASSERT_TRUE(d.remove_nodes({id}));
  EXPECT_EQ(d.history_size(), 6u);
  while (d.can_undo()) ASSERT_TRUE(d.undo());
  EXPECT_EQ(serialize_material(d.graph()), original);
  EXPECT_FALSE(d.dirty()) << "undoing back to the saved state is clean again";
  while (d.can_redo()) ASSERT_TRUE(d.redo());
  EXPECT_EQ(d.graph().find(id), nullptr);
  EXPECT_TRUE(d.dirty());
  // A new edit after an undo drops the redo branch.
  d.undo();
  ASSERT_TRUE(d.can_redo());
  d.set_param(6, "depth", Value::f(0.07));
  EXPECT_FALSE(d.can_redo());
}

TEST(Document, OneSliderDragIsOneUndoStep) {
  Document d = default_doc();
  double before = d.graph().param(*d.graph().find(6), "depth")->num[0];
  for (int i = 1; i <= 30; ++i) ASSERT_TRUE(d.set_param(6, "depth", Value::f(0.06 + i * 0.001), true));
  d.end_merge();
  for (int i = 1; i <= 5; ++i) ASSERT_TRUE(d.set_param(6, "depth", Value::f(0.1 + i * 0.001), true));
  d.end_merge();
  EXPECT_EQ(d.history_size(), 2u);
  d.undo();
  EXPECT_DOUBLE_EQ(d.graph().param(*d.graph().find(6), "depth")->num[0], 0.09);
  d.undo();
  EXPECT_DOUBLE_EQ(d.graph().param(*d.graph().find(6), "depth")->num[0], before);
  // Dragging two different sliders never merges across them.
  d.set_param(6, "depth", Value::f(0.08), true);
  d.set_param(6, "max_steps", Value::i(40), true);
  EXPECT_EQ(d.history_size(), 2u);
  EXPECT_EQ(d.undo_label(), "set max_steps of node 6 (pom)");
}

TEST(Document, BadEditsAreRefusedWithTheReasonAndChangeNothing) {
  Document d = default_doc();
  std::string text = serialize_material(d.graph());
  std::string err;
  EXPECT_FALSE(d.set_param(6, "depth", Value::f(1e6), false, &err));
  EXPECT_NE(err.find("outside"), std::string::npos) << err;
  EXPECT_FALSE(d.set_param(6, "depth", Value::f(std::nan("")), false, &err));
  EXPECT_NE(err.find("finite"), std::string::npos) << err;
  EXPECT_FALSE(d.set_param(6, "nope", Value::f(1), false, &err));
  EXPECT_NE(err.find("node 6 (pom) parameter nope"), std::string::npos) << err;
  EXPECT_FALSE(d.set_param(6, "self_shadow", Value::e("sometimes"), false, &err));
  EXPECT_FALSE(d.set_param(6, "max_steps", Value::f(3.5), false, &err));
  EXPECT_EQ(d.add_node("no_such_stage", 0, 0, &err), -1);
  EXPECT_NE(err.find("no_such_stage"), std::string::npos);
  EXPECT_FALSE(d.remove_nodes({999}, &err));
  EXPECT_FALSE(d.disconnect({6, "view"}, &err));
  EXPECT_EQ(serialize_material(d.graph()), text);
  EXPECT_EQ(d.history_size(), 0u);
}

TEST(Document, LinksOfTheWrongTypeOrClosingACycleAreRefusedWithTheReason) {
  Document d = default_doc();
  std::string why;
  // A vec2 output into a heightfield input.
  EXPECT_FALSE(d.connect({4, "uv"}, {6, "field"}, &why));
  EXPECT_NE(why.find("vec2"), std::string::npos) << why;
  EXPECT_NE(why.find("heightfield"), std::string::npos) << why;
  // Output to output, input to input, unknown ports, self links.
  EXPECT_FALSE(can_link(d.graph(), {6, "field"}, {7, "uv"}, &why));
  EXPECT_NE(why.find("output pin"), std::string::npos) << why;
  EXPECT_FALSE(can_link(d.graph(), {6, "uv"}, {7, "nope"}, &why));
  EXPECT_FALSE(can_link(d.graph(), {6, "uv"}, {6, "uv"}, &why));
  // pom.uv feeds normal_map 7; linking 7's output back into pom closes a cycle (7.normal is vec3; pom.view is vec3).
  EXPECT_FALSE(d.connect({7, "normal"}, {6, "view"}, &why));
  EXPECT_NE(why.find("cycle"), std::string::npos) << why;
  // Replacing a link into an input is fine: the texcoord feeds the normal map directly.
  EXPECT_TRUE(d.connect({4, "uv"}, {7, "uv"}, &why)) << why;
  int into = 0;
  for (const auto& l : d.graph().links) into += l.to == Endpoint{7, "uv"};
  EXPECT_EQ(into, 1);
}

TEST(Document, ChangesAreClassifiedSoLiveParametersNeedNoRebuild) {
  Document d = default_doc();
  Graph a = d.graph();
  std::vector<LiveChange> live;
  d.set_param(6, "depth", Value::f(0.09));
  EXPECT_EQ(classify_change(a, d.graph(), &live), ChangeKind::Live);
  ASSERT_EQ(live.size(), 1u);
  EXPECT_EQ(live[0].node, 6);
  EXPECT_EQ(live[0].param, "depth");
  EXPECT_DOUBLE_EQ(live[0].value.num[0], 0.09);
  Graph b = d.graph();
  d.set_param(6, "self_shadow", Value::e("soft"));  // structural: another shader
  EXPECT_EQ(classify_change(b, d.graph()), ChangeKind::Structural);
  Graph c = d.graph();
  d.move_nodes({1, 2}, 5, 5);
  EXPECT_EQ(classify_change(c, d.graph()), ChangeKind::Layout);
  Graph e = d.graph();
  d.set_type(6, "relief");
  EXPECT_EQ(classify_change(e, d.graph()), ChangeKind::Structural);
  EXPECT_EQ(classify_change(d.graph(), d.graph()), ChangeKind::None);
}

TEST(Document, SetTypeKeepsLinksAndSharedParameters) {
  Document d = default_doc();
  ASSERT_TRUE(d.set_type(6, "parallax"));
  const Node* n = d.graph().find(6);
  EXPECT_EQ(n->type, "parallax");
  EXPECT_DOUBLE_EQ(d.graph().param(*n, "depth")->num[0], 0.06);
  EXPECT_EQ(n->params.count("min_steps"), 0u) << "parallax has no min_steps";
  EXPECT_NE(d.graph().link_into({6, "field"}), nullptr);
  std::string why;
  EXPECT_FALSE(d.set_type(6, "normal_map", &why)) << "its links would no longer fit";
  EXPECT_FALSE(why.empty());
}

TEST(Document, CopyPasteAddsFreshNodesWithTheirInnerLinks) {
  Document d = default_doc();
  std::string clip = d.copy({1, 5, 6});
  size_t nodes = d.graph().nodes.size(), links = d.graph().links.size();
  auto ids = d.paste(clip, 30, 30);
  ASSERT_EQ(ids.size(), 3u);
  EXPECT_EQ(d.graph().nodes.size(), nodes + 3);
  EXPECT_EQ(d.graph().links.size(), links + 2) << "1->5 and 5->6 come along; links from outside do not";
  for (int id : ids) EXPECT_GT(id, 10);
  const Node* copy_of_pom = d.graph().find(ids[2]);
  ASSERT_NE(copy_of_pom, nullptr);
  EXPECT_EQ(copy_of_pom->type, "pom");
  EXPECT_DOUBLE_EQ(copy_of_pom->x, d.graph().find(6)->x + 30);
  d.undo();
  EXPECT_EQ(d.graph().nodes.size(), nodes);
  std::string err;
  EXPECT_TRUE(d.paste("{ not json", 0, 0, &err).empty());
  EXPECT_FALSE(err.empty());
}

TEST(Document, SaveAsRebasesTexturePathsAndAFailedSaveChangesNothing) {
  fs::path dir = temp_dir("save");
  Document d = default_doc();
  fs::create_directories(dir / "sub" / "deeper");
  fs::path file = dir / "sub" / "deeper" / "mine.json";
  std::string err;
  ASSERT_TRUE(d.save_as(file, &err)) << err;
  EXPECT_FALSE(d.dirty());
  LoadResult r = load_material(file);
  ASSERT_TRUE(r.graph);
  // The texture still resolves to the shipped file.
  const Value* tex = r.graph->param(*r.graph->find(1), "file");
  EXPECT_TRUE(fs::exists(r.graph->resolve(tex->str))) << tex->str;
  EXPECT_EQ(fs::canonical(r.graph->resolve(tex->str)), fs::canonical(test::texture("stones_height.png")));
  // A save into a folder that cannot be written fails, and the document and the old file stay as they were.
  std::string before = slurp(file);
  d.set_param(6, "depth", Value::f(0.09));
  EXPECT_FALSE(d.save_as(dir / "no" / "such" / "folder" / "x.json", &err));
  EXPECT_FALSE(err.empty());
  EXPECT_TRUE(d.dirty());
  EXPECT_EQ(d.path(), fs::absolute(file).lexically_normal());
  EXPECT_EQ(slurp(file), before);
  fs::remove_all(dir);
}

TEST(Document, RecoveryFileHoldsTheUnsavedGraphAndGoesAwayOnSave) {
  fs::path dir = temp_dir("recovery");
  setenv("RELIEF_RECOVERY_DIR", (dir / "rec").c_str(), 1);
  Document d = default_doc();
  fs::path file = dir / "m.json";
  std::string err;
  ASSERT_TRUE(d.save_as(file, &err)) << err;
  EXPECT_FALSE(Document::find_recovery(file)) << "nothing unsaved, nothing to recover";
  d.set_param(6, "depth", Value::f(0.11));
  ASSERT_TRUE(d.write_recovery(&err)) << err;
  auto rec = Document::find_recovery(file);
  ASSERT_TRUE(rec);
  LoadResult r = parse_material(rec->text, rec->file.string(), dir);
  ASSERT_TRUE(r.graph);
  EXPECT_DOUBLE_EQ(r.graph->param(*r.graph->find(6), "depth")->num[0], 0.11);
  // Another material has its own recovery file.
  EXPECT_NE(Document::recovery_path(file), Document::recovery_path(dir / "other.json"));
  ASSERT_TRUE(d.save(&err)) << err;
  EXPECT_FALSE(fs::exists(Document::recovery_path(file)));
  EXPECT_FALSE(Document::find_recovery(file));
  unsetenv("RELIEF_RECOVERY_DIR");
  fs::remove_all(dir);
}

TEST(Watcher, ReactsToEventsWithoutWaitingForThePollOrTheDebounce) {
  // A poll of 2 s and a debounce of 1 s: only inotify's events can report a save within a fraction of that.
  fs::path dir = temp_dir("watch-events");
  fs::path f = dir / "b.glsl";
  { std::ofstream(f) << "one\n"; }
  FileWatcher w(2000ms, 1000ms, 3ms);
  if (!w.event_driven()) GTEST_SKIP() << "no inotify here: the watcher polls";
  w.watch({f});
  std::this_thread::sleep_for(50ms);
  struct Save { const char* how; std::function<void()> write; };
  std::vector<Save> saves = {
      {"in place", [&] { std::ofstream(f, std::ios::trunc) << "two\n"; }},
      {"rename", [&] {
         { std::ofstream(dir / "b.tmp") << "three\n"; }
         fs::rename(dir / "b.tmp", f);
       }},
      {"delete then create", [&] {
         fs::remove(f);
         { std::ofstream(f) << "four\n"; }
       }},
  };
  for (const auto& s : saves) {
    auto t0 = std::chrono::steady_clock::now();
    s.write();
    std::vector<FileChange> c;
    while (c.empty() && std::chrono::steady_clock::now() - t0 < 900ms) {
      c = w.take();
      std::this_thread::sleep_for(1ms);
    }
    double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(c.size(), 1u) << s.how;
    EXPECT_TRUE(c[0].exists) << s.how;
    EXPECT_LT(ms, 500.0) << s.how << ": reported after " << ms << " ms (the debounce is 1000 ms)";
    std::printf("%s: reported %.1f ms after the save\n", s.how, ms);
  }
}

TEST(Watcher, WakesItsOwnerWhenAChangeIsReadyAndNotForItsOwnWrites) {
  // The editor sleeps between frames and is woken by on_ready: a change must be takeable when it is called,
  // and an announced write of the owner's must not wake it.
  fs::path dir = temp_dir("watch-wake");
  fs::path f = dir / "c.glsl";
  { std::ofstream(f) << "one\n"; }
  // Declared before the watcher: its thread may still call on_ready while the watcher is being destroyed.
  std::mutex m;
  std::condition_variable cv;
  int wakes = 0;
  FileWatcher w(5ms, 20ms, 3ms);
  w.on_ready([&] {
    std::lock_guard<std::mutex> lock(m);
    ++wakes;
    cv.notify_all();
  });
  w.watch({f});
  std::this_thread::sleep_for(50ms);
  { std::ofstream(f, std::ios::trunc) << "two\n"; }
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 2s, [&] { return wakes > 0; })) << "no wake-up for a save";
  }
  std::vector<FileChange> c = w.take();
  ASSERT_EQ(c.size(), 1u) << "the change is ready when the owner is woken";
  EXPECT_EQ(c[0].path.filename(), "c.glsl");
  int after_save = 0;
  {
    std::lock_guard<std::mutex> lock(m);
    after_save = wakes;
  }
  w.expect(f, "three\n");
  { std::ofstream(f, std::ios::trunc) << "three\n"; }
  std::this_thread::sleep_for(300ms);
  std::lock_guard<std::mutex> lock(m);
  EXPECT_EQ(wakes, after_save) << "the owner's own write woke it";
  EXPECT_TRUE(w.take().empty());
}

TEST(Watcher, AnOwnWriteAnnouncedAfterTheWatcherSawItIsNotReported) {
  // The editor's Ctrl+S: the file is written, then announced. On a busy machine the watcher can see the write and
  // make it ready before the announcement; the announcement must still win (issue 26, item 7).
  fs::path dir = temp_dir("watch-late-expect");
  fs::path f = dir / "m.json";
  { std::ofstream(f) << "one\n"; }
  // Declared before the watcher: its thread may still call on_ready while the watcher is being destroyed.
  std::mutex m;
  std::condition_variable cv;
  bool ready = false;
  FileWatcher w(5ms, 20ms, 3ms);
  w.on_ready([&] {
    std::lock_guard<std::mutex> lock(m);
    ready = true;
    cv.notify_all();
  });
  w.watch({f});
  std::this_thread::sleep_for(50ms);
  { std::ofstream(f, std::ios::trunc) << "two\n"; }
  {
    std::unique_lock<std::mutex> lock(m);
    ASSERT_TRUE(cv.wait_for(lock, 2s, [&] { return ready; })) << "the watcher never saw the write";
  }
  w.expect(f, "two\n");  // late: the change is ready already
  EXPECT_TRUE(w.take().empty()) << "the owner's own write was reported as a change";
  // A later write by someone else is still reported.
  { std::ofstream(f, std::ios::trunc) << "three\n"; }
  EXPECT_EQ(wait_changes(w).size(), 1u);
  fs::remove_all(dir);
}

TEST(Watcher, AFileMovedIntoPlaceChangedWhenItArrivedNotAtItsOldTimeStamp) {
  // `mv f x; mv x f` with other content, or a file restored from an archive: its modification time is old, but
  // the change happened now; the editor's "last reload N ms" is measured from changed_at (issue 26, item 9).
  fs::path dir = temp_dir("watch-old-mtime");
  fs::path f = dir / "m.json", x = dir / "x.json";
  { std::ofstream(f) << "one\n"; }
  FileWatcher w(5ms, 20ms, 3ms);
  w.watch({f});
  std::this_thread::sleep_for(50ms);
  { std::ofstream(x) << "two\n"; }
  fs::last_write_time(x, fs::file_time_type::clock::now() - std::chrono::hours(24 * 18));
  auto before = std::chrono::system_clock::now();
  fs::rename(x, f);
  std::vector<FileChange> c = wait_changes(w);
  ASSERT_EQ(c.size(), 1u);
  double ms = std::chrono::duration<double, std::milli>(std::chrono::system_clock::now() - c[0].changed_at).count();
  EXPECT_GE(c[0].changed_at, before - 50ms);
  EXPECT_LT(ms, 2000.0) << "latency measured from the file's old time stamp";
  fs::remove_all(dir);
}

TEST(Watcher, SeesEverySaveStyleOnceAndNotItsOwnWrites) {
  fs::path dir = temp_dir("watch");
  fs::path f = dir / "a.glsl";
  { std::ofstream(f) << "one\n"; }
  FileWatcher w(5ms, 20ms);
  w.watch({f});
  // In place, truncating.
  { std::ofstream(f, std::ios::trunc) << "two\n"; }
  auto c = wait_changes(w);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].exists);
  // Rename-and-replace.
  { std::ofstream(dir / "a.glsl.new") << "three\n"; }
  fs::rename(dir / "a.glsl.new", f);
  c = wait_changes(w);
  EXPECT_EQ(c.size(), 1u);
  // Delete then create: one change once it has settled, with the new content there.
  fs::remove(f);
  std::this_thread::sleep_for(8ms);
  { std::ofstream(f) << "four\n"; }
  c = wait_changes(w);
  ASSERT_GE(c.size(), 1u);
  EXPECT_TRUE(c.back().exists);
  // Rewriting the same bytes, or touching, is no change.
  { std::ofstream(f, std::ios::trunc) << "four\n"; }
  EXPECT_TRUE(wait_changes(w, 300ms).empty());
  // A burst of saves is coalesced (a pause longer than the debounce inside the burst, on a loaded machine,
  // may add a report), and nothing is left pending once the last save has settled.
  for (int i = 0; i < 200; ++i) {
    std::ofstream(f, std::ios::trunc) << "burst " << i << "\n";
  }
  c = wait_changes(w);
  ASSERT_GE(c.size(), 1u);
  EXPECT_LE(c.size(), 10u);
  EXPECT_TRUE(wait_changes(w, 300ms).empty());
  EXPECT_EQ(slurp(f), "burst 199\n");
  // The owner's own write is not reported.
  w.expect(f, "mine\n");
  { std::ofstream(f, std::ios::trunc) << "mine\n"; }
  w.expect(f, "mine\n");
  EXPECT_TRUE(wait_changes(w, 300ms).empty());
  // A deleted file that stays deleted is reported as such.
  fs::remove(f);
  c = wait_changes(w);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_FALSE(c[0].exists);
  fs::remove_all(dir);
}

TEST(Document, RefusesWhatValidationRefusesWithTheSameWords) {
  // One rule set (core/model/rules.hpp): every bad parameter value the document refuses, validation reports for a
  // material holding it, with the same message; and a link the document refuses, validation reports too.
  struct Bad {
    int node;
    const char* param;
    Value v;
  } bad[] = {{6, "max_steps", Value::i(100000)}, {6, "depth", Value::f(std::nan(""))}, {7, "convention", Value::e("metal")},
             {6, "depth", Value::i(1)}};
  for (const auto& b : bad) {
    Document d = default_doc();
    std::string why;
    EXPECT_FALSE(d.set_param(b.node, b.param, b.v, false, &why)) << b.param;
    Graph g = d.graph();
    g.find(b.node)->params[b.param] = b.v;
    Diagnostics ds = validate(g, "m.json");
    bool same = false;
    for (const auto& x : ds) same |= x.node == b.node && !x.message.empty() && why.find(x.message) != std::string::npos;
    EXPECT_TRUE(same) << b.param << ": document says \"" << why << "\"";
  }
  // A whole number for an int is checked by both (they differed before the rules were shared).
  Document d = default_doc();
  std::string why;
  Value half = Value::i(8);
  half.num[0] = 8.5;
  EXPECT_FALSE(d.set_param(6, "min_steps", half, false, &why));
  EXPECT_NE(why.find("whole"), std::string::npos) << why;
  Graph g = d.graph();
  g.find(6)->params["min_steps"] = half;
  EXPECT_TRUE(has_errors(validate(g, "m.json")));
  // A vec2 into a heightfield: refused by both with the same words.
  EXPECT_FALSE(can_link(d.graph(), {4, "uv"}, {6, "field"}, &why));
  g = d.graph();
  std::erase_if(g.links, [](const Link& l) { return l.to == Endpoint{6, "field"}; });
  g.links.push_back({{4, "uv"}, {6, "field"}});
  bool same = false;
  for (const auto& x : validate(g, "m.json")) same |= x.code == "type-mismatch" && x.message == why;
  EXPECT_TRUE(same) << why;
}

TEST(Document, UndoAcrossASaveAsStillNamesTheSameTextures) {
  // Save as into another folder rebases the texture paths; the history is rebased too, so undoing an edit made
  // before the save resolves to the same files (it used to keep the old relative paths against the new folder).
  fs::path dir = temp_dir("undo-rebase");
  Document d = default_doc();
  fs::create_directories(dir / "a" / "b");
  std::string err;
  ASSERT_TRUE(d.set_param(1, "file", Value::tex("../textures/steps_height.png"), false, &err)) << err;
  ASSERT_TRUE(d.save_as(dir / "a" / "b" / "m.json", &err)) << err;
  ASSERT_TRUE(d.undo());  // back to the stones height map
  const Value* tex = d.graph().param(*d.graph().find(1), "file");
  EXPECT_EQ(fs::canonical(d.graph().resolve(tex->str)), fs::canonical(test::texture("stones_height.png"))) << tex->str;
  ASSERT_TRUE(d.redo());
  tex = d.graph().param(*d.graph().find(1), "file");
  EXPECT_EQ(fs::canonical(d.graph().resolve(tex->str)), fs::canonical(test::texture("steps_height.png"))) << tex->str;
  fs::remove_all(dir);
}
