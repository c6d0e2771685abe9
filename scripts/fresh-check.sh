#!/usr/bin/env bash
# make fresh-check: both README commands as a new user runs them, on a new
# Debian 12 machine with nothing installed. Builds a minimal Debian 12 root with
# debootstrap (from the mirror this machine's apt uses; the base is cached as a
# tarball in build/fresh/), clones the committed HEAD into it, installs only
# `make`, runs `make demo` and then `make test` inside it as root (chroot with
# /proc, /sys, /dev bound; ../shared bound read-only beside the clone, where the
# tests find the real camera frames), and reports each exit code and time.
# Not part of make test. Needs root and the network to the Debian mirror.
#
#   scripts/fresh-check.sh [--keep]     (--keep leaves the root for a look)
#   ZT_FRESH_DEB=1 scripts/fresh-check.sh   then make deb, and the installed packages
# make fresh-check runs a copy of this script (bash reads a script as it runs,
# so editing the checkout during the hour-long check would break it).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=${ZT_FRESH_TOP:-$(cd "$here/.." && pwd)}
work=${ZT_FRESH_DIR:-$top/build/fresh}
root=$work/root
base=$work/debian12-minbase.tar
keep=
[ "${1:-}" = --keep ] && keep=1

die() { echo "fresh-check: $*" >&2; exit 1; }
[ "$(id -u)" -eq 0 ] || die "must run as root (debootstrap and chroot)"
command -v git >/dev/null || die "git not found"
head=$(git -C "$top" rev-parse HEAD) || die "not a git checkout"
git -C "$top" diff --quiet HEAD -- || echo "fresh-check: note: uncommitted changes are not checked, only HEAD $head"
mkdir -p "$work"

