#include "core/edit/watch.hpp"

#include <cstdlib>

#include "core/util/atomic_file.hpp"

#if defined(__linux__)
#include <poll.h>
#include <sys/inotify.h>
#include <unistd.h>
#endif

namespace fs = std::filesystem;
using namespace std::chrono;

namespace relief {

namespace {
// The content and stat of a file, read consistently: the stat is taken again after the read and the read
// repeated if the file changed under it (a writer still at work).
bool snapshot(const fs::path& p, std::string* content, uintmax_t* size, fs::file_time_type* mtime) {
  for (int attempt = 0; attempt < 3; ++attempt) {
    std::error_code ec;
    auto t0 = fs::last_write_time(p, ec);
    if (ec) return false;
    if (!read_file(p, content, nullptr)) return false;
    auto t1 = fs::last_write_time(p, ec);
    if (ec) return false;
    if (t0 == t1) {
      *size = content->size();
      *mtime = t1;
      return true;
    }
  }
  return false;
}

system_clock::time_point to_system(fs::file_time_type t) { return time_point_cast<system_clock::duration>(file_clock::to_sys(t)); }
}  // namespace

uint64_t FileWatcher::hash(const std::string& content) {
  uint64_t h = 1469598103934665603ull;
  for (unsigned char c : content) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h ^ content.size();
}

FileWatcher::FileWatcher(milliseconds poll, milliseconds debounce, milliseconds settle)
    : poll_(poll), debounce_(debounce), settle_(std::min(settle, debounce)) {
#if defined(__linux__)
  if (!std::getenv("RELIEF_WATCH_POLL")) inotify_ = inotify_init1(IN_NONBLOCK | IN_CLOEXEC);  // -1: poll instead
#endif
  thread_ = std::thread([this] { run(); });
}

FileWatcher::~FileWatcher() {
  stop_ = true;
  if (thread_.joinable()) thread_.join();
#if defined(__linux__)
  if (inotify_ >= 0) ::close(inotify_);
#endif
}

void FileWatcher::watch_folders() {
#if defined(__linux__)
  if (inotify_ < 0) return;
  std::map<fs::path, bool> wanted;
  for (const auto& [p, s] : files_) wanted[p.parent_path()] = true;
  for (auto it = folders_.begin(); it != folders_.end();) {
    if (!wanted.count(it->second)) {
      inotify_rm_watch(inotify_, it->first);
      it = folders_.erase(it);
    } else {
      wanted.erase(it->second);
      ++it;
    }
  }
  for (const auto& [dir, _] : wanted) {
    int wd = inotify_add_watch(inotify_, dir.c_str(),
                               IN_CLOSE_WRITE | IN_MOVED_TO | IN_MOVED_FROM | IN_CREATE | IN_DELETE | IN_MODIFY | IN_ATTRIB);
    if (wd >= 0) folders_[wd] = dir;  // a folder that cannot be watched (missing) is still polled
  }
#endif
}

void FileWatcher::wait_for_events() {
#if defined(__linux__)
  // Sleep until an event, or the poll interval (which also catches folders that could not be watched), or sooner
  // when a pending change is due to settle.
  auto timeout = poll_;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    auto now = steady_clock::now();
    for (const auto& [p, s] : files_)
      if (s.pending) {
        auto due = s.last_seen_change + (s.closed ? settle_ : debounce_);
        timeout = std::min(timeout, std::max(milliseconds(1), duration_cast<milliseconds>(due - now) + milliseconds(1)));
      }
  }
  pollfd pfd{inotify_, POLLIN, 0};
  if (::poll(&pfd, 1, int(timeout.count())) <= 0) return;
  alignas(inotify_event) char buf[16384];
  for (;;) {
    ssize_t n = ::read(inotify_, buf, sizeof buf);
    if (n <= 0) break;
    std::lock_guard<std::mutex> lock(mutex_);
    for (char* at = buf; at < buf + n;) {
      auto* e = reinterpret_cast<inotify_event*>(at);
      at += sizeof(inotify_event) + e->len;
      auto dir = folders_.find(e->wd);
      if (dir == folders_.end() || e->len == 0) continue;
      auto f = files_.find(dir->second / e->name);
      if (f == files_.end()) continue;
      // Closed after writing, or renamed into place: complete. Anything else may be followed by more.
      f->second.closed = (e->mask & (IN_CLOSE_WRITE | IN_MOVED_TO)) != 0;
    }
  }
#else
  std::this_thread::sleep_for(poll_);
#endif
}

