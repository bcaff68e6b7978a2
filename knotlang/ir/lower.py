"""Lowering: a checked recipe (or plan) -> an IR document whose geometry has been verified.

The rope starts straight on the table. Every step is realized on the rope as
the previous step left it (:func:`.realize.realize_plan`): the K-data after a
step is what the rope model gives, and its projection is the step's planned
state, or the step is refused with a located diagnostic. Object-level
parameters (KPO §4.2) are measured on those K-data, not assumed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable, Sequence

import numpy as np

from ..diagnostics import Diagnostic, DiagnosticError
from ..recipe.ast import skill_of
from ..topology import Move as TMove
from ..topology import State
from . import schema as S
from .geometry import LIFT_HEIGHT, kpo_cubic
from .kdata import kdata, point_at
from .layout import Layout
from .realize import (PILED, SEARCHES, TOTAL, PlanNotRealizable, Realized, bight_place, crossing_on, loop_place,
                      new_sign, realize_plan)
from .rope_model import SPACING, straight

NOT_REALIZABLE = "I100"
FIXED_END_MOVED = "I101"
NO_LAYOUT = "I102"
BAD_TIGHTEN = "I103"
TOO_LONG = "I104"
SELF_CHECK = "I199"

#: most rope-model points for all components together (5 mm apart: 500 m of rope)
MAX_POINTS = 100_000

#: a rope without a declared length / diameter (m)
DEFAULT_LENGTH = 1.0
DEFAULT_DIAMETER = 0.006
#: ideal ropelength per crossing, in diameters: the tight trefoil needs 16.37 (3 crossings)
ROPELENGTH_PER_CROSSING = 5.5
#: where the gripper takes a pulled segment, from its free end (m)
PULL_GRASP = 0.03


class LoweringError(DiagnosticError):
    """The recipe cannot be compiled to IR; ``diagnostics`` say where and why."""


@dataclass(frozen=True)
class Options:
    lift_height: float = LIFT_HEIGHT
    spacing: float = SPACING
    drags: int = TOTAL  # the geometric search's budget for the whole recipe
    #: skills (Yamakawa's names: "loop production", "rope moving", ...) whose carried part
    #: must pass *over* what it crosses: the robot's gripper works from above the table.
    #: Each backend says which (``Backend.front_skills``); empty: the best geometry either way.
    front: frozenset[str] = frozenset()


def _diag(code: str, message: str, span, hint: str | None = None) -> Diagnostic:
    if span is None:
        return Diagnostic(code, message, 1, 1, 1, hint=hint)
    return Diagnostic(code, message, span.line, span.column, span.length, hint=hint)


# --------------------------------------------------------------------------
# entry point
# --------------------------------------------------------------------------

#: drags for a whole recipe, as a multiple of ``Options.drags`` (both start layouts and every
#: plan of a declarative recipe share it: the work stays bounded however many plans there are)
RECIPE_DRAGS = 6


def lower(checked, file: str = "<input>", text: str | None = None, options: Options = Options(),
          progress: Callable[[str], None] | None = None) -> S.Document:
    """IR of a :class:`knotlang.recipe.CheckedRecipe` that checked without errors.

    ``text``: the recipe file's text (each IR step quotes its line). Raises
    :class:`LoweringError` with located diagnostics when a step cannot be
    realized on the rope (or moves an end the recipe fixes).
    """
    recipe = checked.recipe
    comps = _components(recipe)
    tcomps = checked.components
    names = [c.name for c in tcomps]
    kinds = [c.kind for c in tcomps]
    fixed_ends, fixed, weighted = _fixes(recipe, names)
    start = checked.start
    if start is None or start.n_crossings:
        raise LoweringError([_diag(NO_LAYOUT, "compiling from a knotted start state needs a drawn layout "
                                   "of it (the drawing layer), which is not available yet",
                                   recipe.start.span if recipe.start else recipe.span,
                                   hint="start from the unknotted rope: leave out `start`")])
    total_length = sum(c.length for c in comps)
    points = total_length / options.spacing
    if points > MAX_POINTS:
        raise LoweringError([_diag(TOO_LONG, f"the ropes and objects are {total_length:g} m long: "
                                   f"laid out every {options.spacing * 1000:g} mm that is {points:,.0f} points, more "
                                   f"than the {MAX_POINTS:,} the rope model handles",
                                   recipe.span, hint="give the real lengths (`length 0.8 m`); the "
                                   f"limit is {MAX_POINTS * options.spacing:g} m in all")])
    starts = []  # the straight layout, then its mirror image when that differs
    for mirror in (False, True):
        shape = straight(names, kinds, [c.length for c in comps], [c.diameter for c in comps],
                         options.spacing, [c.place for c in comps], mirror)
        if starts and all(np.array_equal(a, b) for a, b in zip(shape.xy, starts[0].shape.xy)):
            continue
        try:
            lay = Layout(shape)
        except (AssertionError, ValueError):
            continue
        if lay.state == start:
            starts.append(lay)
    if not starts:
        raise LoweringError([_diag(NO_LAYOUT, "the ropes laid straight already cross the objects; give the "
                                   "objects positions clear of them (`at`)", recipe.span)])
    moves = [st.move for st in checked.steps]
    syntax = [st.step for st in checked.steps]
    diags = []
    for i, (mv, node) in enumerate(zip(moves, syntax)):
        if mv.raw.end is not None and mv.raw.end in fixed_ends:
            comp, end = mv.raw.end
            diags.append(_diag(FIXED_END_MOVED, f"this step moves `{names[comp]}.{end}`, which the recipe "
                               "fixes: a clamped, weighted or held end never moves", _span(node, recipe),
                               hint=f"move the other end, or drop `fix {names[comp]}.{end}`"))
    if diags:
        raise LoweringError(diags)
    failed: PlanNotRealizable | None = None
    failed_plan = (moves, syntax)
    realized = None
    # a declarative recipe: the planner's other plans in turn when one's geometry does not work out
    plans = [(moves, syntax)] + [([st.move for st in alt], [st.step for st in alt]) for alt in checked.alternatives]
    pool = [RECIPE_DRAGS * options.drags]
    for k, (plan_moves, plan_syntax) in enumerate(plans):
        tell = None
        if progress is not None:
            def tell(msg: str, k: int = k) -> None:
                progress(f"plan {k + 1}/{len(plans)}: {msg}" if len(plans) > 1 else msg)
        # each start layout with short carries, then long ones, then short ones near the knot
        for search, lay0 in ((sr, lay) for sr in SEARCHES for lay in starts):
            if pool[0] <= 0:
                break
            given = min(options.drags, pool[0])  # one search at most options.drags, all of them the pool
            shared = [given]
            try:
                realized = realize_plan(lay0, plan_moves, plan_syntax, frozenset(fixed_ends), pool=shared,
                                        progress=tell,
                                        finish=lambda lay: _short_end(lay, fixed_ends, names),
                                        front=[(node.skill if node else skill_of(None, mv.op)) in options.front
                                               for node, mv in zip(plan_syntax, plan_moves)],
                                        search=search)
                break
            except PlanNotRealizable as e:  # report the plan and start that got furthest
                if failed is None or e.index > failed.index:
                    failed, failed_plan = e, (plan_moves, plan_syntax)
            finally:
                pool[0] -= given - shared[0]
        if realized is not None:
            moves, syntax = plan_moves, plan_syntax
            break
    if realized is None:
        e = failed
        moves, syntax = failed_plan
        node = syntax[e.index]
        hint = ("give `at`, `angle` or `length` to steer it, or change the steps before so they leave "
                "more room")
        if e.asked:
            hint = ("the ways to do it that the compiler found do not meet the step's `at`/`size`/`length` "
                    "(where they lie is in the message): ask for that, or leave it to the compiler")
        if e.short:
            kept = ", ".join(f"{m:.2f} m after step {n}" for n, m in e.kept)
            said = f" (past its new crossing it kept {kept})" if kept else ""
            hint = (f"the steps before used the end's rope up{said}: have them cross nearer the knot (`at`) "
                    "or leave more rope past each crossing (`length`), or give the rope more length")
        if e.rear and node is not None:
            if node.skill == "rope moving" and "rope permutation" not in options.front:
                hint = ("write the step with `permute`: rope permutation passes one strand under the "
                        "other between the fingers (Yamakawa §3.3.1)")
            elif node.skill in options.front:
                hint = ("this robot works from above the table; a robot that can pass rope under rope "
                        "(the hand's rope permutation, say) can do this step")
        which = (f"none of the planner's {len(plans)} plans can be done on the rope; in the one that got "
                 f"furthest, " if len(plans) > 1 else "")
        if pool[0] <= 0:
            which = f"the search's {RECIPE_DRAGS * options.drags} drags ran out; " + which
        raise LoweringError([_diag(NOT_REALIZABLE, f"{which}step {e.index + 1} ({moves[e.index].op}) cannot be "
                                   f"done on the rope as the steps before leave it: {e.reason}",
                                   _span(node, recipe), hint=hint)]) from None
    lift = float(options.lift_height)
    table = _table(comps, lift)
    steps: list[S.Step] = []
    for i, (r, mv, node) in enumerate(zip(realized, moves, syntax)):
        steps.append(_step(i + 1, r, mv, node, text, lift, fixed, weighted))
    final_lay = realized[-1].after if realized else lay0
    final_state = moves[-1].result if moves else start
    final = S.Stage(final_state.text, list(final_state.labels), kdata(final_lay, final_state))
    if recipe.tighten is not None and moves:
        steps.append(_tighten_step(len(steps) + 1, recipe, text, final_lay, final_state, fixed_ends, names))
    notes = ["the table frame has its origin at the middle of the rope laid straight along x; z is up",
             "the K-data after each step is the kinematic rope model's result (docs/ir.md); its "
             "projection is the step's state_after"]
    if any(c.defaulted for c in comps):
        notes.append(f"a rope without length/diameter is taken as {DEFAULT_LENGTH} m / "
                     f"{DEFAULT_DIAMETER * 1000:g} mm")
    if recipe.tighten is not None:
        notes.append("tightening is not simulated: its K-data are those of the last move")
    for i, r in enumerate(realized):
        piled = r.manipulation.params.get("piled", 0.0)
        if piled > PILED:
            notes.append(f"step {i + 1} draws {piled:.3f} m more of {names[r.manipulation.component]} through "
                         "the end's last crossing than its path lays out; the rope model leaves it piled on the "
                         "end's old course (the K-data measure that much short) until a later carry lays it out")
    closure = recipe.closure.over if recipe.closure else None
    doc = S.Document(
        S.FORMAT, S.VERSION, S.Recipe(recipe.name, recipe.title, file, closure),
        {"length": "m", "angle": "deg", "mass": "kg"}, table, S.rnd(lift),
        [S.Component(c.name, c.kind, S.rnd(c.length), S.rnd(c.diameter)) for c in comps],
        fixed + weighted + [f for f in _held(recipe)],
        S.Stage(start.text, list(start.labels), kdata(lay0, start)), steps, final, notes)
    _self_check(doc, recipe)
    return doc


def _self_check(doc: S.Document, recipe) -> None:
    """Run the validator ``knotc ir check`` and the backends use on what was just built: a
    document it rejects is a compiler bug, reported instead of written. (Shallow: the move
    realizations were already checked against their states by projection.)"""
    from .validate import validate

    bad = validate(S.to_data(doc), deep=False)
    if bad:
        raise LoweringError([_diag(SELF_CHECK, "the IR built for this recipe fails its own validation (a "
                                   f"compiler bug, please report it): {bad[0].message}", recipe.span)])


@dataclass(frozen=True)
class _Comp:
    name: str
    kind: str
    length: float
    diameter: float
    defaulted: bool
    place: tuple[tuple[float, float], float] | None = None  # an object's (x, y) and angle


#: an object without a declared length / diameter (m)
DEFAULT_OBJECT = (0.2, 0.02)


def _components(recipe) -> list[_Comp]:
    if not recipe.components:
        return [_Comp("r", "rope", DEFAULT_LENGTH, DEFAULT_DIAMETER, True)]
    out = []
    for c in recipe.components:
        d_len, d_dia = (DEFAULT_LENGTH, DEFAULT_DIAMETER) if c.is_rope else DEFAULT_OBJECT
        length = c.length.si if c.length is not None else d_len
        dia = c.diameter.si if c.diameter is not None else d_dia
        place = None
        if not c.is_rope and c.at is not None:
            place = ((c.at[0].si, c.at[1].si), c.angle.si if c.angle is not None else 0.0)
        out.append(_Comp(c.name, c.kind, length, dia, c.is_rope and (c.length is None or c.diameter is None),
                         place))
    return out


def _fixes(recipe, names: list[str]) -> tuple[set[tuple[int, str]], list[S.Fixed], list[S.Fixed]]:
    ends, fixed, weighted = set(), [], []
    for fx in recipe.fixes:
        if fx.point.name not in names or fx.point.attr not in ("E_l", "E_r"):
            continue
        ends.add((names.index(fx.point.name), fx.point.attr))
        amount = S.rnd(fx.amount.si) if fx.amount is not None else None
        item = S.Fixed(fx.point.text(), fx.how, amount)
        if fx.how == "weight":
            weighted.append(item)
        elif fx.how == "clamp":
            fixed.append(item)
    return ends, fixed, weighted


def _held(recipe) -> list[S.Fixed]:
    return [S.Fixed(fx.point.text(), fx.how, None) for fx in recipe.fixes if fx.how == "hold"]


def _span(node, recipe):
    return node.span if node is not None else (recipe.steps_span or recipe.span)


def _table(comps: Sequence[_Comp], lift: float) -> S.Table:
    half = 0.5 * max(c.length for c in comps) + 0.2
    return S.Table((S.rnd(-half), S.rnd(half)), (S.rnd(-half), S.rnd(half)), (0.0, S.rnd(lift + 0.3)))


# --------------------------------------------------------------------------
# one move step
# --------------------------------------------------------------------------

def _theta(v: np.ndarray) -> float:
    return S.bearing(math.degrees(math.atan2(float(v[1]), float(v[0]))))


def _seg_of(lay: Layout, state: State, c: int, s: float) -> tuple[str, float]:
    g = lay.segment_at(c, s)
    sp = lay.span(g)
    frac = (s - sp.start) / sp.length if sp.length > 0 else 0.0
    return state.segment_name(g), min(1.0, max(0.0, frac))


def _grasps(r: Realized, mv: TMove, kb: S.KData) -> list[S.Grasp]:
    m = r.manipulation
    c = m.component
    h = r.before.shape.spacing(c)
    name = r.before.shape.names[c]
    out = []
    approach = "front" if m.level == "over" else "rear"
    for role, k in [("carry", m.grasp)] + [("hold", p) for p in m.holds]:
        s = k * h
        seg, frac = _seg_of(r.before, mv.source, c, s)
        seg_after, _ = _seg_of(r.after, mv.result, c, s)
        pt = point_at(kb, name, s)
        out.append(S.Grasp(role, name, seg, seg_after, S.rnd(frac), S.rnd(s), S.vec(pt),
                           approach if role == "carry" else "either",
                           ["T1", "T2", "T3", "R3"] if role == "carry" else []))
    return out


def _match(mv: TMove, grasps: list[S.Grasp]) -> tuple[str | None, list[str]]:
    """The actions layer's key for these grasps, if one action has exactly them."""
    try:
        from ..plan.actions import actions_for
    except ImportError:  # pragma: no cover - the actions layer ships with knotlang
        return None, []
    actions = actions_for(mv)
    keys = [a.key for a in actions]
    carry = grasps[0]
    held = sorted(g.segment_after for g in grasps[1:])
    for a in actions:
        moving = [g for g in a.grasps if not g.held]
        still = sorted(g.after for g in a.grasps if g.held)
        if len(moving) != 1 or a.mode != "carry":
            continue
        g = moving[0]
        if g.after == carry.segment_after and g.approach in (carry.approach, "either") and still == held:
            return a.key, keys
    return None, keys


