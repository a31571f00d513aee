#!/usr/bin/env bash
# What a shared build of a library exports (issue 16): the library's archive, compiled with
# hidden visibility as every build is, linked into a shared object with the version script of
# -DBUILD_SHARED_LIBS=ON (libparticles/exports.map). `nm -D --defined-only` must list the
# public API (names in namespace particles, their typeinfo and vtables), including the symbols
# named in EXPECTED, and nothing else: no std:: or Eigen template, none of src/'s internals.
#
#   exports_test.sh ARCHIVE EXPORTS_MAP EXPECTED_SYMBOL... [-- FORBIDDEN_SYMBOL...]
set -euo pipefail
archive=$1 map=$2
shift 2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }

g++ -shared -o "$tmp/lib.so" -Wl,--whole-archive "$archive" -Wl,--no-whole-archive \
  -Wl,--version-script="$map" -Wl,--unresolved-symbols=ignore-all
nm -D --defined-only "$tmp/lib.so" | awk '$2 != "A" { $1 = ""; $2 = ""; print substr($0, 3) }' | c++filt >"$tmp/exported"
count=$(wc -l <"$tmp/exported")
echo "$archive: $count symbols exported"
[ "$count" -gt 0 ] || fail "nothing exported"
if grep -Ev '^((typeinfo|typeinfo name|vtable|VTT) for )?particles::' "$tmp/exported" >"$tmp/foreign"; then
  head -20 "$tmp/foreign" >&2
  fail "$(wc -l <"$tmp/foreign") exported symbols outside the public API (above, the first 20)"
fi
forbidden=false
for symbol in "$@"; do
  if [ "$symbol" = "--" ]; then forbidden=true; continue; fi
  if $forbidden; then
    if grep -qF -- "$symbol" "$tmp/exported"; then fail "an internal symbol is exported: $symbol"; fi
  else
    grep -qF -- "$symbol" "$tmp/exported" || fail "not exported: $symbol"
  fi
done
echo PASS
