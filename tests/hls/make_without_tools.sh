#!/bin/sh
# `make -C hls ip` and `make -C hls bitstream` on a machine without the Xilinx
# tools must fail, and must name each missing tool and where it comes from.
#   make_without_tools.sh ROOT
set -u
root=$1
for t in vitis_hls vitis-run vivado bootgen; do
	if command -v "$t" >/dev/null 2>&1; then
		echo "SKIP: $t is on PATH here ($(command -v "$t")); this test is for machines without it"
		exit 77
	fi
done
fail=0
expect() { # target, tools that must be named
	target=$1
	shift
	out=$(make --no-print-directory -C "$root/hls" "$target" 2>&1)
	rc=$?
	if [ $rc -eq 0 ]; then
		echo "FAIL make -C hls $target succeeded without the tools"
		fail=1
	fi
	for t in "$@"; do
		if ! printf '%s\n' "$out" | grep -q "not on PATH:.*$t"; then
			echo "FAIL make -C hls $target does not say that $t is missing:"
			printf '%s\n' "$out"
			fail=1
		fi
	done
	printf '%s\n' "$out" | grep -q "settings64.sh" ||
		{ echo "FAIL make -C hls $target does not say how to get the tools"; fail=1; }
	[ $fail -eq 0 ] && echo "ok   make -C hls $target: exit $rc, names $*"
}
expect ip vitis_hls
expect bitstream vitis_hls vivado bootgen
exit $fail
