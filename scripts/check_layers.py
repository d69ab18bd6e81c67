#!/usr/bin/env python3
"""Checks the include graph against the layers of docs/DESIGN.md (section 4, "Layers").

Every quoted include of the project's own code ("pbs/bsdf.h", "render_tool.h") is resolved to the
folder that holds the header; a folder may include its own headers and those of folders on lower
layers only. Tests and benchmarks are exempt. Prints every violation as file:line and exits 1 if
there is one; exits 2 if DESIGN.md's list cannot be read or names no layers.
"""
import os
import re
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
# Where `#include "x/y.h"` is looked up (the include directories the CMake targets export).
INCLUDE_ROOTS = ["modules", "formats", "polatsk/include"]
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"')


def read_layers():
    path = os.path.join(ROOT, "docs", "DESIGN.md")
    text = open(path, encoding="utf-8").read()
    m = re.search(r"<!-- layers:begin -->(.*?)<!-- layers:end -->", text, re.S)
    if not m:
        sys.exit("check_layers: docs/DESIGN.md has no <!-- layers:begin --> ... <!-- layers:end --> list")
    layers = {}
    for line in m.group(1).splitlines():
        item = re.match(r"\s*(\d+)\.\s+(.*)", line)
        if not item:
            continue
        names = re.sub(r"\(.*\)", "", item.group(2))
        for name in names.split(","):
            if name.strip():
                layers[name.strip()] = int(item.group(1))
    if not layers:
        sys.exit("check_layers: docs/DESIGN.md's layer list is empty")
    return layers


def folder_of(rel):
    """The layered folder a source file belongs to: ('pbs', 'pbs'), ('tools', 'nytr-render'), or None."""
    parts = rel.split("/")
    if parts[0] in ("modules", "formats") and len(parts) > 2:
        return parts[1], parts[1]
    if parts[0] == "polatsk":
        return "polatsk", "polatsk"
    if parts[0] == "tools" and len(parts) > 2:
        return "tools", parts[1]
    return None


def exempt(rel):
    name = os.path.basename(rel)
    return rel.startswith(("tests/", "benchmarks/")) or re.search(r"_test(_files)?\.(cpp|h)$|_fuzz\.cpp$", name)


def resolve(rel, header):
    """The repository path of a quoted include from file `rel`, or None (a system header)."""
    local = os.path.normpath(os.path.join(os.path.dirname(rel), header))
    if os.path.isfile(os.path.join(ROOT, local)):
        return local
    for base in INCLUDE_ROOTS:
        cand = os.path.join(base, header)
        if os.path.isfile(os.path.join(ROOT, cand)):
            return cand
    # A header exported by another folder's include directory (a tool's library).
    for tool in sorted(os.listdir(os.path.join(ROOT, "tools"))):
        cand = os.path.join("tools", tool, header)
        if os.path.isfile(os.path.join(ROOT, cand)):
            return cand
    return None


def main():
    layers = read_layers()
    errors = []
    checked = 0
    for top in ("modules", "formats", "polatsk", "tools"):
        for dirpath, _, files in os.walk(os.path.join(ROOT, top)):
            for f in sorted(files):
                if not f.endswith((".cpp", ".h")):
                    continue
                rel = os.path.relpath(os.path.join(dirpath, f), ROOT)
                src = folder_of(rel)
                if src is None or exempt(rel):
                    continue
                if src[0] not in layers:
                    errors.append(f"{rel}: folder '{src[0]}' is not on the layer list of docs/DESIGN.md")
                    continue
                checked += 1
                for n, line in enumerate(open(os.path.join(ROOT, rel), encoding="utf-8"), 1):
                    m = INCLUDE.match(line)
                    if not m:
                        continue
                    target = resolve(rel, m.group(1))
                    if target is None:
                        continue
                    dst = folder_of(target)
                    if dst is None or dst == src:
                        continue
                    if dst[0] not in layers:
                        errors.append(f"{rel}:{n}: includes {m.group(1)} of folder '{dst[0]}', not on the layer list")
                    elif src[0] == "tools" and dst[0] == "tools":
                        errors.append(f"{rel}:{n}: tool '{src[1]}' includes {m.group(1)} of tool '{dst[1]}'")
                    elif layers[dst[0]] >= layers[src[0]]:
                        errors.append(
                            f"{rel}:{n}: '{src[0]}' (layer {layers[src[0]]}) includes {m.group(1)} of "
                            f"'{dst[0]}' (layer {layers[dst[0]]}), not below it")
    for e in errors:
        print("check_layers: " + e, file=sys.stderr)
    if errors:
        print(f"check_layers: {len(errors)} include(s) against the layers of docs/DESIGN.md", file=sys.stderr)
        return 1
    print(f"check_layers: {checked} files follow the layers of docs/DESIGN.md", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
