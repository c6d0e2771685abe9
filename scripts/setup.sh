#!/usr/bin/env bash
# Installs the Debian packages zynqtag needs, and only those that are missing.
# Idempotent: a second run installs nothing. Must run as root (make demo / make test
# call it first). The armhf architecture is added because the VM bench downloads
# armhf kernels and v4l-utils, and `make armhf` the OpenCV sysroot of its
# programs, with `apt-get download` (tests/vm/pins.txt; nothing installed).
set -euo pipefail

# One list, one place, in three profiles:
#   scripts/setup.sh demo    what `make demo` needs: the host build of the library
#                            and programs (OpenCV, libapriltag, Eigen)
#   scripts/setup.sh test    (the default) the demo's packages and everything
#                            `make test` runs: tests, cross builds, kernel, VM, HLS, DT
#   scripts/setup.sh deb     the demo's packages and what `make deb` needs (not a
#                            make test step, so make test does not install these)
profile=${1:-test}
DEMO_PACKAGES=(
  build-essential cmake pkg-config
  libopencv-dev libapriltag-dev libeigen3-dev libdrm-dev
  # MJPEG webcams: their frames decoded to gray (lib/src/accel/jpeg_gray.cpp)
  libjpeg62-turbo-dev
  # the programs' command lines and JSON output (tools/common; header-only)
  libcli11-dev nlohmann-json3-dev
  # the programs' manual pages, generated from --help at build time
  help2man
)
TEST_PACKAGES=(
  # host tests
  clang-format git libgtest-dev
  # make abi-check: the library's ABI against lib/abi/ (abidw, abidiff)
  abigail-tools
  # zynqtag-detect's GStreamer pipeline input in the tests (videotestsrc, appsink)
  gstreamer1.0-plugins-base
  # fuzzing (libFuzzer, clang's ASan + UBSan)
  clang libclang-rt-14-dev
  # make sanitize-asan / sanitize-tsan build with gcc: its ASan, LSan, UBSan
  # and TSan runtimes (build-essential's g++ brings them; named here anyway)
  libasan8 liblsan0 libubsan1 libtsan2
  # armhf cross build of lib/ and tools/, and user-mode runs of it
  gcc-arm-linux-gnueabihf g++-arm-linux-gnueabihf qemu-user
  # the detector's tag families for armhf (multiarch; libapriltag-dev:armhf cannot be
  # co-installed with the amd64 one, so the cross build uses the shared headers)
  libapriltag3:armhf
  # the accelerator's DRM dumb-buffer allocator for armhf (the VM's vgem test)
  libdrm2:armhf
  # MJPEG cameras in the armhf build (the headers are the host's libjpeg62-turbo-dev)
  libjpeg62-turbo:armhf
  # kernel module: cross build, checkpatch (from linux-source), sparse, VM bench
  bc bison flex libssl-dev libelf-dev kmod cpio xz-utils
  sparse linux-source qemu-system-arm
  # (the amd64 linux-kbuild of each pinned armhf kernel is added below)
  # HLS: the Tcl flows' dry run (tclsh) in make test; Vitis/Vivado are the user's
  tcl
  # the HLS cycle model and the pixel constants' derivation (tests/planes)
  python3
  # the Python module (python/, pybind11) and its tests (tests/python): numpy,
  # and Debian's own binding of libapriltag as the yardstick on real frames
  pybind11-dev python3-dev python3-numpy python3-apriltag
  # the A9 cost model: QEMU's TCG plugins built from Debian's qemu source package
  # (apt-get source needs dpkg-dev; the example plugins use glib)
  dpkg-dev libglib2.0-dev
  # device tree: dtc and dt-schema (dt-doc-validate, dt-validate)
  device-tree-compiler dt-schema python3-yaml
  # zynqtag-track's tests: node-mavlink (npm, under Debian's nodejs, from the
  # registry over TLS: the system's certificate authorities) and socat (the
  # serial pseudo-terminal pair)
  nodejs ca-certificates socat
)
DEB_PACKAGES=(
  # dpkg-buildpackage of debian/ (debhelper-compat 13, dh-sequence-dkms), lintian
  dpkg-dev debhelper dh-dkms lintian
  # the armhf library package (dpkg-buildpackage -a armhf, profile
  # pkg.zynqtag.libonly): cross compilers, and the armhf libraries by multiarch
  # whose packages dpkg-shlibdeps names in the package's dependencies
  gcc-arm-linux-gnueabihf g++-arm-linux-gnueabihf
  libapriltag3:armhf libdrm2:armhf libstdc++6:armhf libgcc-s1:armhf
  # arm-linux-gnueabihf-pkg-config, which debhelper gives CMake for a cross build
  pkgconf:armhf
)
case "$profile" in
demo) PACKAGES=("${DEMO_PACKAGES[@]}") ;;
test) PACKAGES=("${DEMO_PACKAGES[@]}" "${TEST_PACKAGES[@]}") ;;
deb) PACKAGES=("${DEMO_PACKAGES[@]}" "${DEB_PACKAGES[@]}") ;;
*) echo "scripts/setup.sh: unknown profile '$profile' (demo, test or deb)" >&2; exit 2 ;;
esac

