# Tests link the static libraries with src/ on the include path (as Box2D's tests do), so they can
# reach internal headers. Every test runs over every compiled backend where it touches the engine.
include(GoogleTest)

# libgomp's workers spin at barriers; with more threads than free cores (ctest -j2, the 3- and
# 4-thread determinism cases on 2 cores) that turns milliseconds into seconds. Passive waiting
# keeps the tests fast on a shared machine; it does not change results.
set(PARTICLES_TEST_ENV "OMP_WAIT_POLICY=passive")

add_executable(core_tests
  support/test_main.cpp
  io/scene_parser_test.cpp
  core/determinism_test.cpp
  core/spawn_test.cpp
  exec/executor_test.cpp
  grid/hash_grid_test.cpp
  physics/collision_test.cpp
  physics/energy_test.cpp
  physics/statics_test.cpp
)
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core_tests PRIVATE particles::core GTest::gtest GTest::gmock)
target_compile_definitions(core_tests PRIVATE PARTICLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(core_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

add_executable(h5md_tests
  support/test_main.cpp
  io/h5md_test.cpp
)
target_include_directories(h5md_tests PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
target_link_libraries(h5md_tests PRIVATE particles::h5md GTest::gtest ${HDF5_C_LIBRARIES})
target_compile_definitions(h5md_tests PRIVATE PARTICLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(h5md_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# End-to-end: runs the `particles` binary as a user would (exit codes, messages, files).
add_executable(cli_tests
  support/test_main.cpp
  apps/cli_test.cpp
  apps/cli_guard_test.cpp
)
target_include_directories(cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cli_tests PRIVATE particles::h5md GTest::gtest)
target_compile_definitions(cli_tests PRIVATE
  PARTICLES_BINARY="$<TARGET_FILE:particles>"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PARTICLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data")
add_dependencies(cli_tests particles)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")
