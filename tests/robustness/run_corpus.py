#!/usr/bin/env python3
"""Feeds every case of a corpus made by make_corpus.py to rasor-cli and counts what must never
happen:

  crash       killed by a signal (SIGSEGV, SIGBUS, SIGABRT, ...)
  hang        still running after --timeout seconds (default 5; killed then)
  memory      peak resident memory above 1 GiB
  internal    stderr says "internal error" (or exit code 2)
  multiline   a failure printed more (or less) than one stderr line
  unnamed     a failure whose message does not name the input file
  accepted    exit 0 for an input that must be rejected
  rejected    a valid seed that failed
  leftover    a *.part / *.tmp / empty file left in the output folder after a failure

    run_corpus.py CORPUS_DIR --cli build/app/rasor-cli [--report report.json] [--verbose]

Prints the counts; exits 1 when any of the above (except `accepted` for cases marked "any")
occurred. Each case gets its own empty output folder.
"""
import argparse
import json
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time

GIB = 1 << 30


def run_one(cli, args, timeout):
    """Runs rasor-cli; returns (returncode or -signal, stdout, stderr, seconds, peak RSS bytes, hung)."""
    start = time.monotonic()
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        p = subprocess.Popen([cli] + args, stdout=out, stderr=err, stdin=subprocess.DEVNULL, start_new_session=True)
        hung = False
        deadline = start + timeout
        status = None
        rusage = None
        while True:
            pid, st, ru = os.wait4(p.pid, os.WNOHANG)
            if pid:
                status, rusage = st, ru
                break
            if time.monotonic() > deadline:
                hung = True
                os.killpg(p.pid, signal.SIGKILL)
                _, status, rusage = os.wait4(p.pid, 0)
                break
            time.sleep(0.005)
        p.returncode = 0  # reaped above; keeps Popen from waiting again
        secs = time.monotonic() - start
        code = -os.WTERMSIG(status) if os.WIFSIGNALED(status) else os.WEXITSTATUS(status)
        out.seek(0)
        err.seek(0)
        return code, out.read().decode(errors="replace"), err.read().decode(errors="replace"), secs, rusage.ru_maxrss * 1024, hung


def leftovers(folder):
    bad = []
    for root, _, files in os.walk(folder):
        for f in files:
            p = os.path.join(root, f)
            if f.endswith((".part", ".tmp")) or (os.path.isfile(p) and os.path.getsize(p) == 0):
                bad.append(os.path.relpath(p, folder))
    return bad


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("corpus")
    ap.add_argument("--cli", required=True)
    ap.add_argument("--timeout", type=float, default=5.0)
    ap.add_argument("--report")
    ap.add_argument("--verbose", action="store_true")
    ap.add_argument("--only", help="substring of the case file to run")
    a = ap.parse_args()
    meta = json.load(open(os.path.join(a.corpus, "cases.json")))
    counts = {k: 0 for k in ("runs", "files", "crash", "hang", "memory", "internal", "multiline", "unnamed", "accepted",
                             "accepted_any", "rejected", "leftover")}
    findings = []
    files = set()
    work = tempfile.mkdtemp(prefix="rasor-corpus-")
    env_note = os.environ.get("RASOR_DATA", "")
    try:
        for i, c in enumerate(meta["cases"]):
            if a.only and a.only not in c["file"]:
                continue
            out = os.path.join(work, f"case{i}")
            os.makedirs(out)
            subst = {"{file}": c["file"], "{out}": out, "{seed_pcd}": meta["seed_pcd"], "{seed_labels}": meta["seed_labels"],
                     "{model}": meta["model"]}
            args = []
            for arg in c["args"]:
                for k, v in subst.items():
                    arg = arg.replace(k, v)
                args.append(arg)
            code, so, se, secs, rss, hung = run_one(a.cli, args, a.timeout)
            counts["runs"] += 1
            files.add(c["file"])
            problems = []
            lines = [l for l in se.splitlines() if l.strip()]
            if hung:
                problems.append("hang")
            elif code < 0:
                problems.append("crash")
            if rss > GIB:
                problems.append("memory")
            if "internal error" in se or code == 2:
                problems.append("internal")
            if code != 0 and not hung and code > 0:
                if len(lines) != 1:
                    problems.append("multiline")
                name = os.path.basename(c["file"].rstrip("/"))
                folder = os.path.basename(os.path.dirname(c["file"]))
                named = name in se or (name == "scene.json" and folder in se)
                # Errors about an output or the command line may name that instead of the input,
                # and an error in a file the input refers to may name that file (a scene.json's scan).
                named = named or any(x in se for x in ("/nonexistent/dir", "--algorithm", out))
                if not named and os.path.isfile(c["file"]) and not c["file"].endswith((".pcd", ".ply", ".vfh")):
                    try:
                        text = open(c["file"], errors="replace").read(1 << 20)
                        named = any(tok in se for tok in re.findall(r'"(/[^"]+)"', text))
                    except OSError:
                        pass
                if not named:
                    problems.append("unnamed")
                if leftovers(out):
                    problems.append("leftover")
            if code == 0 and c["expect"] == "reject":
                problems.append("accepted")
            if code == 0 and c["expect"] == "any":
                counts["accepted_any"] += 1
            if code != 0 and c["expect"] == "accept":
                problems.append("rejected")
            for pr in problems:
                counts[pr] += 1
            if problems or a.verbose:
                findings.append({"file": c["file"], "note": c["note"], "args": args, "code": code, "seconds": round(secs, 2),
                                 "rss_mb": round(rss / 2**20), "problems": problems, "stderr": se[-600:]})
            if a.verbose or problems:
                print(f"[{','.join(problems) or 'ok'}] code {code} {secs:.2f}s {rss / 2**20:.0f}MB {c['file']} ({c['note']})\n    "
                      + (lines[0][:300] if lines else "(no stderr)"), flush=True)
            shutil.rmtree(out, ignore_errors=True)
    finally:
        shutil.rmtree(work, ignore_errors=True)
    counts["files"] = len(files)
    print(json.dumps(counts))
    if a.report:
        with open(a.report, "w") as f:
            json.dump({"counts": counts, "findings": findings}, f, indent=1)
    bad = sum(counts[k] for k in ("crash", "hang", "memory", "internal", "multiline", "unnamed", "accepted", "rejected", "leftover"))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
