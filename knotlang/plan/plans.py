"""Plans: sequences of basic operations from one state to another (Wakamatsu §4).

* untying: a knotted state down to ``E_l - E_r`` with the uncrossing moves (and
  AO_III when ``arrange``), minimal in N_t, by A* or the seed's iterative
  algorithm (:mod:`.search`);
* tying: Theorem 1 -- the reversed untying plan of the target, each uncrossing
  move replaced by the crossing move that undoes it (AO_III by its inverse);
* between any two states: every operation, crossing moves included.

A plan is a tuple of :class:`knotlang.Move` (the type the action model and the
plan selector take). Crossing labels follow the user's words: an untying plan
keeps the labels of the start state, a tying plan creates the crossings with
the labels they have in the target, so "the crossing made by step 2" is the
crossing the user wrote under that name.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Sequence

from ..topology import moves as _moves
from ..topology.moves import RawMove
from ..topology.state import Move, State
from ..topology.word import Word, canonical
from .graph import Limits
from .search import TIE_BUDGET, Path, Search, astar, between, iterative, valley

METHODS = ("astar", "iterative")


@dataclass(frozen=True)
class Plan:
    """One plan: its kind, end states and moves."""

    kind: str  # "untying" | "tying" | "general"
    source: State
    target: State
    moves: tuple[Move, ...]

    @property
    def n_t(self) -> int:
        return len(self.moves)

    def op_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for m in self.moves:
            out[m.op] = out.get(m.op, 0) + 1
        return dict(sorted(out.items()))

    def to_json(self) -> dict:
        return {"kind": self.kind, "from": self.source.text, "to": self.target.text,
                "transitions": self.n_t, "operations": self.op_counts(),
                "steps": [step_json(m) for m in self.moves]}


def step_json(m: Move) -> dict:
    """A move as a plan step: :meth:`Move.to_json` with ``before`` / ``after``
    states and the crossings' stable labels."""
    d = m.to_json()
    after = d.pop("result")
    return {"op": d.pop("op"), "crossings": d.pop("crossings"), "labels": list(m.crossings),
            "segments": d.pop("segments"), **d, "before": m.source.text, "after": after}


@dataclass(frozen=True)
class PlanResult:
    """The plans found and what the search proved.

    ``minimal``: no shorter plan exists (with the operations allowed);
    ``exhaustive``: every plan of that length is in ``plans`` (so a selector
    choosing among them sees them all). ``note`` says what was not proved."""

    plans: tuple[Plan, ...]
    search: Search
    minimal: bool
    exhaustive: bool
    note: str | None = None

    @property
    def n_t(self) -> int | None:
        return self.plans[0].n_t if self.plans else None


# --------------------------------------------------------------------------
# paths -> moves
# --------------------------------------------------------------------------

def follow(start: State, path: Path, *, arrange: bool, crossing: bool = False) -> tuple[Move, ...]:
    """The moves of a search path, with ``start``'s labels carried along."""
    out = []
    s = start
    for k in path.steps:
        m = s.moves(arrange=arrange, crossing=crossing)[k]
        out.append(m)
        s = m.result
    return tuple(out)


def _renumber(word: Word, ids: dict[int, int]) -> Word:
    return tuple(tuple((ids[c >> 2] << 2) | (c & 3) for c in comp) for comp in word)


def reverse_move(m: Move) -> Move:
    """The move that undoes ``m`` (Theorem 1): from ``m.result`` back to
    ``m.source``, labels included -- the crossings a crossing move makes get
    the labels ``m`` removed, and a crossing move is undone by the uncrossing
    move that removes the crossings it made."""
    if m.op.startswith("CO"):
        for u in m.result.moves():
            if u.op == _moves.INVERSE[m.op] and set(u.crossings) == set(m.crossings) \
                    and u.result == m.source:
                return u
        raise AssertionError(f"no uncrossing move undoes {m.describe()}")
    inv = _moves.inverse(m.source.word, m.raw)  # on m.raw.result, ids of m.source
    labels = tuple(m.source.label(x) for x in inv.crossings)
    back = m.result
    _, ids = canonical(m.raw.result)  # ids of m.source -> numbers in back
    if inv.op.startswith("CO"):
        for i, x in enumerate(inv.crossings):
            ids[x] = back.n_crossings + i + 1
    raw = RawMove(inv.op, tuple(ids[x] for x in inv.crossings), inv.segments,
                  _renumber(inv.result, ids), inv.end, inv.over)
    end = raw.end and (back.components[raw.end[0]].name, raw.end[1])
    return Move(raw.op, labels, tuple(back.segment_name(g) for g in raw.segments), m.source, back,
                end, raw.over, raw)


