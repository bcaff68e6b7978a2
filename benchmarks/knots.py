#!/usr/bin/env python3
"""Benchmark knots for the planner (docs/planning.md), each read from a 3D rope shape.

* ``slipknot`` -- semantics.md §6's word ("a loop, then a bight of the tail pushed
  through it"), 5 crossings.
* ``bowknot`` -- the goal of the shipped recipe ``recipes/bowknot.knot`` (from the 3D
  model in ``tools/recipe_models.py``), 11 crossings like Wakamatsu's Fig. 13(a).
* rosettes -- decorative multi-petal knots. The rope is laid along the curve
  ``(R cos t + r cos((k+1) t), R sin t + r sin((k+1) t))``, ``t`` in
  ``[c, c + 2 pi)`` (``R = 1``, cut open at ``c = 0.3``, both ends in the middle):
  ``k`` round petals, each overlapping its neighbours. Its height decides the
  knot: ``laid`` -- the rope is laid down in order, each part on top of what is
  already there (height = t); ``woven`` -- over, under, over, ... along the rope,
  like a mat or a Chinese decorative knot; a weave ``"uuul"`` repeats over, over,
  over, under. The pattern decides the first visit of each crossing along the rope
  (the second is the other strand). A weave is realized in 3D: the curve is sampled, a vertex is put at
  every crossing point, its height is +1 (over) or -1 (under) and the heights in
  between are interpolated along the arc; the word is read back with
  :func:`knotlang.topology.projection.project` and checked against the weave.

  ``rosette-11-woven`` (k = 11, r = 0.7) is *the* 54-crossing decorative benchmark
  knot (the size of the seed's ume-knot); ``rosette-9-laid`` (k = 9, r = 0.8, 45
  crossings) is the benchmark whose uncrossing graph has >= 100,000 states;
  ``rosette-18-uuuul`` (k = 18, r = 0.35) is a second 54-crossing knot with a
  large uncrossing graph (~150,000 states); ``rosette-11-uuull`` (k = 11, r = 0.7)
  a third, whose 43,684-state graph is still small enough for a minimal plan with
  AO_III within 10 s.

    python benchmarks/knots.py            # name, crossings, word of every knot
"""

from __future__ import annotations

import math
import re
import sys
from functools import lru_cache
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from knotlang.topology import State  # noqa: E402

SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
SAMPLES_PER_PETAL = 80


def slipknot() -> State:
    return State.parse(SLIPKNOT)


def bowknot() -> State:
    """The shipped bowknot recipe's goal word."""
    text = (ROOT / "recipes" / "bowknot.knot").read_text(encoding="utf-8")
    m = re.search(r"^\s*goal\s+(E_l.*?E_r)\s*$", text, re.M)
    if m is None:
        raise RuntimeError("recipes/bowknot.knot has no goal word")
    return State.parse(m.group(1))


def rosette_curve(petals: int, r: float, *, radius: float = 1.0, cut: float = 0.3,
                  samples: int | None = None) -> list[tuple[float, float]]:
    """The table path of a rosette rope, open at ``t = cut``."""
    n = samples or SAMPLES_PER_PETAL * petals
    out = []
    for i in range(n):
        t = cut + 2 * math.pi * i / n
        out.append((radius * math.cos(t) + r * math.cos((petals + 1) * t),
                    radius * math.sin(t) + r * math.sin((petals + 1) * t)))
    return out


def weave_pattern(name: str):
    """Visit index along the rope -> over? ``woven`` alternates; a string of u/l repeats."""
    if name == "woven":
        name = "ul"
    if not name or set(name) - {"u", "l"}:
        raise ValueError(f"a weave is 'laid', 'woven' or a pattern of u and l, not {name!r}")
    return lambda i: name[i % len(name)] == "u"


def weave_levels(n: int, crossings: list[int], upper) -> list[bool]:
    """Over/under of each visit: the pattern decides a crossing's first visit and
    the second is the other strand (an open rope need not admit the pattern at
    both visits: Gauss's parity holds for closed curves only)."""
    first: dict[int, bool] = {}
    out = []
    for i, c in enumerate(crossings):
        if c in first:
            out.append(not first[c])
        else:
            first[c] = upper(i)
            out.append(first[c])
    return out


