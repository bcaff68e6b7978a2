"""Check a recipe against rope topology: every step a legal move, every claim true.

The checker replays the steps on crossing states. A step names its move by
what it touches (segments, ends, crossing labels) and optional parameters
(sign, which visit first, over/under); the candidates are the moves the
topology core enumerates (semantics §4, face rule included), so a step is legal
exactly when one of them matches. Where several match, an ``expect`` after the
step may pick one; otherwise the step is ambiguous and says what to add.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..diagnostics import Diagnostic
from ..topology import Component as TComponent
from ..topology import Move, State
from ..topology import moves as M
from ..topology.word import sign as code_sign
from . import ast as A
from .resolve import ResolveError, Resolver

ILLEGAL_MOVE = "K020"
AMBIGUOUS_MOVE = "K021"
LABEL_COUNT = "K022"
LABEL_REUSED = "K023"
EXPECT_MISMATCH = "K030"
GOAL_MISMATCH = "K031"
STATE_COMPONENTS = "K032"
UNREACHABLE = "K033"
NO_GOAL = "K034"
CLOSURE_MISMATCH = "K040"
TIGHTEN_MISMATCH = "K041"
BAD_FIX = "K050"
OBJECT_MOVED = "K051"
FIXED_END_MOVED = "K052"


@dataclass
class CheckedStep:
    step: A.Step | None  # None for a step the planner filled in
    move: Move
    before: State
    after: State


@dataclass
class CheckedRecipe:
    recipe: A.Recipe
    components: list[TComponent]
    start: State | None = None
    steps: list[CheckedStep] = field(default_factory=list)
    final: State | None = None
    goal: State | None = None
    planned: bool = False  # the steps came from the planner (declarative recipe)
    #: a declarative recipe's other plans the robot can do, best first after ``steps``' own
    #: (the IR tries them in turn when a plan's geometry does not work out on the rope)
    alternatives: list[list[CheckedStep]] = field(default_factory=list)
    created: dict[str, int] = field(default_factory=dict)  # label -> step index that made it
    removed: dict[str, int] = field(default_factory=dict)  # label -> step index that removed it
    used_labels: set[str] = field(default_factory=set)
    diagnostics: list[Diagnostic] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        return not any(d.severity == "error" for d in self.diagnostics)


def _diag(code: str, message: str, span: A.Span, hint: str | None = None,
          severity: str = "error") -> Diagnostic:
    return Diagnostic(code, message, span.line, span.column, span.length, severity, hint)


def components_of(recipe: A.Recipe) -> list[TComponent]:
    """Topology components of a recipe: its ropes and objects, or one rope ``r``."""
    if not recipe.components:
        return [TComponent("r")]
    return [TComponent(c.name, "rope" if c.is_rope else "object") for c in recipe.components]


def state_from_text(st: A.StateText, comps: list[TComponent]) -> tuple[State | None, list[Diagnostic]]:
    """Parse a state written in a recipe; its components must be the recipe's."""
    state, diags = State.check(st.text)
    if state is None:
        return None, [Diagnostic(d.code, d.message, st.span.line, st.span.column + d.column - 1,
                                 d.length, hint=d.hint) for d in diags]
    if len(state.components) == 1 and len(comps) == 1:
        return State(state.word, comps, dict(enumerate(state.labels, 1))), []
    names = [c.name for c in state.components]
    want = [c.name for c in comps]
    if sorted(names) != sorted(want):
        return None, [_diag(STATE_COMPONENTS, f"this state has components {', '.join(names)}; the recipe "
                            f"declares {', '.join(want)}", st.span,
                            hint="name every component: `r: E_l - ... - E_r; rod: E_l - ... - E_r`")]
    order = [names.index(n) for n in want]
    word = tuple(state.word[i] for i in order)
    return State(word, comps, dict(enumerate(state.labels, 1))), []


