#!/usr/bin/env bash
# make sanitize-asan / sanitize-tsan (mk/sanitize.mk): configures BUILD with
# -DZT_SANITIZE=LIST at -O1, builds TARGET only (the programs of the tests
# labelled LABEL, tests/CMakeLists.txt), runs the tests labelled LABEL there,
# counts the sanitizer reports in their output (ctest keeps every test's
# output in Testing/Temporary/LastTest.log) and prints one line:
#
#   sanitize: NAME: N tests, N failed, N reports (build Ts, tests Ts)
#
# Exit status 1 when the build failed, no test ran, a test failed or any
# report was found. The *SAN_OPTIONS come from the environment (the makefile).
#
#   scripts/sanitize.sh NAME BUILD LIST LABEL TARGET JOBS
set -uo pipefail
[ $# -eq 6 ] || { echo "usage: sanitize.sh NAME BUILD LIST LABEL TARGET JOBS" >&2; exit 2; }
name=$1 build=$2 list=$3 label=$4 target=$5 jobs=$6
result() { echo "sanitize: $name: $*"; }

t0=$(date +%s)
mkdir -p "$build"
if ! cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=None -DCMAKE_C_FLAGS=-O1 -DCMAKE_CXX_FLAGS=-O1 \
	-DZT_SANITIZE="$list" >"$build/configure.log" 2>&1; then
	cat "$build/configure.log"
	result "FAIL, cmake could not configure $build"
	exit 1
fi
if ! cmake --build "$build" -j "$jobs" --target "$target"; then
	result "FAIL, the build of $target failed"
	exit 1
fi
t1=$(date +%s)

out=$build/sanitize-ctest.log
(cd "$build" && ctest --output-on-failure --no-label-summary --no-tests=error -j "$jobs" \
	-L "^$label\$") 2>&1 | tee "$out"
rc=${PIPESTATUS[0]}
t2=$(date +%s)

# ctest's own count: "100% tests passed, 0 tests failed out of 57"
summary=$(grep -E '^[0-9]+% tests passed, [0-9]+ tests? failed out of [0-9]+' "$out" | tail -n 1)
total=$(sed -n 's/.* out of \([0-9]*\).*/\1/p' <<<"$summary")
failed=$(sed -n 's/.* passed, \([0-9]*\) tests\{0,1\} failed.*/\1/p' <<<"$summary")
# One line per report: ASan and LSan open theirs with "==PID==ERROR:", TSan
# with "WARNING: ThreadSanitizer:", UBSan writes "file:line:col: runtime error:".
# LastTest.log has every test's output; the console's (failed tests only)
# counts too, should another ctest run have rewritten LastTest.log meanwhile.
count_reports() {
	grep -cE '^==[0-9]+==ERROR: (Address|Leak)Sanitizer|^WARNING: ThreadSanitizer:|: runtime error: ' "$1" 2>/dev/null
}
reports=$(count_reports "$build/Testing/Temporary/LastTest.log")
on_console=$(count_reports "$out")
[ "${on_console:-0}" -le "${reports:-0}" ] || reports=$on_console
times="(build $((t1 - t0)) s, tests $((t2 - t1)) s)"
if [ -z "$total" ] || [ "$total" -eq 0 ]; then
	result "FAIL, no test labelled $label ran $times"
	exit 1
fi
if [ "$rc" -ne 0 ] || [ "$failed" -ne 0 ] || [ "${reports:-0}" -ne 0 ]; then
	result "FAIL, $total tests, $failed failed, ${reports:-0} reports $times"
	exit 1
fi
result "$total tests, 0 failed, 0 reports $times"
