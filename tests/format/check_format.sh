#!/bin/sh
# usage: check_format.sh CLANG_FORMAT  (run from the repository's top)
# Fails, naming each file, if a tracked C++ file differs from .clang-format's layout.
set -eu
cf=$1
files=$(git ls-files 'lib/*.cpp' 'lib/*.hpp' 'lib/*.h' 'tools/*.cpp' 'tools/*.hpp' \
        'tests/*.cpp' 'tests/*.hpp' 'hls/*.cpp' 'hls/*.hpp' \
        'python/*.cpp' 'python/*.hpp' 2>/dev/null)
[ -n "$files" ] || { echo "check_format: no files found (not a git checkout?)" >&2; exit 1; }
bad=0 n=0
for f in $files; do
  n=$((n + 1))
  if ! "$cf" --dry-run -Werror "$f" >/dev/null 2>&1; then
    echo "not formatted: $f (clang-format -i $f)" >&2
    bad=$((bad + 1))
  fi
done
echo "check_format: $n files, $bad not formatted"
[ "$bad" -eq 0 ]
