#include "editor/state.hpp"

#include "io/scene_io.hpp"

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>

namespace relief::editor {

double now_s() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

void Log::print(const std::string& text) const {
  ++lines_;
  if (!quiet) std::printf("[frame %d] %s\n", frame, text.c_str());
  std::fflush(stdout);
}

std::string Log::status_line() const {
  std::string text = status_;
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  size_t nl = text.find('\n');
  if (nl == std::string::npos) return text;
  size_t more = size_t(std::count(text.begin() + long(nl), text.end(), '\n'));
  return text.substr(0, nl) + "  (+" + std::to_string(more) + (more == 1 ? " line" : " lines") +
         ": hover here, or the Diagnostics tab)";
}

void Log::status(const std::string& text, bool error) {
  status_ = text;
  status_error_ = error;
  print((error ? "error: " : "") + text);
}

namespace {
bool file_stamp(const std::filesystem::path& p, uintmax_t* size, long long* mtime) {
  std::error_code ec;
  *size = std::filesystem::file_size(p, ec);
  if (ec) return false;
  auto t = std::filesystem::last_write_time(p, ec);
  if (ec) return false;
  *mtime = static_cast<long long>(t.time_since_epoch().count());
  return true;
}
}  // namespace

// The scene file and its external buffers, as one stamp: their sizes summed and their times mixed in unsigned
// arithmetic (a file clock's times can be large negative counts: two of them summed as signed overflow).
std::pair<uintmax_t, long long> SceneView::stamp(const std::filesystem::path& p, const std::vector<std::string>& files) {
  uintmax_t size = 0;
  uint64_t mix = 1469598103934665603ull;
  std::vector<std::filesystem::path> all{p};
  for (const auto& f : files) all.push_back(f);
  for (const auto& f : all) {
    uintmax_t s = 0;
    long long t = 0;
    if (file_stamp(f, &s, &t)) size += s, mix = (mix ^ static_cast<uint64_t>(t)) * 1099511628211ull;
  }
  return {size, static_cast<long long>(mix)};
}

bool SceneView::load(const std::filesystem::path& p, Log& log) {
  bool new_path = p != path;
  Scene s;
  std::string err;
  auto t0 = now_s();
  if (!load_scene(p, &s, &err)) {
    error = err;
    // A reload of the scene shown that failed: wait for the next change. A new file that failed: keep watching the
    // scene shown.
    if (!new_path || path.empty()) {
      path = p;
      stamp_ = stamp(p, scene ? scene->files : std::vector<std::string>{});
    }
    log.status("scene not loaded: " + err + (scene ? " (the preview keeps the last one that loaded)" : ""), true);
    return false;
  }
  double ms = (now_s() - t0) * 1e3;
  error.clear();
  for (const auto& w : s.warnings) log.print("scene: " + w);
  // The camera by name across reloads (the file may reorder or drop cameras); the first one for a new file.
  std::string keep = !new_path && scene && camera >= 0 && camera < static_cast<int>(scene->cameras.size())
                         ? scene->cameras[camera].name : "";
  bool orbit = !new_path && scene && camera < 0;
  camera = s.cameras.empty() ? -1 : 0;
  if (orbit) camera = -1;
  for (int i = 0; i < static_cast<int>(s.cameras.size()) && !keep.empty(); ++i)
    if (s.cameras[i].name == keep) camera = i;
  bool fresh = new_path || !scene;
  path = p;
  stamp_ = stamp(p, s.files);
  char buf[256];
  std::snprintf(buf, sizeof buf, "scene %s: %zu draws, %ld triangles, %zu cameras (loaded in %.0f ms)", p.filename().c_str(),
                s.draws.size(), s.triangles(), s.cameras.size(), ms);
  framing = s.framing_camera();
  s.bounds(&lo, &hi);
  scene = std::move(s);
  if (fresh) {
    on = true;  // a reload leaves the preview on whatever mesh it shows
    ++loads;
  }
  log.status(buf);
  return true;
}

bool SceneView::poll(Log& log) {
  if (path.empty()) return false;
  double now = now_s();
  if (now - last_poll_ < 0.25) return false;
  last_poll_ = now;
  auto st = stamp(path, scene ? scene->files : std::vector<std::string>{});
  if (st == stamp_) return false;
  log.print("scene file changed: reloading " + path.string());
  load(path, log);
  return true;
}

}  // namespace relief::editor
