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
