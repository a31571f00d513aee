# particles::core — the engine. Links neither HDF5 nor OSMesa (DESIGN.md).
add_library(particles_core STATIC
  src/core/executor.cpp
  src/core/scene.cpp
  src/core/simulation.cpp
  src/core/spawn.cpp
  src/core/time_step.cpp
  src/exec/serial.cpp
  src/grid/hash_grid.cpp
  src/io/scene_parser.cpp
)
add_library(particles::core ALIAS particles_core)
target_include_directories(particles_core
  PUBLIC include
  PRIVATE src)
target_link_libraries(particles_core PUBLIC Eigen3::Eigen PRIVATE tomlplusplus::tomlplusplus)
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
if(PARTICLES_VALIDATE)
  target_compile_definitions(particles_core PRIVATE PARTICLES_VALIDATE=1)
endif()
if(PARTICLES_FORCE_SERIAL)
  target_compile_definitions(particles_core PRIVATE PARTICLES_FORCE_SERIAL=1)
endif()

# particles::h5md — H5MD trajectories and checkpoints.
add_library(particles_h5md STATIC
  src/io/h5md_writer.cpp
  src/io/h5md_reader.cpp
)
add_library(particles::h5md ALIAS particles_h5md)
target_include_directories(particles_h5md PUBLIC include PRIVATE src ${HDF5_INCLUDE_DIRS})
target_link_libraries(particles_h5md PUBLIC particles_core PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(particles_h5md PRIVATE ${HDF5_DEFINITIONS})
