#!/usr/bin/env python3
"""Synthetic knot-tying demonstrations for ``knotc learn`` (and its tests).

A *follow-the-leader* motion: a straight rope lies on the table; its end ``E_r``
is dragged along a path and the rest of the rope follows the end's path, as a
rope pulled through a tube would. The path is the drawn knot itself
(``knotlang.draw``: table coordinates of the goal state), approached along a
straight lead-in, with the height lifted by one rope diameter wherever the path
passes over a strand it has already laid (and on the table where it passes
under). Frame by frame the rope slides along the path; its last frame lies
exactly in the knot. Every point gets Gaussian noise, as a tracker's would.

The crossing states along the way are the goal word's prefixes: each new
crossing is the end laid across a strand (KPO's Cross move, CO_IV), the first
one closes a loop. ``demo(...)`` also returns the noise-free state of every
frame, the ground truth the tests compare the learner with.

    python tools/make_demo.py overhand -o demo.csv --noise 0.001
    python tools/make_demo.py recipes/slipknot.knot -o demo.npz --frames 300
    python tools/make_demo.py "E_l - C1u- - C2l- - C1l- - C2u- - E_r" -o demo.json
"""

from __future__ import annotations

import argparse
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
if str(ROOT) not in sys.path:  # run from a checkout without installing
    sys.path.insert(0, str(ROOT))

from knotlang import State  # noqa: E402
from knotlang.topology.projection import project  # noqa: E402


@dataclass
class Demonstration:
    frames: list[np.ndarray]  # noisy, as written
    clean: list[np.ndarray]  # the same frames without noise
    states: list[State]  # noise-free state of every frame
    goal: State
    length: float
    diameter: float

    def distinct_states(self) -> list[State]:
        out: list[State] = []
        for s in self.states:
            if not out or out[-1] != s:
                out.append(s)
        return out


def goal_of(knot: str) -> State:
    """The goal state of a recipe (a path, or a name under recipes/) or a state word."""
    path = Path(knot)
    if not path.exists() and (ROOT / "recipes" / f"{knot}.knot").exists():
        path = ROOT / "recipes" / f"{knot}.knot"
    if path.exists():
        from knotlang.recipe import check_text

        rep = check_text(path.read_text(encoding="utf-8"), str(path), claims=False)
        if not rep.ok or not rep.recipes or rep.recipes[0].final is None:
            raise SystemExit(f"make_demo: {path} does not check; fix it first")
        return rep.recipes[0].final
    return State.parse(knot)


def heights(arc: np.ndarray, visits: list[tuple[float, bool]], diameter: float) -> np.ndarray:
    """Centreline height along the rope: on the table (d/2), lifted by one diameter
    around every upper crossing point (a raised-cosine bump narrower than the gap
    to the neighbouring crossings)."""
    z = np.full(len(arc), diameter / 2)
    pos = sorted(s for s, _ in visits)
    gaps = np.diff(pos) if len(pos) > 1 else np.array([arc[-1]])
    w = min(3 * diameter, 0.45 * float(gaps.min()))
    for s, upper in visits:
        if upper:
            x = np.abs(arc - s) / w
            z = np.maximum(z, diameter / 2 + diameter * np.where(x < 1, 0.5 * (1 + np.cos(np.pi * x)), 0.0))
    return z


def knot_curve(goal: State, length: float, diameter: float) -> np.ndarray:
    """A 3D rope shape (N, 3) lying in ``goal``: the drawing, lifted at upper crossings."""
    from knotlang.draw import layout

    comp = layout(goal, length=length).components[0]
    xy = comp.points
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(xy, axis=0), axis=1))])
    z = heights(arc, [(arc[v.index], v.upper) for v in comp.visits], diameter)
    curve = np.column_stack([xy, z])
    if project([curve]) != goal:  # the drawing guarantees it; say so loudly if not
        raise RuntimeError(f"the lifted drawing does not project to {goal}")
    return curve


def _resample(trace: np.ndarray, arc: np.ndarray, s0: float, s1: float, n: int) -> np.ndarray:
    s = np.linspace(s0, s1, n)
    return np.column_stack([np.interp(s, arc, trace[:, c]) for c in range(3)])


def lead_in(curve: np.ndarray, length: float, goal: State) -> np.ndarray:
    """The straight rope the motion starts from, ending at the knot's ``E_l``.

    It points away from the drawing (along the tail at ``E_l``), turned a little
    where it would cross the knot."""
    start = curve[0]
    back = curve[0, :2] - curve[min(5, len(curve) - 1), :2]
    back /= np.linalg.norm(back)
    for turn in (0, 15, -15, 30, -30, 45, -45, 60, -60, 75, -75, 90, -90):
        a = math.radians(turn)
        d = np.array([back[0] * math.cos(a) - back[1] * math.sin(a), back[0] * math.sin(a) + back[1] * math.cos(a)])
        line = np.array([[start[0] + t * d[0], start[1] + t * d[1], start[2]]
                         for t in np.linspace(length, 0.0, 60)])
        if project([np.vstack([line[:-1], curve])]) == goal:
            return line
    raise RuntimeError("no straight lead-in avoids the knot")


