#!/bin/sh
# usage: check_vectorized.sh CXX SOURCE [compiler flags]
# Every loop marked "// ZT_VECTORIZE" in SOURCE must be reported as vectorized
# by the compiler's -fopt-info-vec-optimized at -O3. Fails and names the line
# of each loop that is not.
set -eu
cxx=$1 src=$2
shift 2
report=$("$cxx" -std=c++17 -O3 "$@" -fopt-info-vec-optimized -c "$src" -o /dev/null 2>&1) || {
  echo "$report"; echo "check_vectorized: compiling $src failed" >&2; exit 1; }
lines=$(grep -n 'ZT_VECTORIZE' "$src" | grep -v '^[0-9]*: *//' | cut -d: -f1)
[ -n "$lines" ] || { echo "check_vectorized: no ZT_VECTORIZE markers in $src" >&2; exit 1; }
fail=0 n=0
for l in $lines; do
  n=$((n + 1))
  if echo "$report" | grep -q "$(basename "$src"):$l:[0-9]*: optimized: loop vectorized"; then
    echo "line $l: vectorized ($(echo "$report" | grep "$(basename "$src"):$l:" | sed 's/.*using //' | sort -u | tr '\n' ' '))"
  else
    echo "line $l: NOT vectorized" >&2; fail=1
  fi
done
[ $fail -eq 0 ] && echo "check_vectorized: all $n marked loops vectorized"
exit $fail
