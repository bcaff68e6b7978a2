#!/usr/bin/env python3
"""Wall time of knotc commands on two builds, runs alternated: this checkout against a revision.

On a shared, noisy machine a before/after figure is only worth quoting when both builds ran
under the same load: the revision is checked out into a temporary git worktree, both trees'
bytecode is compiled first, and each command runs ``--runs`` times per build, the builds taking
turns (``python -m knotlang`` with the tree as working directory, so each runs its own code).
Prints one table row per command: the medians, and the ratio this / base.

    python benchmarks/bench_ab.py --base 7de5204 [--runs 7] [--cmd "compile recipes/overhand.knot --backend scara"]
"""

from __future__ import annotations

import argparse
import compileall
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

#: the commands timed by default: the README's main job, for each robot kind, and the check
DEFAULT = [f"compile recipes/overhand.knot --backend {b} -o {{out}}" for b in ("scara", "hand", "dual-arm")] + [
    "check recipes/overhand.knot"]


def run(tree: Path, args: list[str]) -> float:
    """Wall time (s) of one ``python -m knotlang ARGS`` in ``tree``; a failure stops the benchmark."""
    t0 = time.perf_counter()
    r = subprocess.run([sys.executable, "-m", "knotlang", *args], cwd=tree, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{tree}: knotc {' '.join(args)} exited {r.returncode}:\n{r.stderr.strip()}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--base", required=True, help="git revision to compare against (e.g. a commit or HEAD~1)")
    ap.add_argument("--runs", type=int, default=7, help="runs per command and build (default 7)")
    ap.add_argument("--cmd", action="append", help="a knotc command line ({out}: a scratch output file); "
                    "repeatable; default: compile the overhand for every backend, and check it")
    a = ap.parse_args()
    cmds = a.cmd or DEFAULT
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "base"
        subprocess.run(["git", "worktree", "add", "--detach", "-q", str(base), a.base], cwd=ROOT, check=True)
        try:
            for tree in (ROOT, base):
                compileall.compile_dir(tree / "knotlang", quiet=1)
                compileall.compile_dir(tree / "backends", quiet=1)
            print(f"## knotc wall time, this checkout against {a.base} (median of {a.runs}, runs alternated)\n")
            print("| command | base (s) | this (s) | this / base |")
            print("| --- | ---: | ---: | ---: |")
            for cmd in cmds:
                times: dict[str, list[float]] = {"base": [], "this": []}
                for _ in range(a.runs):
                    for name, tree in (("base", base), ("this", ROOT)):
                        args = shlex.split(cmd.format(out=str(Path(tmp) / f"out-{name}.json")))
                        times[name].append(run(tree, args))
                mb, mt = statistics.median(times["base"]), statistics.median(times["this"])
                print(f"| `knotc {cmd.format(out='OUT')}` | {mb:.3f} | {mt:.3f} | {mt / mb:.2f} |")
        finally:
            subprocess.run(["git", "worktree", "remove", "--force", str(base)], cwd=ROOT, check=False)
            subprocess.run(["git", "worktree", "prune"], cwd=ROOT, check=False)


if __name__ == "__main__":
    main()
