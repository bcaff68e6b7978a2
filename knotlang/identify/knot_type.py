"""What knot a state ties: close it, simplify, compute Jones, look the name up.

Chirality convention: a factor's ``mirror`` is relative to KnotInfo's diagram of
that knot. KnotInfo's 3_1 is the right-handed (positive) trefoil, ``V = t + t^3 -
t^4``; Yamakawa's overhand knot (all crossings negative, semantics §2) is the
left-handed one, so it reports ``3_1`` with ``mirror: true``. The granny knot is
``3_1#3_1`` with both factors of one chirality, the square knot ``3_1#3_1`` with
one of each.

The Jones polynomial finds the table knots and sums that may fit; when there is at
least one, the Alexander polynomial of the diagram (:mod:`.alexander`) is computed
too and every candidate whose Alexander polynomial differs is dropped (and kept in
``ruled_out``). When several table knots or sums are left, ``name`` is None and all
of them are listed in ``candidates``; when none is left the knot is not in the table
and is reported by its invariants only. ``invariants`` says which invariants the
answer rests on: diagrams of more than :data:`ALEXANDER_MAX_CROSSINGS` crossings
after simplification are named by Jones alone. Links (several closed components)
are reported by Jones only.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from ..topology import State
from ..topology.word import Word
from .alexander import alexander_of_word, format_alexander
from .closure import close
from .jones import format_jones, jones_of_word
from .laurent import Poly
from .simplify import R3_BUDGET, simplify_closed
from .table import Factor, KnotTable, default_table

UNKNOT = "0_1"
ALEXANDER_MAX_CROSSINGS = 60  # above this (after simplification) names rest on Jones alone
TABLE_MAX_CROSSINGS = 10  # the table's prime knots


@dataclass(frozen=True)
class KnotType:
    """The type of one closed diagram."""

    jones: Poly  # in s = t^(1/2)
    crossings: int  # of the closed diagram after simplification
    components: int
    candidates: tuple[tuple[Factor, ...], ...]  # () is the unknot
    word: Word  # the simplified closed diagram (components read cyclically)
    alexander: Poly | None = None  # in t, normalised; None when not computed
    ruled_out: tuple[tuple[Factor, ...], ...] = ()  # Jones matches the Alexander polynomial rules out

    @property
    def invariants(self) -> tuple[str, ...]:
        """The invariants the name (or its absence) was checked with."""
        return ("jones", "alexander") if self.alexander is not None else ("jones",)

    @property
    def name(self) -> str | None:
        """Factor names joined by ``#`` in table order, or None unless one sum of
        table knots fits (up to chirality)."""
        names = {tuple(n for n, _ in cand) for cand in self.candidates}
        if len(names) != 1:
            return None
        only = names.pop()
        return "#".join(only) if only else UNKNOT

    @property
    def factors(self) -> tuple[Factor, ...]:
        """The summands with their chirality; a chirality on which the candidates
        disagree is None. Empty for the unknot and when unnamed."""
        if self.name is None or not self.candidates:
            return ()
        out = []
        for pos in zip(*self.candidates):
            mirrors = {m for _, m in pos}
            out.append((pos[0][0], mirrors.pop() if len(mirrors) == 1 else None))
        return tuple(out)

    def to_json(self) -> dict[str, Any]:
        return {
            "name": self.name,
            "factors": [_factor_json(f) for f in self.factors],
            "jones": format_jones(self.jones),
            "crossings": self.crossings,
            "candidates": [_candidate_json(c) for c in self.candidates],
            "invariants": list(self.invariants),
            # a name from a diagram of at most 10 crossings is the knot's (it is a table knot or
            # a sum of them, and the only one with these invariants); above that it may be a
            # knot beyond the table that shares them
            "certain": self.name is not None and self.crossings <= TABLE_MAX_CROSSINGS,
            "alexander": format_alexander(self.alexander) if self.alexander is not None else None,
            "ruled_out": [_candidate_json(c) for c in self.ruled_out],
        }

    def describe(self) -> str:
        """One line for people: ``3_1 (mirror)``, ``3_1#3_1 (one mirrored)``, ..."""
        if self.components > 1:
            return f"{self.components}-component link"
        name = self.name
        if name is None:
            if self.ruled_out:
                twins = " or ".join(f"{_show(c)}'s" for c in self.ruled_out)
                return (f"not in the table: its Jones polynomial equals {twins}, "
                        "but its Alexander polynomial differs")
            if not self.candidates:
                return "not in the table (prime knots up to 10 crossings and their sums)"
            return "one of " + ", ".join(_show(c) for c in self.candidates) + self._basis()
        return (_show(self.factors) if self.factors else name) + self._basis()

    def _basis(self) -> str:
        """What a name rests on, when that needs saying."""
        if self.alexander is None:
            return f" (by Jones alone: Alexander not computed above {ALEXANDER_MAX_CROSSINGS} crossings)"
        if self.crossings > TABLE_MAX_CROSSINGS:
            return (f" (by Jones and Alexander; with {self.crossings} crossings it could still be "
                    "a knot outside the table)")
        return ""


def _factor_json(f: Factor) -> dict[str, Any]:
    return {"name": f[0], "mirror": f[1]}


def _candidate_json(c: tuple[Factor, ...]) -> dict[str, Any]:
    return {"name": "#".join(n for n, _ in c) or UNKNOT, "factors": [_factor_json(f) for f in c]}


def _show(factors: tuple[Factor, ...]) -> str:
    if not factors:
        return UNKNOT
    marks = {False: "", True: "*", None: "(?)"}
    return "#".join(f"{n}{marks[m]}" for n, m in factors)


@dataclass(frozen=True)
class Identification:
    """Both closures of a state."""

    over: KnotType
    under: KnotType
    ends_same_face: bool

    def to_json(self) -> dict[str, Any]:
        return {"over": self.over.to_json(), "under": self.under.to_json(),
                "ends_same_face": self.ends_same_face}


def knot_type(closed: Word, table: KnotTable | None = None, budget: int = R3_BUDGET) -> KnotType:
    """Type of a closed word (components read as cycles)."""
    word = simplify_closed(closed, budget)
    n = sum(len(comp) for comp in word) // 2
    jones = jones_of_word(word)
    cands: tuple[tuple[Factor, ...], ...] = ()
    alexander: Poly | None = None
    ruled_out: tuple[tuple[Factor, ...], ...] = ()
    if len(word) == 1:
        table = table or default_table()
        cands = tuple(table.candidates(jones, n))
        if cands and n <= ALEXANDER_MAX_CROSSINGS:
            alexander = alexander_of_word(word)
            ruled_out = tuple(c for c in cands if table.alexander_of(c) != alexander)
            cands = tuple(c for c in cands if c not in ruled_out)
    return KnotType(jones, n, len(word), cands, word, alexander, ruled_out)


def identify(state: State | Word, table: KnotTable | None = None,
             budget: int = R3_BUDGET) -> Identification:
    """Knot types of the over- and under-closure of a state (semantics §5).

    ``ends_same_face`` is True when no closing arc had to cross anything (for one
    rope: its two ends lie in one face); then both closures are the same knot.
    """
    word = state.word if isinstance(state, State) else state
    over = close(word, over=True)
    under = close(word, over=False)
    same = over.added == 0
    kt_over = knot_type(over.word, table, budget)
    kt_under = kt_over if same else knot_type(under.word, table, budget)
    return Identification(kt_over, kt_under, same)
