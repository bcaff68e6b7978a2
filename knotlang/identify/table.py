"""Names from the knot table: prime knots up to 10 crossings and their sums.

The table (``knotlang/data/knots.tsv``, from KnotInfo; see the README there)
holds one chirality per knot, with KnotInfo's Jones and Alexander polynomials. A
factor is ``(name, mirror)``: ``mirror`` False when the knot is the table's own
diagram (Jones as listed), True for its mirror image (Jones with ``t -> 1/t``), and
None when the Jones polynomial cannot tell (a chiral knot whose Jones polynomial is
symmetric, such as 9_42). Amphicheiral knots are always ``mirror`` False.

A connected sum's Jones polynomial is the product of its summands', so
:meth:`KnotTable.candidates` divides by table entries, with any number of
summands: spans add under connected sum, every nontrivial table knot has a Jones
span of at least 3 (in t) and no diagram has a span above its crossing count
(Kauffman, Murasugi, Thistlethwaite), so the search ends after at most ``span / 3
<= crossings / 3`` factors. The Jones polynomial does not tell every pair of knots
apart; every table knot or sum that fits is returned, except prime knots whose
crossing number exceeds the diagram's crossings (a diagram never has fewer
crossings than its knot) and sums of adequate knots whose crossing numbers add up
to more (crossing number is additive for adequate knots). Given the diagram's
Alexander polynomial (multiplicative under connected sum, blind to mirror images),
candidates whose product of Alexander polynomials differs are dropped too.
"""

from __future__ import annotations

import re
from bisect import bisect_left
from dataclasses import dataclass
from functools import lru_cache
from importlib.resources import files
from typing import Iterator

from .laurent import Poly, divide, key, mirror, mul

Factor = tuple[str, "bool | None"]


@dataclass(frozen=True)
class TableKnot:
    """One row of the table."""

    name: str
    crossings: int
    symmetry: str
    adequate: bool
    jones: Poly  # in s = t^(1/2), KnotInfo's chirality
    pd: tuple[tuple[int, int, int, int], ...]
    alexander: Poly | None = None  # in t, symmetric, Delta(1) = 1 (None: not in the file)

    @property
    def amphicheiral(self) -> bool:
        return self.crossings == 0 or "amphicheiral" in self.symmetry

    @property
    def order(self) -> tuple[int, int]:
        """Rolfsen order: crossing number, then index."""
        n, _, i = self.name.partition("_")
        return int(n), int(re.match(r"\d+", i).group(0)) if i else 0


def _parse_coefficients(text: str) -> Poly:
    """``lowest power, then the coefficients from there up`` -> ``{power: coefficient}``."""
    nums = [int(v) for v in text.split()]
    lo = nums[0]
    return {lo + k: c for k, c in enumerate(nums[1:]) if c}


def _parse_jones(text: str) -> Poly:
    return {2 * e: c for e, c in _parse_coefficients(text).items()}


def _parse_pd(text: str) -> tuple[tuple[int, int, int, int], ...]:
    if text == "-":
        return ()
    return tuple(tuple(int(e) for e in x.split(",")) for x in text.split(";"))  # type: ignore[misc]


def tsv_records(text: str) -> Iterator[dict[str, str]]:
    """The rows of a shipped data file: ``#`` comments and blank lines skipped, the first
    row the header, tab-separated columns."""
    header = None
    for line in text.splitlines():
        if not line or line.startswith("#"):
            continue
        cols = line.split("\t")
        if header is None:
            header = cols
            continue
        yield dict(zip(header, cols))


def parse_table(text: str) -> list[TableKnot]:
    rows = []
    for rec in tsv_records(text):
        alex = rec.get("alexander")
        rows.append(TableKnot(rec["name"], int(rec["crossings"]), rec["symmetry"],
                              rec["adequate"] == "Y", _parse_jones(rec["jones"]), _parse_pd(rec["pd"]),
                              _parse_coefficients(alex) if alex else None))
    return rows


@dataclass(frozen=True)
class Entry:
    """A table knot in one chirality."""

    knot: TableKnot
    mirror: bool | None
    jones: Poly

    @property
    def factor(self) -> Factor:
        return self.knot.name, self.mirror

    @property
    def probe(self) -> tuple[int, ...]:
        return _probe(self.jones)


_PROBE_POINTS = (2, 3, 5)


def _probe(p: Poly) -> tuple[int, ...]:
    """``p`` shifted to lowest power 0, evaluated at a few integers. If ``q`` divides
    ``p`` in Z[x, 1/x], then each value of ``q`` divides the matching value of ``p``:
    a cheap exact test that rules out most divisions."""
    lo = min(p)
    return tuple(sum(c * x ** (e - lo) for e, c in p.items()) for x in _PROBE_POINTS)


