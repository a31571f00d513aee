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
