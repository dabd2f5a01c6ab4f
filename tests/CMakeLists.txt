find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that need no GL context: the material model, codegen, glslang, meshes, images.
add_executable(relief_tests_core
  test_material.cpp
  test_validate.cpp
  test_codegen.cpp
  test_mesh.cpp
  test_image.cpp
  test_ground_truth.cpp
  test_bake.cpp
  test_document.cpp
  test_robustness.cpp
  test_loop_bounds.cpp
  test_scene.cpp
)
target_link_libraries(relief_tests_core PRIVATE relief_core relief_bake relief_io relief_export GTest::gtest_main)
target_compile_definitions(relief_tests_core PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_core DISCOVERY_TIMEOUT 60)

# Tests on a real headless GL context (Mesa's llvmpipe where there is no GPU).
add_executable(relief_tests_gl test_gl.cpp test_stages.cpp test_bench.cpp test_user_stages.cpp test_fit.cpp test_frames.cpp test_gpu_bake.cpp
               test_scene_stats.cpp test_scene_trace.cpp)
target_link_libraries(relief_tests_gl PRIVATE relief_gl relief_io relief_bench GTest::gtest_main)
target_compile_definitions(relief_tests_gl PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_gl DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# The command line, as a user runs it: exit codes, messages, exports accepted by glslangValidator.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:relief> ${GLSLANG_VALIDATOR}
         ${PROJECT_SOURCE_DIR})
# The one exit-code table, for every error class and command (docs/CLI.md).
add_test(NAME exit_codes COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes_test.sh $<TARGET_FILE:relief> ${PROJECT_SOURCE_DIR})

# relief bench --quick as a user runs it: every output file, a plot, the Pareto names.
add_test(NAME bench_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_test.sh $<TARGET_FILE:relief>)