# the mirror this machine's apt uses, and its suites (main, updates, security)
srcs=/etc/apt/sources.list.d/debian.sources
mirror=$(sed -n 's/^URIs: *\(http[^ ]*\/debian\)\/\{0,1\}$/\1/p' "$srcs" 2>/dev/null | head -n 1)
mirror=${mirror:-http://deb.debian.org/debian}

if [ ! -s "$base" ]; then
	if ! command -v debootstrap >/dev/null; then
		echo "fresh-check: installing debootstrap (for this check only)"
		DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends debootstrap >/dev/null ||
			die "cannot install debootstrap"
	fi
	echo "fresh-check: debootstrap --variant=minbase bookworm from $mirror (cached in $base)"
	rm -rf "$work/base"
	debootstrap --variant=minbase bookworm "$work/base" "$mirror" >"$work/debootstrap.log" 2>&1 ||
		{ tail -n 20 "$work/debootstrap.log" >&2; die "debootstrap failed (log: $work/debootstrap.log)"; }
	tar -C "$work/base" -cf "$base.tmp" . && mv "$base.tmp" "$base"
	rm -rf "$work/base"
fi

mounts=()
cleanup() {
	local i
	for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount -l "${mounts[$i]}" 2>/dev/null; done
	[ -n "$keep" ] || rm -rf "$root"
}
trap cleanup EXIT
bind() { # host-path root-relative-path [ro]
	mkdir -p "$root$2"
	mount --bind "$1" "$root$2" || die "cannot bind $1"
	mounts+=("$root$2")
	[ "${3:-}" = ro ] && mount -o remount,bind,ro "$root$2"
	return 0
}

echo "fresh-check: a new root from $base"
rm -rf "$root"
mkdir -p "$root"
tar -C "$root" -xf "$base" || die "cannot unpack $base"
# the machine's own sources (bookworm, -updates, -security), resolver
if [ -s "$srcs" ]; then
	rm -f "$root/etc/apt/sources.list"
	cp "$srcs" "$root/etc/apt/sources.list.d/debian.sources"
fi
cp -L /etc/resolv.conf "$root/etc/resolv.conf"
# and its network's trust: the local certificate authorities this machine adds
# (a proxy's, a company's) are what a new machine on the same network has too;
# ca-certificates, when make's set-up installs it, takes them into the
# system bundle that npm and Node read
if compgen -G "/usr/local/share/ca-certificates/*.crt" >/dev/null; then
	mkdir -p "$root/usr/local/share/ca-certificates"
	cp /usr/local/share/ca-certificates/*.crt "$root/usr/local/share/ca-certificates/"
fi
bind /proc /proc
bind /sys /sys
bind /dev /dev
bind /dev/pts /dev/pts
[ -d "$top/../shared" ] && bind "$(cd "$top/../shared" && pwd)" /root/shared ro
git clone -q --no-local "$top" "$root/root/zynqtag" || die "git clone failed"
git -C "$root/root/zynqtag" checkout -q "$head" || die "cannot check out $head"

run() { # name command -> prints and records exit code and time
	local name=$1 t0 rc
	shift
	echo "fresh-check: $name (log: $work/$name.log)"
	t0=$(date +%s)
	chroot "$root" /usr/bin/env -i HOME=/root PATH=/usr/sbin:/usr/bin:/sbin:/bin TERM=dumb LANG=C.UTF-8 \
		bash -c "$*" >"$work/$name.log" 2>&1
	rc=$?
	times[$name]=$(($(date +%s) - t0))
	codes[$name]=$rc
	tr '\r' '\n' <"$work/$name.log" | grep -v '^ *$' | tail -n 4 | sed 's/^/    /'
}
declare -A times codes
run install-make 'apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends make'
run make-demo 'cd /root/zynqtag && make demo'
run make-test 'cd /root/zynqtag && make test'
steps=(install-make make-demo make-test)
# ZT_FRESH_DEB=1: the Debian packages too, as a user of them gets them: make
# deb, apt-get install of the amd64 .debs in the fresh root, then the
# installed zynqtag-detect (from /usr/bin, on /usr/lib's libzynqtag.so.0) on a
# scene rendered by the build of make test, where it must find both tags.
if [ "${ZT_FRESH_DEB:-0}" = 1 ]; then
	run make-deb 'cd /root/zynqtag && make deb'
	run deb-install 'cd /root/zynqtag && DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends ./build/deb/*.deb'
	# (set -x: the log names the command that failed; ldd names the library by
	# the loader cache's path, /lib/... on a merged-/usr Debian)
	run deb-detect 'set -ex; cd /root/zynqtag
		[ "$(command -v zynqtag-detect)" = /usr/bin/zynqtag-detect ]
		ldd /usr/bin/zynqtag-detect | grep -E "libzynqtag.so.0 => (/usr)?/lib/"
		zynqtag-detect --version
		build/bin/zynqtag-render -o /tmp/deb-scene.png --size 640x480 --fov 60 \
			--tag tag36h11,0,0.10,-0.06,0.00,0.50,20,-15,10 \
			--tag tag36h11,7,0.08,0.09,-0.03,0.60,-10,25,0 --clutter 6 --noise 2 --seed 3
		zynqtag-detect --json /tmp/deb-scene.png >/tmp/deb-scene.json
		grep -q "\"id\":0," /tmp/deb-scene.json && grep -q "\"id\":7," /tmp/deb-scene.json
		echo "installed zynqtag-detect found tags 0 and 7"'
	steps+=(make-deb deb-install deb-detect)
fi

echo "fresh-check: HEAD $head, Debian $(cat "$root/etc/debian_version") minbase from $mirror"
fail=0
for n in "${steps[@]}"; do
	printf 'fresh-check: %-13s exit %-3s %3dm%02ds\n' "$n" "${codes[$n]}" $((times[$n] / 60)) $((times[$n] % 60))
	[ "${codes[$n]}" -eq 0 ] || fail=1
done
grep -E '^(  [a-z0-9.-]+ +(PASS|FAIL)|make test: |[0-9]+% tests passed)' "$work/make-test.log" | sed 's/^/    /'
exit $fail
