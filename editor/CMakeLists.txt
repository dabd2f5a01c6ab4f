# relief-editor: GLFW + Dear ImGui (Debian's libimgui.a holds the GLFW and OpenGL 3 backends) over the
# runtime libraries. The editor owns no logic the runtime should: the document, undo stack, watcher,
# codegen and renderer are all in runtime/.
find_package(glfw3 3.3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
add_executable(relief-editor main.cpp app.cpp input_queue.cpp state.cpp layout.cpp bars.cpp canvas_panel.cpp inspector_panel.cpp
                             code_panel.cpp compare_panel.cpp preview_panel.cpp scene_overlay.cpp files_panel.cpp fit_panel.cpp script.cpp)
target_include_directories(relief-editor PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(relief-editor PRIVATE relief_gl relief_io relief_bench relief_export glfw PkgConfig::IMGUI)
