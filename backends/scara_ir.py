"""Read an IR document (``knotlang.ir.schema``) as SCARA carries: one gripper, weights for the rest.

For every ``move`` step: the carry grasp (the IR's ``carry`` grasp point and
jaw direction ``path.grasp.theta``), the rest-to-rest pieces the IR's commands
describe -- lift at the grasp point to ``path.height``, the planar path
(``path.pieces``: G2 Bezier pieces, then the line to the destination), lower
at the destination to the grasp height -- and the IR's ``hold`` grasps, which
one gripper cannot also hold: each becomes a weight laid on that rope point
for the step (Wakamatsu §6). For the ``tighten`` step: one ``pull`` is done by
the gripper (a segment inside the knot first, as Wakamatsu pulled the
slipknot's bow), the other pulls and the unclamped holds get weights.

Before any geometry, the plan is realized for one hand with
:mod:`.scara_plan` (``knotlang.plan.select``); then each IR step is checked
against the SCARA: a carry grasp the IR makes from the rear (the carried
part passes *under* rope lying on the table) is refused with the front action
plan selection found for that step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..diagnostics import Diagnostic
from .base import BAD_INPUT, REFUSED, BackendRefusal
from .robot import RobotModel
from .scara_motion import Carry, blended_yaw, turn_of

#: sampling of the IR's planar pieces (m)
DS = 0.001


def _document(ir: Any):
    """The IR as ``knotlang.ir.schema.Document`` (a plain mapping is converted)."""
    from ..ir import schema as S

    if isinstance(ir, S.Document):
        return ir
    if isinstance(ir, dict) and ir.get("format") == S.FORMAT:
        from ..ir.validate import validate

        diags = validate(ir, deep=False)  # the checks knotc ir check makes, shared
        if diags:
            raise BackendRefusal(diags)
        return S.from_data(ir)
    raise BackendRefusal([Diagnostic(BAD_INPUT, "the SCARA backend lowers knotlang IR documents "
                                     f"(format {S.FORMAT!r}); got {type(ir).__name__}")])


def _where(step) -> tuple[int, int]:
    return (step.source.line, step.source.column) if step.source is not None else (1, 1)


def _refuse(step, message: str, code: str = REFUSED, hint: str | None = None) -> BackendRefusal:
    line, col = _where(step)
    return BackendRefusal([Diagnostic(code, f"step {step.index}: {message}", line, col, hint=hint)])


# --------------------------------------------------------------------------
# the plan, for plan selection
# --------------------------------------------------------------------------

def _topology_move(doc, step):
    """The ``knotlang.topology`` move of an IR step, or a refusal (the IR is inconsistent)."""
    from .kinematics.ir_paths import step_move

    m = step_move(doc, step)
    if m is None:
        raise _refuse(step, f"the IR's move ({step.move.text}) is not a move of its state_before", BAD_INPUT)
    return m


def _capability(doc):
    from ..plan.capability import Capability

    fixed = {f.point: f.how for f in doc.fixed if f.point.rsplit(".", 1)[-1] in ("E_l", "E_r")}
    data: dict = {"preset": "scara"}
    if fixed:
        data["fixed_ends"] = fixed
    return Capability.from_dict(data)


def _describe(step) -> str:
    """A realized step's action in words: what the gripper takes, from where, how it moves."""
    parts = []
    for g, side in zip(step.action.grasps, step.sides):
        if side == "fixed":
            parts.append(f"{g.segment} held by its fixed end")
        else:
            what = "held" if g.held else f"moved {'+'.join(g.motion)}"
            parts.append(f"grasp {g.segment} ({g.role}) from the {side}, {what}")
    return "; ".join(parts)


# --------------------------------------------------------------------------
# geometry
# --------------------------------------------------------------------------

def _table_path(path) -> tuple[np.ndarray, tuple[int, ...], tuple[int, ...]]:
    """The planar path sampled by arc length (M x 2), the samples nearest the IR's waypoints
    (KPO's moveRope points, every centimetre) and the samples where its pieces meet."""
    from ..ir.geometry import Path, Piece

    pieces = tuple(Piece(p.kind, np.asarray(p.control_points, dtype=float)) for p in path.pieces)
    pts = []
    joins = [0]
    for k, pc in enumerate(pieces):
        sub, _, _ = Path((pc,)).sample(DS)
        pts.append(sub if k == 0 else sub[1:])
        joins.append(joins[-1] + len(sub) - 1)
    table = np.vstack(pts)
    way = np.asarray(path.waypoints, dtype=float)[:, :2] if path.waypoints else table[:1]
    near = np.argmin(np.linalg.norm(table[None, :, :] - way[:, None, :], axis=2), axis=1)
    return table, tuple(sorted(set(int(i) for i in near))), tuple(joins)


def _rope_tangent(kd, component: str, s: float) -> float:
    """Direction of the rope (rad) at arc length ``s`` of ``component`` in K-data ``kd``."""
    comp = next(c for c in kd.components if c.name == component)
    P = np.asarray(comp.points, dtype=float)
    ss = np.asarray(comp.s, dtype=float)
    a = np.array([np.interp(s - 0.005, ss, P[:, i]) for i in (0, 1)])
    b = np.array([np.interp(s + 0.005, ss, P[:, i]) for i in (0, 1)])
    d = b - a
    return math.atan2(d[1], d[0]) if np.hypot(*d) > 0 else 0.0