def _determinant(p: Poly) -> int | None:
    """``|V(-1)|`` of a knot's Jones polynomial (in ``s = t^(1/2)``, ``t = -1`` is ``s = i``),
    the knot's determinant; None for half-integer powers (a link with an even number of
    components)."""
    if any(e % 2 for e in p):
        return None
    return abs(sum(c if (e // 2) % 2 == 0 else -c for e, c in p.items()))


class KnotTable:
    """The table, indexed by Jones polynomial (both chiralities)."""

    def __init__(self, knots: list[TableKnot]):
        self.knots = sorted(knots, key=lambda k: k.order)
        self.by_name = {k.name: k for k in self.knots}
        self.entries: list[Entry] = []
        for k in self.knots:
            if k.crossings == 0:
                continue
            m = mirror(k.jones)
            if k.amphicheiral:
                self.entries.append(Entry(k, False, k.jones))
            elif m == k.jones:
                self.entries.append(Entry(k, None, k.jones))
            else:
                self.entries.append(Entry(k, False, k.jones))
                self.entries.append(Entry(k, True, m))
        self._probes = [e.probe for e in self.entries]
        # the search walks the entries by Jones span (then table order): a sum's factors
        # are listed in that order, so every sum is met once
        spans = [max(e.jones) - min(e.jones) for e in self.entries]
        self._order = sorted(range(len(self.entries)), key=lambda i: (spans[i], i))
        self._spans = [spans[i] for i in self._order]
        self.by_jones: dict[tuple, list[int]] = {}  # -> positions in the search order
        by_det: dict[int, list[int]] = {}
        for pos, i in enumerate(self._order):
            self.by_jones.setdefault(key(self.entries[i].jones), []).append(pos)
            by_det.setdefault(_determinant(self.entries[i].jones), []).append(pos)
        self._by_det = sorted(by_det.items())  # (determinant, positions in the search order)

    def candidates(self, jones: Poly, diagram_crossings: int | None = None,
                   max_factors: int | None = None, *,
                   alexander: Poly | None = None) -> list[tuple[Factor, ...]]:
        """Every sum of table knots with this Jones polynomial (of at most
        ``max_factors`` summands when given; the span bounds the search anyway), and,
        when ``alexander`` is given, with that Alexander polynomial too.

        Each candidate is a tuple of factors in table order; ``()`` is the unknot.
        """
        if jones == {0: 1}:
            out = [()]
        else:
            found: list[tuple[int, ...]] = []
            self._search(jones, 0, max_factors, (), found)
            out = []
            for combo in found:
                ents = [self.entries[i] for i in sorted(self._order[pos] for pos in combo)]
                if diagram_crossings is not None and not self._fits(ents, diagram_crossings):
                    continue
                out.append(tuple(e.factor for e in ents))
        if alexander is not None:
            out = [c for c in out if self.alexander_of(c) == alexander]
        return sorted(set(out), key=_candidate_order(self))

    def alexander_of(self, factors: tuple[Factor, ...]) -> Poly:
        """The Alexander polynomial of a sum of table knots (the product of theirs)."""
        out: Poly = {0: 1}
        for name, _ in factors:
            a = self.by_name[name].alexander
            if a is None:
                raise ValueError(f"the table has no Alexander polynomial for {name}")
            out = mul(out, a)
        return out

    def _search(self, jones: Poly, start: int, left: int | None, picked: tuple[int, ...],
                found: list[tuple[int, ...]]) -> None:
        for pos in self.by_jones.get(key(jones), []):
            if pos >= start:
                found.append(picked + (pos,))
        if left is not None and left <= 1:
            return
        span = max(jones) - min(jones)
        values = _probe(jones)
        spans, order, entries, probes = self._spans, self._order, self.entries, self._probes
        # a factor's determinant |V(-1)| divides the sum's (it is multiplicative)
        det = _determinant(jones)
        tried = sorted(pos for d, group in self._by_det if det is None or det % d == 0
                       for pos in group[bisect_left(group, start):])
        for pos in tried:
            if 2 * spans[pos] > span:  # the quotient needs a span of at least this one's
                break
            i = order[pos]
            if any(v % d for v, d in zip(values, probes[i]) if d):
                continue
            q = divide(jones, entries[i].jones)
            if q is not None and q != {0: 1}:
                self._search(q, pos, None if left is None else left - 1, picked + (pos,), found)

    @staticmethod
    def _fits(ents: list[Entry], n: int) -> bool:
        if len(ents) == 1:
            return ents[0].knot.crossings <= n
        if all(e.knot.adequate for e in ents):
            return sum(e.knot.crossings for e in ents) <= n
        return True


def _candidate_order(table: KnotTable):
    def order(cand: tuple[Factor, ...]):
        return (len(cand), [(table.by_name[n].order, m is None, bool(m)) for n, m in cand])
    return order


@lru_cache(maxsize=1)
def default_table() -> KnotTable:
    """The shipped table (read once)."""
    text = files("knotlang").joinpath("data/knots.tsv").read_text(encoding="utf-8")
    return KnotTable(parse_table(text))
