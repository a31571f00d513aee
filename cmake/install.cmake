# `cmake --install BUILD --prefix P` (docs/library.md): the `particles` binary, the public headers,
# the libraries, the CMake package (find_package(particles CONFIG): particles::core, ::h5md,
# ::render), a pkg-config file, the plot scripts, the example scenes, the man page and the bash
# completion.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

install(TARGETS ${PARTICLES_LIBRARIES} EXPORT particlesTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY ${PROJECT_SOURCE_DIR}/libparticles/include/particles
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} FILES_MATCHING PATTERN "*.hpp")

# pkg-config: relocatable (prefix from the .pc file's own folder), like the CMake package.
file(RELATIVE_PATH PARTICLES_PC_UP /root/${CMAKE_INSTALL_LIBDIR}/pkgconfig /root)
set(PARTICLES_PC_LIBS "-lparticles_h5md -lparticles_core")
set(PARTICLES_PC_REQUIRES_PRIVATE "tomlplusplus hdf5-serial")
set(PARTICLES_PC_PRIVATE "")
if(TARGET particles_render)
  set(PARTICLES_PC_LIBS "-lparticles_render ${PARTICLES_PC_LIBS}")
  string(APPEND PARTICLES_PC_REQUIRES_PRIVATE " osmesa zlib")
endif()
if(PARTICLES_WITH_TBB)
  string(APPEND PARTICLES_PC_REQUIRES_PRIVATE " tbb")
endif()
if(PARTICLES_WITH_OPENMP)
  string(APPEND PARTICLES_PC_PRIVATE " -fopenmp")
endif()
if(PARTICLES_WITH_HIGHWAY)
  string(APPEND PARTICLES_PC_REQUIRES_PRIVATE " libhwy")
endif()
set(PARTICLES_HAVE_RENDER_TARGET OFF)
if(TARGET particles_render)
  set(PARTICLES_HAVE_RENDER_TARGET ON)
endif()
configure_file(${CMAKE_CURRENT_LIST_DIR}/particles.pc.in ${PROJECT_BINARY_DIR}/particles.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/particles.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

set(PARTICLES_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/particles)
install(EXPORT particlesTargets NAMESPACE particles:: DESTINATION ${PARTICLES_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/particlesConfig.cmake.in
  ${PROJECT_BINARY_DIR}/particlesConfig.cmake INSTALL_DESTINATION ${PARTICLES_CMAKE_DIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/particlesConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/particlesConfig.cmake ${PROJECT_BINARY_DIR}/particlesConfigVersion.cmake
  DESTINATION ${PARTICLES_CMAKE_DIR})

if(TARGET particles)
  if(BUILD_SHARED_LIBS)
    # The installed binary finds the installed libraries wherever the prefix is.
    file(RELATIVE_PATH particles_lib_from_bin /root/${CMAKE_INSTALL_BINDIR} /root/${CMAKE_INSTALL_LIBDIR})
    set_target_properties(particles PROPERTIES INSTALL_RPATH "$ORIGIN/${particles_lib_from_bin}")
  endif()
  install(TARGETS particles RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot-scaling ${PROJECT_SOURCE_DIR}/scripts/plot-accuracy
    ${PROJECT_SOURCE_DIR}/scripts/plot-sweep ${PROJECT_SOURCE_DIR}/scripts/check_h5md.py
    ${PROJECT_SOURCE_DIR}/scripts/export-gsd ${PROJECT_SOURCE_DIR}/scripts/import-gsd
    DESTINATION ${CMAKE_INSTALL_DATADIR}/particles/scripts)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/apps/scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/particles/scenes
    FILES_MATCHING PATTERN "*.toml")
  install(FILES ${PROJECT_BINARY_DIR}/apps/particles.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  install(FILES ${PROJECT_BINARY_DIR}/apps/particles.bash-completion
    DESTINATION ${CMAKE_INSTALL_DATADIR}/bash-completion/completions RENAME particles)
endif()
