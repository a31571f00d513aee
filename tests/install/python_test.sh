#!/usr/bin/env bash
# The installed Python module (issue 17): `cmake --install` of the built tree into a temporary
# prefix puts the package under PREFIX/PYDIR; /usr/bin/python3 imports it from there (not from
# the build tree) and runs a scene to the state hash the installed `particles run` prints.
#
#   python_test.sh BUILD_DIR SOURCE_DIR CMAKE PYDIR
set -euo pipefail
build=$1 src=$2 cmake=$3 pydir=$4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
fail() { echo "FAIL: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
for f in __init__.py scene.py toml_text.py; do
  [ -e "$prefix/$pydir/particles/$f" ] || fail "not installed: $pydir/particles/$f"
done
ls "$prefix/$pydir/particles/"_particles*.so >/dev/null 2>&1 || fail "not installed: $pydir/particles/_particles*.so"

expected=$(cd "$tmp" && "$prefix/bin/particles" run "$src/examples/embed/scene.toml" --steps 500 | sed -n 's/^state hash: //p')
[ -n "$expected" ] || fail "particles run printed no state hash"
got=$(cd "$tmp" && env -u PYTHONPATH PYTHONPATH="$prefix/$pydir" /usr/bin/python3 -c "
import particles, sys
assert particles.__file__.startswith('$prefix/'), particles.__file__
sim = particles.Simulation(particles.Scene.from_toml(sys.argv[1]))
sim.run(500)
print(f'{sim.state_hash():016x}')
" "$src/examples/embed/scene.toml") || fail "the installed module did not run"
echo "installed module: $got (particles run: $expected)"
[ "$got" = "$expected" ] || fail "state hash $got, particles run: $expected"
echo "PASS"
