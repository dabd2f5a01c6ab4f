// Key and character input queued between frames. ImGui 1.86 reads io.KeysDown when a frame starts and its GLFW
// backend writes it as events arrive, so a press and its release inside one frame (a quick tap, `xdotool key`)
// would never be seen. Here the events wait in order, and each frame takes them up to the first one that would
// change a key a second time or release a key after a press: a tap is down for one frame and up the next, and a
// chord's keys are down together in one frame whatever order they are released in.
#pragma once

struct GLFWwindow;

namespace relief::editor {

// After ImGui_ImplGlfw_InitForOpenGL: the window's key and character callbacks queue instead of the backend's.
void queue_key_input(GLFWwindow* window);
// Before each ImGui frame: hands the backend the queued events that fit in this frame.
void feed_queued_input(GLFWwindow* window);
// Whether events are still waiting (the loop must draw another frame).
bool input_pending();

}  // namespace relief::editor