void FileWatcher::watch(const std::vector<fs::path>& files) {
  std::map<fs::path, State> next;
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& f : files) {
    fs::path p = fs::absolute(f).lexically_normal();
    if (auto it = files_.find(p); it != files_.end()) {
      next[p] = it->second;
      continue;
    }
    State s;
    std::string content;
    s.exists = snapshot(p, &content, &s.size, &s.mtime);
    if (s.exists) s.hash = hash(content);
    next[p] = s;
  }
  files_ = std::move(next);
  watch_folders();
}

void FileWatcher::expect(const fs::path& path, const std::string& content) {
  fs::path p = fs::absolute(path).lexically_normal();
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = files_.find(p);
  if (it == files_.end()) return;
  State& s = it->second;
  s.exists = true;
  s.hash = hash(content);
  s.pending = false;
  std::error_code ec;
  s.size = content.size();
  s.mtime = fs::last_write_time(p, ec);
  ++s.generation;
  // The watcher may have seen the write and made it ready before this announcement (a busy machine): it was the
  // owner's, so it is no change to report.
  std::erase_if(ready_, [&](const FileChange& c) { return c.path == p; });
}

std::vector<FileChange> FileWatcher::take() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<FileChange> out;
  out.swap(ready_);
  return out;
}

void FileWatcher::on_ready(std::function<void()> f) {
  std::lock_guard<std::mutex> lock(mutex_);
  on_ready_ = std::move(f);
}

size_t FileWatcher::watched() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return files_.size();
}

void FileWatcher::scan_one(const fs::path& p, State& s, std::vector<FileChange>& out) {
  auto now = steady_clock::now();
  std::error_code ec;
  bool exists = fs::exists(p, ec);
  uintmax_t size = exists ? fs::file_size(p, ec) : 0;
  auto mtime = exists ? fs::last_write_time(p, ec) : fs::file_time_type{};
  bool stat_changed = exists != s.exists || size != s.size || mtime != s.mtime;
  if (stat_changed || s.pending) {
    uint64_t h = 0;
    std::string content;
    if (exists) {
      if (!snapshot(p, &content, &size, &mtime)) return;  // mid-write or vanished: look again next time
      h = hash(content);
    }
    bool differs = exists != s.exists || (exists && h != s.hash);
    s.size = size;
    s.mtime = mtime;
    if (!differs) {
      // Same content as reported (touched, or rewritten with the same bytes): nothing to do.
      s.exists = exists;
      s.pending = false;
      return;
    }
    if (!s.pending || s.pending_hash != h || s.pending_exists != exists) {
      s.pending = true;
      s.pending_hash = h;
      s.pending_exists = exists;
      s.last_seen_change = now;
      return;
    }
    if (now - s.last_seen_change >= (s.closed ? settle_ : debounce_)) {
      s.pending = false;
      s.exists = exists;
      s.hash = h;
      FileChange c;
      c.path = p;
      c.exists = exists;
      // When it changed: the modification time, kept within what the watcher saw. A file moved or copied into
      // place keeps an old time stamp (mv, cp -p, an archive), yet it changed no earlier than one poll before
      // the watcher first saw it, nor later than then.
      auto seen = system_clock::now() - duration_cast<system_clock::duration>(now - s.last_seen_change);
      c.changed_at = exists ? std::clamp(to_system(mtime), seen - duration_cast<system_clock::duration>(poll_), seen) : seen;
      out.push_back(c);
    }
  }
}

void FileWatcher::run() {
  while (!stop_) {
    std::map<fs::path, State> states;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      states = files_;
    }
    std::vector<FileChange> out;
    for (auto& [p, s] : states) scan_one(p, s, out);
    std::function<void()> notify;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto& [p, s] : states) {
        auto it = files_.find(p);
        // An expect() that arrived during the scan wins over what the scan saw.
        if (it != files_.end() && it->second.generation == s.generation) {
          bool closed = it->second.closed;  // events that arrived during the scan stay
          it->second = s;
          it->second.closed = closed;
        }
      }
      for (auto& c : out) {
        auto it = files_.find(c.path);
        if (it != files_.end() && it->second.generation == states[c.path].generation) {
          ready_.push_back(c);
          notify = on_ready_;
        }
      }
    }
    if (notify) notify();
    if (inotify_ >= 0) wait_for_events();
    else std::this_thread::sleep_for(poll_);
  }
}

}  // namespace relief