def _continue_labels(moves: Sequence[Move], start: State) -> tuple[Move, ...]:
    """``moves`` renamed so that they continue from ``start`` (the same state with
    other labels): its crossings keep ``start``'s names, the crossings the moves
    make keep theirs unless a name is taken."""
    if not moves:
        return ()
    first = moves[0].source
    names = {a: b for a, b in zip(first.labels, start.labels)}
    used = set(start.labels)
    k = 0
    for m in moves:
        for lab in m.result.labels:
            if lab not in names:
                new = lab
                while new in used:
                    k += 1
                    new = f"C{k}"
                names[lab] = new
                used.add(new)
    return tuple(Move(m.op, tuple(names[c] for c in m.crossings), m.segments,
                      m.result.relabel(names), m.source.relabel(names), m.end, m.over, m.raw)
                 for m in moves)


def reverse_plan(moves: Sequence[Move]) -> tuple[Move, ...]:
    """A tying plan from an untying one (Theorem 1)."""
    return tuple(reverse_move(m) for m in reversed(moves))


# --------------------------------------------------------------------------
# planning
# --------------------------------------------------------------------------

def _unknot_like(state: State) -> State:
    return State.unknot(list(state.components))


SEARCH_STATES = 2_000_000  # default bound of an untying search (about 700 MB)


def untying_plans(state: State, *, arrange: bool = False, method: str = "astar",
                  limits: Limits | None = None, max_plans: int = 64,
                  still: frozenset = frozenset()) -> PlanResult:
    """Minimal untying plans of ``state`` (uncrossing moves, AO_III when ``arrange``).
    Without a state bound, :data:`SEARCH_STATES` applies (memory). ``still``: ends
    ``(component, "E_l"|"E_r")`` never pulled out: the plans are the shortest that
    leave them where they are (A* only), longer than the minimal ones if need be."""
    limits = limits or Limits()
    if limits.max_states is None:
        limits = replace(limits, max_states=SEARCH_STATES)
    if method == "iterative":
        if still:
            raise ValueError("the iterative algorithm cannot keep ends still; use method 'astar'")
        if arrange:
            raise ValueError("the iterative algorithm uses uncrossing moves only (Wakamatsu §4); "
                             "use method 'astar' with AO_III")
        search = iterative(state, limits=limits)
    elif method == "astar":
        search = astar(state, arrange=arrange, limits=limits, max_plans=max_plans,
                       tie_budget=0 if max_plans == 1 else TIE_BUDGET, still=still)
    else:
        raise ValueError(f"unknown method {method!r} (one of {', '.join(METHODS)})")
    target = _unknot_like(state)
    plans = tuple(Plan("untying", state, target, follow(state, p, arrange=arrange))
                  for p in search.paths)
    note = None
    if not plans:
        note = f"no plan found: stopped at {search.stopped}" if search.stopped else "no plan"
    elif method == "iterative":
        note = "the iterative algorithm gives one minimal plan, not all of them"
    elif not search.exhaustive:
        note = "more plans of the same length exist than were listed"
    return PlanResult(plans, search, bool(plans), bool(plans) and search.exhaustive, note)


def tying_plans(state: State, **kw) -> PlanResult:
    """Minimal tying plans of ``state`` from ``E_l - E_r``: reversed untying plans."""
    res = untying_plans(state, **kw)
    source = _unknot_like(state)
    plans = tuple(Plan("tying", source, state, reverse_plan(p.moves)) for p in res.plans)
    return PlanResult(plans, res.search, res.minimal, res.exhaustive, res.note)


