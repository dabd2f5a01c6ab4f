#include "editor/state.hpp"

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

}  // namespace relief::editor