def woven_shape(path: list[tuple[float, float]], upper) -> list[tuple[float, float, float]]:
    """A 3D polyline over ``path`` whose i-th crossing visit is over iff ``upper(i)``."""
    from knotlang.topology.projection import project_shape

    flat = [(x, y, i * 1e-3) for i, (x, y) in enumerate(path)]  # any heights: find the crossings
    shape = project_shape([flat])
    visits = sorted(shape.visits[0], key=lambda v: (v.edge, v.t))
    levels = weave_levels(len(visits), [v.crossing for v in visits], upper)
    points: list[tuple[float, float, float | None]] = []
    k = 0
    for e in range(len(path) - 1):
        points.append((*path[e], None))
        while k < len(visits) and visits[k].edge == e:
            t = visits[k].t
            (x0, y0), (x1, y1) = path[e], path[e + 1]
            points.append((x0 + t * (x1 - x0), y0 + t * (y1 - y0), 1.0 if levels[k] else -1.0))
            k += 1
    points.append((*path[-1], None))
    # interpolate the free heights along the arc between the fixed ones
    fixed = [i for i, p in enumerate(points) if p[2] is not None]
    out = []
    arc = [0.0]
    for a, b in zip(points, points[1:]):
        arc.append(arc[-1] + math.hypot(b[0] - a[0], b[1] - a[1]))
    j = 0
    for i, (x, y, z) in enumerate(points):
        if z is None:
            while j + 1 < len(fixed) and fixed[j + 1] < i:
                j += 1
            lo = fixed[j] if fixed and fixed[j] < i else None
            hi = next((f for f in fixed[j:] if f > i), None)
            if lo is None and hi is None:
                z = 0.0
            elif lo is None:
                z = points[hi][2]
            elif hi is None:
                z = points[lo][2]
            else:
                w = (arc[i] - arc[lo]) / (arc[hi] - arc[lo])
                z = points[lo][2] + w * (points[hi][2] - points[lo][2])
        out.append((x, y, z))
    return out


@lru_cache(maxsize=None)
def rosette(petals: int, r: float, weave: str = "woven") -> State:
    """A rosette rope read from its 3D shape (see the module docstring)."""
    from knotlang.topology.projection import project

    path = rosette_curve(petals, r)
    if weave == "laid":
        n = len(path)
        return project([[(x, y, i / n) for i, (x, y) in enumerate(path)]])
    upper = weave_pattern(weave)
    state = project([woven_shape(path, upper)])
    word = state.word[0]
    if [bool(code & 2) for code in word] != weave_levels(len(word), [c >> 2 for c in word], upper):
        raise RuntimeError(f"the {weave} rosette's heights did not give the weave")
    return state


KNOTS = {
    "slipknot": (slipknot, "semantics.md §6 slipknot"),
    "bowknot": (bowknot, "recipes/bowknot.knot goal (11 crossings)"),
    "rosette-11-woven": (lambda: rosette(11, 0.7, "woven"),
                         "11-petal rosette, woven over-under: the 54-crossing decorative knot"),
    "rosette-9-laid": (lambda: rosette(9, 0.8, "laid"),
                       "9-petal rosette laid in order: uncrossing graph >= 100,000 states"),
    "rosette-18-uuuul": (lambda: rosette(18, 0.35, "uuuul"),
                         "18-petal rosette, weave over x4 / under: 54 crossings, large graph"),
    "rosette-11-uuull": (lambda: rosette(11, 0.7, "uuull"),
                         "11-petal rosette, weave over x3 / under x2: 54 crossings, mid-size graph"),
}


def knot(name: str) -> State:
    return KNOTS[name][0]()


def main() -> int:
    for name, (make, what) in KNOTS.items():
        s = make()
        print(f"{name}: {s.n_crossings} crossings -- {what}\n  {s}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
