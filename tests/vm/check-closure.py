#!/usr/bin/env python3
"""Checks that every program of the guest's initramfs, and every library the
guest loads by name (GStreamer's plugins, the project's libraries), finds its
loader and, to closure, every library it needs inside the initramfs, as the
guest's loader will look for them (symbolic links resolved inside the tree,
never on the host). Libraries that nothing loads are not followed.

A missing loader shows up in the guest only as busybox's "not found", several
checks later; here it stops the bench before the boot, naming the file.

    check-closure.py INITRAMFS_DIR    (exit 1 and one line per problem)
"""
import os
import subprocess
import sys

# what the guest dlopens or preloads besides the programs' DT_NEEDED
DLOPENED = ["/usr/lib/gstreamer-1.0/", "/opt/zt/lib/"]
# glibc's built-in search path on Debian armhf (the guest has no ld.so.cache),
# then the guest's LD_LIBRARY_PATH for the project's binaries (guest.sh)
LIB_DIRS = ["/lib/arm-linux-gnueabihf", "/usr/lib/arm-linux-gnueabihf", "/lib", "/usr/lib", "/opt/zt/lib"]


def resolve(root, path, depth=0):
    """The host path of the guest path `path`, links followed inside `root`; None if absent."""
    if depth > 40:
        return None
    parts = [p for p in path.split("/") if p]
    cur = ""
    for i, part in enumerate(parts):
        host = root + cur + "/" + part
        if os.path.islink(host):
            target = os.readlink(host)
            base = target if target.startswith("/") else cur + "/" + target
            rest = "/".join(parts[i + 1:])
            return resolve(root, os.path.normpath(base + ("/" + rest if rest else "")), depth + 1)
        if not os.path.exists(host):
            return None
        cur += "/" + part
    return root + cur


def elf_needs(path):
    """(interpreter or None, [needed libraries], [RPATH/RUNPATH entries]) of an ELF file."""
    out = subprocess.run(["readelf", "-l", "-d", "-W", path], capture_output=True, text=True).stdout
    interp, needed, runpath = None, [], []
    for line in out.splitlines():
        if "Requesting program interpreter:" in line:
            interp = line.split(":", 1)[1].strip(" ]")
        elif "(NEEDED)" in line:
            needed.append(line.split("[", 1)[1].rstrip("]"))
        elif "(RPATH)" in line or "(RUNPATH)" in line:
            runpath += line.split("[", 1)[1].rstrip("]").split(":")
    return interp, needed, runpath


def is_elf(path):
    with open(path, "rb") as f:
        return f.read(4) == b"\x7fELF"


def main():
    root = os.path.abspath(sys.argv[1])
    problems, todo, seen = [], [], set()
    for dirpath, _, files in os.walk(root):
        for name in files:
            path = os.path.join(dirpath, name)
            if os.path.islink(path) or not is_elf(path):
                continue
            guest = path[len(root):]
            interp, _, _ = elf_needs(path)
            if interp or any(guest.startswith(d) for d in DLOPENED):
                todo.append(guest)
    while todo:
        guest = todo.pop()
        if guest in seen:
            continue
        seen.add(guest)
        interp, needed, runpath = elf_needs(root + guest)
        if interp and resolve(root, interp) is None:
            problems.append(f"{guest}: its loader {interp} is not in the initramfs")
        dirs = [d.replace("$ORIGIN", os.path.dirname(guest)) for d in runpath] + LIB_DIRS
        for lib in needed:
            found = next((d + "/" + lib for d in dirs if resolve(root, d + "/" + lib)), None)
            if found is None:
                problems.append(f"{guest}: needs {lib}, which is not in the initramfs")
            else:
                todo.append(resolve(root, found)[len(root):])
    for p in problems:
        print(f"vm-test: {p}", file=sys.stderr)
    if problems:
        sys.exit(1)
    print(f"vm-test: initramfs closure: {len(seen)} ELF files loaded, every loader and library present")


if __name__ == "__main__":
    main()