def _object_level(r: Realized, mv: TMove, L: float) -> S.ObjectLevel:
    """KPO's parameters, measured on the rope after the move."""
    m = r.manipulation
    after = r.after
    res = mv.result
    raw = mv.raw
    new = [res.number(lab) for lab in mv.crossings]
    crossed = raw.segments[-1] if mv.op != "CO_II" else raw.segments[1]
    seg_name = mv.source.segment_name(crossed) if mv.op != "CO_I" else mv.source.segment_name(raw.segments[0])
    direction = m.level
    terminal = None
    length = None
    argument = None
    visits = after.crossing_s(new[0])  # (component, s, upper) of both visits
    on_end = []
    if mv.op == "CO_IV":  # the end's own visit lies on its terminal segment
        c_end, e_end = raw.end
        last = after.visit_s[c_end][-1] if e_end == "E_r" else after.visit_s[c_end][0]
        on_end = [v for v in visits if v[0] == c_end and abs(v[1] - last) < 1e-9]
    # the visit on the crossed segment and the other (for a CO_II, `position` is the `at` of
    # realize.bight_place)
    on_x, position = crossing_on(r.before, after, new[0], crossed if mv.op != "CO_I" else raw.segments[0],
                                 leave=on_end)
    mover = on_end[:1] if mv.op == "CO_IV" else [v for v in visits if v not in on_x[:1]]
    if on_x and mover:
        t_o = after.shape.heading(on_x[0][0], on_x[0][1])
        t_m = after.shape.heading(mover[0][0], mover[0][1])
        if mv.op == "CO_IV" and raw.end[1] == "E_l":
            t_m = -t_m  # the end's direction: towards the end
        argument = S.bearing(math.degrees(math.atan2(t_o[0] * t_m[1] - t_o[1] * t_m[0], float(t_o @ t_m))))
    if mv.op == "CO_IV":
        c, end = raw.end
        terminal = "end_terminal" if end == "E_r" else "start_terminal"
        length = after.end_span(c, end).length / L
        direction = "over" if raw.over else "under"
    elif mv.op == "CO_I":  # the language's `at` and `size` of a loop (realize.loop_place)
        direction = "over" if raw.over else "under"
        place = loop_place(r.before, after, mv)
        if place is not None:
            position, length = place
    elif mv.op == "CO_II":  # the language's `length` of it (realize.bight_place)
        length = bight_place(r, mv)[1]
    return S.ObjectLevel(terminal, seg_name, None if position is None else S.rnd(position), direction,
                         argument, None if length is None else S.rnd(length))


