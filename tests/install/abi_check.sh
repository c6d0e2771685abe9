#!/usr/bin/env bash
# libzynqtag's ABI against the committed baseline (abigail-tools; docs/packages.md).
#   abi_check.sh check  SOURCE_DIR BUILD_DIR BASELINE   abidiff BASELINE -> this build; one verdict line
#   abi_check.sh update SOURCE_DIR BUILD_DIR BASELINE   write BASELINE from this build
# (BASELINE relative to SOURCE_DIR: lib/abi/libzynqtag.so.0.abi, from mk/packages.mk)
# BUILD_DIR is make lib-only's tree (RelWithDebInfo: abidw reads the types
# from the DWARF). Only the public headers' types are recorded (--headers-dir,
# --drop-private-types, lib/abi/private.suppr); locations, paths and parameter
# names are left out, so the baseline changes only with the interface,
# whatever the checkout.
# check passes on no change and on additions only (new functions and
# variables); anything removed or changed fails, also what libabigail calls
# harmless (an overload that replaces a removed function, an added
# enumerator): make abi-update records such a change on purpose.
set -uo pipefail
mode=$1 src=$2 build=$3 baseline_rel=$4
baseline=$src/$baseline_rel
say() { echo "abi-$mode: $*"; }

for t in abidw abidiff; do
	command -v "$t" >/dev/null ||
		{ say "FAIL: $t not found (Debian's abigail-tools: scripts/setup.sh test)"; exit 1; }
done
lib=$(find "$build/lib" -maxdepth 1 -name 'libzynqtag.so.0.*' -type f 2>/dev/null | head -n1)
[ -n "$lib" ] || { say "FAIL: no libzynqtag.so.0.* in $build/lib (make lib-only)"; exit 1; }

out=$build/abi
mkdir -p "$out"
current=$out/libzynqtag.so.0.abi
if ! abidw --headers-dir "$src/lib/include/zynqtag" --headers-dir "$src/include/zynqtag" \
	--suppressions "$src/lib/abi/private.suppr" --drop-private-types --exported-interfaces-only \
	--no-show-locs --no-corpus-path --no-comp-dir-path --no-parameter-names --no-elf-needed \
	--type-id-style hash --out-file "$current.tmp" "$lib" 2>"$out/abidw.log"; then
	cat "$out/abidw.log"
	say "FAIL: abidw could not read $lib"
	exit 1
fi
# The translation units' paths relative to the checkout, so that the baseline
# does not depend on where it was made (abidiff does not compare them).
sed "s|path='$src/|path='|" "$current.tmp" >"$current" && rm -f "$current.tmp"
# Exported functions and variables recorded (the ELF symbol tables of the XML).
count() {
	sed -n "/<elf-$1-symbols>/,/<\/elf-$1-symbols>/p" "$2" | grep -c '<elf-symbol '
}
nf=$(count function "$current") nv=$(count variable "$current")
if [ "$nf" -eq 0 ]; then
	say "FAIL: abidw found no exported function in $lib"
	exit 1
fi

if [ "$mode" = update ]; then
	mkdir -p "$(dirname "$baseline")"
	cp "$current" "$baseline"
	say "wrote $baseline_rel ($nf functions, $nv variables); commit it with the change"
	exit 0
fi
[ "$mode" = check ] || { echo "abi_check.sh: check or update, not '$mode'" >&2; exit 2; }
[ -f "$baseline" ] || { say "FAIL: no baseline $baseline_rel (make abi-update)"; exit 1; }

report=$out/abidiff.txt
# --harmless --redundant: nothing filtered out of the report or its counts.
abidiff --no-default-suppression --harmless --redundant --no-show-locs "$baseline" "$current" \
	>"$report" 2>&1
rc=$?
cat "$report"
# abidiff's exit status is a bit mask: 1 error, 2 usage, 4 an ABI change,
# 8 an incompatible one.
if [ $((rc & 3)) -ne 0 ]; then
	say "FAIL: abidiff failed (exit $rc, $report)"
	exit 1
fi
if [ "$rc" -eq 0 ]; then
	say "PASS: libzynqtag.so.0 matches $baseline_rel ($nf functions, $nv variables)"
	exit 0
fi
# A change: only additions pass. Every summary line ("Functions changes
# summary: 0 Removed, 1 Changed, 3 Added functions", the variables' and the
# symbols' without debug info) must count 0 removed and 0 changed, and
# nothing else (SONAME, architecture) may have changed.
sum() { sed -n "s/$1/\\1/p" "$report" | awk '{ s += $1 } END { print s + 0 }'; }
removed=$(sum '.*changes summary: \([0-9]*\) Removed.*')
changed=$(sum '.*changes summary: [0-9]* Removed[^,]*, \([0-9]*\) Changed.*')
added=$(sum '.*changes summary: .*, \([0-9]*\) Added.*')
if [ $((rc & 8)) -eq 0 ] && [ "$removed" -eq 0 ] && [ "$changed" -eq 0 ] &&
	[ "$added" -gt 0 ] && ! grep -q -E 'filtered out|SONAME changed|architecture changed' "$report"; then
	say "PASS: additions only: $added added against $baseline_rel (make abi-update records them)"
	exit 0
fi
say "FAIL: $removed removed, $changed changed, $added added against $baseline_rel (abidiff exit $rc, $report)"
exit 1
