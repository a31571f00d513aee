#!/usr/bin/env bash
# Runs every libFuzzer target (tests/fuzz/) for M minutes each, from its seed corpus, and prints
# what each did: inputs tried, coverage (libFuzzer's edges), corpus size, crashes. Builds the
# `fuzz` preset first (clang-14 with ASan + UBSan; scripts/setup-system.sh installs it).
#
#   scripts/fuzz.sh [--minutes M] [--jobs J] [TARGET…]      (default: 5 minutes, 1 job, every target)
#
# The corpus a run grows is kept in build/fuzz/long/TARGET (not in the source tree); a crash
# leaves its input there as crash-*, to be copied to tests/fuzz/regressions/TARGET/ with its fix.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
minutes=5 jobs=1 targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --minutes) minutes=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n '2,9p' "$0"; exit 0 ;;
    *) targets+=("$1"); shift ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=(scene overrides frame_file)
(cd "$root" && cmake --preset fuzz >/dev/null && cmake --build --preset fuzz -j "$(nproc)")
build=$root/build/fuzz
export LSAN_OPTIONS=suppressions=$root/tests/fuzz/lsan.supp ASAN_OPTIONS=allocator_may_return_null=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
for target in "${targets[@]}"; do
  work=$build/long/$target
  mkdir -p "$work/corpus"
  cp -n "$root/tests/fuzz/corpus/$target/"* "$work/corpus/"
  dict=()
  [ "$target" = frame_file ] || dict=(-dict="$root/tests/fuzz/corpus/scene.dict")
  log=$work/fuzz.log
  (cd "$work" && "$build/tests/fuzz/fuzz_$target" -max_total_time=$((minutes * 60)) -timeout=10 -rss_limit_mb=2048 \
    -jobs="$jobs" -workers="$jobs" -print_final_stats=1 "${dict[@]}" corpus) > "$log" 2>&1 || status=1
  [ "$jobs" -gt 1 ] && cat "$work"/fuzz-*.log >> "$log" 2>/dev/null
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | awk '{ s += $2 } END { print s + 0 }')
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | awk '{ print $2 }')
  crashes=$(find "$work" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'leak-*' -o -maxdepth 1 -name 'timeout-*' -o -maxdepth 1 -name 'oom-*' | wc -l)
  echo "$target: $runs inputs in $minutes min, coverage $cov edges, corpus $(ls "$work/corpus" | wc -l) files, $crashes crash/leak/timeout/oom inputs ($log)"
done
exit $status