def _move_carry(step, k: int) -> Carry:
    act, path = step.action, step.path
    carry = [g for g in act.grasps if g.role == "carry"]
    if len(carry) != 1 or path is None:
        raise _refuse(step, f"the IR step has {len(carry)} carried grasps (the SCARA moves one)",
                      BAD_INPUT if path is None else REFUSED)
    g = carry[0]
    if g.approach == "rear":
        raise _refuse(step, f"the IR carries {g.segment} {act.level} the rope it crosses, a grasp "
                            "from below the table; a SCARA's gripper is above it",
                      hint="plan selection has a front action for this step (named above); the IR has to "
                           "realize that action's geometry for a robot over a table")
    gp = np.asarray(g.point, dtype=float)
    z = float(path.height)
    table, stops, joins = _table_path(path)
    start = np.array([table[0, 0], table[0, 1]])
    if np.hypot(*(start - gp[:2])) > 1e-4:
        raise _refuse(step, "the IR path does not start at its grasp point", BAD_INPUT)
    lift = np.array([gp, [gp[0], gp[1], z]])
    plane = np.column_stack([table, np.full(len(table), z)])
    plane[0] = lift[-1]
    d = plane[-1]
    lower = np.array([d, [d[0], d[1], gp[2]]])
    yaw0 = math.radians(path.grasp.theta)
    yaw = blended_yaw(plane, yaw0, turn_of(table))
    held = []
    for h in act.grasps:
        if h.role == "hold":
            held.append({"kind": "weight", "point": list(h.point), "segment": h.segment,
                         "reason": f"held still while the gripper carries {g.segment}"})
    label = step.source.text if step.source is not None else (step.move.text if step.move else f"step {step.index}")
    line, col = _where(step)
    return Carry(k, label, (lift, plane, lower), (np.full(2, yaw0), yaw, np.full(2, yaw[-1])),
                 ((), stops, ()), line, col, tuple(held), ((), joins, ()))


def _terminal_segments(state_text: str) -> set[str]:
    from ..topology import State

    st = State.parse(state_text)
    single = len(st.components) == 1
    out = set()
    for c, comp in enumerate(st.components):
        for idx in (0, len(st.word[c])):
            out.add(f"S{idx}" if single else f"{comp.name}.S{idx}")
    return out


def _tighten_carry(step, k: int) -> Carry | None:
    """The one pull the gripper does; the other pulls and the unclamped holds get weights."""
    pulls = [c for c in step.commands if c.op == "pull"]
    holds = [c for c in step.commands if c.op == "hold"]
    line, col = _where(step)
    if not pulls:
        return None
    terminal = _terminal_segments(step.state_before)
    inner = [p for p in pulls if p.segment not in terminal]
    pull = (inner or pulls)[0]
    weights = []
    for c in pulls:
        if c is not pull:
            weights.append({"kind": "weight", "point": list(c.point), "segment": c.segment,
                            "reason": f"one gripper pulls {pull.segment}; a weight holds this pulled "
                                      "segment instead (Wakamatsu §6)"})
    for c in holds:
        if "clamp" not in (c.note or ""):
            weights.append({"kind": "weight", "point": list(c.point), "segment": c.segment,
                            "reason": "held still while the gripper pulls"})
    p = np.asarray(pull.point, dtype=float)
    dirn = np.asarray(pull.direction, dtype=float)
    dist = float(pull.distance or 0.0)
    comp = next((s.component for s in step.kdata_before.segments if s.name == pull.segment), None)
    yaw0 = _rope_tangent(step.kdata_before, comp, float(pull.arc_length)) if comp else math.atan2(dirn[1], dirn[0])
    piece = np.array([p, [p[0] + dist * dirn[0], p[1] + dist * dirn[1], p[2]]])
    label = step.source.text if step.source is not None else "tighten"
    return Carry(k, f"{label} (pull {pull.segment})", (piece,), (np.full(2, yaw0),), ((),), line, col,
                 tuple(weights))


def carries_from_ir(ir: Any, robot: RobotModel) -> tuple[list[Carry], dict]:
    """The SCARA's carries for an IR document and the metadata to keep with the program."""
    from .scara_plan import realize_one_hand

    doc = _document(ir)
    moves_steps = [s for s in doc.steps if s.kind == "move"]
    tmoves = [_topology_move(doc, s) for s in moves_steps]
    one = realize_one_hand(tmoves, _capability(doc), [_where(s) for s in moves_steps])
    carries: list[Carry] = []
    for i, step in enumerate(doc.steps):
        if step.kind == "move":
            j = moves_steps.index(step)
            try:
                carries.append(_move_carry(step, i))
            except BackendRefusal as exc:
                d = exc.diagnostics[0]
                note = ("the one-hand action plan selection gives: "
                        f"{_describe(one.realization.steps[j])}")
                raise BackendRefusal([Diagnostic(d.code, f"{d.message}; {note}", d.line, d.column,
                                                 hint=d.hint)]) from None
        elif step.kind == "tighten":
            c = _tighten_carry(step, i)
            if c is not None:
                carries.append(c)
        else:
            raise _refuse(step, f"unknown IR step kind {step.kind!r}", BAD_INPUT)
    if not carries:
        raise BackendRefusal([Diagnostic(BAD_INPUT, "the IR has no step that moves rope")])
    meta = {"recipe": doc.recipe.name, "recipe_file": doc.recipe.file,
            "ir": {"format": doc.format, "version": doc.version, "steps": len(doc.steps)},
            "realization": {"n_t": one.realization.n_t, "n_r": one.realization.n_r,
                            "weights_on_ends": list(one.weights)}}
    return carries, meta
