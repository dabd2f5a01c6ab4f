#include "editor/state.hpp"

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

void Log::status(const std::string& text, bool error) {
  status_ = text;
  status_error_ = error;
  print((error ? "error: " : "") + text);
}

}  // namespace relief::editor
