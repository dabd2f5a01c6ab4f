# The core: material model, registry, validation, code generation, glslang checks, meshes.
# No GL, no windowing, no image files: testable as text, and small enough for the GPU machine.
add_library(relief_core STATIC
  core/types.cpp
  core/registry.cpp
  core/stage_decl.cpp
  core/rules.cpp
  core/new_material.cpp
  core/suggest.cpp
  core/nodes.cpp
  core/graph.cpp
  core/material_io.cpp
  core/validate.cpp
  core/codegen.cpp
  core/glsl_check.cpp
  core/export.cpp
  core/paths.cpp
  core/mesh.cpp
  core/frames.cpp
  core/atomic_file.cpp
  core/reference.cpp
  core/ground_truth.cpp
  core/raw_image.cpp
  core/document.cpp
  core/watch.cpp
)
# Installed, the headers are include/relief/{core,gl,bake}/: both <relief/core/codegen.hpp> and the
# "core/codegen.hpp" the headers use among themselves resolve (docs/EMBEDDING.md).
target_include_directories(relief_core PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                              $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>
                                              $<INSTALL_INTERFACE:include/relief> $<INSTALL_INTERFACE:include>)
target_link_libraries(relief_core
  PUBLIC glm::glm nlohmann_json::nlohmann_json
  PRIVATE glslang::glslang glslang::SPIRV glslang::glslang-default-resource-limits Threads::Threads)
target_compile_definitions(relief_core PRIVATE RELIEF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The default material is embedded in the binary, from the same file that ships in assets/.
set(RELIEF_DEFAULT_MATERIAL ${PROJECT_SOURCE_DIR}/assets/materials/default.json)
set(RELIEF_EMBED_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/relief_embedded_default.hpp)
add_custom_command(OUTPUT ${RELIEF_EMBED_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${RELIEF_DEFAULT_MATERIAL} -DOUTPUT=${RELIEF_EMBED_HEADER}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${RELIEF_DEFAULT_MATERIAL} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the default material")
add_custom_target(relief_embed DEPENDS ${RELIEF_EMBED_HEADER})
add_dependencies(relief_core relief_embed)

# Bakers (max pyramid, ...) and their on-disk cache: core and threads.
add_library(relief_bake STATIC bake/bake.cpp)
target_include_directories(relief_bake PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_link_libraries(relief_bake PUBLIC relief_core Threads::Threads)

# GL: RAII objects, headless EGL context, renderer. Links only the core, EGL and OpenGL.
add_library(relief_gl STATIC
  gl/gl.cpp
  gl/context.cpp
  gl/renderer.cpp
  gl/gpu_bake.cpp
)
target_include_directories(relief_gl PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>)
target_compile_definitions(relief_gl PUBLIC GL_GLEXT_PROTOTYPES)
target_link_libraries(relief_gl PUBLIC relief_core relief_bake OpenGL::OpenGL OpenGL::EGL)

# Benchmarks: ground truth comparisons and frame timings. Core and GL only, so the GPU machine can run it.
add_library(relief_bench STATIC bench/bench.cpp bench/fit.cpp)
target_include_directories(relief_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relief_bench PUBLIC relief_gl)

# Image files through OpenImageIO, kept beside the core so that the core and GL stay small.
add_library(relief_io STATIC io/image_io.cpp)
target_include_directories(relief_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relief_io PUBLIC relief_core PRIVATE PkgConfig::OIIO)

# The export package (docs/EXPORT.md): every target, the textures, the bakes as EXR files and the manifest.
# The manifest's JSON Schema is written into every package, from the file in docs/.
set(RELIEF_SCHEMA_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/relief_embedded_schema.hpp)
add_custom_command(OUTPUT ${RELIEF_SCHEMA_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/docs/export-manifest.schema.json -DOUTPUT=${RELIEF_SCHEMA_HEADER}
          -DVAR=kExportManifestSchema -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/export-manifest.schema.json ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the export manifest's schema")
add_library(relief_export STATIC export/package.cpp ${RELIEF_SCHEMA_HEADER})
target_include_directories(relief_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(relief_export PUBLIC relief_core relief_bake relief_io PRIVATE PkgConfig::SPIRV_CROSS)

# The command-line tool: a thin front end over the libraries.
add_executable(relief cli/main.cpp cli/commands.cpp cli/trace_bench.cpp cli/bake_cmd.cpp cli/new_cmd.cpp cli/fit_cmd.cpp
               cli/frames_cmd.cpp)
target_compile_definitions(relief PRIVATE RELIEF_VERSION="${PROJECT_VERSION}")
target_link_libraries(relief PRIVATE relief_gl relief_io relief_bench relief_export)

# The benchmark for the GPU machine: core, GL and the benchmark, no image library; statically linked C++
# runtime so that it runs on the GPU machine's newer distribution as built here.
add_executable(relief-gpu-bench cli/gpu_bench_main.cpp)
target_link_libraries(relief-gpu-bench PRIVATE relief_bench)
target_link_options(relief-gpu-bench PRIVATE -static-libstdc++ -static-libgcc)
