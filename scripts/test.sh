#!/usr/bin/env bash
# Builds everything with tests (installing missing Debian packages first) and runs the whole
# suite with ctest. `.ci/run` calls exactly this.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup-system.sh"
cmake -S "$root" -B "$root/build/test" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON >/dev/null
cmake --build "$root/build/test" -j "$(nproc)"
cd "$root/build/test"
ctest --output-on-failure -j "$(nproc)" "$@"

# Sanitizers (issue 4): the hard-case suite under ASan+UBSan, and again under TSan, whose preset
# runs the parallel cases on the std::thread backend (Debian's oneTBB/libgomp are not
# instrumented). PARTICLES_HARD_SMALL=1 shortens the long runs; only hard_case_tests (and the
# `particles` binary it drives) is built. PARTICLES_SKIP_SANITIZERS=1 skips this part.
if [ "${PARTICLES_SKIP_SANITIZERS:-0}" != 1 ]; then
  for preset in asan tsan; do
    (cd "$root" && cmake --preset "$preset" >/dev/null)
    cmake --build "$root/build/$preset" -j "$(nproc)" --target hard_case_tests
    (cd "$root/build/$preset" && PARTICLES_HARD_SMALL=1 \
      TSAN_OPTIONS="halt_on_error=1 second_deadlock_stack=1" \
      ctest --output-on-failure -j "$(nproc)" -R Hard)
  done
fi

# Fuzzing (issue 18, docs/reliability.md): the libFuzzer targets (clang-14, ASan + UBSan) built
# alone, each run for a fixed number of inputs from its seed corpus, after the inputs earlier runs
# found. PARTICLES_SKIP_FUZZ=1 skips this part.
if [ "${PARTICLES_SKIP_FUZZ:-0}" != 1 ]; then
  (cd "$root" && cmake --preset fuzz >/dev/null)
  cmake --build "$root/build/fuzz" -j "$(nproc)" --target fuzz_targets
  (cd "$root/build/fuzz" && ctest --output-on-failure -j "$(nproc)" -R '^Fuzz\.')
fi