def _path(r: Realized, kb: S.KData, lift: float) -> tuple[S.Path, float, list]:
    m = r.manipulation
    c = m.component
    lay = r.before
    top = max(float(np.max(np.asarray(k.points)[:, 2])) for k in kb.components) + 0.5 * max(lay.shape.diameters)
    z = top + lift
    pts, tans, arc = m.path.sample(0.01)
    cross_i = int(np.argmin(np.hypot(*(pts - m.cross).T)))
    h = lay.shape.spacing(c)
    lo = max((a for a in m.pins if a < m.grasp), default=-1)
    hi = min((a for a in m.pins if a > m.grasp), default=len(lay.shape.xy[c]))
    clear = _clearance(kb, pts, z, lay.shape.names[c], (lo + 1) * h, (hi - 1) * h)
    pieces = [S.Piece(p.kind, len(p.control) - 1, [S.vec(q) for q in p.control]) for p in m.path.pieces]
    last = m.path.pieces[-2].control if len(m.path.pieces) > 1 else m.path.pieces[0].control
    t0 = last[1] - last[0] if np.hypot(*(last[1] - last[0])) > 0 else tans[0]
    cubic = kpo_cubic(last[0], t0, m.cross, m.cross_dir)
    grasp_pt = point_at(kb, lay.shape.names[c], m.grasp * h)
    grasp_theta = _theta(lay.shape.tangent(c, m.grasp * h))
    way = [S.vec((p[0], p[1], z)) for p in pts]
    path = S.Path(S.Pose(S.vec(grasp_pt), grasp_theta),
                  S.Pose(S.vec((m.cross[0], m.cross[1], z)), _theta(m.cross_dir)),
                  S.Pose(S.vec((m.dest[0], m.dest[1], z)), _theta(tans[-1])),
                  S.rnd(z), S.rnd(lift), S.rnd(clear), S.rnd(float(arc[-1])), pieces,
                  [S.vec(q) for q in cubic], way)
    return path, z, [way[: cross_i + 1], pts, tans]


