"""Reading an IR document for the dual-arm and hand backends: paths, points, moves, skills.

The IR (``knotlang.ir.schema``) gives each step its grasps (a carried point and
the points held still), the carried point's path on the table at the carry
height, and the rope's K-data. The backends need it as tool paths:

* :func:`carry` -- the carried point's three rest-to-rest pieces, as the IR's
  commands list them: lift at the grasp, the table path at the carry height
  (the IR's Bezier and line pieces, sampled finely), lower at the
  destination; with the jaw direction along them (across the rope at the
  grasp, then turning with the path by the SCARA's smooth blend);
* :func:`across` -- the jaw direction across the rope at a point of it;
* :func:`moves` -- the topology moves of the steps (for plan selection);
* :func:`skill` -- the Yamakawa skill a step is written with (``Step.skill``);
* :func:`free_end_distance` -- how far along the rope a point is from an end
  that is not fixed.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

#: sampling of the IR's table path (m)
SAMPLE = 0.002


def document(ir: Any):
    """The IR as a :class:`knotlang.ir.schema.Document` (a document or its plain data);
    anything else is refused (``B012``), never a traceback."""
    from ...ir.schema import FORMAT, Document, from_data
    from ..base import BAD_INPUT, refuse

    if isinstance(ir, Document):
        return ir
    if isinstance(ir, dict) and ir.get("format") == FORMAT:
        try:
            return from_data(ir)
        except (KeyError, TypeError, ValueError, IndexError) as exc:
            raise refuse(f"the IR document is incomplete: {type(exc).__name__} {exc}",
                         code=BAD_INPUT) from None
    raise refuse(f"this backend lowers knotlang IR documents (format {FORMAT!r}), not "
                 f"{type(ir).__name__}", code=BAD_INPUT)


def across(kd, component: str, s: float) -> float:
    """Jaw direction (rad) across the rope at arc length ``s``: the tangent turned by 90 deg."""
    from ...ir.kdata import point_at

    comp = next(c for c in kd.components if c.name == component)
    h = 0.002
    lo, hi = max(0.0, s - h), min(float(comp.length), s + h)
    d = point_at(kd, component, hi) - point_at(kd, component, lo)
    return math.atan2(float(d[1]), float(d[0])) + math.pi / 2


def carry(step) -> tuple[tuple[np.ndarray, ...], tuple[np.ndarray, ...]]:
    """Tool points (pieces, each N x 3) and jaw yaws of the carried point of a move step.

    :func:`joins` gives where along the table piece the IR's own pieces meet.
    """
    from ...ir.geometry import Path, Piece
    from ..scara_motion import blended_yaw, turn_of

    p = step.path
    grasp = np.asarray(p.grasp.point, dtype=float)
    z = float(p.height)
    dest = np.asarray(p.destination.point, dtype=float)
    path = Path(tuple(Piece(pc.kind, np.asarray(pc.control_points, dtype=float)) for pc in p.pieces))
    pts, _, _ = path.sample(SAMPLE)
    table = np.column_stack([pts, np.full(len(pts), z)])
    lift = np.vstack([grasp, [grasp[0], grasp[1], z]])
    lower = np.vstack([[dest[0], dest[1], z], [dest[0], dest[1], grasp[2]]])
    g = next(x for x in step.action.grasps if x.role == "carry")
    yaw0 = across(step.kdata_before, g.component, g.arc_length)
    yaws = blended_yaw(table, yaw0, turn_of(table))
    return (lift, table, lower), (np.full(2, yaw0), yaws, np.full(2, float(yaws[-1])))


def joins(step) -> tuple[tuple[float, ...], ...]:
    """Per carried piece, the fractions of its length where the IR's path points lie inside it
    (the joins of its Bezier and line pieces): where a stop-and-go robot would rest."""
    from ...ir.geometry import Piece

    lengths = [Piece(pc.kind, np.asarray(pc.control_points, dtype=float)).length() for pc in step.path.pieces]
    total = float(sum(lengths))
    inner = tuple(float(x) / total for x in np.cumsum(lengths)[:-1]) if total > 0 else ()
    return ((), inner, ())


def moves(doc) -> list:
    """The topology move of every move step, rebuilt from the IR's states (for plan selection);
    raises ``ValueError`` naming a step whose move is not one of its ``state_before``."""
    out = []
    for st in doc.steps:
        if st.kind != "move":
            continue
        found = step_move(doc, st)
        if found is None:
            raise ValueError(f"IR step {st.index}: no {st.move.op} of {st.state_before} gives "
                             f"{st.state_after}")
        out.append(found)
    return out


def step_move(doc, st) -> Any:
    """The one move of ``st.state_before`` with the step's operation, segments, side and end
    whose result is ``st.state_after`` (``None`` if there is none).

    The source state's moves are scanned in their order (``State.moves``), but only the family
    of the step's operation (crossing moves, CO_*, are listed apart from the others), and only
    those with its operation and segments are made into states: building every result is most
    of the work. The end matters: both ends passed under a lone rod give one state.
    """
    from ...topology.moves import all_moves
    from ...topology.state import Component

    comps = [Component(c.name, "rope" if c.kind == "rope" else "object") for c in doc.components]
    before = _state(st.state_before, st.labels_before, comps)
    after = _state(st.state_after, st.labels_after, comps)
    mv = st.move
    crossing = mv.op.startswith("CO")
    for raw in all_moves(before.word, before.movable, uncrossing=not crossing, arrange=not crossing,
                         crossing=crossing):
        if raw.op != mv.op or [before.segment_name(g) for g in raw.segments] != list(mv.segments):
            continue
        m = before.apply(raw)
        if m.result.word != after.word:
            continue
        if mv.end is not None and (m.end is None or not mv.end.endswith(m.end[1])):
            continue
        if mv.over is not None and m.over is not None and bool(m.over) != bool(mv.over):
            continue
        return m
    return None


def _state(text: str, labels: Sequence[str], comps) -> Any:
    from ...topology import State

    s = State.parse(text)
    if len(comps) == len(s.components):
        by = {c.name: c for c in comps}
        s = State(s.word, [by.get(c.name, c) for c in s.components],
                  dict(enumerate(labels, 1)) if labels else None)
    return s


def keyword(step) -> str:
    """The keyword the step is written with (its first word; the operation for a planned step)."""
    if step.source is not None and step.source.text.split():
        return step.source.text.split()[0]
    return step.move.op


def skill(step) -> str:
    """Yamakawa's skill the step is performed with, as the recipe language defines it."""
    from ...recipe.ast import skill_of

    return skill_of(keyword(step), step.move.op)


def free_end_distance(doc, component: str, s: float) -> float:
    """Arc length from ``s`` to the nearer end of ``component`` that is not fixed (inf if none)."""
    comp = next(c for c in doc.components if c.name == component)
    single = len(doc.components) == 1
    fixed = {f.point for f in doc.fixed}
    best = math.inf
    for end, d in (("E_l", s), ("E_r", float(comp.length) - s)):
        if f"{component}.{end}" in fixed or (single and end in fixed):
            continue
        best = min(best, d)
    return best


def clamped_hold(doc, step, cmd) -> bool:
    """Is a tightening ``hold`` on the terminal segment of a clamped or weighted end (no hand)?"""
    if cmd.op != "hold":
        return False
    seg = next((k for k in step.kdata_before.segments if k.name == cmd.segment), None)
    if seg is None:
        return False
    length = float(next(c.length for c in doc.components if c.name == seg.component))
    single = len(doc.components) == 1
    for f in doc.fixed:
        comp, _, end = f.point.rpartition(".")
        if f.how not in ("clamp", "weight") or (comp or (seg.component if single else "")) != seg.component:
            continue
        if (end == "E_l" and seg.start <= 1e-9) or (end == "E_r" and seg.end >= length - 1e-9):
            return True
    return False
