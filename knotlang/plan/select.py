"""Plan selection (Wakamatsu §4): realize plans with actions, count N_t and N_r, choose.

N_t is the number of transitions of a plan. N_r is the number of regrasps: the
steps, after the first, whose action needs a grasp — a rope segment with an
approach side — that the robot does not hold when the step starts (Wakamatsu
Fig. 14: re-grasping the same segment from the other side, releasing one
segment for another, or adding a grasp each count one). Grasps are followed
through the moves: the grasps of an action end on the result segments that
hold the same rope points (two grasped neighbours of a removed bigon end on one
segment), and a spare hand may keep holding a segment the next move leaves
alone. Releasing is free; the first grasp is not a regrasp. A fixed end holds
its terminal segment without a hand (an end fixed by ``hold`` takes a hand for
the whole plan, so fewer are left for actions).
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import combinations, product
from typing import TYPE_CHECKING, Callable, Iterable, Sequence

from ..topology.state import Move
from .actions import Action, Grasp, actions_for, untouched_segments
from .capability import Capability

if TYPE_CHECKING:
    from .plans import PlanResult

Held = frozenset[tuple[str, str]]  # (segment name, "front" | "rear")


@dataclass(frozen=True)
class Step:
    """One move with the action chosen for it and the concrete approach side of each grasp.

    ``sides[i]`` is ``front`` or ``rear`` for a grasp held by a hand, ``fixed`` for
    a held grasp that a fixed end provides.
    """

    move: Move
    action: Action
    sides: tuple[str, ...]
    regrasp: bool  # this step grasps a point not held when it starts
    held: tuple[tuple[str, str], ...]  # what the hands hold after the step, sorted

    def to_json(self) -> dict:
        return {"move": self.move.to_json(), "action": self.action.to_json(),
                "sides": list(self.sides), "regrasp": self.regrasp,
                "held": [list(h) for h in self.held]}


@dataclass(frozen=True)
class Realization:
    """A plan with one action per step, minimal in N_r for the capability."""

    steps: tuple[Step, ...]
    n_t: int
    n_r: int
    cost: float

    @property
    def moves(self) -> tuple[Move, ...]:
        return tuple(s.move for s in self.steps)

    @property
    def actions(self) -> tuple[Action, ...]:
        return tuple(s.action for s in self.steps)

    def to_json(self) -> dict:
        return {"n_t": self.n_t, "n_r": self.n_r, "cost": self.cost,
                "steps": [s.to_json() for s in self.steps]}


@dataclass(frozen=True)
class Rejection:
    """A plan the capability cannot realize: the first step that fails and why."""

    moves: tuple[Move, ...]
    step: int  # 0-based index of the failing move
    reason: str

    def to_json(self) -> dict:
        return {"n_t": len(self.moves), "step": self.step,
                "move": self.moves[self.step].to_json(), "reason": self.reason}


@dataclass(frozen=True)
class Selection:
    """Realized plans, best first, and the rejected ones (in input order)."""

    ranked: tuple[Realization, ...]
    rejected: tuple[Rejection, ...]
    capability: Capability

    @property
    def best(self) -> Realization | None:
        return self.ranked[0] if self.ranked else None

    def to_json(self, limit: int | None = None) -> dict:
        ranked = self.ranked if limit is None else self.ranked[:limit]
        rejected = self.rejected if limit is None else self.rejected[:limit]
        return {"capability": self.capability.to_dict(),
                "plans": len(self.ranked) + len(self.rejected),
                "realized": len(self.ranked), "rejected": len(self.rejected),
                "best": self.best.to_json() if self.best else None,
                "ranked": [r.to_json() for r in ranked],
                "rejections": [r.to_json() for r in rejected]}


class Unrealizable(Exception):
    """Raised by :func:`realize`; carries the :class:`Rejection`."""

    def __init__(self, rejection: Rejection):
        super().__init__(rejection.reason)
        self.rejection = rejection


# --------------------------------------------------------------------------
# one move
# --------------------------------------------------------------------------

def _fixed_segments(move: Move, action: Action, cap: Capability) -> set[str]:
    """Names (in the drawn state) of terminal segments whose end is fixed."""
    if not cap.fixed_ends:
        return set()
    word = move.raw.result if action.drawn_in == "result" else move.source.word
    comps = move.source.components
    single = len(comps) == 1
    out = set()
    for c, comp in enumerate(comps):
        for end, s in (("E_l", 0), ("E_r", len(word[c]))):
            if cap.is_fixed(comp.name, end, single):
                out.add(f"S{s}" if single else f"{comp.name}.S{s}")
    return out


def _end_fixed(move: Move, cap: Capability) -> str | None:
    """``"E_r (clamp)"`` when the end a UO_IV / CO_IV move works on is fixed."""
    if move.end is None:
        return None
    comp, end = move.end
    single = len(move.source.components) == 1
    if not cap.is_fixed(comp, end, single):
        return None
    kind = cap.fixed_ends.get(f"{comp}.{end}") or cap.fixed_ends.get(end)
    return f"{end if single else f'{comp}.{end}'} ({kind})"


def _check(move: Move, action: Action, cap: Capability) -> tuple[tuple[Grasp, ...] | None, str]:
    """``(hand grasps, "")`` if ``cap`` can perform ``action``, else ``(None, reason)``."""
    fixed_end = _end_fixed(move, cap)
    if fixed_end and action.part == "end":
        return None, f"to move fixed end {fixed_end}"
    clamped = _fixed_segments(move, action, cap)
    hand = tuple(g for g in action.grasps if not (g.held and g.segment in clamped))
    if len(hand) > cap.free_hands:
        held = cap.hands - cap.free_hands
        return None, (f"{len(hand)} hands (the robot has {cap.hands}"
                      f"{f', {held} holding an end' if held else ''})")
    missing = sorted(action.motions - cap.motions)
    if missing:
        return None, f"motion {', '.join(missing)}"
    if any(g.approach != "either" and g.approach not in cap.sides for g in hand):
        return None, ("a rear approach (front only on a table)" if cap.front_only
                      else "a front approach (rear only)")
    return hand, ""


def admissible(move: Move, capability: Capability) -> tuple[list[Action], str | None]:
    """Actions of ``move`` the capability can perform, or ``([], reason)``."""
    ok, reasons = [], []
    for a in actions_for(move):
        hand, why = _check(move, a, capability)
        if hand is None:
            reasons.append(why)
        else:
            ok.append(a)
    if ok:
        return ok, None
    if not reasons:
        return [], "no action moves rope here (only rigid objects take part)"
    counts: dict[str, int] = {}
    for r in reasons:
        counts[r] = counts.get(r, 0) + 1
    return [], f"no admissible action: of {len(reasons)} actions, " + ", ".join(
        f"{n} need {r}" for r, n in sorted(counts.items()))


@dataclass(frozen=True)
class _Option:
    action: Action
    sides: tuple[str, ...]
    needed: Held
    after: Held
    n_hand: int


def _options(move: Move, actions: list[Action], cap: Capability) -> list[_Option]:
    out = []
    for a in actions:
        hand, _ = _check(move, a, cap)
        assert hand is not None
        hand_ids = {id(g) for g in hand}
        choices = []
        for g in a.grasps:
            if id(g) not in hand_ids:
                choices.append(("fixed",))
            elif g.approach == "either":
                choices.append(cap.sides)
            else:
                choices.append((g.approach,))
        for sides in product(*choices):
            need = frozenset((g.before, s) for g, s in zip(a.grasps, sides) if s != "fixed")
            after = frozenset((g.after, s) for g, s in zip(a.grasps, sides) if s != "fixed")
            out.append(_Option(a, tuple(sides), need, after, len(hand)))
    return out


# --------------------------------------------------------------------------
# a plan
# --------------------------------------------------------------------------

def _rejection(plan: Sequence[Move], i: int, why: str) -> Rejection:
    m = plan[i]
    return Rejection(tuple(plan), i, f"step {i + 1} ({m.op} {', '.join(m.crossings)} on "
                                     f"{', '.join(m.segments)}"
                                     f"{' end ' + m.end[1] if m.end else ''}): {why}")


def try_realize(plan: Sequence[Move], capability: Capability) -> Realization | Rejection:
    """Like :func:`realize` but returns the :class:`Rejection` instead of raising."""
    plan = list(plan)
    for i in range(1, len(plan)):
        if plan[i].source != plan[i - 1].result:
            raise ValueError(f"plan is not connected at step {i + 1}: "
                             f"{plan[i - 1].result} then {plan[i].source}")
    opts: list[list[_Option]] = []
    for i, m in enumerate(plan):
        acts, why = admissible(m, capability)
        if not acts:
            return _rejection(plan, i, why or "no admissible action")
        opts.append(_options(m, acts, capability))
    cost = sum(capability.op_weight(m.op) for m in plan)
    if not plan:
        return Realization((), 0, 0, 0.0)
    # dynamic programming over what the hands hold after each step; entries are
    # (n_r, grasps used, back-pointer); iteration follows list order, so ties
    # resolve to the earliest option (actions_for order) deterministically.
    layers: list[dict[Held, tuple[int, int, Held | None, _Option, bool]]] = []
    first: dict[Held, tuple[int, int, Held | None, _Option, bool]] = {}
    for o in opts[0]:
        key = o.after
        if key not in first or (0, o.n_hand) < first[key][:2]:
            first[key] = (0, o.n_hand, None, o, False)
    layers.append(first)
    for i in range(1, len(plan)):
        keep = untouched_segments(plan[i])
        cur: dict[Held, tuple[int, int, Held | None, _Option, bool]] = {}
        for held, (nr, ng, _, _, _) in layers[-1].items():
            for o in opts[i]:
                regrasp = not o.needed <= held
                spare = capability.free_hands - o.n_hand
                carried = sorted((keep[s], side) for s, side in held - o.needed if s in keep)
                carried = [h for h in carried if h not in o.after]
                for k in range(min(spare, len(carried)), -1, -1):
                    for extra in combinations(carried, k):
                        key = o.after | frozenset(extra)
                        val = (nr + regrasp, ng + o.n_hand)
                        if key not in cur or val < cur[key][:2]:
                            cur[key] = (*val, held, o, regrasp)
                    if k:  # keeping more never hurts: smaller subsets are dominated
                        break
        layers.append(cur)
    # pick the best final entry, then walk back
    end_key = min(layers[-1], key=lambda h: (layers[-1][h][:2], sorted(h)))
    steps: list[Step] = []
    key: Held | None = end_key
    for i in range(len(plan) - 1, -1, -1):
        assert key is not None
        nr, ng, parent, o, regrasp = layers[i][key]
        steps.append(Step(plan[i], o.action, o.sides, regrasp, tuple(sorted(key))))
        key = parent
    steps.reverse()
    n_r = sum(s.regrasp for s in steps)
    return Realization(tuple(steps), len(plan), n_r, cost)


def realize(plan: Sequence[Move], capability: Capability) -> Realization:
    """Assign an action to each step with the fewest regrasps; raise :class:`Unrealizable`.

    Among realizations with the same N_r, fewer grasps in total win, then the
    earlier actions in :func:`actions_for` order.
    """
    out = try_realize(plan, capability)
    if isinstance(out, Rejection):
        raise Unrealizable(out)
    return out


def plan_key(moves: Sequence[Move]) -> tuple:
    """Deterministic identity of a plan, for tie-breaks: ops, places and states."""
    return tuple((m.op, m.segments, m.end or ("", ""), m.result.text) for m in moves)


def score(r: Realization, capability: Capability) -> tuple:
    """Ranking key: (N_t, N_r, cost) or the weighted sum first; ties by :func:`plan_key`."""
    if capability.lexicographic:
        return (r.n_t, r.n_r, r.cost, plan_key(r.moves))
    w = (capability.weight("transitions") * r.n_t + capability.weight("regrasps") * r.n_r
         + capability.weight("cost") * r.cost)
    return (w, r.n_t, r.n_r, r.cost, plan_key(r.moves))


def select(plans: Iterable[Sequence[Move]], capability: Capability) -> Selection:
    """Realize every plan and rank by (N_t, N_r, cost, tie-break) or the weighted score."""
    ranked, rejected = [], []
    for p in plans:
        out = try_realize(p, capability)
        (rejected if isinstance(out, Rejection) else ranked).append(out)
    ranked.sort(key=lambda r: score(r, capability))
    return Selection(tuple(ranked), tuple(rejected), capability)


def keeping_still(start, goal, capability: Capability, search: Callable[..., PlanResult]
                  ) -> tuple[PlanResult, list[Realization]]:
    """The plans from ``start`` to ``goal`` that ``capability`` can do, best first, without
    those that carry an end it keeps still (``fix``: the compiler never moves one, I101).

    ``search(**kw)`` runs the planner (``kw`` adds ``still=``). When every minimal plan
    carries a kept end and ``start`` has no crossing, the shortest plans that never do are
    searched for (longer ones). Returns the search result the ranking comes from, and the
    ranking (empty when nothing will do)."""
    still = capability.still_ends(goal.components)

    def ranked(res) -> list[Realization]:
        if not res.plans:
            return []
        return [r for r in select([p.moves for p in res.plans], capability).ranked
                if not any(mv.raw.end in still for mv in r.moves)]

    res = search()
    out = ranked(res)
    if not out and still and res.plans and start.n_crossings == 0:
        res = search(still=still)
        out = ranked(res)
    return res, out
