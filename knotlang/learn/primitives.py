"""Name the moves that explain a change and read their parameters from the frames.

Between two held states the explanation (:mod:`.explain`) gives the shortest
state paths. Several moves may lead from one state to the next (an end laid
across a strand or a loop twisted in, the left or the right end): the frames
decide, by these criteria in order:

1. **Crossings stay where they are.** Each choice says which crossing of the
   state before is which crossing after; the right one keeps the crossings that
   persist at the points where they were seen before (sum of distances, before
   frame to after frame). This also decides between shortest paths.
2. **A kink is a loop.** Making or removing a kink is loop production (CO_I /
   UO_I) even when an end did it (CO_IV / UO_IV across its own terminal segment
   gives the same state): the skill a recipe names for a loop.
3. **The end that moved.** Between an end move of ``E_l`` and one of ``E_r``,
   the end whose terminal segment changed shape most (its points' distance to
   the other frame's rope) is the one carried.

Then the object-level parameters of KPO §4.2 are measured on the frames where
the new state is confirmed (the median over them): for an end laid across a
segment (the Cross move, CO_IV) the *terminal*, the crossed *segment*, the
*position* on it (0 at its start, 1 at its end, by arc length), the *direction*
(over / under), the *argument* (angle between the crossed segment's direction
and the end's direction of travel, 0-180 deg) and the *length* (new terminal
segment / rope); for a loop its position and size; for a bight (CO_II) the
position on the crossed segment.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterator, Sequence

from ..recipe.emit import step_text
from ..topology import Move, State
from .explain import Explanation, moves_of
from .observe import Observation

SKILLS = {"CO_I": "loop production", "CO_IV": "rope moving", "CO_II": "rope moving",
          "UO_I": "rope pulling", "UO_II": "rope pulling", "UO_IV": "rope pulling",
          "AO_III": "rope permutation"}
OP_RANK = {"CO_I": 0, "UO_I": 0, "CO_IV": 1, "UO_IV": 1, "CO_II": 2, "UO_II": 2, "AO_III": 3}
#: most move combinations compared for one explanation
MAX_CHOICES = 256
#: positions are kept off the very ends of a segment (a cross point on a crossing is no place)
EDGE = 0.01


@dataclass
class LearnedStep:
    """One step of the learned recipe."""

    move: Move
    text: str  # the recipe line, parameters included
    params: dict = field(default_factory=dict)  # KPO's object-level parameters, as measured
    before: int = 0  # frame index of the state before (last frame it was held)
    after: int = 0  # first frame of the state after
    part: tuple[int, int] = (1, 1)  # move k of n explaining one change of state

    @property
    def skill(self) -> str:
        return SKILLS[self.move.op]


class Labels:
    """Fresh crossing labels A, B, ..., Z, AA, AB, ... never used before in the recipe."""

    def __init__(self, taken: Sequence[str] = ()):
        self.taken = set(taken)
        self.n = 0

    def _name(self, n: int) -> str:
        s = ""
        n += 1
        while n:
            n, r = divmod(n - 1, 26)
            s = chr(65 + r) + s
        return s

    def fresh(self, k: int) -> list[str]:
        out = []
        while len(out) < k:
            lab = self._name(self.n)
            self.n += 1
            if lab not in self.taken:
                self.taken.add(lab)
                out.append(lab)
        return out

    def peek(self, k: int) -> list[str]:
        """The next ``k`` labels, without taking them."""
        saved, n = set(self.taken), self.n
        out = self.fresh(k)
        self.taken, self.n = saved, n
        return out


def step_choices(state: State, target: State, labels: Labels) -> list[Move]:
    """The distinct moves a recipe can write from ``state`` to ``target``: one per step
    text (the checker takes the first move matching a step and its ``expect``)."""
    out: dict[str, Move] = {}
    for m in moves_of(state):
        if m.result != target:
            continue
        created = len(m.raw.crossings) if m.op.startswith("CO") else 0
        mv = state.apply(m.raw, labels.peek(created))
        out.setdefault(step_text(mv), mv)
    return list(out.values())


def choose(expl: Explanation, start: State, labels: Labels, before: Observation,
           after: Sequence[Observation], diameter: float) -> list[Move]:
    """The labelled moves that explain ``expl`` best, by the criteria of the module doc."""
    best_key, best = None, None
    tried = 0
    for index, path in enumerate(expl.paths):
        for moves in _combinations(start, path, labels):
            tried += 1
            final = moves[-1].result if moves else start
            key = (round(_displacement(start, final, before, after[0]), 9),
                   sum(OP_RANK[m.op] for m in moves),
                   -round(sum(_end_motion(m, start, final, before, after[0]) for m in moves), 9),
                   index, tried)
            if best_key is None or key < best_key:
                best_key, best = key, moves
            if tried >= MAX_CHOICES:
                break
        if tried >= MAX_CHOICES:
            break
    assert best is not None, "an explanation always has a path"
    # take the labels for real, in step order
    out, state = [], start
    for m in best:
        created = len(m.raw.crossings) if m.op.startswith("CO") else 0
        mv = state.apply(m.raw, labels.fresh(created))
        out.append(mv)
        state = mv.result
    return out


def _combinations(start: State, path: Sequence[State], labels: Labels) -> Iterator[list[Move]]:
    """Every sequence of step choices along one state path (labels tentative)."""
    def walk(state: State, k: int, taken: list[str]) -> Iterator[list[Move]]:
        if k == len(path):
            yield []
            return
        probe = Labels(sorted(labels.taken | set(taken)))
        probe.n = labels.n
        for m in step_choices(state, path[k], probe):
            for rest in walk(m.result, k + 1, taken + list(m.crossings if m.op.startswith("CO") else ())):
                yield [m] + rest

    yield from walk(start, 0, [])


def _displacement(start: State, end: State, before: Observation, after: Observation) -> float:
    """Sum of distances between where each persisting crossing was and where it is."""
    total = 0.0
    for lab in start.labels:
        if lab in end.labels:
            p = before.crossing_point(start.number(lab))
            q = after.crossing_point(end.number(lab))
            total += math.hypot(*(p - q))
    return total


def _deviation(points, other) -> "object":
    """Distance of each point to the polyline ``other`` (x, y, z)."""
    import numpy as np

    a, b = other[:-1], other[1:]
    ab = b - a
    den = np.maximum((ab * ab).sum(axis=1), 1e-300)
    ap = points[:, None, :] - a[None, :, :]
    t = np.clip((ap * ab[None]).sum(axis=2) / den[None], 0.0, 1.0)
    near = a[None] + t[..., None] * ab[None]
    return np.sqrt(((points[:, None, :] - near) ** 2).sum(axis=2)).min(axis=1)


def _end_motion(m: Move, start: State, final: State, before: Observation, after: Observation) -> float:
    """How much the terminal segment an end move carries changed shape (0 for others):
    the median distance of its points to the rope in the other frame."""
    import numpy as np

    if m.op not in ("CO_IV", "UO_IV") or len(m.source.word) != 1:
        return 0.0
    end, lab = m.end[1], m.crossings[0]
    if m.op == "CO_IV":  # the new terminal segment, after the move
        if lab not in final.labels:
            return 0.0
        obs, other, s = after, before, after.visit(final.number(lab), bool(m.raw.over)).s
    else:  # the terminal segment that was pulled out, before the move
        if lab not in start.labels:
            return 0.0
        obs, other, s = before, after, before.visit(start.number(lab), _end_upper(m.source, end)).s
    pick = obs.arc >= s if end == "E_r" else obs.arc <= s
    pts = obs.points[pick]
    return float(np.median(_deviation(pts, other.points))) if len(pts) else 0.0


def _end_upper(state: State, end: str) -> bool:
    code = state.word[0][0] if end == "E_l" else state.word[0][-1]
    return bool(code & 2)


# --------------------------------------------------------------------------
# object-level parameters
# --------------------------------------------------------------------------

def _median(values: list[float]) -> float | None:
    vals = sorted(v for v in values if v is not None and math.isfinite(v))
    if not vals:
        return None
    n = len(vals)
    return vals[n // 2] if n % 2 else 0.5 * (vals[n // 2 - 1] + vals[n // 2])


class _Geometry:
    """Arc-length positions of labelled crossings in one confirming frame."""

    def __init__(self, obs: Observation, final: State):
        self.obs, self.final = obs, final

    def s(self, label: str, upper: bool) -> float | None:
        try:
            return self.obs.visit(self.final.number(label), upper).s
        except KeyError:
            return None

    def bounds(self, state: State, g: int) -> tuple[float | None, float | None]:
        """Where segment ``S<g>`` of ``state`` (one rope) begins and ends in this frame."""
        comp = state.word[0]
        a = 0.0 if g == 0 else self.s(state.label(comp[g - 1] >> 2), bool(comp[g - 1] & 2))
        b = self.obs.length if g == len(comp) else self.s(state.label(comp[g] >> 2), bool(comp[g] & 2))
        return a, b


def _fraction(x: float | None, a: float | None, b: float | None) -> float | None:
    if x is None or a is None or b is None or not b > a:
        return None
    return min(1.0 - EDGE, max(EDGE, (x - a) / (b - a)))


def measure(move: Move, final: State, frames: Sequence[Observation], diameter: float,
            before: Observation | None = None) -> dict:
    """KPO's object-level parameters of ``move`` from the frames showing ``final``
    (the state at the end of the explanation the move belongs to). ``before``: a frame
    showing ``move.source``; a Cross move's position is then read on the crossed segment as
    it lay there (as the compiler reads `at`): carrying an end may draw rope through the
    crossing that bounds it."""
    if len(move.source.word) != 1:
        return {}
    was = _Geometry(before, move.source) if before is not None else None
    per_frame = [_measure_one(move, _Geometry(o, final), diameter, was) for o in frames]
    keys = per_frame[0].keys() if per_frame else ()
    out: dict = {}
    for k in keys:
        vals = [p[k] for p in per_frame]
        if isinstance(vals[0], (int, float)) or vals[0] is None:
            m = _median(vals)
            if m is not None:
                out[k] = m
        else:
            out[k] = vals[0]
    return out


#: the chords that measure a crossing's argument reach this many rope diameters either side of it:
#: a wider window bends with the rope (on the shipped recipes' demonstrations with 0.5 mm of noise the
#: error is at most 6 deg at 1 diameter, 10 at 2, 16 at 3)
ANGLE_SPAN = 1.0


def _measure_one(move: Move, geo: _Geometry, d: float, was: _Geometry | None = None) -> dict:
    import numpy as np

    src, raw = move.source, move.raw
    seg_name = src.segment_name
    if move.op == "CO_IV":
        end = move.end[1]
        lab = move.crossings[0]
        over = bool(raw.over)
        g = raw.segments[0]
        s_end, s_x = geo.s(lab, over), geo.s(lab, not over)
        a, b = (was or geo).bounds(src, g)
        if a is None or b is None:
            a, b = geo.bounds(src, g)
        out: dict = {"terminal": end, "segment": seg_name(g), "direction": "over" if over else "under",
                     "position": _fraction(s_x, a, b), "argument": None, "length": None}
        if s_end is not None and s_x is not None:
            v = geo.obs.direction(s_x, ANGLE_SPAN * d)
            # the end's direction of travel past the crossing (the IR's argument: the path's heading
            # at the cross point, along which the rope is laid beyond it)
            ahead = 1 if end == "E_r" else -1
            u = geo.obs.direction(s_end, ANGLE_SPAN * d, ahead) * float(ahead)
            out["argument"] = math.degrees(math.acos(float(np.clip(v @ u, -1.0, 1.0))))
            L = geo.obs.length
            out["length"] = (L - s_end) / L if end == "E_r" else s_end / L
        return out
    if move.op == "CO_I":
        lab = move.crossings[0]
        s1, s2 = geo.s(lab, True), geo.s(lab, False)
        a, b = geo.bounds(src, raw.segments[0])
        if s1 is None or s2 is None:
            return {"segment": seg_name(raw.segments[0]), "position": None, "size": None}
        lo, hi = sorted((s1, s2))
        return {"segment": seg_name(raw.segments[0]), "position": _fraction(0.5 * (lo + hi), a, b),
                "size": (hi - lo) / geo.obs.length}
    if move.op == "CO_II":
        ga, gb = raw.segments
        out = {"segment": seg_name(gb), "direction": "over", "position": None}
        if ga != gb:
            xs = [geo.s(lab, False) for lab in move.crossings]
            a, b = geo.bounds(src, gb)
            if None not in xs:
                out["position"] = _fraction(0.5 * (xs[0] + xs[1]), a, b)
        return out
    return {}


def _num(x: float, digits: int) -> str:
    text = f"{x:.{digits}f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text == "-0" else text


def with_parameters(move: Move, params: dict) -> str:
    """The step line for ``move`` with its measured parameters (``at``, ``size``,
    ``angle``, ``length``) placed before ``as``."""
    base = step_text(move)
    opts = []
    if params.get("position") is not None and move.op in ("CO_I", "CO_IV", "CO_II"):
        opts.append(f"at {_num(params['position'], 2)}")
    if move.op == "CO_I" and params.get("size") is not None:
        opts.append(f"size {_num(min(0.99, max(0.001, params['size'])), 3)}")
    if move.op == "CO_IV":
        if params.get("argument") is not None:
            opts.append(f"angle {_num(params['argument'], 0)} deg")
        if params.get("length") is not None:
            opts.append(f"length {_num(max(0.001, params['length']), 3)}")
    if not opts:
        return base
    head, sep, tail = base.rpartition(" as ")
    if not sep:
        return f"{base} {' '.join(opts)}"
    return f"{head} {' '.join(opts)} as {tail}"


def learned_steps(expl: Explanation, start: State, labels: Labels, before: Observation,
                  after: Sequence[Observation], diameter: float, frames: tuple[int, int]) -> list[LearnedStep]:
    """The recipe steps explaining one change of held state."""
    moves = choose(expl, start, labels, before, after, diameter)
    final = moves[-1].result if moves else start
    out = []
    for k, m in enumerate(moves):
        params = measure(m, final, after, diameter, before if k == 0 else None)
        out.append(LearnedStep(m, with_parameters(m, params), params, frames[0], frames[1], (k + 1, len(moves))))
    return out


__all__ = ["LearnedStep", "Labels", "OP_RANK", "SKILLS", "choose", "learned_steps", "measure", "step_choices",
           "with_parameters"]
