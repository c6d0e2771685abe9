#!/usr/bin/env bash
# make test's runner: runs every step (`make <step>`) even when an earlier one
# failed, keeps each step's output in build/test-logs/<step>.log (and on the
# terminal), then prints one summary of all steps and fails if any failed.
# When the last step is ctest, its summary line is printed again last, so the
# output still ends with ctest's verdict.
#
#   scripts/run-steps.sh STEP...      (make test passes TEST_STEPS)
set -uo pipefail
logs=${ZT_TEST_LOGS:-build/test-logs}
mkdir -p "$logs"
make=${MAKE:-make}
declare -a names=() verdicts=() times=()
failed=0
for step in "$@"; do
	echo "==== make test: $step"
	t0=$(date +%s)
	"$make" --no-print-directory "$step" 2>&1 | tee "$logs/$step.log"
	rc=${PIPESTATUS[0]}
	t=$(($(date +%s) - t0))
	names+=("$step") times+=("$t")
	if [ "$rc" -eq 0 ]; then
		verdicts+=(PASS)
	else
		verdicts+=("FAIL (exit $rc)")
		failed=$((failed + 1))
	fi
done

echo
echo "==== make test: summary (logs in $logs/)"
for i in "${!names[@]}"; do
	printf '  %-22s %-14s %5ss\n' "${names[$i]}" "${verdicts[$i]}" "${times[$i]}"
done
# the steps' own one-line verdicts, where they print one
grep -h -E '^(vm-test [0-9a-z.]+ \(|kernel-check: |dtbs-check: [0-9]+/|sanitize: |fuzz: |a9-model: |abi-check: )' \
	"$logs"/*.log 2>/dev/null | sed 's/^/  /'
if [ "$failed" -eq 0 ]; then
	echo "make test: all ${#names[@]} steps passed"
else
	echo "make test: $failed of ${#names[@]} steps FAILED"
fi
last=${names[$((${#names[@]} - 1))]:-}
if [ "$last" = ctest ]; then
	line=$(grep -E '^[0-9]+% tests passed' "$logs/ctest.log" | tail -n 1)
	echo "${line:-ctest: no summary line (see $logs/ctest.log)}"
fi
[ "$failed" -eq 0 ]
