#!/usr/bin/env bash
# The write-speed cost of the Fletcher32 checksums (issue 18, docs/reliability.md): the `output`
# seconds of `particles run` (frames and checkpoints written) for two builds, interleaved A, B, A,
# B, … so that a slow stretch of a shared machine hits both alike. Prints each build's median,
# min and max, and the ratio B/A of the medians.
#
#   perf/checksum_cost.sh PARTICLES_A PARTICLES_B [--rounds 7] [--steps 6000] [--every 20] [-- RUN ARGS…]
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
a=$1 b=$2
shift 2
rounds=7 steps=6000 every=20
while [ $# -gt 0 ]; do
  case "$1" in
    --rounds) rounds=$2; shift 2 ;;
    --steps) steps=$2; shift 2 ;;
    --every) every=$2; shift 2 ;;
    --) shift; break ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg); $rounds rounds of $steps steps, a frame every $every, $*"
for r in $(seq "$rounds"); do
  for build in A B; do
    binary=$a; [ $build = B ] && binary=$b
    "$binary" run "$root/apps/scenes/default.toml" --backend serial --steps "$steps" --every "$every" \
      -o "$tmp/t.h5" "$@" 2>/dev/null | awk -v build=$build '$1 == "output" { print build, $2 }' >> "$tmp/times"
  done
done
size=$(stat -c %s "$tmp/t.h5")
/usr/bin/python3 - "$tmp/times" "$size" <<'PY'
import statistics, sys
rows = [line.split() for line in open(sys.argv[1])]
median = {}
for build in "AB":
    times = [float(t) for b, t in rows if b == build]
    median[build] = statistics.median(times)
    print(f"{build}: output median {median[build]:.3f} s (min {min(times):.3f}, max {max(times):.3f}, n {len(times)})")
print(f"B/A = {median['B'] / median['A']:.3f}; last file (B) {int(sys.argv[2]) / 2**20:.1f} MiB")
PY