def _clearance(kb: S.KData, pts: np.ndarray, z: float, carried: str, s0: float, s1: float) -> float:
    """Least height of the carried path above rope within 2 cm of it (the carried part left out)."""
    best = math.inf
    for comp in kb.components:
        P = np.asarray(comp.points, dtype=float)
        s = np.asarray(comp.s, dtype=float)
        keep = ~((comp.name == carried) & (s >= s0) & (s <= s1)) if comp.name == carried else np.ones(len(s), bool)
        P = P[keep]
        if not len(P):
            continue
        d = np.hypot(pts[:, None, 0] - P[None, :, 0], pts[:, None, 1] - P[None, :, 1])
        near = d < 0.02
        if near.any():
            tops = np.where(near, P[None, :, 2], -np.inf).max(axis=1)
            best = min(best, float((z - tops[np.isfinite(tops)]).min()))
    return best if math.isfinite(best) else z


def _step(index: int, r: Realized, mv: TMove, node, text: str | None, lift: float, fixed: list[S.Fixed],
          weighted: list[S.Fixed]) -> S.Step:
    kb = kdata(r.before, mv.source)
    ka = kdata(r.after, mv.result)
    m = r.manipulation
    L = r.before.shape.lengths[m.component]
    grasps = _grasps(r, mv, kb)
    key, admissible = _match(mv, grasps)
    part = "strand" if m.params.get("strand") else {"end": "end", "bight": "bight", "loop": "loop",
                                                      "swing": "loop", "twist": "loop"}[m.family]
    action = S.Action(key, m.family, "carry", part, m.level, grasps, [f.point for f in fixed],
                      [f.point for f in weighted], admissible)
    path, z, (to_cross, pts, tans) = _path(r, kb, lift)
    commands = _commands(grasps, path, z, r)
    source = None
    if node is not None:
        source = S.Source(node.span.line, node.span.column, source_line(text, node.span, node.keyword))
    sign = new_sign(mv) if mv.op.startswith("CO") else None
    move = S.Move(mv.op, list(mv.crossings), list(mv.segments),
                  None if mv.end is None else (mv.end[1] if len(mv.source.components) == 1 else f"{mv.end[0]}.{mv.end[1]}"),
                  mv.over, sign, mv.describe())
    return S.Step(index, "move", source, move, mv.source.text, mv.result.text, list(mv.source.labels),
                  list(mv.result.labels), action, _object_level(r, mv, L), path, commands, kb, ka)


