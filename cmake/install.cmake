# Installing Relief: programs in bin/, shaders and assets in share/relief/ (where the programs look for them,
# beside their own bin/), docs in share/doc/relief/, the libraries Relief::core and Relief::gl with their
# headers under include/relief/ and a versioned CMake package (lib/cmake/Relief). See docs/EMBEDDING.md.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(RELIEF_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/Relief)

install(TARGETS relief relief-editor RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/shaders DESTINATION ${CMAKE_INSTALL_DATADIR}/relief COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/assets/materials ${PROJECT_SOURCE_DIR}/assets/textures ${PROJECT_SOURCE_DIR}/assets/scenes
        DESTINATION ${CMAKE_INSTALL_DATADIR}/relief/assets COMPONENT runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/examples/stages DESTINATION ${CMAKE_INSTALL_DATADIR}/relief/examples COMPONENT runtime)
set(RELIEF_DOC_DIR ${CMAKE_INSTALL_DATADIR}/doc/relief)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${RELIEF_DOC_DIR} COMPONENT runtime PATTERN "bench" EXCLUDE)
install(FILES ${PROJECT_SOURCE_DIR}/README.md DESTINATION ${RELIEF_DOC_DIR} COMPONENT runtime)

# The libraries for embedding: the core (no GL), the bakers it needs, and GL. Static, like the build.
set_target_properties(relief_core PROPERTIES EXPORT_NAME core)
set_target_properties(relief_bake PROPERTIES EXPORT_NAME bake)
set_target_properties(relief_gl PROPERTIES EXPORT_NAME gl)
install(TARGETS relief_core relief_bake relief_gl EXPORT ReliefTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT dev
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The core's headers keep their parts' folders (core/model/, core/codegen/, ...: docs/ARCHITECTURE.md).
foreach(part core gl bake)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/runtime/${part}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/relief/${part}
          COMPONENT dev FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(EXPORT ReliefTargets NAMESPACE Relief:: DESTINATION ${RELIEF_CMAKE_DIR} COMPONENT dev)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ReliefConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ReliefConfig.cmake INSTALL_DESTINATION ${RELIEF_CMAKE_DIR}
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ReliefConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ReliefConfig.cmake ${PROJECT_BINARY_DIR}/ReliefConfigVersion.cmake
        DESTINATION ${RELIEF_CMAKE_DIR} COMPONENT dev)

# cpack -G DEB: one package with the programs, the data and the development files. Its dependencies are the
# Debian packages of the shared libraries the programs link (dpkg-shlibdeps); glslang and Dear ImGui are
# static in Debian and linked in.
set(CPACK_PACKAGE_NAME relief)
set(CPACK_PACKAGE_VENDOR "Relief")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "per-pixel displacement materials: node graph, GLSL generation, editor")
set(CPACK_PACKAGE_DESCRIPTION "Relief authors per-pixel displacement materials (parallax, relief, pyramidal, cone
and sphere tracing) as node graphs, generates GLSL 4.50, GLSL ES 3.00 and SPIR-V validated by glslang, renders
them headlessly and measures each method's error against the exact intersection.")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_CONTACT "Relief maintainers <relief@example.invalid>")
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
# Headless rendering needs an EGL implementation at run time (glvnd's vendor: Mesa's, or a GPU driver's), which
# no linked library names; Mesa renders on the CPU with its DRI drivers (llvmpipe).
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libegl-mesa0 | libegl-vendor")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libgl1-mesa-dri, fonts-dejavu-core")
# The build is RelWithDebInfo; the package carries no debug info (programs stripped, archives stripped of
# debug sections after cpack staged them).
set(CPACK_STRIP_FILES ON)
set(CPACK_PRE_BUILD_SCRIPTS ${PROJECT_SOURCE_DIR}/cmake/strip_archives.cmake)
include(CPack)
