#!/usr/bin/env bash
# State hashes of the benchmark scenes, the determinism scene and every numerics variant, on
# every backend and thread count: the record that a refactoring changed no bit.
#
#   perf/hash_matrix.sh BUILD_DIR [--set K=V]… > hashes.txt     (then diff two such files)
#
# --set applies to every run after its own settings, e.g. contacts.neighbour_list=false (the
# grid's pairs every step: the hashes from before the neighbour list).
# Each line: scene, variant, backend, threads, particles, state hash (FNV-1a of positions and
# velocities after the steps, particles_bench's column). Timings are dropped: only bits count.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "$1" && pwd)
shift
extra=("$@")
bench=$build/perf/particles_bench
scenes=$root/perf/scenes
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT


run() { # scene variant steps backends threads [--set ...]; serial runs at 1 thread only
  local scene=$1 variant=$2 steps=$3 backends=$4 threads=$5 backend
  shift 5
  for backend in ${backends//,/ }; do
    "$bench" --scene "$scene" --backend "$backend" --threads "$([ "$backend" = serial ] && echo 1 || echo "$threads")" \
      --steps "$steps" --repeats 1 --warmup 0 "$@" "${extra[@]}" |
      awk -v s="$(basename "$scene" .toml)" -v v="$variant" 'NR > 1 && $1 != "triad" { print s, v, $1, $2, $3, $NF }'
  done
}

all=serial,tbb,openmp
for p in float32 mixed float64; do
  run "$scenes/dense_pile.toml" "$p" 300 "$all" 1,2 --set time.precision=$p
  run "$scenes/determinism.toml" "$p" 400 "$all" 1,2 --set time.precision=$p
done
run "$scenes/uneven_pile.toml" float32 300 "$all" 1,2
run "$scenes/gravity_only.toml" default 20 tbb,openmp 1,2 # no time.precision: the default (mixed since issue 12)
run "$root/apps/scenes/default.toml" float32 3000 "$all" 1,2

# The numerics variants (particles accuracy's), each in the precisions it runs in.
d=$scenes/determinism.toml
for p in float32 float64; do
  run "$d" "$p/absolute" 400 serial,tbb 2 --set time.precision=$p --set numerics.state=absolute
done
for p in float32 mixed float64; do
  run "$d" "$p/extrapolated" 400 serial,tbb 2 --set time.precision=$p --set numerics.dashpot_velocity=extrapolated
  run "$d" "$p/velocity_verlet" 400 serial,tbb 2 --set time.precision=$p --set numerics.integrator=velocity_verlet
  run "$d" "$p/symplectic_euler" 400 serial,tbb 2 --set time.precision=$p --set numerics.integrator=symplectic_euler
  run "$d" "$p/impulse" 400 serial,tbb 2 --set time.precision=$p --set numerics.response=impulse
  for s in rsqrt rsqrt_cancellation_free rsqrt_newton; do
    run "$d" "$p/$s" 400 serial,tbb 2 --set time.precision=$p --set numerics.sqrt=$s
  done
  run "$d" "$p/clamp" 400 serial,tbb 2 --set time.precision=$p --set contacts.clamp=true --set walls.clamp=true
  run "$d" "$p/threshold" 400 serial,tbb 2 --set time.precision=$p --set velocity_threshold.min_speed=0.5
  run "$d" "$p/relax" 400 serial,tbb 2 --set time.precision=$p --set relax.max_overlap=0.01
done
run "$d" float32/absolute_impulse 400 serial,tbb 2 --set numerics.state=absolute --set numerics.response=impulse
# Pipelines without contacts (no grid: walls per chunk) and without walls.
sed '/^\[contacts\]/,+2d' "$d" > "$tmp/no_contacts.toml"
sed '/^\[walls\]/,+2d; s/velocity = \[-\?1[05].0, 0.0\]/velocity = [0.0, 0.0]/' "$d" > "$tmp/no_walls.toml"
for p in float32 mixed float64; do
  run "$tmp/no_contacts.toml" "$p" 400 serial,tbb 1,2 --set time.precision=$p --set time.dt=1e-3
  run "$tmp/no_walls.toml" "$p" 100 serial,tbb 1,2 --set time.precision=$p
done
