// relief-editor: opens a window (GLFW, OpenGL 4.5 core), sets up Dear ImGui and runs the editor.
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <vector>
#include <string>

#include "core/model/material_io.hpp"
#include "core/util/paths.hpp"
#include "core/model/registry.hpp"
#include "core/model/validate.hpp"
#include "editor/app.hpp"
#include "editor/input_queue.hpp"

void ImGui_NewFrame() {
  ImGui_ImplOpenGL3_NewFrame();
  ImGui_ImplGlfw_NewFrame();
  ImGui::NewFrame();
}

void ImGui_Render() {
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

namespace {

const char* kHelp = R"(relief-editor - author per-pixel displacement materials: node graph, live preview, hot reload.

Usage: relief-editor [MATERIAL] [options]

Opens MATERIAL (a .json material file), or the embedded default material when none is given.

Options:
  --size WxH          window size (default 1600x900)
  --frames N          quit after N frames (for scripted runs and screenshots)
  --screenshot PNG    write the window to PNG after the last frame
  --script FILE       run editor commands from FILE, one per line (docs/EDITOR.md)
  --restore ask|yes|no  what to do with an autosaved graph from a run that did not end cleanly (default ask)
  --autosave-ms N     autosave interval for unsaved changes (default 2000)
  --shaders DIR       use this copy of shaders/ (also RELIEF_SHADERS)
  --assets DIR        use this copy of assets/ (also RELIEF_ASSETS)
  --stages DIR        a folder of user stage files (docs/STAGES.md), watched: a stage dropped in appears in the
                      palette; repeatable. A `stages/` folder beside the material is searched and watched too
  --trust-paths       let materials read textures outside their own folder (refused otherwise)
  --scene S.gltf      preview on a glTF 2.0 scene (.gltf or .glb) through its cameras, watched for changes; also
                      File > Open scene... (docs/SCENES.md)
  --quiet             no log on stdout

Exit codes: 0 success, 1 the material cannot be read or a script check failed, 2 bad arguments,
4 no display or no OpenGL 4.5 context.
)";

}  // namespace

int main(int argc, char** argv) {
  relief::editor::Options opt;
  std::vector<std::filesystem::path> stage_dirs;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "relief-editor: %s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    try {
      if (a == "-h" || a == "--help") {
        std::fputs(kHelp, stdout);
        return 0;
      } else if (a == "--frames") opt.frames = std::stoi(value());
      else if (a == "--screenshot") opt.screenshot = value();
      else if (a == "--script") opt.script = value();
      else if (a == "--restore") {
        opt.restore = value();
        if (opt.restore != "ask" && opt.restore != "yes" && opt.restore != "no") {
          std::fprintf(stderr, "relief-editor: --restore %s: expected ask, yes or no\n", opt.restore.c_str());
          return 2;
        }
      } else if (a == "--autosave-ms") opt.autosave_ms = std::stoi(value());
      else if (a == "--size") {
        std::string v = value();
        if (std::sscanf(v.c_str(), "%dx%d", &opt.width, &opt.height) != 2 || opt.width < 64 || opt.height < 64 ||
            opt.width > 16384 || opt.height > 16384) {
          std::fprintf(stderr, "relief-editor: --size %s: expected WxH, e.g. 1280x800\n", v.c_str());
          return 2;
        }
      } else if (a == "--shaders") relief::set_shader_dir(value());
      else if (a == "--assets") relief::set_asset_dir(value());
      else if (a == "--stages") {
        std::string d = value();
        std::error_code ec;
        if (!std::filesystem::is_directory(d, ec)) {
          std::fprintf(stderr, "relief-editor: --stages %s: not a folder\n", d.c_str());
          return 2;
        }
        stage_dirs.push_back(d);
      }
      else if (a == "--scene") opt.scene = value();
      else if (a == "--quiet") opt.quiet = true;
      else if (a == "--trust-paths") relief::set_trust_texture_paths(true);
      else if (!a.empty() && a[0] == '-') {
        std::fprintf(stderr, "relief-editor: unknown option %s (see --help)\n", a.c_str());
        return 2;
      } else if (opt.material) {
        std::fprintf(stderr, "relief-editor: one material at a time (%s and %s)\n", opt.material->c_str(), a.c_str());
        return 2;
      } else opt.material = a;
    } catch (const std::exception&) {
      std::fprintf(stderr, "relief-editor: %s: not a number\n", a.c_str());
      return 2;
    }
  }

  // The registry with the user's stage folders; problems in stage files are reported (the editor shows them
  // again in its status bar) and those files left out.
  for (const auto& d : relief::Registry::reload(stage_dirs)) std::fprintf(stderr, "relief-editor: %s\n", relief::format(d).c_str());

  glfwSetErrorCallback([](int code, const char* msg) { std::fprintf(stderr, "relief-editor: GLFW error %d: %s\n", code, msg); });
  if (!glfwInit()) {
    std::fprintf(stderr, "relief-editor: no display (set DISPLAY, or run under Xvfb: see README)\n");
    return 4;
  }
  glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
  glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
  glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
  glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
  GLFWwindow* window = glfwCreateWindow(opt.width, opt.height, "Relief", nullptr, nullptr);
  if (!window) {
    std::fprintf(stderr, "relief-editor: cannot create an OpenGL 4.5 core window (install libgl1-mesa-dri, or a GPU driver)\n");
    glfwTerminate();
    return 4;
  }
  glfwMakeContextCurrent(window);
  glfwSwapInterval(opt.frames >= 0 || opt.script ? 0 : 1);

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed: nothing to remember
  // DejaVu (fonts-dejavu-core) when present: UI, code (mono) and a large copy the canvas scales down.
  // Without it, ImGui's built-in font serves all three.
  const char* sans = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
  const char* mono = "/usr/share/fonts/truetype/dejavu/DejaVuSansMono.ttf";
  if (std::FILE* f = std::fopen(sans, "rb")) {
    std::fclose(f);
    io.Fonts->AddFontFromFileTTF(sans, 15.0f);
    if (std::FILE* m = std::fopen(mono, "rb")) {
      std::fclose(m);
      io.Fonts->AddFontFromFileTTF(mono, 14.0f);
    } else {
      io.Fonts->AddFontFromFileTTF(sans, 14.0f);
    }
    io.Fonts->AddFontFromFileTTF(sans, 26.0f);
  }
  ImGui::StyleColorsDark();
  ImGui::GetStyle().WindowRounding = 0.0f;
  relief::editor::count_window_events(window);  // before the backend, which chains to these
  ImGui_ImplGlfw_InitForOpenGL(window, true);
  relief::editor::queue_key_input(window);  // taps shorter than a frame still act
  ImGui_ImplOpenGL3_Init("#version 330");

  int rc;
  {
    relief::editor::App app(window, opt);
    rc = app.run();
  }
  ImGui_ImplOpenGL3_Shutdown();
  ImGui_ImplGlfw_Shutdown();
  ImGui::DestroyContext();
  glfwDestroyWindow(window);
  glfwTerminate();
  return rc;
}
