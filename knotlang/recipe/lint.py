"""Lints: legal recipes that are probably not what the author meant.

Codes are stable (docs/diagnostics.md). Lints that need a later layer (the
planner for N_t / N_r, knot identity, tightening) run when that layer is
installed and say so when it is not.
"""

from __future__ import annotations

from ..diagnostics import Diagnostic
from . import ast as A
from .checker import CheckedRecipe

UNDONE = "K101"
LONGER_THAN_MINIMUM = "K102"
MORE_REGRASPS = "K103"
ENDS_APART = "K104"
UNTIGHTENABLE = "K105"
UNUSED_LABEL = "K106"
NO_CLOSURE = "K107"
NUMBERED_SEGMENT = "K108"
NO_TIGHTEN = "K109"
UNCHECKED_CLAIM = "K110"


def _warn(code: str, message: str, span: A.Span, hint: str | None = None) -> Diagnostic:
    return Diagnostic(code, message, span.line, span.column, span.length, "warning", hint)


def lint(checked: CheckedRecipe) -> list[Diagnostic]:
    r = checked.recipe
    out: list[Diagnostic] = []
    steps = r.steps or []
    # K101: a crossing made by one step and removed by a later one
    for label, made in checked.created.items():
        gone = checked.removed.get(label)
        if gone is not None and gone > made:
            out.append(_warn(UNDONE, f"this step removes crossing `{label}`, which the step on line "
                             f"{steps[made].span.line} made", steps[gone].span,
                             hint="the two steps cancel out; drop both"))
    # K106: labels given with `as` that nothing refers to
    referenced = set(checked.used_labels)
    if r.tighten:
        for ref in r.tighten.pull + r.tighten.hold:
            referenced.update(p.name for p in (ref.start, ref.end) if p is not None)
    for s in steps:
        for p in s.labels:
            if p.name not in referenced:
                out.append(_warn(UNUSED_LABEL, f"label `{p.name}` is never used", p.span,
                                 hint="drop `as ...` or refer to the crossing in a later step"))
    # K108: numbered segments change meaning when crossings are added before them
    for s in steps:
        for ref in (s.segment, s.target):
            if ref is not None and ref.end is None and ref.start.attr and ref.start.attr[:1] == "S":
                out.append(_warn(NUMBERED_SEGMENT, f"`{ref.text()}` names a segment by number", ref.span,
                                 hint="numbers shift as crossings are added; name it by its bounds, e.g. "
                                 "`A.over -> B`"))
    final = checked.final
    if final is not None and final.n_crossings:
        dg = final.diagram
        for i, c in enumerate(final.components):
            if c.movable and not dg.ends_same_face(i):
                span = r.goal.span if r.goal else (r.steps_span or r.span)
                out.append(_warn(ENDS_APART, f"in the final state the ends of `{c.name}` lie in different faces",
                                 span, hint="the over- and under-closure may differ; state both with "
                                 "`closure X under Y`"))
    if final is not None and final.n_crossings:
        out += _tightenable(checked)
    if final is not None and steps and not checked.planned:
        out += _against_planner(checked)
    # K107 only where a claim can be made: several components close to a link, and
    # `closure` names knots (a rope tied to a rod or to another rope has no such claim)
    if r.closure is None and final is not None and final.n_crossings and len(final.components) == 1:
        out.append(_warn(NO_CLOSURE, f"knot `{r.name}` does not say which knot it ties", r.span,
                         hint="add `closure 3_1` (or the knot's name); the checker verifies it"))
    if r.tighten is None and final is not None and final.n_crossings:
        out.append(_warn(NO_TIGHTEN, f"knot `{r.name}` does not say how to tighten it", r.span,
                         hint="add `tighten auto` or `tighten pull r.E_l, r.E_r`"))
    return out


def _tightenable(checked: CheckedRecipe) -> list[Diagnostic]:
    """K105: a final state that no grasp can pull tight (a claimed one is K041 instead)."""
    r = checked.recipe
    if r.tighten is not None:
        return []
    try:
        from ..tighten import tighten
    except ImportError:  # pragma: no cover - the layer ships with knotlang
        return []
    result = tighten(checked.final)
    if result.kind != "untightenable":
        return []
    span = r.goal.span if r.goal else (r.steps_span or r.span)
    why = result.steps[-1] if result.steps else ""
    return [_warn(UNTIGHTENABLE, "the final state cannot be pulled tight: pulling would undo it", span,
                  hint=why or None)]


PLAN_LIMITS = (50_000, 5.0)  # states, seconds: a lint never hangs on a large knot


def _against_planner(checked: CheckedRecipe) -> list[Diagnostic]:
    """K102 / K103: the recipe's steps against the planner's minimal plans (N_t, then N_r)."""
    try:
        from ..plan import plan
        from ..plan.graph import Limits
        from ..plan.select import Unrealizable, keeping_still, realize
    except ImportError:  # pragma: no cover - the planner ships with knotlang
        return []
    from .constraints import capability_of

    r = checked.recipe
    span = r.steps_span or r.span
    mine = [st.move for st in checked.steps]
    try:
        cap = capability_of(r)
        ours = realize(mine, cap)
        # only plans this recipe's robot can do count, and none that carries a fixed end (when every
        # minimal one does, the shortest that do not: what a goal-only recipe gets)
        res, ranked = keeping_still(checked.start, checked.final, cap, lambda **kw: plan(
            checked.start, checked.final, limits=Limits(*PLAN_LIMITS), max_plans=16, **kw))
    except (Unrealizable, ValueError):
        return []
    if not res.plans or not res.minimal or not ranked:
        return []  # no proof of a shorter plan within the bounds, or none this robot can do: say nothing
    best = ranked[0]
    if len(mine) > best.n_t:
        return [_warn(LONGER_THAN_MINIMUM, f"these {len(mine)} steps can be done in {best.n_t} (the planner's "
                      f"minimum N_t for a {cap.name} robot with this recipe's fixed ends)", span,
                      hint="`knotc plan` shows the shorter plans")]
    if len(mine) < best.n_t:
        return []
    if ours.n_r > best.n_r:
        return [_warn(MORE_REGRASPS, f"these steps need {ours.n_r} regrasp{'s' if ours.n_r != 1 else ''}; a plan "
                      f"of the same length needs {best.n_r} (N_r, {cap.name} robot)", span,
                      hint="`knotc plan --json` lists the plans with their regrasps")]
    return []
