# Benchmarks (not tests: timings live here, measured as medians and ratios on a noisy machine).
add_executable(particles_bench particles_bench.cpp)
target_include_directories(particles_bench PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src)
target_link_libraries(particles_bench PRIVATE particles::core particles::h5md fmt::fmt)
if(PARTICLES_WITH_OPENMP)
  target_link_libraries(particles_bench PRIVATE OpenMP::OpenMP_CXX)
endif()

add_executable(micro_bench micro_bench.cpp)
target_include_directories(micro_bench PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src)
target_link_libraries(micro_bench PRIVATE particles::core benchmark::benchmark)

# Offline rendering: ms per frame at 100,000 disks / 720p and 1M / 1080p, readback included.
if(TARGET particles::render)
  add_executable(render_bench render_bench.cpp)
  target_link_libraries(render_bench PRIVATE particles::render)
endif()