def follow_the_leader(curve: np.ndarray, lead: np.ndarray, frames: int, points: int,
                      still: int = 0) -> list[np.ndarray]:
    """Frames of a rope of the curve's length whose end runs along lead-in + curve.

    Frame ``k`` covers the trace's arc-length window ``[a_k, a_k + L]``, the head
    ``a_k`` advancing evenly; ``still`` frames are added at both ends (the rope at
    rest before and after the motion), as a camera that runs a little longer."""
    trace = np.vstack([lead[:-1], curve])
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(trace, axis=0), axis=1))])
    lead_len = float(np.linalg.norm(np.diff(lead, axis=0), axis=1).sum())
    L = arc[-1] - lead_len
    heads = np.concatenate([np.zeros(still), np.linspace(0.0, L, frames), np.full(still, L)])
    return [_resample(trace, arc, a + lead_len - L, a + lead_len, points) for a in heads]


def demo(knot: str | State, *, frames: int = 240, points: int = 160, noise: float = 0.001,
         length: float = 0.8, diameter: float = 0.006, still: int = 6, seed: int = 0) -> Demonstration:
    """A noisy follow-the-leader demonstration tying ``knot`` (see the module docstring)."""
    goal = knot if isinstance(knot, State) else goal_of(knot)
    curve = knot_curve(goal, length, diameter)
    clean = follow_the_leader(curve, lead_in(curve, length, goal), frames, points, still)
    rng = np.random.default_rng(seed)
    noisy = [f + rng.normal(0.0, noise, f.shape) for f in clean] if noise > 0 else [f.copy() for f in clean]
    return Demonstration(noisy, clean, [project([f]) for f in clean], goal, length, diameter)


def stop_motion(recipe: str, *, backend: str | None = None, hold: int = 8, noise: float = 0.001,
                seed: int = 0) -> Demonstration:
    """A demonstration made of the compiled IR's own rope shapes: the K-data before the
    first step and after every move, each held for ``hold`` frames, as a camera that
    only sees the rope at rest between the robot's moves (the moves themselves are the
    skipped frames). The geometry is the kinematic rope model's, so the parameters a
    learner measures on it are ones the IR can realize; ``backend`` realizes the steps
    as that robot does them (``--for``). One-rope recipes only."""
    from knotlang.backends.base import get_backend
    from knotlang.backends.compile import recipe_ir

    path = Path(recipe)
    if not path.exists():
        path = ROOT / "recipes" / f"{recipe}.knot"
    doc, _ = recipe_ir(path, backend=get_backend(backend) if backend else None)
    if len(doc.components) != 1 or doc.components[0].kind != "rope":
        raise ValueError("stop-motion demonstrations are made for one-rope recipes")
    shapes = [doc.initial.kdata] + [st.kdata_after for st in doc.steps if st.kind == "move"]
    n = max(len(k.components[0].points) for k in shapes)

    def even(k) -> np.ndarray:  # K-data put extra points at crossings: the same n points everywhere
        P = np.asarray(k.components[0].points, dtype=float)
        arc = np.asarray(k.components[0].s, dtype=float)
        t = np.linspace(0.0, arc[-1], n)
        return np.column_stack([np.interp(t, arc, P[:, i]) for i in range(3)])

    clean = [even(k) for k in shapes for _ in range(hold)]
    rng = np.random.default_rng(seed)
    noisy = [f + rng.normal(0.0, noise, f.shape) for f in clean] if noise > 0 else [f.copy() for f in clean]
    goal = State.parse(doc.final.state)
    return Demonstration(noisy, clean, [project([f]) for f in clean], goal, doc.components[0].length,
                         doc.components[0].diameter)


def main(argv: list[str] | None = None) -> int:
    from knotlang.cli.common import write_atomic
    from knotlang.learn.formats import FORMATS, write_demo

    p = argparse.ArgumentParser(prog="make_demo.py", description=__doc__.split("\n\n")[0])
    p.add_argument("knot", help="a recipe file, a recipe name under recipes/ (overhand), or a state word")
    p.add_argument("-o", "--output", required=True, help="demonstration file to write ('-' for stdout)")
    p.add_argument("--format", choices=FORMATS, help="default: from the output's extension, else csv")
    p.add_argument("--frames", type=int, default=240, help="frames of motion (default 240)")
    p.add_argument("--points", type=int, default=160, help="tracked points per frame (default 160)")
    p.add_argument("--noise", type=float, default=0.001, help="Gaussian noise per coordinate, metres (0.001)")
    p.add_argument("--length", type=float, default=0.8, help="rope length, metres (0.8)")
    p.add_argument("--diameter", type=float, default=0.006, help="rope diameter, metres (0.006)")
    p.add_argument("--seed", type=int, default=0, help="noise seed (0)")
    p.add_argument("--states", action="store_true", help="print the noise-free state sequence to stderr")
    p.add_argument("--from-ir", action="store_true",
                   help="a stop-motion demonstration from the recipe's compiled IR (its rope at rest "
                        "after every move) instead of a follow-the-leader motion")
    p.add_argument("--for", dest="for_backend", metavar="NAME",
                   help="with --from-ir: the IR realized as backend NAME does it (from above for scara)")
    p.add_argument("--hold", type=int, default=8, help="with --from-ir: frames per rest (8)")
    args = p.parse_args(argv)
    fmt = args.format or (Path(args.output).suffix.lstrip(".").lower() if args.output != "-" else "csv")
    if fmt not in FORMATS:
        fmt = "csv"
    if args.from_ir:
        d = stop_motion(args.knot, backend=args.for_backend, hold=args.hold, noise=args.noise, seed=args.seed)
    else:
        d = demo(args.knot, frames=args.frames, points=args.points, noise=args.noise, length=args.length,
                 diameter=args.diameter, seed=args.seed)
    write_atomic(args.output, write_demo(d.frames, fmt, d.diameter))
    if args.states:
        for s in d.distinct_states():
            print(s, file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
