#!/usr/bin/env bash
# The dense_pile benchmark (issue 2): 100,000 disks fallen into a settled pile, timed over 2000
# steps from the settled state, for each backend at 1 and 2 threads (or --threads LIST).
# Also the gravity-only scene of 4 million disks beside a STREAM triad.
#
#   perf/run_dense_pile.sh [BUILD_DIR] [--threads 1,2] [--repeats 5] [--machine NAME] [--prepare-only]
#
# The settled state is made once with `particles run` and cached in BUILD_DIR/perf/:
#   1. the fall: dense_pile.toml for 60,000 steps (8.4 s of simulated time);
#   2. drag 2/s then 5/s for 15,000 + 20,000 steps: the frictionless pile sloshes for a long time
#      otherwise (only the normal dashpot damps it).
# Results go to perf/results/NAME/ (default <host>_<cores>cores) as CSV, with this command line.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-$root/build/release}" && pwd)
[ $# -gt 0 ] && shift
threads=1,2
repeats=5
machine=
prepare_only=0
while [ $# -gt 0 ]; do
  case "$1" in
    --threads) threads=$2; shift 2 ;;
    --repeats) repeats=$2; shift 2 ;;
    --machine) machine=$2; shift 2 ;;
    --prepare-only) prepare_only=1; shift ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
bin=$build/apps/particles
bench=$build/perf/particles_bench
cache=$build/perf
mkdir -p "$cache"
scenes=$root/perf/scenes

# Each phase is written under a temporary name and renamed when complete, so an interrupted
# preparation restarts at the phase it was in.
phase() { # output, then the run's arguments
  local out=$1; shift
  [ -f "$out" ] && return 0
  "$bin" run "$@" -q -o "$out.tmp"
  mv "$out.tmp" "$out"
}
phase "$cache/dense_pile_fall.h5" "$scenes/dense_pile.toml" --steps 60000 --every 10000
phase "$cache/dense_pile_drag1.h5" "$scenes/dense_pile_settled.toml" --set particles.file="$cache/dense_pile_fall.h5" \
  --set drag.coefficient=2 --steps 15000 --every 5000
phase "$cache/dense_pile_settled.h5" "$scenes/dense_pile_settled.toml" --set particles.file="$cache/dense_pile_drag1.h5" \
  --set drag.coefficient=5 --steps 20000 --every 5000
[ "$prepare_only" = 1 ] && exit 0

host=$(hostname -s 2>/dev/null || echo machine)
cores=$(nproc)
out=$root/perf/results/${machine:-${host}_${cores}cores}
mkdir -p "$out"
{
  echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') ($cores cores)"
  echo "# perf/run_dense_pile.sh --threads $threads --repeats $repeats${machine:+ --machine $machine}"
} > "$out/README.txt"

echo "== dense_pile (settled), 2000 steps" | tee -a "$out/README.txt"
"$bench" --scene "$scenes/dense_pile_settled.toml" --set particles.file="$cache/dense_pile_settled.h5" \
  --backend tbb,openmp --threads "$threads" --steps 2000 --repeats "$repeats" --csv "$out/dense_pile.csv" \
  | tee -a "$out/README.txt"
echo "== gravity_only, 4M disks, 200 steps, with a STREAM triad" | tee -a "$out/README.txt"
"$bench" --scene "$scenes/gravity_only.toml" --backend tbb,openmp --threads "$threads" --steps 200 \
  --repeats "$repeats" --warmup 10 --triad --csv "$out/gravity_only.csv" | tee -a "$out/README.txt"
