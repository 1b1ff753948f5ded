#!/usr/bin/env python3
"""Checks that every #include "core/<module>/..." in core/ follows the declared module graph
(core/modules.txt). Prints each include against the direction and exits 1 if there is one.

    scripts/check-layering.py [SOURCE_DIR]      # default: the repository of this script
"""
import os
import re
import sys

root = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), ".."))
core = os.path.join(root, "core")
table = os.path.join(core, "modules.txt")

allowed = {}
with open(table, encoding="utf-8") as f:
    for n, line in enumerate(f, 1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith("!"):
            # The table once listed open cycles as "!file -> module"; the modules are library
            # targets now (core/CMakeLists.txt), where an exception would be a link cycle.
            sys.exit(f"{table}:{n}: exceptions are not allowed: break the cycle instead")
        m = re.fullmatch(r"(\w+):\s*(.*)", line)
        if not m:
            sys.exit(f"{table}:{n}: expected 'module: modules it may include'")
        allowed[m.group(1)] = set(m.group(2).split())
for mod, deps in allowed.items():
    for d in deps:
        if d not in allowed:
            sys.exit(f"{table}: module '{mod}' may include '{d}', which the table does not declare")

# The declared graph itself must be acyclic: a depth-first search.
state = {}
def visit(m, path):
    if state.get(m) == 1:
        sys.exit(f"{table}: the declared graph has a cycle: {' -> '.join(path + [m])}")
    if state.get(m) == 2:
        return
    state[m] = 1
    for d in sorted(allowed[m]):
        visit(d, path + [m])
    state[m] = 2
for m in sorted(allowed):
    visit(m, [])

include = re.compile(r'^\s*#\s*include\s*"core/([A-Za-z0-9_]+)/')
problems = []
folders = sorted(d for d in os.listdir(core) if os.path.isdir(os.path.join(core, d)))
for mod in folders:
    if mod not in allowed:
        problems.append(f"core/{mod}/: module not declared in core/modules.txt")
        continue
    for dirpath, _, files in os.walk(os.path.join(core, mod)):
        for name in sorted(files):
            if not name.endswith((".h", ".hpp", ".cpp", ".cc", ".in")):
                continue
            path = os.path.join(dirpath, name)
            rel = os.path.relpath(path, core)
            with open(path, encoding="utf-8", errors="replace") as f:
                for n, line in enumerate(f, 1):
                    m = include.match(line)
                    if not m:
                        continue
                    target = m.group(1)
                    if target == mod or target in allowed[mod]:
                        continue
                    problems.append(f"core/{rel}:{n}: {mod} must not include {target} ({line.strip()})")
if problems:
    print("\n".join(problems))
    print(f"{len(problems)} include(s) against the declared layering (core/modules.txt)")
    sys.exit(1)
print(f"layering holds: {len(folders)} modules, no exceptions")
