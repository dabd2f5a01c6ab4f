#include "editor/state.hpp"

#include "io/scene_io.hpp"

#include <algorithm>

#include <chrono>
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

bool SceneView::load(const std::filesystem::path& p, Log& log) {
  file_stamp(p, &size_, &mtime_);
  bool new_path = p != path;
  path = p;
  Scene s;
  std::string err;
  auto t0 = now_s();
  if (!load_scene(p, &s, &err)) {
    error = err;
    log.status("scene not loaded: " + err + (scene ? " (the preview keeps the last one that loaded)" : ""), true);
    return false;
  }
  double ms = (now_s() - t0) * 1e3;
  error.clear();
  for (const auto& w : s.warnings) log.print("scene: " + w);
  if (new_path || !scene) camera = s.cameras.empty() ? -1 : 0;
  if (camera >= static_cast<int>(s.cameras.size())) camera = s.cameras.empty() ? -1 : 0;
  char buf[256];
  std::snprintf(buf, sizeof buf, "scene %s: %zu meshes, %ld triangles, %zu cameras (loaded in %.0f ms)", p.filename().c_str(),
                s.draws.size(), s.triangles(), s.cameras.size(), ms);
  scene = std::move(s);
  on = true;
  ++loads;
  log.status(buf);
  return true;
}

bool SceneView::poll(Log& log) {
  if (path.empty()) return false;
  double now = now_s();
  if (now - last_poll_ < 0.25) return false;
  last_poll_ = now;
  uintmax_t size = 0;
  long long mtime = 0;
  if (!file_stamp(path, &size, &mtime) || (size == size_ && mtime == mtime_)) return false;
  log.print("scene file changed: reloading " + path.string());
  load(path, log);
  return true;
}

}  // namespace relief::editor
