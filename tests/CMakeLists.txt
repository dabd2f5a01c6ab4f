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
)
target_link_libraries(relief_tests_core PRIVATE relief_core relief_bake relief_io GTest::gtest_main)
target_compile_definitions(relief_tests_core PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_core DISCOVERY_TIMEOUT 60)

# Tests on a real headless GL context (Mesa's llvmpipe where there is no GPU).
add_executable(relief_tests_gl test_gl.cpp test_stages.cpp test_bench.cpp)
target_link_libraries(relief_tests_gl PRIVATE relief_gl relief_io relief_bench GTest::gtest_main)
target_compile_definitions(relief_tests_gl PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_gl DISCOVERY_TIMEOUT 60 PROPERTIES RUN_SERIAL TRUE)

# The command line, as a user runs it: exit codes, messages, exports accepted by glslangValidator.
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)
add_test(NAME cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:relief> ${GLSLANG_VALIDATOR}
         ${PROJECT_SOURCE_DIR})

# relief bench --quick as a user runs it: every output file, a plot, the Pareto names.
add_test(NAME bench_quick COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bench_test.sh $<TARGET_FILE:relief>)

# The editor under its own Xvfb (Mesa): panels, hot reload, broken edits, compare mode, crash recovery.
if(TARGET relief-editor)
  add_test(NAME editor COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/editor_test.sh $<TARGET_FILE:relief-editor> ${PROJECT_SOURCE_DIR})
  set_tests_properties(editor PROPERTIES RUN_SERIAL TRUE TIMEOUT 300)
endif()
