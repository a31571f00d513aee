#!/usr/bin/env bash
# The install as a consumer sees it (issue 16): `cmake --install` of the built tree into a
# temporary prefix; the files a user and other tools look for are there (headers, archives,
# package files, plot scripts found by the installed binary, scenes, man page, completion); examples/embed, built
# against that prefix with find_package(particles CONFIG) and again through pkg-config, prints
# the same state hash as the installed `particles run` of the same scene.
#
#   embed_test.sh BUILD_DIR SOURCE_DIR CMAKE
set -euo pipefail
build=$1 src=$2 cmake=$3
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }

libdir=$(cd "$prefix" && ls -d lib*/ | head -1)
libdir=${libdir%/}
for f in bin/particles include/particles/particles.hpp include/particles/export.hpp \
         "$libdir"/libparticles_core.a "$libdir"/libparticles_h5md.a \
         "$libdir"/cmake/particles/particlesConfig.cmake "$libdir"/cmake/particles/particlesTargets.cmake \
         "$libdir"/pkgconfig/particles.pc \
         share/particles/scripts/plot-scaling share/particles/scripts/plot-accuracy share/particles/scenes/default.toml \
         share/man/man1/particles.1 share/bash-completion/completions/particles; do
  [ -e "$prefix/$f" ] || fail "not installed: $f"
done
[ -x "$prefix/share/particles/scripts/plot-scaling" ] || fail "plot-scaling is not executable"
if ls "$prefix/include/particles" | grep -qv '\.hpp$'; then fail "include/particles holds other files than headers"; fi
grep -q '^\.SS particles run' "$prefix/share/man/man1/particles.1" || fail "the man page lacks the run subcommand"
grep -q 'metrics' "$prefix/share/man/man1/particles.1" || fail "the man page lacks run --metrics"
grep -q '^complete -o default -F _particles particles$' "$prefix/share/bash-completion/completions/particles" ||
  fail "the bash completion does not register _particles"
# The installed binary finds its plot scripts in the prefix (`scale --plot`, `accuracy`), not in
# the source tree it was built from.
"$prefix/bin/particles" --version | grep -qx "scripts: $prefix/share/particles/scripts" ||
  fail "installed particles --version: $("$prefix/bin/particles" --version | grep scripts:)"

# find_package(particles CONFIG)
"$cmake" -S "$src/examples/embed" -B "$tmp/embed" -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_BUILD_TYPE=Release \
  >"$tmp/configure.log" 2>&1 || { cat "$tmp/configure.log"; fail "configuring examples/embed against $prefix"; }
"$cmake" --build "$tmp/embed" >"$tmp/build.log" 2>&1 || { cat "$tmp/build.log"; fail "building examples/embed"; }
grep -q "warning" "$tmp/build.log" && { cat "$tmp/build.log"; fail "examples/embed builds with warnings"; }

# pkg-config, with the archives' own dependencies (--static)
export PKG_CONFIG_PATH=$prefix/$libdir/pkgconfig
flags=$(pkg-config --cflags --libs --static particles) || fail "pkg-config particles"
g++ -std=c++20 -O1 -o "$tmp/embed_pc" "$src/examples/embed/main.cpp" $flags -pthread || fail "building with pkg-config: $flags"

expected=$(cd "$tmp" && "$prefix/bin/particles" run "$src/examples/embed/scene.toml" --threads 2 | sed -n 's/^state hash: //p')
[ -n "$expected" ] || fail "particles run printed no state hash"
for run in "$tmp/embed/embed 3" "$tmp/embed/embed 1" "$tmp/embed_pc 2"; do
  got=$($run | sed -n 's/^state hash: //p')
  echo "$run: $got (particles run: $expected)"
  [ "$got" = "$expected" ] || fail "$run: state hash $got, particles run: $expected"
done
echo "PASS"