PROOF_STATES = 200_000  # default budget of the search for plans shorter than the valley plans


def general_plans(source: State, target: State, *, arrange: bool = False,
                  limits: Limits | None = None, max_plans: int = 64) -> PlanResult:
    """Minimal plans between two states with every operation (crossing moves too).

    First the best plans that untie down to a common state and tie up from
    there (:func:`.search.valley`: two small uncrossing graphs); then A* over
    every operation looks for anything shorter, within ``limits`` (default
    :data:`PROOF_STATES` states). If it finishes without finding one, the valley
    plans are minimal."""
    if target.n_crossings > source.n_crossings:
        # every move has an inverse, so a plan read backwards is a plan; searching
        # from the state with more crossings is much cheaper (the bound steers it)
        res = general_plans(target, source, arrange=arrange, limits=limits, max_plans=max_plans)
        plans = tuple(Plan("general", source, target, reverse_plan(p.moves)) for p in res.plans)
        return PlanResult(plans, res.search, res.minimal, res.exhaustive, res.note)
    limits = limits or Limits()
    v, pairs = valley(source, target, arrange=arrange, limits=limits, max_plans=max_plans)
    proof_limits = limits if limits.bounded else replace(limits, max_states=PROOF_STATES)
    if limits.timeout is not None:
        proof_limits = replace(proof_limits, timeout=max(0.0, limits.timeout - v.seconds))
    proof = between(source, target, arrange=arrange, limits=proof_limits, max_plans=max_plans,
                    below=v.n_t)
    search = Search("valley+astar", states=v.states + proof.states,
                    transitions=v.transitions + proof.transitions,
                    expanded=v.expanded + proof.expanded, complete=v.complete and proof.complete,
                    stopped=proof.stopped or v.stopped, seconds=v.seconds + proof.seconds)
    if proof.paths:  # shorter than every valley plan (or no valley plan)
        search.n_t, search.paths, search.exhaustive = proof.n_t, proof.paths, proof.exhaustive
        plans = tuple(Plan("general", source, target,
                           follow(source, p, arrange=arrange, crossing=True)) for p in proof.paths)
        return PlanResult(plans, search, True, proof.exhaustive,
                          None if proof.exhaustive else "more plans of the same length exist")
    plans = []
    for down, up in pairs:
        first = follow(source, down, arrange=arrange)
        second = reverse_plan(follow(target, up, arrange=arrange))
        middle = first[-1].result if first else source
        plans.append(Plan("general", source, target, first + _continue_labels(second, middle)))
    plans = tuple(plans)
    search.n_t = v.n_t
    minimal = bool(plans) and proof.complete
    if not plans:
        note = "no plan found" + (f": stopped at {search.stopped}" if search.stopped else "")
    elif minimal:
        note = ("minimal; the plans listed untie to a common state and tie from there, "
                "other plans of the same length may exist")
    else:
        note = (f"the shortest plans that untie to a common state and tie from there; "
                f"shorter plans were not ruled out (stopped at {proof.stopped})")
    return PlanResult(plans, search, minimal, False, note)


def plan(source: State, target: State, **kw) -> PlanResult:
    """Minimal plans from ``source`` to ``target``: untying when the target is
    unknotted, tying (Theorem 1) when the source is, otherwise every operation.
    ``method`` only applies to untying and tying."""
    if [c.kind for c in source.components] != [c.kind for c in target.components]:
        raise ValueError("the two states have different components (number or kind)")
    if source == target:
        return PlanResult((Plan("none", source, target, ()),), Search("none", states=1), True,
                          True, "FROM and TO are the same state")
    if target.n_crossings == 0:
        return untying_plans(source, **kw)
    if source.n_crossings == 0:
        return tying_plans(target, **kw)
    kw.pop("method", None)
    return general_plans(source, target, **kw)
