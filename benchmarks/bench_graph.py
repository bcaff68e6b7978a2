#!/usr/bin/env python3
"""State graphs and minimal plans of the benchmark knots, beside Wakamatsu §4's figures.

Prints tables (not a timed test); docs/planning.md quotes them. Knots are in
``benchmarks/knots.py``. Times are medians of ``--repeats`` runs (wall clock on
this machine, which other jobs may share: the load average is printed).

1. full graphs: states, transitions, seconds, states/s with 1 and 2 worker
   processes (``jobs``), and memory per state -- the bytes the graph keeps
   (words, index, edge arrays; ``sys.getsizeof``) and the peak RSS growth of a
   fresh process that builds it;
2. minimal plans: A* (uncrossing; with AO_III), the seed's iterative algorithm.

    python benchmarks/bench_graph.py [--repeats 3] [--quick] [--only NAME,...]
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))
sys.path.insert(0, str(HERE))

import knots  # noqa: E402

from knotlang.plan.graph import Limits, build_graph  # noqa: E402
from knotlang.plan.search import astar, iterative  # noqa: E402

# Wakamatsu et al. 2006, §4 (833 MHz Alpha 21264): (states, transitions, seconds)
PAPER = {
    ("slipknot", False): (14, 39, 0.010), ("slipknot", True): (21, 68, 0.010),
    ("bowknot", False): (53, 153, 0.015), ("bowknot", True): (932, 4282, 0.5),
    ("ume-knot (54 crossings)", False): (77_796, 398_841, 22_200.0),
}
GRAPHS = [  # (knot, arrange, repeats factor, jobs to try)
    ("slipknot", False), ("slipknot", True), ("bowknot", False), ("bowknot", True),
    ("rosette-11-woven", False), ("rosette-11-woven", True),
    ("rosette-9-laid", False), ("rosette-18-uuuul", False), ("rosette-11-uuull", False),
]
PLANS = ["slipknot", "bowknot", "rosette-11-woven", "rosette-9-laid", "rosette-18-uuuul", "rosette-11-uuull"]


def graph_bytes(g) -> int:
    """Bytes the graph keeps: words, the word -> id index, the edge arrays."""
    size = sys.getsizeof(g.flats) + sum(sys.getsizeof(f) for f in g.flats)
    size += sys.getsizeof(g.index) + sum(sys.getsizeof(v) for v in g.index.values() if v > 256)
    return size + sum(sys.getsizeof(a) for a in (g.offsets, g.targets, g.ops))


def rss_growth(name: str, arrange: bool, jobs: int) -> int:
    """Resident-memory growth (bytes) of a fresh interpreter while it builds and
    holds the graph (VmRSS after minus before; the knot is projected first)."""
    code = (
        "import gc, sys, json; sys.path[:0] = [%r, %r]\n"
        "def rss():\n"
        "    for line in open('/proc/self/status'):\n"
        "        if line.startswith('VmRSS:'): return int(line.split()[1]) * 1024\n"
        "import knots\nfrom knotlang.plan.graph import build_graph\n"
        "s = knots.knot(%r); gc.collect(); before = rss()\n"
        "g = build_graph(s, arrange=%r, jobs=%d)\n"
        "gc.collect(); print(json.dumps([before, rss(), g.n_states]))\n"
    ) % (str(HERE.parent), str(HERE), name, arrange, jobs)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    before, after, _ = json.loads(out.stdout)
    return after - before


def median_run(fn, repeats: int):
    times, last = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        last = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), last


def graphs(names, repeats: int, quick: bool) -> None:
    print("\n## Full graphs (uncrossing moves; +AO_III where marked)\n")
    print(f"{'knot':22s} {'n':>3} {'AO':>3} {'states':>8} {'transitions':>11} "
          f"{'s (jobs=1)':>10} {'s (jobs=2)':>10} {'states/s':>9} {'B/state':>8} {'RSS B/state':>11}"
          f"   paper (states / transitions / s)")
    for name, arrange in GRAPHS:
        if names and name not in names:
            continue
        s = knots.knot(name)
        big = name.startswith("rosette") and not (name == "rosette-11-woven" and not arrange)
        reps = 1 if (quick and big) else repeats
        t1, g = median_run(lambda: build_graph(s, arrange=arrange, jobs=1,
                                               limits=Limits(timeout=600)), reps)
        t2, g2 = median_run(lambda: build_graph(s, arrange=arrange, jobs=2,
                                                limits=Limits(timeout=600)), reps)
        assert (g2.n_states, g2.n_transitions) == (g.n_states, g.n_transitions)
        best = min(t1, t2)
        rss = rss_growth(name, arrange, 2) / g.n_states if g.n_states >= 10_000 else float("nan")
        paper = PAPER.get((name, arrange))
        ptxt = f"{paper[0]:,} / {paper[1]:,} / {paper[2]:g}" if paper else ""
        done = "" if g.complete else " (incomplete)"
        print(f"{name:22s} {s.n_crossings:3d} {'yes' if arrange else 'no':>3} {g.n_states:8d} "
              f"{g.n_transitions:11d} {t1:10.3f} {t2:10.3f} {g.n_states / best:9,.0f} "
              f"{graph_bytes(g) / g.n_states:8.0f} {rss:11.0f}   {ptxt}{done}")
    p = PAPER[("ume-knot (54 crossings)", False)]
    print(f"{'(paper) ume-knot':22s} {54:3d} {'no':>3} {p[0]:8d} {p[1]:11d} {p[2]:10.0f}"
          f"{'':>11} {p[0] / p[2]:9.1f}   with AO_III: out of memory (1 GB)")


def plans(names, repeats: int, quick: bool) -> None:
    print("\n## Minimal untying plans (tying plans are these, reversed)\n")
    print(f"{'knot':22s} {'n':>3} {'method':>10} {'N_t':>4} {'ops':28s} {'expanded':>9} "
          f"{'states':>8} {'plans':>6} {'seconds':>8}")
    for name in PLANS:
        if names and name not in names:
            continue
        s = knots.knot(name)
        reps = 1 if quick else repeats
        for method, arrange in (("astar", False), ("astar", True), ("iterative", False)):
            def run():
                lim = Limits(timeout=60)
                if method == "iterative":
                    return iterative(s, limits=lim)
                return astar(s, arrange=arrange, limits=lim)
            t, res = median_run(run, reps)
            ops = ""
            if res.paths:
                from knotlang.plan.plans import follow

                moves = follow(s, res.paths[0], arrange=arrange)
                counts: dict[str, int] = {}
                for m in moves:
                    counts[m.op] = counts.get(m.op, 0) + 1
                ops = " ".join(f"{k}x{v}" for k, v in sorted(counts.items()))
            label = method + ("+AO" if arrange else "")
            nt = res.n_t if res.n_t is not None else "-"
            stop = f" stopped: {res.stopped}" if res.stopped else ""
            print(f"{name:22s} {s.n_crossings:3d} {label:>10} {nt!s:>4} {ops:28s} {res.expanded:9d} "
                  f"{res.states:8d} {len(res.paths):6d} {t:8.3f}{stop}")
    print(f"{'(paper) ume-knot':22s} {54:3d} {'iterative':>10} {27:4d} {'UO_IIx27':28s} "
          f"{'':>9} {1512:8d} {'':>6} {15:8.1f}   (5,113 transitions)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--quick", action="store_true", help="one run of the big graphs")
    ap.add_argument("--only", default="", help="comma-separated knot names")
    ap.add_argument("--skip-graphs", action="store_true")
    ap.add_argument("--skip-plans", action="store_true")
    args = ap.parse_args(argv)
    names = [n for n in args.only.split(",") if n]
    print(f"# bench_graph: load average {os.getloadavg()[0]:.2f} on {os.cpu_count()} cores")
    if not args.skip_graphs:
        graphs(names, args.repeats, args.quick)
    if not args.skip_plans:
        plans(names, args.repeats, args.quick)
    return 0


if __name__ == "__main__":
    sys.exit(main())