# The editor under its own Xvfb (Mesa): panels, hot reload, broken edits, compare mode, crash recovery.
if(TARGET relief-editor)
  add_test(NAME editor COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_test.sh $<TARGET_FILE:relief-editor> ${PROJECT_SOURCE_DIR}
           $<TARGET_FILE:relief>)
  # Install, find_package from an out-of-tree example, the .deb (not in the sanitizer build: an example built
  # outside it would need the sanitizer flags too).
  if(NOT RELIEF_SANITIZE AND NOT RELIEF_FUZZ)
    add_test(NAME package COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
  endif()
  set_tests_properties(editor PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  # Real X input (xdotool): every File/Edit/View shortcut and menu item on a material outside the repository.
  add_test(NAME editor_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_input_test.sh $<TARGET_FILE:relief-editor>
           $<TARGET_FILE:relief> ${PROJECT_SOURCE_DIR})
  set_tests_properties(editor_input PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  # A glTF scene with real X input: its cameras, the orbit camera, hot reload, File > Open scene.
  add_test(NAME editor_scene COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_scene_test.sh $<TARGET_FILE:relief-editor>
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(editor_scene PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
  # The Fit panel on the loaded scene and the preview's overlay (branch, error in pixels), with real X input.
  add_test(NAME editor_scene_fit COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_scene_fit_test.sh $<TARGET_FILE:relief-editor>
           ${PROJECT_SOURCE_DIR})
  set_tests_properties(editor_scene_fit PROPERTIES RUN_SERIAL TRUE TIMEOUT 400)
  # Left alone it sleeps (no frames, next to no CPU) and a saved shader still wakes it.
  add_test(NAME editor_idle COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_idle_test.sh $<TARGET_FILE:relief-editor> ${PROJECT_SOURCE_DIR})
  set_tests_properties(editor_idle PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endif()

# Fuzzing (docs/ROBUSTNESS.md). The targets' bodies replay every seed and saved finding in the ordinary
# suite; with -DRELIEF_FUZZ=ON (clang) they are also libFuzzer executables, each run for a bounded time.
add_library(relief_fuzz_targets STATIC fuzz/fuzz_targets.cpp)
target_link_libraries(relief_fuzz_targets PUBLIC relief_core relief_io)
add_executable(relief_tests_fuzz_regressions fuzz/test_fuzz_regressions.cpp)
target_link_libraries(relief_tests_fuzz_regressions PRIVATE relief_fuzz_targets GTest::gtest_main)
target_compile_definitions(relief_tests_fuzz_regressions PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_fuzz_regressions DISCOVERY_TIMEOUT 60)
if(RELIEF_FUZZ)
  set(RELIEF_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzzer runs in the test suite")
  foreach(target material codegen image stage_file)
    add_executable(fuzz_${target} fuzz/fuzz_${target}.cpp)
    target_link_libraries(fuzz_${target} PRIVATE relief_fuzz_targets)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/material)
    set(seconds ${RELIEF_FUZZ_SECONDS})
    if(target STREQUAL "image")
      set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/image)
    elseif(target STREQUAL "stage_file")
      # Stage files: the shipped and example stages and the hostile ones; half the time (a small, fast target).
      set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/stage_file)
      math(EXPR seconds "(${RELIEF_FUZZ_SECONDS} + 1) / 2")
    endif()
    add_test(NAME fuzz_${target} COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/run_fuzzer.sh $<TARGET_FILE:fuzz_${target}>
             ${target} ${seeds} ${seconds})
    set_tests_properties(fuzz_${target} PROPERTIES TIMEOUT 900)
  endforeach()
endif()

# The core's parts include each other only in the allowed directions (docs/ARCHITECTURE.md).
add_test(NAME layers COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers_test.sh ${PROJECT_SOURCE_DIR})

# The bad-input matrix: every row asserts the exit code and the message (docs/ROBUSTNESS.md).
add_test(NAME bad_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_input_test.sh $<TARGET_FILE:relief> ${PROJECT_SOURCE_DIR})

# The export's consumer: a host written only against an export package and docs/EXPORT.md (no Relief library),
# rendering its GL 4.5, GLES 3.0 and SPIR-V targets through EGL (tests/export_test.sh).
add_executable(relief-export-host export_host/host.cpp)
target_compile_definitions(relief-export-host PRIVATE GL_GLEXT_PROTOTYPES)
target_link_libraries(relief-export-host PRIVATE OpenGL::OpenGL OpenGL::EGL nlohmann_json::nlohmann_json PkgConfig::OIIO)
# The same package's SPIR-V target through Vulkan, headless (Mesa's lavapipe where there is no GPU): export_test.sh's
# 6th argument. libvulkan-dev and mesa-vulkan-drivers are in quickstart.sh's packages.
find_package(Vulkan REQUIRED)
add_executable(relief-export-vk-host export_host/vk_host.cpp)
target_link_libraries(relief-export-vk-host PRIVATE Vulkan::Vulkan nlohmann_json::nlohmann_json PkgConfig::OIIO)
set(export_vk_host $<TARGET_FILE:relief-export-vk-host>)
find_program(SPIRV_VAL spirv-val REQUIRED)
add_test(NAME export COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/export_test.sh $<TARGET_FILE:relief> $<TARGET_FILE:relief-export-host>
                             ${GLSLANG_VALIDATOR} ${SPIRV_VAL} ${PROJECT_SOURCE_DIR} ${export_vk_host})
set(RELIEF_NODE_MODULES ${PROJECT_SOURCE_DIR}/.node/node_modules CACHE PATH "npm modules holding three (the three.js target's test)")
add_test(NAME export_threejs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/threejs_test.sh $<TARGET_FILE:relief> ${RELIEF_NODE_MODULES}
                                     ${PROJECT_SOURCE_DIR})
# glTF scenes from another writer: the validator, the loader's messages, tangents against the reference MikkTSpace,
# rendering through the scene's cameras.
add_test(NAME scene COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/scene_test.sh $<TARGET_FILE:relief> ${RELIEF_NODE_MODULES}
                            ${PROJECT_SOURCE_DIR})
