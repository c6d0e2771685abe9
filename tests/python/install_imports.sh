#!/usr/bin/env bash
# `make install` gives a module Debian's python3 imports: the build installed
# into a temporary prefix, then, with PYTHONPATH alone (no LD_LIBRARY_PATH),
# `import zynqtag` must load the installed module and, through its RPATH, the
# installed libzynqtag, and detect a tag.
#   install_imports.sh BUILD_DIR PYTHON
set -euo pipefail
build=$1
python=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/p
fail() { echo "FAIL: $*"; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
site=$prefix/lib/python3/dist-packages
ls "$site"/zynqtag.*.so >/dev/null 2>&1 || fail "no zynqtag module in $site"

cd "$tmp"  # not the build tree: nothing but PYTHONPATH leads to the module
env -u LD_LIBRARY_PATH PYTHONPATH="$site" "$python" -c "import zynqtag" || fail "import zynqtag"
env -u LD_LIBRARY_PATH PYTHONPATH="$site" "$python" - "$prefix" <<'PY' || fail "the installed module"
import os, sys
import numpy as np
import zynqtag
prefix = sys.argv[1]
assert zynqtag.__file__.startswith(prefix + "/"), zynqtag.__file__
libs = [l.split()[-1] for l in open("/proc/self/maps") if "libzynqtag.so" in l]
assert libs and all(p.startswith(prefix + "/") for p in libs), libs
# a blank frame has no tags; the call goes through the whole library
assert zynqtag.Detector().detect(np.full((64, 64), 200, np.uint8)) == []
print("PASS: %s imports with PYTHONPATH=%s, libzynqtag from %s"
      % (zynqtag.__file__, os.path.dirname(zynqtag.__file__), sorted(set(libs))[0]))
PY