if [ "$(id -u)" -ne 0 ]; then
  echo "scripts/setup.sh: must run as root to install Debian packages (try: sudo make ...)" >&2
  exit 1
fi

if [ "$profile" != demo ] && ! dpkg --print-foreign-architectures | grep -qx armhf; then
  echo "setup: adding the armhf architecture (for the VM bench's and make deb's armhf packages)"
  dpkg --add-architecture armhf
  NEED_UPDATE=1
fi

# The A9 cost model (tools/a9/qemu-plugins.sh) fetches the source of the
# installed qemu-user: a deb-src entry for each of this machine's Debian
# mirrors, in a file of its own.
SRC_LIST=/etc/apt/sources.list.d/zynqtag-src.sources
if [ "$profile" = test ] && [ ! -f "$SRC_LIST" ]; then
  src=""
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && [ "$f" != "$SRC_LIST" ] || continue
    grep -q "^URIs:.*debian" "$f" || continue
    src+=$(sed -n '/^#/d;s/^Types:.*\bdeb\b.*/Types: deb-src/;p' "$f")$'\n\n'
  done
  if [ -f /etc/apt/sources.list ]; then
    src_lines=$(sed -n 's/^deb \(.*debian.*\)/deb-src \1/p' /etc/apt/sources.list)
  fi
  if [ -n "$src" ] || [ -n "${src_lines:-}" ]; then
    echo "setup: adding deb-src entries for this machine's Debian mirrors ($SRC_LIST)"
    printf '# zynqtag (scripts/setup.sh): Debian source packages, for the A9 cost model\n%s' "$src" > "$SRC_LIST"
    if [ -n "${src_lines:-}" ]; then
      printf '%s\n' "$src_lines" > /etc/apt/sources.list.d/zynqtag-src.list
    fi
    NEED_UPDATE=1
  fi
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
# npm: Debian's package, unless the installed nodejs brings its own npm (a
# nodejs packaged elsewhere conflicts with Debian's npm)
[ "$profile" != test ] || command -v npm >/dev/null 2>&1 ||
  dpkg-query -W -f='${Status}' npm 2>/dev/null | grep -q "install ok installed" || missing+=(npm)

if [ ${#missing[@]} -gt 0 ] || [ -n "${NEED_UPDATE:-}" ] || [ ! -d /var/lib/apt/lists ] ||
   { [ "$profile" != demo ] && [ -z "$(ls /var/lib/apt/lists/*armhf_Packages* 2>/dev/null)" ]; }; then
  echo "setup: apt-get update"
  apt-get update -q
fi

# Kernel module / VM bench: the amd64 linux-kbuild of exactly the version of
# each armhf kernel the bench uses (pinned in tests/vm/pins.txt, read through
# tests/vm/resolve.sh; several linux-kbuild-6.12.*+deb12 exist).
for series in $([ "$profile" = test ] && echo 6.1 6.12); do
  res=$("$(dirname "$0")/../tests/vm/resolve.sh" "$series") ||
    { echo "setup: cannot resolve the kernel packages for $series" >&2; exit 1; }
  kb=$(sed -n 's/^ZT_KBUILD=//p' <<<"$res")
  kbver=$(sed -n 's/^ZT_PKGVER=//p' <<<"$res")
  if [ "$(dpkg-query -W -f='${Version}' "$kb" 2>/dev/null || true)" != "$kbver" ]; then
    missing+=("$kb=$kbver")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all Debian packages of the $profile profile are installed"
  exit 0
fi
echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
DEBIAN_FRONTEND=noninteractive apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup: done"