def source_line(text: str | None, span, fallback: str) -> str:
    """The step as written (the first line of its span), for the reader of the IR."""
    if text:
        lines = text.splitlines()
        if 1 <= span.line <= len(lines):
            return lines[span.line - 1].strip()
    return fallback


def _commands(grasps: list[S.Grasp], path: S.Path, z: float, r: Realized) -> list[S.Command]:
    out: list[S.Command] = []
    holds = [g for g in grasps if g.role == "hold"]
    for i, g in enumerate(holds, 1):
        out.append(S.Command("hold", f"h{i}", g.point, None, "either", segment=g.segment,
                             arc_length=g.arc_length, note="a second hand, a weight or a fixture keeps this "
                             "point still"))
    carry = grasps[0]
    gx, gy, gz = carry.point
    th = path.grasp.theta
    out.append(S.Command("grasp", "g1", carry.point, th, carry.approach, segment=carry.segment,
                         arc_length=carry.arc_length))
    out.append(S.Command("move", "g1", S.vec((gx, gy, z)), th, note="lift"))
    way = path.waypoints
    ci = int(np.argmin([math.hypot(w[0] - path.cross.point[0], w[1] - path.cross.point[1]) for w in way]))
    out.append(S.Command("move", "g1", path.cross.point, path.cross.theta, along=way[: ci + 1],
                         note="along the curve to the cross point"))
    out.append(S.Command("move", "g1", path.destination.point, path.destination.theta,
                         note="straight on to the destination"))
    dx, dy, _ = path.destination.point
    out.append(S.Command("move", "g1", S.vec((dx, dy, gz)), path.destination.theta, note="lower"))
    out.append(S.Command("release", "g1"))
    out.append(S.Command("move", "g1", path.destination.point, path.destination.theta, note="retreat"))
    for i, _ in enumerate(holds, 1):
        out.append(S.Command("release", f"h{i}"))
    return out


