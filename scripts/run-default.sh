#!/usr/bin/env bash
# Builds everything (installing missing Debian packages first) and runs the default scene:
# a box of disks falling under gravity into a pile, written to default.h5, with a summary.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/setup-system.sh"
cmake -S "$root" -B "$root/build/release" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=OFF >/dev/null
cmake --build "$root/build/release" --target particles -j "$(nproc)"
"$root/build/release/apps/particles" run "$root/apps/scenes/default.toml" -o default.h5 "$@"
