# particles::core — the engine. Links neither HDF5 nor OSMesa (docs/design.md). Static by
# default; -DBUILD_SHARED_LIBS=ON makes the three libraries shared (docs/library.md).
add_library(particles_core
  src/core/build_info.cpp
  src/core/escape_report.cpp
  src/core/executor.cpp
  src/core/overlap_monitor.cpp
  src/core/pipeline.cpp
  src/core/scene.cpp
  src/core/simulation.cpp
  src/core/spawn.cpp
  src/core/state_hash.cpp
  src/core/time_step.cpp
  src/effects/attractor.cpp
  src/effects/contact_kernel.cpp
  src/effects/contacts.cpp
  src/effects/drag.cpp
  src/effects/gravity.cpp
  src/effects/segments.cpp
  src/effects/walls.cpp
  src/exec/serial.cpp
  src/grid/hash_grid.cpp
  src/io/scene_parser.cpp
  src/io/scene/attractor_table.cpp
  src/io/scene/contacts_table.cpp
  src/io/scene/friction_keys.cpp
  src/io/scene/drag_table.cpp
  src/io/scene/gravity_table.cpp
  src/io/scene/key_suggestions.cpp
  src/io/scene/numerics_table.cpp
  src/io/scene/output_table.cpp
  src/io/scene/particles_table.cpp
  src/io/scene/relax_table.cpp
  src/io/scene/render_table.cpp
  src/io/scene/scene_tables.cpp
  src/io/scene/segments_table.cpp
  src/io/scene/sides.cpp
  src/io/scene/table_reader.cpp
  src/io/scene/time_table.cpp
  src/io/scene/toml_writer.cpp
  src/io/scene/velocity_threshold_table.cpp
  src/io/scene/walls_table.cpp
  src/io/scene/world_table.cpp
)
add_library(particles::core ALIAS particles_core)
target_include_directories(particles_core
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE src)
target_link_libraries(particles_core PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
# Build info (particles/build_info.hpp): the commit is read at every build, the rest at configure.
set(particles_generated ${CMAKE_CURRENT_BINARY_DIR}/generated)
add_custom_target(particles_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUTPUT=${particles_generated}/particles_git_commit.hpp
          -P ${PROJECT_SOURCE_DIR}/cmake/git_commit.cmake
  BYPRODUCTS ${particles_generated}/particles_git_commit.hpp
  COMMENT "" VERBATIM)
add_dependencies(particles_core particles_git_commit)
target_include_directories(particles_core PRIVATE ${particles_generated})
set_source_files_properties(src/core/build_info.cpp PROPERTIES COMPILE_DEFINITIONS
  "PARTICLES_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\";PARTICLES_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\"")
if(PARTICLES_WITH_TBB)
  target_sources(particles_core PRIVATE src/exec/tbb.cpp)
  target_link_libraries(particles_core PRIVATE TBB::tbb)
  target_compile_definitions(particles_core PRIVATE PARTICLES_HAVE_TBB=1)
endif()
if(PARTICLES_WITH_OPENMP)
  target_sources(particles_core PRIVATE src/exec/openmp.cpp)
  target_link_libraries(particles_core PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(particles_core PRIVATE PARTICLES_HAVE_OPENMP=1)
endif()
if(PARTICLES_WITH_STD_THREADS)
  target_sources(particles_core PRIVATE src/exec/std_thread.cpp)
  target_compile_definitions(particles_core PRIVATE PARTICLES_HAVE_STD_THREADS=1)
endif()
if(PARTICLES_WITH_HIGHWAY)
  # The contact kernel's SIMD (src/effects/contact_kernel.cpp): Highway compiles it once per
  # instruction set and picks one at run time, so the rest stays plain x86-64. The definition is
  # on that file alone: the other objects do not change with the option.
  find_package(hwy 1.0 CONFIG)
  if(NOT hwy_FOUND)
    message(FATAL_ERROR "PARTICLES_WITH_HIGHWAY needs Google Highway (Debian: libhwy-dev); "
                        "or configure with -DPARTICLES_WITH_HIGHWAY=OFF (the scalar contact kernel)")
  endif()
  target_link_libraries(particles_core PRIVATE hwy::hwy)
  set_source_files_properties(src/effects/contact_kernel.cpp PROPERTIES COMPILE_DEFINITIONS PARTICLES_HAVE_HIGHWAY=1)
endif()
if(PARTICLES_VALIDATE)
  target_compile_definitions(particles_core PRIVATE PARTICLES_VALIDATE=1)
endif()
if(PARTICLES_FORCE_SERIAL)
  target_compile_definitions(particles_core PRIVATE PARTICLES_FORCE_SERIAL=1)
endif()

# particles::h5md — H5MD trajectories and checkpoints.
add_library(particles_h5md
  src/io/checkpoint_friction.cpp
  src/io/h5md_writer.cpp
  src/io/h5md_reader.cpp
  src/io/hdf5_version.cpp
  src/io/lammps_data_reader.cpp
  src/io/run_parameters.cpp
  src/io/export/trajectory_frames.cpp
  src/io/export/xdmf_writer.cpp
  src/io/export/lammps_data.cpp
  src/io/export/lammps_dump.cpp
)
add_library(particles::h5md ALIAS particles_h5md)
target_include_directories(particles_h5md PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> PRIVATE src ${HDF5_INCLUDE_DIRS})
target_link_libraries(particles_h5md PUBLIC particles_core PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(particles_h5md PRIVATE ${HDF5_DEFINITIONS})

# particles::render — offline frames (OpenGL 3.3 core in an OSMesa context), PNG and ffmpeg
# output, and the trajectory frames `render --from` reads (HDF5, through particles::h5md's
# internal helpers in src/io). The core links none of it.
if(PARTICLES_WITH_RENDER)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(OSMESA QUIET IMPORTED_TARGET osmesa)
  endif()
  if(NOT OSMESA_FOUND)
    find_path(OSMESA_INCLUDE_DIR GL/osmesa.h)
    find_library(OSMESA_LIBRARY OSMesa)
    if(NOT OSMESA_INCLUDE_DIR OR NOT OSMESA_LIBRARY)
      message(FATAL_ERROR "PARTICLES_WITH_RENDER needs OSMesa (Debian: libosmesa6-dev); "
                          "or configure with -DPARTICLES_WITH_RENDER=OFF")
    endif()
  endif()
  find_path(PARTICLES_GLCOREARB_DIR GL/glcorearb.h HINTS ${OSMESA_INCLUDE_DIRS} ${OSMESA_INCLUDE_DIR})
  if(NOT PARTICLES_GLCOREARB_DIR)
    message(FATAL_ERROR "PARTICLES_WITH_RENDER needs GL/glcorearb.h (Debian: libgl-dev)")
  endif()
  find_package(ZLIB REQUIRED)
  find_package(Threads REQUIRED)

  add_library(particles_render
    src/render/colormap.cpp
    src/render/disk_layout.cpp
    src/render/frame_renderer.cpp
    src/render/frame_sinks.cpp
    src/render/gl_functions.cpp
    src/render/legend.cpp
    src/render/mesa_version.cpp
    src/render/osmesa_context.cpp
    src/render/output_file.cpp
    src/render/png_writer.cpp
    src/render/render_geometry.cpp
    src/render/trajectory_reader.cpp
  )
  add_library(particles::render ALIAS particles_render)
  target_include_directories(particles_render
    PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    PRIVATE src ${PARTICLES_GLCOREARB_DIR} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(particles_render
    PUBLIC particles_core
    PRIVATE ZLIB::ZLIB Threads::Threads ${HDF5_C_LIBRARIES})
  target_compile_definitions(particles_render PRIVATE ${HDF5_DEFINITIONS})
  set(PARTICLES_OSMESA_PKGCONFIG "${OSMESA_FOUND}" PARENT_SCOPE) # for the package config (cmake/install.cmake)
  # Mesa's own version: osmesa.pc carries the OSMesa library's (8.0.0), so ask Debian's package
  # database for the Mesa release the library came from; else say what pkg-config knows.
  execute_process(COMMAND dpkg-query -W -f=\${Version} libosmesa6
    OUTPUT_VARIABLE PARTICLES_MESA_VERSION RESULT_VARIABLE dpkg_rc ERROR_QUIET)
  if(NOT dpkg_rc EQUAL 0 OR NOT PARTICLES_MESA_VERSION)
    set(PARTICLES_MESA_VERSION "unknown (osmesa ${OSMESA_VERSION})")
  endif()
  set_source_files_properties(src/render/mesa_version.cpp PROPERTIES
    COMPILE_DEFINITIONS "PARTICLES_MESA_VERSION=\"${PARTICLES_MESA_VERSION}\"")
  if(OSMESA_FOUND)
    target_link_libraries(particles_render PRIVATE PkgConfig::OSMESA)
  else()
    target_include_directories(particles_render PRIVATE ${OSMESA_INCLUDE_DIR})
    target_link_libraries(particles_render PRIVATE ${OSMESA_LIBRARY})
  endif()
endif()

# Only the public API (PARTICLES_API, include/particles/export.hpp) is visible outside the
# libraries; a shared build exports nothing else (the version script also hides the std::
# templates they instantiate). Position-independent code, so the static archives can go into a
# consumer's shared library.
set(particles_libraries particles_core particles_h5md)
if(TARGET particles_render)
  list(APPEND particles_libraries particles_render)
endif()
foreach(lib IN LISTS particles_libraries)
  string(REPLACE "particles_" "" export_name ${lib})
  set_target_properties(${lib} PROPERTIES
    EXPORT_NAME ${export_name}
    POSITION_INDEPENDENT_CODE ON
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR})
  if(BUILD_SHARED_LIBS)
    target_link_options(${lib} PRIVATE "LINKER:--version-script=${CMAKE_CURRENT_SOURCE_DIR}/exports.map")
    set_property(TARGET ${lib} APPEND PROPERTY LINK_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/exports.map)
  endif()
endforeach()
set(PARTICLES_LIBRARIES ${particles_libraries} PARENT_SCOPE)