def check(recipe: A.Recipe, *, plan_missing: bool = True) -> CheckedRecipe:
    """Replay and verify one recipe (topology only; claims are checked by :mod:`.claims`)."""
    comps = components_of(recipe)
    out = CheckedRecipe(recipe, comps)
    diags = out.diagnostics
    # fixes
    for fx in recipe.fixes:
        names = [c.name for c in comps]
        if fx.point.name not in names or fx.point.attr not in ("E_l", "E_r"):
            diags.append(_diag(BAD_FIX, f"`fix {fx.point.text()}`: only a rope end can be fixed "
                               "(`fix r.E_r clamp`)", fx.point.span))
        elif not comps[names.index(fx.point.name)].movable:
            diags.append(_diag(BAD_FIX, f"`{fx.point.name}` is a rigid object; it never moves, so fixing it "
                               "says nothing", fx.point.span, severity="warning"))
    # start
    if recipe.start is not None:
        out.start, d = state_from_text(recipe.start, comps)
        diags += d
    else:
        out.start = State.unknot(comps)
    if recipe.goal is not None:
        out.goal, d = state_from_text(recipe.goal, comps)
        diags += d
    if out.start is None:
        return out
    if recipe.steps is None:
        if recipe.goal is not None and out.goal is None:
            return out  # the goal itself was rejected, and said so
        if out.goal is None:
            diags.append(_diag(NO_GOAL, f"knot `{recipe.name}` has neither steps nor a goal", recipe.span,
                               hint="add `steps { ... }` or `goal E_l - ... - E_r`"))
            return out
        if plan_missing:
            _plan(out)
        return out
    _replay(out)
    if out.final is not None and out.goal is not None and out.final != out.goal:
        diags.append(_diag(GOAL_MISMATCH, f"the steps end in `{out.final}`, not in the goal", recipe.goal.span,
                           hint=f"goal is `{out.goal}`"))
    return out


def _plan(out: CheckedRecipe) -> None:
    """Declarative recipe: the planner finds the steps, chosen for the recipe's robot
    (minimal N_t, then fewest regrasps; never moving a fixed end)."""
    r = out.recipe
    try:
        from ..plan import DEFAULT_LIMITS, plan
        from ..plan.select import keeping_still
    except ImportError:  # pragma: no cover - the planner ships with knotlang
        out.diagnostics.append(_diag(UNREACHABLE, "this recipe gives only a goal and no planner is installed",
                                     r.goal.span))
        return
    from .constraints import capability_of

    try:
        cap = capability_of(r)
        res, ranked = keeping_still(out.start, out.goal, cap, lambda **kw: plan(
            out.start, out.goal, limits=DEFAULT_LIMITS, max_plans=16, **kw))
        best = ranked[0] if ranked else None
    except ValueError as exc:
        out.diagnostics.append(_diag(UNREACHABLE, f"no plan reaches the goal: {exc}", r.goal.span))
        return
    if best is None:
        if res.plans:  # the planner searches minimal plans only; longer ones are not tried
            msg = (f"none of the {len(res.plans)} minimal plans ({len(res.plans[0].moves)} moves) can be done by "
                   f"this recipe's robot")
            hint = "a longer plan may avoid the fixed end: give the steps, or check `fix`, `hands`, `approach`"
        else:
            why = f": the search stopped at its {res.search.stopped} bound" if res.search.stopped else ""
            msg, hint = "no plan reaches the goal from the start" + why, None
        out.diagnostics.append(_diag(UNREACHABLE, msg, r.goal.span, hint=hint))
        return
    for k, realization in enumerate(ranked):
        state = out.start
        steps = []
        for mv in realization.moves:
            steps.append(CheckedStep(None, mv, state, mv.result))
            state = mv.result
        if k == 0:
            out.steps, out.final = steps, state
        else:
            out.alternatives.append(steps)
    out.planned = True


