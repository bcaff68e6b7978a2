#!/usr/bin/env python3
"""Where motion time goes: each kind of move against its proven lower bound, and what the timing buys.

Programs: seeded random KPO-like carries through the SCARA backend (grasp, lift, a G2 quintic
to a cross point with random headings -- loops, hairpins, near-cusps --, a line, lower; the
same generator as ``bench_compile.py``), and the shipped overhand through the hand backend.

For every move (rest to rest) three timings of the same path are compared:

* **uniform**: one ruckig profile along the arc length slowed down uniformly until every
  limit holds (``follow(..., relax=False)``: the worst point decides the whole move);
* **ours**: what the backends write (``follow``: the same, then the chain of ruckig profiles
  under the path's local speed limit when a limit binds; the faster one);
* **stop-and-go**: the path with a rest at every IR path point (KPO's waypoints, 1 cm).

against the **bound** (``knotlang.trajectory.bounds.path_bound``: the largest of the chord,
speed-envelope, per-joint and curvature-aware acceleration bounds -- each one a proof; it
ignores jerk on curves, so no timing reaches it on a bend whose tool jerk binds). The
tables print totals per move kind with ratios, then per-program medians. Motion times are
deterministic; the compute time per program is the median of ``--repeat`` runs.

    python benchmarks/bench_motion.py [--programs 20] [--seed 7] [--repeat 3]
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
import time
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

TARGET_RATIO = 1.10


def random_programs(n: int, seed: int) -> list:
    """``n`` programs of three KPO-like carries (``bench_compile.carries_table`` times them too)."""
    import random

    from test_backend_scara import kpo_carry

    rng = random.Random(seed)
    out = []
    for _ in range(n):
        cs = []
        for k in range(3):
            g = (rng.uniform(-0.15, 0.15), rng.uniform(-0.12, 0.12))
            c = (rng.uniform(-0.15, 0.15), rng.uniform(-0.12, 0.12))
            if math.dist(g, c) < 0.05:
                c = (c[0] + 0.06, c[1])
            a, b = rng.uniform(0, 2 * math.pi), rng.uniform(0, 2 * math.pi)
            d = (c[0] + 0.06 * math.cos(b), c[1] + 0.06 * math.sin(b))
            cs.append(kpo_carry(k, g, (math.cos(a), math.sin(a)), c, (math.cos(b), math.sin(b)), d))
        out.append(cs)
    return out


def kind_of(path) -> str:
    """A short name for the kind of move (the carry's middle piece is the curved table path)."""
    if path.kind == "carry":
        return "carry: table path" if "(2/3)" in path.label else "carry: lift/lower"
    return path.kind


def time_paths(paths, limits, cart, period, fk) -> list[dict]:
    """Uniform, ours, stop-and-go and the bound of each path."""
    from knotlang.trajectory.assemble import stop_and_go
    from knotlang.trajectory.bounds import path_bound
    from knotlang.trajectory.follow import follow

    rows = []
    for p in paths:
        uniform = follow(p.s, p.q, limits, cart, tool=p.tool, period=period, fk=fk, relax=False)
        ours = follow(p.s, p.q, limits, cart, tool=p.tool, period=period, fk=fk)
        b = path_bound(p.s, p.q, limits, p.tool, cart, fk)
        rows.append({"kind": kind_of(p), "uniform": uniform.duration, "ours": ours.duration,
                     "stop": stop_and_go(p, cart, limits, period, fk), "bound": b["bound"],
                     "which": max(("line", "arc", "joints", "curved"), key=lambda k: b[k]),
                     "binding": ours.binding})
    return rows


def scara_rows(programs) -> tuple[list[list[dict]], list[float]]:
    """Per program its timed paths, and the compute time of lowering it (figures off)."""
    import numpy as np

    from knotlang.backends.base import LowerOptions, get_backend
    from knotlang.backends.scara_motion import plan
    from knotlang.trajectory.assemble import JointPath

    backend = get_backend("scara")
    robot = backend.load_robot()
    limits = [j.limits for j in robot.joints]
    out, secs = [], []
    for cs in programs:
        t0 = time.perf_counter()
        backend.program_from_carries(cs, robot, {}, LowerOptions())
        secs.append(time.perf_counter() - t0)
        arm = backend.arm(robot, backend.place(robot, cs))
        travel_z = max(float(np.max(pc[:, 2])) for c in cs for pc in c.pieces)
        items, _, _ = plan(cs, robot, arm, "auto", travel_z)
        paths = [it for it in items if isinstance(it, JointPath)]
        out.append(time_paths(paths, limits, robot.cartesian, robot.sample_period,
                              lambda q, arm=arm: arm.fk(q)[:, :3]))
    return out, secs


def table(rows: list[dict], title: str) -> None:
    agg = defaultdict(lambda: defaultdict(float))
    count = defaultdict(int)
    for r in rows:
        for k in ("uniform", "ours", "stop", "bound"):
            agg[r["kind"]][k] += r[k]
        count[r["kind"]] += 1
    print(f"### {title}\n")
    print("| moves | n | bound (s) | ours (s) | ours / bound | uniform (s) | uniform / bound | "
          "stop-and-go (s) | stop-and-go / ours |")
    print("| --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: | ---: |")
    total = defaultdict(float)
    for kind in sorted(agg):
        a = agg[kind]
        for k, v in a.items():
            total[k] += v
        print(f"| {kind} | {count[kind]} | {a['bound']:.2f} | {a['ours']:.2f} | {a['ours'] / a['bound']:.3f} | "
              f"{a['uniform']:.2f} | {a['uniform'] / a['bound']:.3f} | {a['stop']:.2f} | "
              f"{a['stop'] / a['ours']:.2f} |")
    print(f"| **all** | {len(rows)} | {total['bound']:.2f} | {total['ours']:.2f} | "
          f"**{total['ours'] / total['bound']:.3f}** | {total['uniform']:.2f} | "
          f"{total['uniform'] / total['bound']:.3f} | {total['stop']:.2f} | {total['stop'] / total['ours']:.2f} |\n")
    which = defaultdict(int)
    for r in rows:
        if r["kind"] == "carry: table path":
            which[r["which"]] += 1
    if which:
        print("curved table paths: the bound is the " + ", ".join(f"{k} bound for {v}" for k, v in sorted(which.items()))
              + "; what binds our timing: " + ", ".join(
                  f"{k} {v}" for k, v in sorted(_binding_counts(rows).items())) + "\n")


def _binding_counts(rows):
    out = defaultdict(int)
    for r in rows:
        if r["kind"] == "carry: table path":
            out[r["binding"]] += 1
    return out


def hand_rows(repeat: int) -> tuple[list[dict], float]:
    from knotlang.backends.base import get_backend
    from knotlang.backends.compile import recipe_ir
    from knotlang.backends.kinematics.skills import HAND_KINDS, hand_limits, plan

    backend = get_backend("hand")
    robot = backend.load_robot()
    ir, _ = recipe_ir(ROOT / "recipes" / "overhand.knot")
    secs = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        backend.lower(ir, robot)
        secs.append(time.perf_counter() - t0)
    tasks, _ = backend.tasks_from_ir(ir, robot)
    hp = backend.planner(robot)
    p = plan(tasks, hp)
    from knotlang.trajectory.assemble import JointPath

    limits = [j.limits for j in robot.joints]
    rows = []
    for it in p.items:
        if not isinstance(it, JointPath):
            continue
        hand = it.kind in HAND_KINDS
        r = time_paths([it], limits, hand_limits(limits) if hand else hp.cart, robot.sample_period,
                       None if hand else (lambda q: q[:, :3]))[0]
        r["kind"] = "hand joints" if hand else ("arm: rope moving" if it.kind == "carry" else f"arm: {it.kind}")
        rows.append(r)
    return rows, statistics.median(secs)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--programs", type=int, default=20)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--repeat", type=int, default=3, help="runs per compute-time figure")
    a = ap.parse_args()
    print(f"## motion time against the proven lower bound (target: ours / bound <= {TARGET_RATIO})\n")
    progs = random_programs(a.programs, a.seed)
    rows, secs = scara_rows(progs)
    for _ in range(a.repeat - 1):
        secs = [min(x, y) for x, y in zip(secs, scara_rows(progs)[1])]
    table([r for prog in rows for r in prog], f"SCARA, {a.programs} random KPO-like programs of 3 carries "
          f"(seed {a.seed}); lowering takes {statistics.median(secs):.3f} s per program (median)")
    ratios = sorted(sum(r["ours"] for r in prog) / sum(r["bound"] for r in prog) for prog in rows)
    print(f"per program: ours / bound median {statistics.median(ratios):.3f}, best {ratios[0]:.3f}, "
          f"worst {ratios[-1]:.3f}; within 10 %: {sum(x <= TARGET_RATIO for x in ratios)} of {len(ratios)}\n")
    hrows, hsec = hand_rows(a.repeat)
    table(hrows, f"hand, recipes/overhand.knot (lowering {hsec:.3f} s, median of {a.repeat})")


if __name__ == "__main__":
    main()
