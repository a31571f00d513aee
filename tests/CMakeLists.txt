# Tests link the static libraries with src/ on the include path (as Box2D's tests do), so they can
# reach internal headers. Every test runs over every compiled backend where it touches the engine.
include(GoogleTest)

# libgomp's workers spin at barriers; with more threads than free cores (ctest -j2, the 3- and
# 4-thread determinism cases on 2 cores) that turns milliseconds into seconds. Passive waiting
# keeps the tests fast on a shared machine; it does not change results.
set(PARTICLES_TEST_ENV "OMP_WAIT_POLICY=passive")

add_executable(core_tests
  support/test_main.cpp
  support/fp_traps_test.cpp
  io/scene_parser_test.cpp
  core/determinism_test.cpp
  core/spawn_test.cpp
  core/open_sides_test.cpp
  core/parallel_grain_test.cpp
  core/neighbour_list_test.cpp
  core/state_edit_test.cpp
  exec/executor_test.cpp
  grid/hash_grid_test.cpp
  physics/collision_test.cpp
  physics/energy_test.cpp
  physics/friction_test.cpp
  physics/statics_test.cpp
  physics/numerics_test.cpp
  physics/precision_default_test.cpp
  effects/segments_test.cpp
  effects/contact_kernel_test.cpp
)
target_include_directories(core_tests PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(core_tests PRIVATE particles::core GTest::gtest GTest::gmock)
target_compile_definitions(core_tests PRIVATE PARTICLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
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
  apps/batch_cli_test.cpp
)
target_include_directories(cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cli_tests PRIVATE particles::h5md GTest::gtest)
target_compile_definitions(cli_tests PRIVATE
  PARTICLES_BINARY="$<TARGET_FILE:particles>"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  PARTICLES_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  PARTICLES_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
add_dependencies(cli_tests particles particles_docs)
gtest_discover_tests(cli_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# `particles sweep`: the plan and records as units (apps/sweep/ compiled in), and the binary end to
# end. The Slurm test starts a single-node Slurm on localhost (munge, slurmctld, slurmd) and runs a
# 4-task array sweep through scripts/slurm/sweep.sbatch; it is skipped (exit 77) without the
# slurm-wlm and munge packages.
add_executable(sweep_tests
  support/test_main.cpp
  sweep/sweep_plan_test.cpp
  sweep/sweep_cli_test.cpp
  ${PROJECT_SOURCE_DIR}/apps/sweep/sweep_plan.cpp
  ${PROJECT_SOURCE_DIR}/apps/sweep/run_record.cpp
)
target_include_directories(sweep_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sweep_tests PRIVATE particles::h5md fmt::fmt nlohmann_json::nlohmann_json GTest::gtest)
target_compile_definitions(sweep_tests PRIVATE
  PARTICLES_BINARY="$<TARGET_FILE:particles>"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(sweep_tests particles)
gtest_discover_tests(sweep_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")
add_test(NAME SweepSlurm.ArraySweepMergedEqualsLocal
  COMMAND ${PROJECT_SOURCE_DIR}/scripts/slurm/test-local-slurm.sh $<TARGET_FILE:particles>)
set_tests_properties(SweepSlurm.ArraySweepMergedEqualsLocal PROPERTIES
  SKIP_RETURN_CODE 77 TIMEOUT 240 ENVIRONMENT "${PARTICLES_TEST_ENV}")

# `particles scale` (issue 7): its arithmetic on synthetic tables, the measuring on every backend ×
# thread count, the engine's execution profile, and the command end to end. The tool's sources
# are compiled in from apps/scale/ (they depend on particles::core and fmt only).
add_executable(scale_tests
  support/test_main.cpp
  scale/scaling_model_test.cpp
  scale/scale_runner_test.cpp
  scale/scale_cli_test.cpp
  ${PROJECT_SOURCE_DIR}/apps/scale/scaling_model.cpp
  ${PROJECT_SOURCE_DIR}/apps/scale/scale_runner.cpp
)
target_include_directories(scale_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(scale_tests PRIVATE particles::core GTest::gtest fmt::fmt)
target_compile_definitions(scale_tests PRIVATE
  PARTICLES_BINARY="$<TARGET_FILE:particles>"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(scale_tests particles)
gtest_discover_tests(scale_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# Renderer (particles::render): pixels read back from OSMesa, PNG and ffmpeg output, the
# trajectory reader, and `particles render` end to end. Absent with PARTICLES_WITH_RENDER=OFF.
if(TARGET particles::render)
  find_package(ZLIB REQUIRED) # the tests' own PNG reader
  add_executable(render_tests
    support/test_main.cpp
    render/render_values_test.cpp
    render/frame_renderer_test.cpp
    render/render_io_test.cpp
    render/render_cli_test.cpp
  )
  target_include_directories(render_tests PRIVATE
    ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/render)
  target_link_libraries(render_tests PRIVATE particles::render particles::h5md ZLIB::ZLIB GTest::gtest)
  target_compile_definitions(render_tests PRIVATE
    PARTICLES_BINARY="$<TARGET_FILE:particles>"
    PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(render_tests particles)
  gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")
endif()

# `particles accuracy` (issue 5): the references, the metrics of known cases on the quick grid,
# the target table, and the command end to end. The study's sources come from apps/accuracy/.
add_executable(accuracy_tests
  support/test_main.cpp
  accuracy/accuracy_study_test.cpp
  accuracy/accuracy_cli_test.cpp
  ${PROJECT_SOURCE_DIR}/apps/accuracy/study.cpp
  ${PROJECT_SOURCE_DIR}/apps/accuracy/scenarios.cpp
  ${PROJECT_SOURCE_DIR}/apps/accuracy/reference.cpp
  ${PROJECT_SOURCE_DIR}/apps/accuracy/report.cpp
)
target_include_directories(accuracy_tests PRIVATE ${PROJECT_SOURCE_DIR}/apps ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(accuracy_tests PRIVATE particles::core GTest::gtest fmt::fmt)
target_compile_definitions(accuracy_tests PRIVATE PARTICLES_BINARY="$<TARGET_FILE:particles>")
add_dependencies(accuracy_tests particles)
gtest_discover_tests(accuracy_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# Hard cases H1–H15 of docs/numerics.md §3 (issue 4): one suite per case (test names contain "Hard"),
# each from a scene file under hard_cases/scenes/. Every test writes its measured figures to
# hard_results/<Suite>.<Test>.csv, which scripts/hard-cases-table prints as the README table.
# PARTICLES_HARD_SMALL=1 (scripts/test.sh, sanitizer builds) shortens the long runs.
add_executable(hard_case_tests
  support/test_main.cpp
  hard_cases/collision_cases_test.cpp
  hard_cases/engine_option_cases_test.cpp
  hard_cases/robustness_cases_test.cpp
  hard_cases/stability_cases_test.cpp
)
target_include_directories(hard_case_tests PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(hard_case_tests PRIVATE particles::core particles::h5md GTest::gtest)
target_compile_definitions(hard_case_tests PRIVATE
  PARTICLES_HARD_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/hard_cases/scenes"
  PARTICLES_HARD_RESULTS="${CMAKE_CURRENT_BINARY_DIR}/hard_results")
# Sanitizer builds (scripts/test.sh) build the suite alone, not the whole `particles` app: the one
# case that drives the binary (HardH10NaN.UnstableScene…) then skips.
if(PARTICLES_SANITIZE)
  target_compile_definitions(hard_case_tests PRIVATE PARTICLES_BINARY="")
else()
  target_compile_definitions(hard_case_tests PRIVATE PARTICLES_BINARY="$<TARGET_FILE:particles>")
  add_dependencies(hard_case_tests particles)
endif()
gtest_discover_tests(hard_case_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# The install (issue 16): `cmake --install` into a temporary prefix, examples/embed built against
# it (find_package and pkg-config) and run on its own thread pool: the same state hash as the
# installed `particles run`. And what a shared build exports: only the public API.
add_test(NAME Install.EmbedExampleMatchesParticlesRun
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/embed_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND})
set_tests_properties(Install.EmbedExampleMatchesParticlesRun PROPERTIES TIMEOUT 120 ENVIRONMENT "${PARTICLES_TEST_ENV}")
add_test(NAME Install.CoreExportsOnlyThePublicApi
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/exports_test.sh $<TARGET_FILE:particles_core>
    ${PROJECT_SOURCE_DIR}/libparticles/exports.map
    "particles::Simulation::create(" "particles::makeExecutor(" "particles::loadScene(" "particles::stateHash("
    "typeinfo for particles::ConfigError" -- "particles::detail::")
add_test(NAME Install.H5mdExportsOnlyThePublicApi
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/exports_test.sh $<TARGET_FILE:particles_h5md>
    ${PROJECT_SOURCE_DIR}/libparticles/exports.map
    "particles::H5mdWriter::create(" "particles::readResumeData(" -- "particles::detail::")

# The public headers' documentation comments: Doxygen with warnings as errors (docs/api/). CI
# installs doxygen (scripts/setup-system.sh); without it the test fails, it does not skip.
if(DOXYGEN)
  add_test(NAME Docs.DoxygenPublicHeaders COMMAND ${DOXYGEN} ${PARTICLES_DOXYFILE}
    WORKING_DIRECTORY ${PROJECT_BINARY_DIR}/docs/api)
else()
  add_test(NAME Docs.DoxygenPublicHeaders
    COMMAND sh -c "echo 'doxygen is not installed (Debian: doxygen; scripts/setup-system.sh installs it)' >&2; exit 1")
endif()

# `particles export` opened by the real clients (issue 15, docs/interop.md): python3-gsd, ParaView's
# XDMF reader (pvpython), LAMMPS (lmp), MDAnalysis (the 3d layout), each a Debian package of
# scripts/setup-system.sh; layout-3d checks that our own readers read that layout; a case
# whose client is missing is skipped (77). Interop.Run writes the trajectories the others read.
if(NOT PARTICLES_SANITIZE)
  set(PARTICLES_INTEROP_WORK "${CMAKE_CURRENT_BINARY_DIR}/interop")
  foreach(interop_case run gsd xdmf lammps-data lammps-dump mdanalysis layout-3d bad-input)
    add_test(NAME Interop.${interop_case}
      COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/interop/interop_test.py
              $<TARGET_FILE:particles> ${PARTICLES_INTEROP_WORK} ${interop_case})
    set_tests_properties(Interop.${interop_case} PROPERTIES
      SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "${PARTICLES_TEST_ENV}")
    if(interop_case STREQUAL "run")
      set_tests_properties(Interop.run PROPERTIES FIXTURES_SETUP interop_trajectory)
    else()
      set_tests_properties(Interop.${interop_case} PROPERTIES FIXTURES_REQUIRED interop_trajectory)
    endif()
  endforeach()
endif()

# Issue 13 (docs/granular.md): oblique disk-wall impacts with friction against LAMMPS
# gran/hooke/history, three angles of each case (sticking, the transition, sliding); the whole table
# is perf/friction_validation/oblique_impact.py's. Skipped (77) without lmp.
if(NOT PARTICLES_SANITIZE)
  add_test(NAME FrictionValidation.ObliqueImpactsAgainstLammps
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/perf/friction_validation/oblique_impact.py
            $<TARGET_FILE:particles> ${CMAKE_CURRENT_BINARY_DIR}/oblique_impact --angles 10,30,70
            --tolerance 1e-9)
  # no __pycache__ in the source tree (the script imports its LAMMPS module from there)
  set_tests_properties(FrictionValidation.ObliqueImpactsAgainstLammps PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "${PARTICLES_TEST_ENV};PYTHONDONTWRITEBYTECODE=1")
  # Rolling resistance against LAMMPS rolling sds: one disk on a floor and on inclines below and
  # above tan θ = μ_r, the same dt (docs/granular.md); measured agreement 2e-13.
  add_test(NAME FrictionValidation.RollingResistanceAgainstLammps
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/perf/friction_validation/rolling_resistance.py
            $<TARGET_FILE:particles> ${CMAKE_CURRENT_BINARY_DIR}/rolling_resistance --tolerance 1e-9)
  set_tests_properties(FrictionValidation.RollingResistanceAgainstLammps PROPERTIES
    SKIP_RETURN_CODE 77 TIMEOUT 120 ENVIRONMENT "${PARTICLES_TEST_ENV};PYTHONDONTWRITEBYTECODE=1")
  # Issue 13 (docs/granular.md, "Hopper discharge"): a 24 d0 silo of 1,000 disks discharges through
  # D = 6..10 d0 at μ = 0.5 (Beverloo: b in 1.5 ± 0.15, k in [1, 3] d0 with b = 3/2) and at μ = 0
  # (k below 1 d0, the rate falling as the fill drains); the full study is the script's default
  add_test(NAME FrictionValidation.HopperDischargeFollowsBeverloo
    COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/perf/friction_validation/hopper_beverloo.py
            $<TARGET_FILE:particles> ${CMAKE_CURRENT_BINARY_DIR}/hopper_beverloo --fresh
            --silo 24 --disks 1000 --widths 6,7,8,9,10 --frictionless --test)
  set_tests_properties(FrictionValidation.HopperDischargeFollowsBeverloo PROPERTIES
    TIMEOUT 300 ENVIRONMENT "${PARTICLES_TEST_ENV};PYTHONDONTWRITEBYTECODE=1")
endif()

# Issue 18 (docs/reliability.md): checksums against damaged trajectories, resource limits
# checked before allocating, faults injected while writing. Library-level cases and the binary
# driven as a child process (exit status, messages, peak memory through wait4).
add_executable(reliability_tests
  support/test_main.cpp
  reliability/checksum_test.cpp
  reliability/corruption_cli_test.cpp
  reliability/resource_limits_test.cpp
  reliability/fault_injection_test.cpp
  reliability/file_system_faults_test.cpp
  reliability/output_faults_test.cpp
  reliability/interrupt_test.cpp
  reliability/kill_points_test.cpp
)
target_include_directories(reliability_tests PRIVATE ${PROJECT_SOURCE_DIR}/libparticles/src ${CMAKE_CURRENT_SOURCE_DIR}
  ${HDF5_INCLUDE_DIRS})
target_link_libraries(reliability_tests PRIVATE particles::h5md GTest::gtest ${HDF5_C_LIBRARIES})
target_compile_definitions(reliability_tests PRIVATE PARTICLES_BINARY="$<TARGET_FILE:particles>"
  PARTICLES_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(reliability_tests particles kill_at_write)
# Preloaded into the binary by the kill-point tests: a SIGKILL at the n-th write of a run.
add_library(kill_at_write MODULE reliability/kill_at_write.cpp)
target_link_libraries(kill_at_write PRIVATE ${CMAKE_DL_LIBS})
# Not instrumented in the sanitizer builds: preloaded, it would pull their runtime in before the binary's.
target_compile_options(kill_at_write PRIVATE -fno-sanitize=all)
target_link_options(kill_at_write PRIVATE -fno-sanitize=all)
target_compile_definitions(reliability_tests PRIVATE KILL_AT_WRITE_LIBRARY="$<TARGET_FILE:kill_at_write>")
gtest_discover_tests(reliability_tests DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "${PARTICLES_TEST_ENV}")

# The fuzz targets' seed corpora and the inputs fuzz runs found (tests/fuzz/regressions/), each
# run once through its target without libFuzzer (the `fuzz` preset mutates them: tests/fuzz/).
include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/targets.cmake)
foreach(target ${PARTICLES_FUZZ_TARGETS})
  particles_fuzz_target(${target} _replay ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay_main.cpp)
  set(inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${target})
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${target})
    list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions/${target})
  endif()
  add_test(NAME FuzzReplay.${target} COMMAND fuzz_${target}_replay ${inputs})
endforeach()
