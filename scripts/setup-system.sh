#!/usr/bin/env bash
# Installs the Debian packages particles needs, only those missing (apt-get, as root or via sudo).
# Used by scripts/run-default.sh and scripts/test.sh; safe to run again.
set -euo pipefail

packages=(
  g++ cmake make pkg-config git
  libeigen3-dev libtbb-dev libhdf5-dev hdf5-tools libtomlplusplus-dev libcli11-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libhwy-dev        # the SIMD contact kernel (libparticles/src/effects/contact_kernel.cpp): Highway's run-time dispatch over SSE4/AVX2/AVX-512
  libosmesa6-dev ffmpeg
  python3 python3-h5py python3-matplotlib python3-numpy
  nlohmann-json3-dev  # metrics.json, params.json, run --metrics (apps/sweep/run_record.cpp, apps/run_metrics.cpp)
  help2man doxygen   # the man page (built with the binary) and the library reference (a ctest test)
  python3-jsonschema # the test that validates run --metrics against docs/run-metrics.schema.json
  slurm-wlm munge   # the Slurm sweep test (scripts/slurm/test-local-slurm.sh) starts its own daemons
  python3-gsd       # `particles export --to gsd` writes through it (scripts/export-gsd); the interop tests read GSD with it
  lammps python3-paraview python3-mdanalysis   # the interop tests: LAMMPS, ParaView's XDMF reader, MDAnalysis open our files
  pybind11-dev python3-dev python3-pytest   # the Python module (python/, docs/python.md) and its pytest suite (ctest Python.*)
  e2fsprogs mount   # Fault.FileSystemTurnedReadOnly…: mkfs.ext4 and a loop mount (tests/reliability/file_system_faults_test.cpp)
  clang-14 libclang-rt-14-dev   # the fuzz preset (tests/fuzz, scripts/fuzz.sh): libFuzzer and clang's ASan/UBSan runtimes are in libclang-rt-14-dev
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

echo "setup-system: installing ${missing[*]}" >&2
sudo=()
if [ "$(id -u)" -ne 0 ]; then
  command -v sudo >/dev/null || { echo "setup-system: need root (or sudo) to install: ${missing[*]}" >&2; exit 1; }
  sudo=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
"${sudo[@]}" apt-get update -qq
"${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
