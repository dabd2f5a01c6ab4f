find_package(GTest REQUIRED)
include(GoogleTest)

# Tests that need no GL context: the material model, codegen, glslang, meshes, images.
add_executable(relief_tests_core
  test_graph.cpp
)
target_link_libraries(relief_tests_core PRIVATE relief_core relief_io GTest::gtest_main)
target_compile_definitions(relief_tests_core PRIVATE RELIEF_TEST_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
gtest_discover_tests(relief_tests_core DISCOVERY_TIMEOUT 60)