def _replay(out: CheckedRecipe) -> None:
    state = out.start
    diags = out.diagnostics
    for i, step in enumerate(out.recipe.steps or []):
        res = Resolver(state, {lab: out.recipe.steps[k].span.line for lab, k in out.removed.items()})
        try:
            candidates = _candidates(step, state, res, out)
        except ResolveError as e:
            diags.append(_diag(e.code, e.message, e.span, e.hint))
            return
        expect_state = None
        if step.expect is not None:
            expect_state, d = state_from_text(step.expect, out.components)
            diags += d
        if not candidates:
            diags.append(_diag(ILLEGAL_MOVE, _illegal_reason(step, state), step.span,
                               hint=_illegal_hint(step, state)))
            return
        if len(candidates) > 1 and expect_state is not None:
            picked = [m for m in candidates if State(m.result, state.components) == expect_state]
            if picked:
                candidates = picked[:1]
        if len(candidates) > 1:
            results = "; ".join(f"`{State(m.result, state.components)}`" for m in candidates[:4])
            diags.append(_diag(AMBIGUOUS_MOVE, f"{len(candidates)} different moves match this step", step.span,
                               hint=f"add sign/first/over-under details or an `expect` line; they give {results}"))
            return
        raw = candidates[0]
        created = len(raw.crossings) if raw.op.startswith("CO") else 0
        labels = [p.name for p in step.labels]
        if step.labels and len(labels) != created:
            diags.append(_diag(LABEL_COUNT, f"this step makes {created} crossing{'s' if created != 1 else ''} "
                               f"but names {len(labels)}", step.labels[0].span))
            return
        for p in step.labels:
            if p.name in state.labels or p.name in out.created or p.name in out.removed:
                diags.append(_diag(LABEL_REUSED, f"label `{p.name}` is already used", p.span,
                                   hint="every crossing gets its own label"))
                return
            if any(c.name == p.name for c in state.components):
                diags.append(_diag(LABEL_REUSED, f"`{p.name}` is a component name", p.span))
                return
        if not labels and created:
            labels = [f"s{i + 1}" if created == 1 else f"s{i + 1}{'ab'[k]}" for k in range(created)]
        move = state.apply(raw, labels)
        if raw.op.startswith("CO"):
            for lab in move.crossings:
                out.created[lab] = i
        elif raw.op.startswith("UO"):
            for lab in move.crossings:
                out.removed[lab] = i
        out.steps.append(CheckedStep(step, move, state, move.result))
        state = move.result
        if expect_state is not None and state != expect_state:
            diags.append(_diag(EXPECT_MISMATCH, f"after this step the rope is `{state}`", step.expect.span,
                               hint=f"the recipe expects `{expect_state}`"))
            return
    out.final = state


def _candidates(step: A.Step, state: State, res: Resolver, out: CheckedRecipe) -> list[M.RawMove]:
    word, movable = state.word, state.movable
    dg = state.diagram
    for p in step.crossings:
        if step.kind != "pull_out":
            out.used_labels.add(p.name)
    for ref in (step.segment, step.target):
        if ref is not None:
            for p in (ref.start, ref.end):
                if p is not None:
                    out.used_labels.add(p.name)
    if step.kind == "loop":
        g = res.segment(step.segment)
        comp = dg.segment(g).component
        if not movable[comp]:
            raise ResolveError(OBJECT_MOVED, f"`{state.components[comp].name}` is a rigid object; a loop is "
                               "made in a rope", step.segment.span)
        ms = [m for m in M.co1(word, movable) if m.segments == (g,)]
        if step.sign is not None:
            ms = [m for m in ms if _new_sign(m) == step.sign]
        if step.first is not None:
            ms = [m for m in ms if m.over == (step.first == "over")]
        return ms
    if step.kind == "cross":
        target = res.segment(step.target)
        over = step.level == "over"
        p = step.segment.start
        if step.segment.end is None and p.attr in ("E_l", "E_r"):
            if step.keyword == "CO_II":
                raise ResolveError(ILLEGAL_MOVE, "CO_II lays a segment across another; an end is moved by CO_IV",
                                   step.segment.span)
            c, end = res.end(p)
            if not movable[c]:
                raise ResolveError(OBJECT_MOVED, f"`{p.name}` is a rigid object; its ends never move",
                                   step.segment.span)
            _not_fixed(out.recipe, p, step.segment.span)
            ms = [m for m in M.co4(word, movable) if m.end == (c, end) and m.segments == (target,)
                  and m.over == over]
        else:
            if step.keyword == "CO_IV":
                raise ResolveError(ILLEGAL_MOVE, "CO_IV moves an end; give `r.E_l` or `r.E_r`", step.segment.span)
            g = res.segment(step.segment)
            if not movable[dg.segment(g).component] and not movable[dg.segment(target).component]:
                raise ResolveError(OBJECT_MOVED, "both strands belong to rigid objects", step.span)
            want = (g, target) if over else (target, g)
            if g == target:
                ms = [m for m in M.co2(word, movable) if m.segments == (g, g) and m.over == over]
            else:
                ms = [m for m in M.co2(word, movable) if m.segments == want]
        if step.sign is not None:
            ms = [m for m in ms if _new_sign(m) == step.sign]
        if step.order is not None:
            if not all(m.op == "CO_II" for m in ms):
                raise ResolveError(ILLEGAL_MOVE, "`order` is for a strand laid across a segment (CO_II): it says "
                                   "whether the two new crossings come in the same order along both", step.span)
            ms = [m for m in ms if co2_order(m) == step.order]
        return ms
    if step.kind == "arrange":
        xs = {res.crossing(p.name, p.span) for p in step.crossings}
        return [m for m in M.ao3(word, movable) if set(m.crossings) == xs]
    if step.kind == "pull_out":
        c, end = res.end(step.crossings[0])
        if not movable[c]:
            raise ResolveError(OBJECT_MOVED, f"`{state.components[c].name}` is a rigid object; its ends never move",
                               step.crossings[0].span)
        _not_fixed(out.recipe, step.crossings[0], step.crossings[0].span)
        return [m for m in M.uo4(word, movable) if m.end == (c, end)]
    if step.kind == "pull_kink":
        x = res.crossing(step.crossings[0].name, step.crossings[0].span)
        return [m for m in M.uo1(word, movable) if m.crossings == (x,)]
    if step.kind == "pull_apart":
        xs = {res.crossing(p.name, p.span) for p in step.crossings}
        return [m for m in M.uo2(word, movable) if set(m.crossings) == xs]
    raise AssertionError(step.kind)  # pragma: no cover