# --------------------------------------------------------------------------
# tightening
# --------------------------------------------------------------------------

def _tighten_step(index: int, recipe, text: str | None, lay: Layout, state: State, fixed_ends: set,
                  names: list[str]) -> S.Step:
    from ..recipe.resolve import ResolveError, Resolver

    t = recipe.tighten
    res = Resolver(state)
    if t.auto:
        from ..tighten import tighten

        plan = tighten(state)
        pull = [_seg_index(state, n) for n in plan.pull]
        hold = [_seg_index(state, n) for n in plan.hold]
    else:
        try:
            pull = [res.segment(ref) for ref in t.pull]
            hold = [res.segment(ref) for ref in t.hold]
        except ResolveError as e:
            raise LoweringError([_diag(BAD_TIGHTEN, e.message, e.span, e.hint)]) from None
    k = kdata(lay, state)
    dg = state.diagram
    core = 0.0
    for c, comp in enumerate(state.word):
        if len(comp) >= 2:
            vs = lay.visit_s[c]
            core += vs[-1] - vs[0]
    need = ROPELENGTH_PER_CROSSING * max(lay.shape.diameters) * state.n_crossings
    commands: list[S.Command] = []
    pulls = [g for g in pull if not _is_fixed_end(state, g, fixed_ends)]
    slack = max(0.0, core - need)
    centre = lay.projection.points.mean(axis=0) if state.n_crossings else np.zeros(2)
    gid = 0
    for g in pull + hold:
        sp = lay.span(g)
        ref = dg.segment(g)
        name = names[ref.component]
        is_end = dg.is_terminal(g)
        if is_end:
            s = sp.end - PULL_GRASP if ref.index == len(state.word[ref.component]) else sp.start + PULL_GRASP
            s = min(max(s, sp.start), sp.end)
        else:
            s = 0.5 * (sp.start + sp.end)
        p = point_at(k, name, s)
        gid += 1
        if g in hold or g not in pulls:
            how = "the clamp holds it" if g not in hold else "held still while the others pull"
            commands.append(S.Command("hold", f"t{gid}", S.vec(p), None, "either", segment=state.segment_name(g),
                                      arc_length=S.rnd(s), note=how))
            continue
        d = np.asarray(p[:2]) - centre
        norm = float(np.hypot(*d))
        direction = d / norm if norm > 1e-9 else lay.shape.tangent(ref.component, s)
        room = sp.length - PULL_GRASP if is_end else sp.length / 2
        dist = min(slack / max(1, len(pulls)), max(0.0, room))
        commands.append(S.Command("pull", f"t{gid}", S.vec(p), None, "either", direction=S.vec(direction),
                                  distance=S.rnd(dist), segment=state.segment_name(g), arc_length=S.rnd(s),
                                  note="pull until the knot is tight (estimated distance)"))
    line = source_line(text, t.span, "tighten")
    return S.Step(index, "tighten", S.Source(t.span.line, t.span.column, line), None, state.text, state.text,
                  list(state.labels), list(state.labels), None, None, None, commands, k, k)


def _short_end(lay: Layout, fixed_ends: set, names: list[str]) -> str | None:
    """Why the finished knot will not do: a free rope end left too short to grasp for
    the pull (``PULL_GRASP`` from its tip, plus a rope's width), or ``None``."""
    for c, comp in enumerate(lay.state.word):
        if lay.shape.kinds[c] != "rope" or not comp:
            continue
        need = PULL_GRASP + lay.shape.diameters[c]
        for end in ("E_l", "E_r"):
            left = lay.end_span(c, end).length
            if (c, end) not in fixed_ends and left < need:
                return (f"it leaves {names[c]}.{end} only {left * 1000:.0f} mm of rope beyond the knot "
                        f"(at least {need * 1000:.0f} mm to grasp it)")
    return None


def _seg_index(state: State, name: str) -> int:
    for g in range(state.diagram.n_segments):
        if state.segment_name(g) == name:
            return g
    raise KeyError(name)


def _is_fixed_end(state: State, g: int, fixed_ends: set) -> bool:
    dg = state.diagram
    ref = dg.segment(g)
    n = len(state.word[ref.component])
    return ((ref.component, "E_l") in fixed_ends and ref.index == 0) or (
        (ref.component, "E_r") in fixed_ends and ref.index == n)
