#!/usr/bin/env bash
# Two builds side by side on the settled dense pile (the dense_pile benchmark), interleaved:
# A, B, A, B, … so that a slow stretch of a shared machine hits both alike. Prints each build's
# median ms/step (with min and max) and particle-steps/s per thread count and the ratio B/A of
# the medians. The two may be one build under two settings (--a-set, --b-set: e.g. the neighbour
# list against the grid's pairs every step); --set applies to both.
#
#   perf/compare_builds.sh BUILD_A BUILD_B [--rounds 9] [--steps 500] [--threads 1,2] [--backend tbb]
#                          [--set K=V]… [--a-set "K=V …"] [--b-set "K=V …"]
#
# The settled state is prepared once with BUILD_A's `particles` (perf/run_dense_pile.sh's recipe)
# and cached in BUILD_A/perf/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
a=$(cd "$1" && pwd)
b=$(cd "$2" && pwd)
shift 2
rounds=9 steps=500 threads=1,2 backend=tbb a_sets= b_sets= common=()
while [ $# -gt 0 ]; do
  case "$1" in
    --set) common+=(--set "$2"); shift 2 ;;
    --a-set) a_sets=$2; shift 2 ;;
    --b-set) b_sets=$2; shift 2 ;;
    --rounds) rounds=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --backend) backend=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
cache=$a/perf
scenes=$root/perf/scenes
"$root/perf/run_dense_pile.sh" "$a" --prepare-only

echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') ($(nproc) cores), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# A = $a ${a_sets}, B = $b ${b_sets}; both ${common[*]}; $rounds rounds of $steps steps, $backend"
tmp=$(mktemp)
trap 'rm -f "$tmp"' EXIT
for r in $(seq "$rounds"); do
  for t in ${threads//,/ }; do
    for build in A B; do
      dir=$a extra=$a_sets; [ $build = B ] && dir=$b extra=$b_sets
      sets=("${common[@]}")
      for s in $extra; do sets+=(--set "$s"); done
      ms=$("$dir/perf/particles_bench" --scene "$scenes/dense_pile_settled.toml" \
        --set particles.file="$cache/dense_pile_settled.h5" "${sets[@]}" --backend "$backend" --threads "$t" \
        --steps "$steps" --repeats 1 --warmup 50 | awk 'NR == 2 { print $4, $NF, $3 }')
      echo "$build $t $ms" >> "$tmp"
    done
  done
done
echo "# load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$tmp" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
hashes = {}
for build, t, ms, h, n in rows:
    hashes.setdefault(t, set()).add(h)
for t in sorted({r[1] for r in rows}, key=int):
    med = {}
    for build in "AB":
        v = [float(r[2]) for r in rows if r[0] == build and r[1] == t]
        n = int(next(r[4] for r in rows if r[0] == build))
        med[build] = statistics.median(v)
        print(f"{build} threads {t}: median {med[build]:.4f} ms/step (min {min(v):.4f}, max {max(v):.4f}, n {len(v)}), "
              f"{n / (med[build] * 1e-3) / 1e6:.1f} M particle-steps/s")
    same = "same state hash" if len(hashes[t]) == 1 else "STATE HASHES DIFFER"
    print(f"   threads {t}: B/A = {med['B'] / med['A']:.4f} ({same})")
PY
