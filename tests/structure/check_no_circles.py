#!/usr/bin/env python3
"""Checks the source tree's layering: no circle between the modules of host/, firmware/ and shared/.

A module is a header and the source file of the same stem in the same stage (host/<stage>, shared,
firmware/core, firmware/board/<target>, firmware/robot, ...): what a file includes, its module uses. A
circle (module a includes a header of module b, and b one of a, directly or through others) means two
files lean on each other, which the project's structure forbids. Prints every circle and exits 1 if there
is one. Standard-library Python; run as `check_no_circles.py SOURCE_DIR`.
"""
import os
import re
import sys

TREES = ("host", "firmware", "shared")
SOURCE_SUFFIXES = (".c", ".cpp", ".h", ".hpp")
INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def stage_of(relative):
    """The stage folder a file belongs to: host/<stage>, firmware/board/<target>, firmware/<part>, shared."""
    parts = relative.split("/")
    if parts[0] == "host":
        return "/".join(parts[:2])
    if parts[0] == "firmware":
        if parts[1] == "board" and len(parts) > 3:
            return "/".join(parts[:3])
        return "/".join(parts[:2])
    return parts[0]


def module_of(relative):
    return stage_of(relative) + ":" + os.path.splitext(os.path.basename(relative))[0]


def source_files(root):
    for tree in TREES:
        for directory, _, names in os.walk(os.path.join(root, tree)):
            for name in names:
                if name.endswith(SOURCE_SUFFIXES):
                    path = os.path.join(directory, name)
                    yield os.path.relpath(path, root)


def resolve(include, including, files):
    """The project file an #include names: the one whose path ends with it, nearest the including file."""
    candidates = [f for f in files if f == include or f.endswith("/" + include)]
    if not candidates:
        return None
    same_stage = [f for f in candidates if stage_of(f) == stage_of(including)]
    return (same_stage or candidates)[0]


def circles(edges):
    """The strongly connected components with more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

    def visit(v):
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    sys.setrecursionlimit(10000)
    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def main(root):
    files = sorted(source_files(root))
    edges = {}
    for relative in files:
        with open(os.path.join(root, relative), encoding="utf-8", errors="replace") as f:
            text = f.read()
        for include in INCLUDE.findall(text):
            target = resolve(include, relative, files)
            if target is not None and module_of(target) != module_of(relative):
                edges.setdefault(module_of(relative), set()).add(module_of(target))
    found = circles(edges)
    for component in found:
        print("circle between: " + ", ".join(component))
    print(f"{len(files)} files, {len(edges)} modules with project includes, {len(found)} circles")
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "."))
