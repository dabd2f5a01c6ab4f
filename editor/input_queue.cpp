#include "editor/input_queue.hpp"

#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>

#include <deque>
#include <mutex>
#include <set>

namespace relief::editor {

namespace {

struct Event {
  bool is_char = false;
  int key = 0, scancode = 0, action = 0, mods = 0;
  unsigned codepoint = 0;
};

// GLFW calls back on the main thread (inside glfwPollEvents), as does the feed; the lock is for safety only.
std::mutex g_mutex;
std::deque<Event> g_queue;

void on_key(GLFWwindow*, int key, int scancode, int action, int mods) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_queue.push_back({false, key, scancode, action, mods, 0});
}

void on_char(GLFWwindow*, unsigned c) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_queue.push_back({true, 0, 0, 0, 0, c});
}

}  // namespace

void queue_key_input(GLFWwindow* window) {
  glfwSetKeyCallback(window, on_key);
  glfwSetCharCallback(window, on_char);
}

void feed_queued_input(GLFWwindow* window) {
  std::deque<Event> now;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    std::set<int> changed;
    bool pressed = false;
    while (!g_queue.empty()) {
      const Event& e = g_queue.front();
      if (!e.is_char && e.action != GLFW_REPEAT) {
        // A key changes once a frame, and a release waits for the frame after a press: xdotool's ctrl+c is
        // ctrl down, c down, ctrl up, c up, and the frame that sees c go down must still see ctrl held.
        if (changed.count(e.key) || (e.action == GLFW_RELEASE && pressed)) break;
        changed.insert(e.key);
        pressed |= e.action == GLFW_PRESS;
      }
      now.push_back(e);
      g_queue.pop_front();
    }
  }
  // The backend's own callbacks (which also pass each event on to the ones installed before it).
  for (const Event& e : now) {
    if (e.is_char) ImGui_ImplGlfw_CharCallback(window, e.codepoint);
    else ImGui_ImplGlfw_KeyCallback(window, e.key, e.scancode, e.action, e.mods);
  }
}

bool input_pending() {
  std::lock_guard<std::mutex> lock(g_mutex);
  return !g_queue.empty();
}

}  // namespace relief::editor
