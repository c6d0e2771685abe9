#!/usr/bin/env bash
# Validates one compiled device tree with dt-validate (Debian's dt-schema) and
# fails on any error, since dt-validate itself always exits 0.
#
#   dt-check.sh -s SCHEMA.json -n NODE [-b BASE.dtb] [-x EXPECT] TREE.dtb
#
#   -s  processed schema (dt-mk-schema -j) holding the zynqtag binding
#   -n  path of the zynqtag node in TREE; it must have been matched by the
#       zynqtag binding, so a check that silently skips the node fails
#       (dt-validate skips everything under __overlay__, and nodes whose
#       compatible no schema knows)
#   -b  baseline tree: errors dt-validate reports for BASE itself (QEMU's or
#       mainline Zynq's own nodes) are not counted; only what TREE adds is
#   -x  negative test: TREE must fail, and the errors must contain EXPECT
#
# dt-validate runs with -m, so a node whose compatible matches no schema (a
# misspelt compatible) is an error too.
set -euo pipefail
prog=dt-check.sh
die() { echo "$prog: $*" >&2; exit 2; }

schema= node= base= expect= negative=
while getopts "s:n:b:x:" o; do
	case $o in
	s) schema=$OPTARG ;;
	n) node=$OPTARG ;;
	b) base=$OPTARG ;;
	x) expect=$OPTARG; negative=1 ;;
	*) die "usage: $prog -s SCHEMA.json -n NODE [-b BASE.dtb] [-x EXPECT] TREE.dtb" ;;
	esac
done
shift $((OPTIND - 1))
[ $# -eq 1 ] || die "usage: $prog -s SCHEMA.json -n NODE [-b BASE.dtb] [-x EXPECT] TREE.dtb"
tree=$1
[ -n "$schema" ] && [ -n "$node" ] || die "-s and -n are required"
for f in "$schema" "$tree" ${base:+"$base"}; do
	[ -f "$f" ] || die "no such file: $f"
done
for f in "$tree" ${base:+"$base"}; do # dt-validate takes anything else for YAML
	case $f in *.dtb) ;; *) die "$f: dt-validate reads a flattened tree only from a file named *.dtb (copy a .dtbo to .dtb, or apply it to a base with fdtoverlay)" ;; esac
done
command -v dt-validate >/dev/null || die "dt-validate not found (Debian package dt-schema; run scripts/setup.sh)"
fdtget "$tree" "$node" compatible >/dev/null 2>&1 || die "$tree has no node $node"

tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# One dt-validate run per tree: -m reports nodes whose compatible matches no
# schema, -M lists the schemas each node matched. The file name is taken out
# so that base and tree compare; continuation lines join their message.
validate() { # dtb -> normalised lines
	dt-validate -m -M -s "$schema" "$1" >"$tmp/out" 2>&1 || true
	sed -e "s|$(realpath "$1")|TREE|g" -e "s|$1|TREE|g" -e 's/:[0-9]*:[0-9]*: /: /' "$tmp/out" |
		awk '/^\t/ { line = line " " substr($0, 2); next }
		     { if (line != "") print line; line = $0 }
		     END { if (line != "") print line }' | sort -u
}
validate "$tree" >"$tmp/tree.all"
grep -v ': matched on schema(s)' "$tmp/tree.all" >"$tmp/tree.err" || true
if [ -n "$base" ]; then
	# The base's errors, cached beside it (several trees share one base).
	cache=$base.dt-check-errors
	if [ ! -f "$cache" ] || [ "$cache" -ot "$base" ] || [ "$cache" -ot "$schema" ]; then
		validate "$base" | grep -v ': matched on schema(s)' >"$cache.tmp" || true
		mv "$cache.tmp" "$cache"
	fi
	comm -23 "$tmp/tree.err" "$cache" >"$tmp/new.err"
else
	cp "$tmp/tree.err" "$tmp/new.err"
fi

# Was the node really checked against the zynqtag binding?
id=http://devicetree.org/schemas/media/zynqtag,fpga-core.yaml#
if grep -F -- "TREE: $node: matched on schema(s)" "$tmp/tree.all" | grep -qF -- " $id"; then
	matched=yes
else
	matched=no
fi

if [ -z "$negative" ]; then
	if [ -s "$tmp/new.err" ]; then
		echo "$prog: FAIL $tree: dt-validate reports:" >&2
		sed 's/^/  /' "$tmp/new.err" >&2
		exit 1
	fi
	if [ "$matched" != yes ]; then
		echo "$prog: FAIL $tree: $node was not matched by $id, so it was not validated" >&2
		exit 1
	fi
	echo "$prog: ok   $tree: $node valid against the zynqtag binding"
else
	if [ ! -s "$tmp/new.err" ] && [ "$matched" = yes ]; then
		echo "$prog: FAIL $tree: expected dt-validate to reject $node ($expect), it passed" >&2
		exit 1
	fi
	if ! grep -qF -- "$expect" "$tmp/new.err"; then
		echo "$prog: FAIL $tree: rejected, but not with the expected '$expect':" >&2
		sed 's/^/  /' "$tmp/new.err" >&2
		exit 1
	fi
	echo "$prog: ok   $tree: rejected as expected:"
	grep -F -- "$expect" "$tmp/new.err" | sed 's/^/  /'
fi
