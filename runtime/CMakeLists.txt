# The core: material model, registry, validation, code generation, glslang checks, meshes.
# No GL, no windowing, no image files: testable as text, and small enough for the GPU machine.
add_library(relief_core STATIC
  # util/: no Relief includes (files, paths, names, images in memory, diagnostics)
  core/util/atomic_file.cpp
  core/util/paths.cpp
  core/util/suggest.cpp
  core/util/raw_image.cpp
  # model/: the material model (types, graph, node-type registry, rules, validation, files, graph edits)
  core/model/types.cpp
  core/model/bake_kind.cpp
  core/model/registry.cpp
  core/model/rules.cpp
  core/model/graph.cpp
  core/model/graph_edit.cpp
  core/model/material_io.cpp
  core/model/new_material.cpp
  core/model/validate.cpp
  # stages/: the node types (C++ and stage files) and the registry's library
  core/stages/loop_bounds.cpp
  core/stages/stage_decl.cpp
  core/stages/nodes.cpp
  core/stages/library.cpp
  core/stages/stage_text.cpp
  core/stages/parallax_family.cpp
  core/stages/normal_family.cpp
  # codegen/: GLSL generation, glslang checks, one target's files
  core/codegen/codegen.cpp
  core/codegen/glsl_check.cpp
  core/codegen/interface.cpp
  core/codegen/dialect.cpp
  # truth/: CPU references and the exact ground truth
  core/truth/reference.cpp
  core/truth/ground_truth.cpp
  # geometry/: meshes and tangent frames
  core/geometry/mesh.cpp
  core/geometry/frames.cpp
  core/geometry/tangents.cpp
  core/geometry/scene.cpp
  core/geometry/scene_raw.cpp
  # edit/: the editor's document (undo, recovery) and file watcher
  core/edit/document.cpp
  core/edit/watch.cpp
)
# Installed, the headers are include/relief/{core,gl,bake}/: both <relief/core/codegen/codegen.hpp> and the
# "core/codegen/codegen.hpp" the headers use among themselves resolve (docs/EMBEDDING.md).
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
add_library(relief_bench STATIC bench/bench.cpp bench/fit.cpp bench/scene_stats.cpp bench/scene_trace.cpp bench/scene_fit.cpp)
target_include_directories(relief_bench PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relief_bench PUBLIC relief_gl)

# Image files through OpenImageIO, kept beside the core so that the core and GL stay small.
add_library(relief_io STATIC io/image_io.cpp io/scene_io.cpp)
target_include_directories(relief_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(relief_io SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
target_link_libraries(relief_io PUBLIC relief_core PRIVATE PkgConfig::OIIO)

# The export package (docs/EXPORT.md): every target, the textures, the bakes as EXR files and the manifest.
# The manifest's JSON Schema is written into every package, from the file in docs/.
set(RELIEF_SCHEMA_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/relief_embedded_schema.hpp)
add_custom_command(OUTPUT ${RELIEF_SCHEMA_HEADER}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/docs/export-manifest.schema.json -DOUTPUT=${RELIEF_SCHEMA_HEADER}
          -DVAR=kExportManifestSchema -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/docs/export-manifest.schema.json ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the export manifest's schema")
# The three.js module's static part and the shadow caster's sources, kept as files of their own languages.
set(RELIEF_EXPORT_SOURCES_HEADERS)
foreach(pair "threejs_module.js:kThreejsModule:threejs" "shadow_caster.vert.in:kShadowCasterVertex:caster_vert"
             "shadow_caster.frag.in:kShadowCasterFragment:caster_frag")
  string(REPLACE ":" ";" parts "${pair}")
  list(GET parts 0 src)
  list(GET parts 1 var)
  list(GET parts 2 stem)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/generated/relief_embedded_${stem}.hpp)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${CMAKE_CURRENT_SOURCE_DIR}/export/${src} -DOUTPUT=${out} -DVAR=${var}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/export/${src} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
    COMMENT "Embedding export/${src}")
  list(APPEND RELIEF_EXPORT_SOURCES_HEADERS ${out})
endforeach()
add_library(relief_export STATIC export/package.cpp ${RELIEF_SCHEMA_HEADER} ${RELIEF_EXPORT_SOURCES_HEADERS})
target_include_directories(relief_export PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(relief_export PUBLIC relief_core relief_bake relief_io PRIVATE PkgConfig::SPIRV_CROSS)

# The command-line tool: a thin front end over the libraries.
add_executable(relief cli/main.cpp cli/commands.cpp cli/trace_bench.cpp cli/bake_cmd.cpp cli/new_cmd.cpp cli/fit_cmd.cpp
               cli/frames_cmd.cpp cli/scene_cmd.cpp)
target_compile_definitions(relief PRIVATE RELIEF_VERSION="${PROJECT_VERSION}")
target_link_libraries(relief PRIVATE relief_gl relief_io relief_bench relief_export)

# The benchmark for the GPU machine: core, GL and the benchmark, no image library; statically linked C++
# runtime so that it runs on the GPU machine's newer distribution as built here.
add_executable(relief-gpu-bench cli/gpu_bench_main.cpp)
target_link_libraries(relief-gpu-bench PRIVATE relief_bench)
target_link_options(relief-gpu-bench PRIVATE -static-libstdc++ -static-libgcc)
