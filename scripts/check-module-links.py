#!/usr/bin/env python3
"""Checks the link side of the declared module graph (core/modules.txt): every symbol a module's
library needs from another RASOR module must come from a module it may include (directly or
through the modules those may include). Static libraries do not check this when they are made,
and an executable linking all of them hides a reference against the direction, so the ctest
`module_links` reads the built archives with nm. Prints each offending reference; exits 1.

    scripts/check-module-links.py core/modules.txt MODULE=ARCHIVE...
"""
import re
import subprocess
import sys

table, pairs = sys.argv[1], sys.argv[2:]
allowed = {}
with open(table, encoding="utf-8") as f:
    for line in f:
        line = line.split("#", 1)[0].strip()
        m = re.fullmatch(r"(\w+):\s*(.*)", line)
        if m:
            allowed[m.group(1)] = set(m.group(2).split())

def closure(mod, seen=None):
    seen = set() if seen is None else seen
    for d in allowed.get(mod, ()):
        if d not in seen:
            seen.add(d)
            closure(d, seen)
    return seen

archives = dict(p.split("=", 1) for p in pairs)
missing = sorted(set(allowed) - set(archives))
if missing:
    sys.exit(f"no archive given for module(s) {', '.join(missing)}")

def symbols(path, flag):
    out = subprocess.run(["nm", "-g", "--format=posix", flag, path], check=True,
                         capture_output=True, text=True).stdout
    names = set()
    for line in out.splitlines():
        parts = line.split()
        # "archive[member.o]:" headers have one field; symbol lines are "name type [value size]".
        if len(parts) >= 2 and not line.endswith(":"):
            names.add(parts[0])
    return names

defined = {m: symbols(p, "--defined-only") for m, p in archives.items()}
owner = {}
for m, names in defined.items():
    for n in names:
        owner.setdefault(n, set()).add(m)

problems = []
for m, p in sorted(archives.items()):
    ok = closure(m) | {m}
    for n in sorted(symbols(p, "--undefined-only") - defined[m]):
        others = owner.get(n, set())
        if others and not (others & ok):
            problems.append((m, sorted(others)[0], n))

if problems:
    demangled = subprocess.run(["c++filt"], input="\n".join(n for _, _, n in problems), capture_output=True,
                               text=True).stdout.splitlines()
    for (m, o, _), d in zip(problems, demangled):
        print(f"rasor_{m} needs {d} from rasor_{o}, which core/modules.txt does not let {m} use")
    print(f"{len(problems)} reference(s) against the declared module graph")
    sys.exit(1)
print(f"module links hold: {len(archives)} module libraries, every cross-module reference declared")
