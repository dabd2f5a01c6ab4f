// Watching files for hot reload: a thread compares each file's content (not only its time stamp), so saves by
// rename-and-replace, truncate-and-write and delete-then-create are all seen. On Linux it waits on inotify
// events for the files' folders: a file closed after writing, or renamed into place, is reported once it has
// been quiet for `settle` (a few milliseconds, to coalesce bursts); other changes (a write still open, a
// deletion that a create may follow) wait for `debounce`. Without inotify it polls every `poll`. Writes the
// owner announces (its own saves) are not reported.
#pragma once
#include <atomic>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

namespace relief {

struct FileChange {
  std::filesystem::path path;
  bool exists = true;
  // When the file changed: its modification time when it exists, kept between one poll before the watcher first
  // saw the change and that moment (a file moved into place keeps an old time stamp), so latency measured from
  // here includes the polling and the debounce; for a deletion, when it was first seen.
  std::chrono::system_clock::time_point changed_at;
};

class FileWatcher {
 public:
  explicit FileWatcher(std::chrono::milliseconds poll = std::chrono::milliseconds(10),
                       std::chrono::milliseconds debounce = std::chrono::milliseconds(30),
                       std::chrono::milliseconds settle = std::chrono::milliseconds(3));
  ~FileWatcher();
  FileWatcher(const FileWatcher&) = delete;
  FileWatcher& operator=(const FileWatcher&) = delete;

  // Replaces the watched set. Files already watched keep their state; new ones start from what is on disk.
  void watch(const std::vector<std::filesystem::path>& files);
  // The owner wrote `content` to `path` itself: that content becomes the known state, with no report (also when
  // the watcher saw the write first and holds it ready for take()).
  void expect(const std::filesystem::path& path, const std::string& content);
  // Settled changes since the last call.
  std::vector<FileChange> take();
  // Called on the watcher's thread each time settled changes become ready for take() (an editor that sleeps
  // between frames wakes its loop here). Set it before watching; it must be cheap and thread-safe.
  void on_ready(std::function<void()> f);
  size_t watched() const;
  // Whether changes arrive as events (inotify) rather than by polling.
  bool event_driven() const { return inotify_ >= 0; }

  static uint64_t hash(const std::string& content);

 private:
  struct State {
    bool exists = false;
    uint64_t hash = 0;         // of the last reported (or expected) content
    uintmax_t size = 0;
    std::filesystem::file_time_type mtime{};
    bool pending = false;      // differs from the reported state; waiting to settle
    uint64_t pending_hash = 0;
    bool pending_exists = false;
    std::chrono::steady_clock::time_point last_seen_change;
    uint64_t generation = 0;   // bumped by expect()
    bool closed = false;       // the last event was a close after writing or a rename into place
  };
  void run();
  void scan_one(const std::filesystem::path& p, State& s, std::vector<FileChange>& out);
  void wait_for_events();    // inotify: until an event or the next deadline; marks the files' `closed`
  void watch_folders();      // inotify: one watch per folder of a watched file (mutex_ held)

  std::chrono::milliseconds poll_, debounce_, settle_;
  int inotify_ = -1;
  std::map<int, std::filesystem::path> folders_;  // watch descriptor -> folder
  mutable std::mutex mutex_;
  std::map<std::filesystem::path, State> files_;
  std::vector<FileChange> ready_;
  std::function<void()> on_ready_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace relief
