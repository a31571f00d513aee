# libFuzzer targets (issue 18, docs/reliability.md): configure with the `fuzz` preset (clang-14,
# ASan + UBSan, PARTICLES_FUZZ=ON). Only these targets and the libraries they link are built.
# Fuzz.<target> runs each for a fixed number of inputs from its seed corpus (the CI smoke run);
# scripts/fuzz.sh runs them for minutes.
include(${CMAKE_CURRENT_SOURCE_DIR}/targets.cmake)
# Inputs per smoke run: the H5MD reader writes each input to a file and HDF5 reads it, about 60
# inputs a second on the 2-core VM against about 2000 for the text parsers.
set(PARTICLES_FUZZ_RUNS 20000 CACHE STRING "inputs each text Fuzz.<target> smoke test tries")
set(PARTICLES_FUZZ_FILE_RUNS 1500 CACHE STRING "inputs Fuzz.frame_file tries")
set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

add_custom_target(fuzz_targets)
foreach(target ${PARTICLES_FUZZ_TARGETS})
  particles_fuzz_target(${target} "")
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_targets fuzz_${target})
  set(dict "")
  set(runs ${PARTICLES_FUZZ_RUNS})
  if(target STREQUAL "frame_file")
    set(runs ${PARTICLES_FUZZ_FILE_RUNS})
  else()
    set(dict -dict=${fuzz_corpus}/scene.dict) # the scene's keys: mutations that reach the tables
  endif()
  # The regressions first (each once), then a copy of the seed corpus, mutated: the inputs a
  # run adds stay out of the source tree.
  add_test(NAME Fuzz.${target}
    COMMAND sh -c "rm -rf work && mkdir -p work && cp ${fuzz_corpus}/${target}/* work/ && \
if [ -d ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target} ]; then \
$<TARGET_FILE:fuzz_${target}> ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target}/* || exit 1; fi && \
exec $<TARGET_FILE:fuzz_${target}> -runs=${runs} -timeout=10 -rss_limit_mb=2048 -seed=1 ${dict} work"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${target})
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/${target})
  # allocator_may_return_null: a huge malloc fails as glibc's would (HDF5 then reports an error)
  # instead of ending the run: HDF5 asks for one on some damaged files (regressions/frame_file).
  set_tests_properties(Fuzz.${target} PROPERTIES TIMEOUT 600
    ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;ASAN_OPTIONS=allocator_may_return_null=1;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
endforeach()