def _not_fixed(recipe: A.Recipe, end: A.Point, span: A.Span) -> None:
    """An end the recipe fixes (clamp, weight, hold) is never moved by a step."""
    for fx in recipe.fixes:
        if fx.point.name == end.name and fx.point.attr == end.attr:
            raise ResolveError(FIXED_END_MOVED, f"this step moves `{end.text()}`, which line {fx.span.line} fixes "
                               f"({fx.how})", span, hint="move the other end, or do not fix this one")


def co2_order(m: M.RawMove) -> str:
    """``same`` when a CO_II's two crossings come in the same order along both strands."""
    x, y = m.crossings
    pos: dict[tuple[int, bool], tuple[int, int]] = {}
    for c, comp in enumerate(m.result):
        for i, code in enumerate(comp):
            if code >> 2 in (x, y):
                pos[(code >> 2, bool(code & 2))] = (c, i)
    upper = pos[(x, True)] < pos[(y, True)]
    lower = pos[(x, False)] < pos[(y, False)]
    return "same" if upper == lower else "reverse"


def _new_sign(m: M.RawMove) -> int:
    """Sign of the first crossing a crossing move creates."""
    x = m.crossings[0]
    for comp in m.result:
        for code in comp:
            if code >> 2 == x:
                return code_sign(code)
    raise AssertionError("created crossing missing")  # pragma: no cover


def _illegal_reason(step: A.Step, state: State) -> str:
    if step.kind == "pull_kink":
        return f"`{step.crossings[0].name}` is not a kink: its two visits are not next to each other (UO_I)"
    if step.kind == "pull_apart":
        a, b = (p.name for p in step.crossings)
        return (f"`{a}` and `{b}` cannot be pulled apart (UO_II): their upper visits and their lower visits must "
                "be consecutive and the two segments between them must bound a face")
    if step.kind == "arrange":
        return ("these three crossings do not bound a 3-sided face with one upper, one lower and one mixed "
                "segment, so AO_III cannot slide a strand across")
    if step.kind == "cross":
        what = "end" if step.segment.end is None and step.segment.start.attr in ("E_l", "E_r") else "strand"
        return (f"the {what} `{step.segment.text()}` cannot be laid {step.level} `{step.target.text()}`"
                + (" with that sign" if step.sign is not None else "")
                + ": they do not share a face of the diagram")
    if step.kind == "loop":
        return "no loop with these parameters can be made here"
    return "this move cannot be made in the current state"


def _illegal_hint(step: A.Step, state: State) -> str | None:
    return f"the rope is now `{state}`"
