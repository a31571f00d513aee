#!/usr/bin/env bash
# The contact phase's time per disk and step on the settled dense pile, two builds interleaved
# (A, B, A, B, …), from `particles run`'s phase table. Prints each build's median, min and max
# in ns per disk-step per thread count, and the state hashes.
#
#   perf/contact_phase.sh BUILD_A BUILD_B [--rounds 5] [--steps 1000] [--threads 1,2] [--set K=V]…
#
# The settled state is the one perf/compare_builds.sh prepares in BUILD_A/perf/.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
a=$(cd "$1" && pwd)
b=$(cd "$2" && pwd)
shift 2
rounds=5 steps=1000 threads=1,2 sets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --threads) threads=$2; shift 2 ;;
    --set) sets+=(--set "$2"); shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
"$root/perf/run_dense_pile.sh" "$a" --prepare-only
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //') ($(nproc) cores), load $(cut -d' ' -f1-3 /proc/loadavg)"
echo "# A = $a, B = $b; ${sets[*]}; $rounds rounds of $steps steps, tbb"
for r in $(seq "$rounds"); do
  for t in ${threads//,/ }; do
    for build in A B; do
      dir=$a; [ $build = B ] && dir=$b
      "$dir/apps/particles" run "$root/perf/scenes/dense_pile_settled.toml" \
        --set particles.file="$a/perf/dense_pile_settled.h5" "${sets[@]}" --backend tbb --threads "$t" \
        --steps "$steps" --every "$steps" -o "$tmp/run.h5" --force > "$tmp/out.txt" 2>&1
      n=$(awk '/^particles run:/ { print $3 }' "$tmp/out.txt")
      s=$(awk '$1 == "contacts" { print $2 }' "$tmp/out.txt")
      h=$(awk '/^state hash:/ { print $3 }' "$tmp/out.txt")
      echo "$build $t $s $n $h" >> "$tmp/rows"
    done
  done
done
echo "# load at the end $(cut -d' ' -f1-3 /proc/loadavg)"
/usr/bin/python3 - "$tmp/rows" "$steps" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
steps = int(sys.argv[2])
for t in sorted({r[1] for r in rows}, key=int):
    med = {}
    for build in "AB":
        ns = [float(s) / (int(n) * steps) * 1e9 for b, tt, s, n, h in rows if b == build and tt == t]
        med[build] = statistics.median(ns)
        print(f"{build} threads {t}: contact phase median {med[build]:.2f} ns per disk-step "
              f"(min {min(ns):.2f}, max {max(ns):.2f}, n {len(ns)})")
    hashes = {h for b, tt, s, n, h in rows if tt == t}
    print(f"   threads {t}: B/A = {med['B'] / med['A']:.4f} ({'same state hash' if len(hashes) == 1 else 'HASHES DIFFER: ' + ' '.join(sorted(hashes))})")
PY
