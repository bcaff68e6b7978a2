"""Tightenability of a crossing state (Wakamatsu §5), on the combinatorial map.

*Tightening* is pulling some grasped segments apart until the other segments
are as short as they get, without the crossing state changing. A state is

* **complete** when grasping and pulling the terminal segments is enough: with
  both ends held no UO_I or UO_II applies (UO_IV needs a free end);
* **partial** when some intermediate *outer* segments (on the outer face: the
  only ones a hand can pull away from the knot) must be grasped too. Grasping
  them cuts the rope into pieces, and (a) each piece, keeping only the crossings
  with both visits in it (and with rigid objects), admits no UO_I / UO_II, and
  some piece keeps a crossing, in every connected part (the paper's test); (b) every UO_I / UO_II of the whole
  state has a grasped target segment (our addition: the paper's test forgets the
  crossings between pieces, and without (b) a bow's ears may slip);
* **untightenable** when no choice of outer segments satisfies (a) and (b).

The search is exact: a piece's verdict depends only on its two ends and (b) on
which candidates a path passes, so the fewest grasps are a shortest path over
the candidate segments (O(K^2) piece checks for K outer segments, not 2^K).
``docs/tightening.md`` gives the paper's reasoning, this formalisation and the
choices made where the paper is unreadable or silent.
"""

from __future__ import annotations

import heapq
from bisect import bisect_right
from dataclasses import dataclass, field
from typing import Any, Sequence

from .topology.diagram import Diagram
from .topology.moves import uo1, uo2
from .topology.state import State
from .topology.word import Word, format_visit

COMPLETE = "complete"
PARTIAL = "partial"
UNTIGHTENABLE = "untightenable"
KINDS = (COMPLETE, PARTIAL, UNTIGHTENABLE)


@dataclass(frozen=True)
class Piece:
    """One part of a rope between two grasped segments, as the check sees it.

    ``word``: the piece's visits that survive (crossings with both visits in the
    piece, or with an object), printed with the state's crossing numbers.
    ``loosening``: a UO_I / UO_II of that word (the first found), which would
    change the piece when it is pulled; empty for a tight piece.
    """

    component: str
    first: str  # grasped segment where the piece starts (S0 at E_l)
    last: str  # grasped segment where it ends (Sm at E_r)
    crossings: tuple[int, ...]  # crossing numbers kept in the piece
    word: str
    loosening: tuple[str, ...] = ()

    @property
    def knotted(self) -> bool:
        """Keeps a crossing (its own, or with an object): there is something to tighten."""
        return bool(self.crossings)

    @property
    def tight(self) -> bool:
        return not self.loosening

    def to_json(self) -> dict[str, Any]:
        return {"component": self.component, "from": self.first, "to": self.last,
                "crossings": list(self.crossings), "word": self.word,
                "knotted": self.knotted, "loosening": list(self.loosening)}


@dataclass(frozen=True)
class Tightening:
    """How (and whether) a state can be pulled tight.

    ``pull``: grasped segments to pull apart (the ends of knotted pieces);
    ``hold``: grasped segments only kept in place so the state cannot change
    (ends of pieces without crossings). The paper's *pulling segments* are
    :attr:`grasp`, both together. ``steps`` is the reasoning, in order.
    """

    kind: str
    pull: tuple[str, ...]
    hold: tuple[str, ...]
    outer: tuple[str, ...]
    cuts: tuple[str, ...] = ()
    pieces: tuple[Piece, ...] = ()
    steps: tuple[str, ...] = ()
    alternatives: tuple[tuple[str, ...], ...] = ()  # other fewest-cut choices
    order: dict[str, int] = field(default_factory=dict, repr=False, compare=False)

    @property
    def grasp(self) -> tuple[str, ...]:
        """Every grasped segment, in rope order: the paper's pulling segments."""
        return tuple(sorted(self.pull + self.hold, key=lambda s: self.order.get(s, 0)))

    def to_json(self) -> dict[str, Any]:
        return {"kind": self.kind, "pull": list(self.pull), "hold": list(self.hold),
                "grasp": list(self.grasp), "cuts": list(self.cuts), "outer": list(self.outer),
                "pieces": [p.to_json() for p in self.pieces], "steps": list(self.steps),
                "alternatives": [list(a) for a in self.alternatives]}


# --------------------------------------------------------------------------
# outer segments
# --------------------------------------------------------------------------

def outer_faces(state: State) -> dict[int, int]:
    """Outer face of every connected part that holds a rope, keyed by component.

    The part of component 0 uses semantics §3 (the face round the first
    ``E_l``); another part, drawn apart on the table, uses the face round the
    ``E_l`` of its first component likewise.
    """
    dg = state.diagram
    out: dict[int, int] = {}
    for part in dg.parts:
        if not any(state.components[c].movable for c in part):
            continue
        face = dg.end_face(min(part), "E_l")
        for c in part:
            out[c] = face
    return out


def outer_segments(state: State) -> list[int]:
    """Global indices of the rope segments on the outer face, in tracing order.

    The order is Wakamatsu's trace: start at ``E_l`` going along the rope with
    the outer region on the right, switch at crossings so that it stays on the
    right (Table 1), turn back at ``E_r``. That walk is exactly the face walk of
    the outer face in the combinatorial map, started at ``S0``'s forward dart.
    """
    dg = state.diagram
    seen: dict[int, None] = {}
    for part in dg.parts:
        if not any(state.components[c].movable for c in part):
            continue
        start = d = 2 * dg.seg_base[min(part)]
        while True:
            g = d >> 1
            if state.components[dg.segment(g).component].movable:
                seen.setdefault(g, None)
            d = dg.sigma[d ^ 1]
            if d == start:
                break
    return list(seen)


# --------------------------------------------------------------------------
# pieces
# --------------------------------------------------------------------------

class _Pieces:
    """Verdicts of the pieces of one state, memoised by (rope, start, end)."""

    def __init__(self, state: State):
        self.state = state
        self.word = state.word
        self.objects = [c for c, comp in enumerate(state.components) if not comp.movable]
        self.where: dict[int, list[tuple[int, int]]] = {}
        for c, comp in enumerate(self.word):
            for p, code in enumerate(comp):
                self.where.setdefault(code >> 2, []).append((c, p))
        self.object_ids = {x for x, vs in self.where.items()
                           if any(c in self.objects for c, _ in vs)}
        self.memo: dict[tuple[int, int, int], Piece] = {}

    def view(self, c: int, a: int, b: int) -> tuple[Word, tuple[int, ...]]:
        """The word the check sees for visits ``a .. b-1`` of rope ``c``: the
        piece (with its own and its object crossings) and every object."""
        comp = self.word[c]
        inside = {}
        for p in range(a, b):
            x = comp[p] >> 2
            inside[x] = inside.get(x, 0) + 1
        own = tuple(sorted(x for x, k in inside.items() if k == 2))
        keep = set(own) | {x for x in inside if x in self.object_ids}
        piece = tuple(code for code in comp[a:b] if (code >> 2) in keep)
        objs = []
        for o in self.objects:
            objs.append(tuple(code for code in self.word[o]
                              if (code >> 2) in keep or all(k in self.objects for k, _ in self.where[code >> 2])))
        kept = tuple(sorted(keep))
        return (piece, *objs), kept

    def piece(self, c: int, a: int, b: int) -> Piece:
        key = (c, a, b)
        hit = self.memo.get(key)
        if hit is not None:
            return hit
        view, kept = self.view(c, a, b)
        out = Piece(*self._names(c, a, b), kept, _format(view[0]), _first_loosening(view, len(self.objects)))
        self.memo[key] = out
        return out

    def _names(self, c: int, a: int, b: int) -> tuple[str, str, str]:
        st = self.state
        base = st.diagram.seg_base[c]
        return st.components[c].name, st.segment_name(base + a), st.segment_name(base + b)


def _format(comp: tuple[int, ...]) -> str:
    return " - ".join(["E_l", *(format_visit(code) for code in comp), "E_r"])


def _first_loosening(view: Word, n_objects: int) -> tuple[str, ...]:
    """The first UO_I / UO_II of a piece's view (one is enough to reject it;
    a tight piece, the only kind a result reports, has none)."""
    if not view[0]:
        return ()
    movable = (True,) + (False,) * n_objects
    for m in uo1(view, movable):
        return (_describe(m.op, m.crossings),)
    for m in uo2(view, movable, Diagram(view)):
        return (_describe(m.op, m.crossings),)
    return ()


def _describe(op: str, crossings: Sequence[int]) -> str:
    return f"{op} " + ", ".join(f"C{x}" for x in sorted(crossings))


# --------------------------------------------------------------------------
# cut search
# --------------------------------------------------------------------------

# (node, parts that already have a knotted piece, positions still to grasp)
_Key = tuple[int, frozenset, frozenset]


class _Search:
    """Fewest intermediate grasps over all ropes at once.

    Nodes are global segment indices: every rope's terminal segments (always
    grasped) and its candidate cuts, in rope order, so a choice of cuts is a
    path. An edge between two grasps of one rope is the piece between them and
    must be tight (rule a); the candidates it skips stay free, so every
    loosening move of the whole state that has a skipped target must be blocked
    by another grasp later on the path (rule b): those are carried along as
    positions still to grasp.
    """

    def __init__(self, state: State, pieces: _Pieces, ropes: list[int], cands: list[int],
                 partners: dict[int, list[int | None]]):
        dg = state.diagram
        self.pieces, self.cands, self.partners = pieces, cands, partners
        self.rope_nodes: list[list[int]] = []
        self.base = {}
        for c in ropes:
            b, m = dg.seg_base[c], len(state.word[c])
            self.base[c] = b
            self.rope_nodes.append(sorted({b, b + m, *(g for g in cands if b < g < b + m)}))
        self.rope_of = {g: r for r, nodes in enumerate(self.rope_nodes) for g in nodes}
        self.ropes = ropes
        # every connected part of the diagram with a crossing needs a knotted piece
        part_of = {c: i for i, part in enumerate(dg.parts) for c in part}
        self.part = [part_of[c] for c in ropes]
        self.needed = frozenset(part_of[c] for c in ropes
                                if any(state.word[k] for k in dg.parts[part_of[c]]))

    def successors(self, key: _Key, only_end: bool = False):
        """Yield ``(v, key after grasping v next)`` for the grasps allowed after
        ``key``'s node on its rope, nearest first (the rope's end last).

        Walking outwards, every passed candidate becomes free: that is invalid
        if it had to be grasped, or if some loosening move has it as its only
        graspable target; its moves' other targets must be grasped later.
        """
        u, knotted, required = key
        r = self.rope_of[u]
        nodes = self.rope_nodes[r]
        c = self.ropes[r]
        base = self.base[c]
        later = set(required)
        for v in nodes[bisect_right(nodes, u):]:
            end = v == nodes[-1]
            if end or not only_end:
                pc = self.pieces.piece(c, u - base, v - base)
                if pc.tight:
                    done = knotted | {self.part[r]} if pc.knotted else knotted
                    yield v, (v, done, frozenset(later - {v}))
            if end or v in later:
                return
            for t in self.partners.get(v, ()):
                if t is None:
                    return
                if t > v:  # a smaller t is u itself, or was grasped, or was passed (then v is in later)
                    later.add(t)

    def run(self, cap: int) -> tuple[int, list[tuple[int, ...]]] | None:
        first = self.rope_nodes[0][0]
        goal = self.rope_nodes[-1][-1]
        layer: dict[_Key, list[tuple[int, ...]]] = {(first, frozenset(), frozenset()): [()]}
        for k in range(len(self.cands) + 1):
            layer = self._close(layer, cap)
            done = sorted(p for (node, knotted, req), paths in layer.items()
                          if node == goal and knotted >= self.needed and not req for p in paths)
            if done:
                return k, done[:cap]
            nxt: dict[_Key, list[tuple[int, ...]]] = {}
            for key, paths in sorted(layer.items(), key=lambda kv: _order(kv[0])):
                end = self.rope_nodes[self.rope_of[key[0]]][-1]
                for v, new in self.successors(key):
                    if v != end:
                        nxt.setdefault(new, []).extend(p + (v,) for p in paths)
            if not nxt:
                return None
            layer = {key: sorted(set(v))[:cap] for key, v in nxt.items()}
        return None

    def _close(self, layer: dict[_Key, list[tuple[int, ...]]], cap: int
               ) -> dict[_Key, list[tuple[int, ...]]]:
        """Add everything reachable without a new cut: to the rope's end, and on
        from a rope's end to the next rope's start. Edges only go forward, so
        states are settled in node order."""
        out = {key: list(v) for key, v in layer.items()}
        heap = [_order(key) + (key,) for key in out]
        heapq.heapify(heap)
        done: set[_Key] = set()
        while heap:
            key = heapq.heappop(heap)[-1]
            if key in done:
                continue
            done.add(key)
            paths = out[key] = sorted(set(out[key]))[:cap]
            u = key[0]
            r = self.rope_of[u]
            end = self.rope_nodes[r][-1]
            if u == end:
                if r + 1 == len(self.rope_nodes):
                    continue
                new: _Key | None = (self.rope_nodes[r + 1][0], key[1], key[2])
            else:
                new = next((k for v, k in self.successors(key, only_end=True) if v == end), None)
            if new is not None:
                out.setdefault(new, []).extend(paths)
                heapq.heappush(heap, _order(new) + (new,))
        return out


def _order(key: _Key) -> tuple:
    return (key[0], tuple(sorted(key[1])), tuple(sorted(key[2])))


# --------------------------------------------------------------------------
# the analysis
# --------------------------------------------------------------------------

def tighten(state: State, *, max_alternatives: int = 8) -> Tightening:
    """Decide complete / partial / untightenable and which segments to grasp."""
    dg = state.diagram
    name = state.segment_name
    order = {name(g): g for g in range(dg.n_segments)}
    ropes = [c for c, comp in enumerate(state.components) if comp.movable]
    terminals: list[int] = []
    for c in ropes:
        base, m = dg.seg_base[c], len(state.word[c])
        terminals.extend(dict.fromkeys((base, base + m)))
    term_names = tuple(name(g) for g in terminals)
    outer = outer_segments(state)
    outer_names = tuple(name(g) for g in outer)
    steps = [f"outer segments (tracing the outer face from E_l): {', '.join(outer_names) or 'none'}"]

    def result(kind: str, pull=(), hold=(), **kw) -> Tightening:
        return Tightening(kind, tuple(pull), tuple(hold), outer_names, steps=tuple(steps),
                          order=order, **kw)

    if not ropes:
        steps.append("no rope: nothing can be pulled")
        return result(UNTIGHTENABLE)
    if state.n_crossings == 0:
        steps.append("no crossings: pulling the terminal segments cannot change the state")
        return result(COMPLETE, term_names)

    faces = outer_faces(state)
    for c in ropes:
        for end in ("E_l", "E_r"):
            if dg.end_face(c, end) != faces[c]:
                g = dg.end_segment(c, end)
                steps.append(f"terminal segment {name(g)} ({end}) is an inner segment: it lies in "
                             f"face {dg.end_face(c, end)}, not in the outer face {faces[c]}, so it "
                             "cannot be pulled away without the rope crossing itself (the method "
                             "assumes both terminal segments are outer)")
                return result(UNTIGHTENABLE)

    loosening = [m for m in state.moves() if m.op in ("UO_I", "UO_II")]
    if not loosening:
        steps.append("with the terminal segments grasped no UO_I or UO_II applies "
                     "(UO_IV needs a free end): pulling them keeps the crossing state")
        return result(COMPLETE, term_names)
    steps.append("not completely tightenable: with the terminal segments grasped the state can "
                 "still change by " + "; ".join(_move_text(m) for m in loosening))

    outer_set = set(outer)
    cands = sorted(g for g in outer if not dg.is_terminal(g))
    partners: dict[int, list[int | None]] = {}
    for m in loosening:
        opts = sorted({order[s] for s in m.segments} & outer_set)
        if not opts:
            steps.append(f"untightenable: {_move_text(m)} moves only inner segments, which no hand "
                         "can hold, so the state changes whatever is grasped")
            return result(UNTIGHTENABLE)
        for s in opts:
            partners.setdefault(s, []).append(next((t for t in opts if t != s), None))

    pieces = _Pieces(state)
    found = _Search(state, pieces, ropes, cands, partners).run(max_alternatives + 1)
    checked = len(pieces.memo)
    if found is None:
        steps.append(f"untightenable: no choice among the {2 ** len(cands) - 1} non-empty sets of the "
                     f"{len(cands)} intermediate outer segments ({checked} distinct pieces checked) "
                     "leaves every piece tight, some piece with a crossing and every loosening move "
                     "with a grasped segment")
        return result(UNTIGHTENABLE)
    n_cuts, choices = found

    def unpack(cuts: tuple[int, ...]) -> list[Piece]:
        ps = []
        for c in ropes:
            base, m = dg.seg_base[c], len(state.word[c])
            bounds = [0, *(g - base for g in cuts if base < g < base + m), m]
            ps.extend(pieces.piece(c, a, b) for a, b in zip(bounds, bounds[1:]) if a < b or m == 0)
        return ps

    cuts = choices[0]
    chosen = unpack(cuts)
    pull, hold = _pull_hold(terminals, cuts, chosen, name)
    for g in cuts:
        blocked = [_move_text(m) for m in loosening if name(g) in m.segments]
        if blocked:
            steps.append(f"grasping {name(g)} holds a target segment of {'; '.join(blocked)}, "
                         "so that move cannot happen")
    for pc in chosen:
        what = (f"keeps C{', C'.join(map(str, pc.crossings))} and no UO_I/UO_II applies: "
                "it tightens when its two ends are pulled apart") if pc.knotted else \
            "keeps no crossing of its own: it only becomes a straight piece"
        steps.append(f"piece {pc.first}..{pc.last} of {pc.component}: {pc.word}: {what}")
    steps.append(f"partially tightenable with {n_cuts} intermediate pulling segment(s) "
                 f"{', '.join(name(g) for g in cuts)} ({checked} distinct pieces checked)")
    if hold:
        steps.append(f"hold {', '.join(hold)}: it ends no piece with a crossing, it is only kept in "
                     "place against the pull so that the state cannot change")
    alts = []
    for other in choices[1:max_alternatives + 1]:
        a_pull, a_hold = _pull_hold(terminals, other, unpack(other), name)
        alts.append(tuple(sorted(a_pull + a_hold, key=order.__getitem__)))
    return result(PARTIAL, pull, hold, cuts=tuple(name(g) for g in cuts), pieces=tuple(chosen),
                  alternatives=tuple(alts))


def _move_text(m) -> str:
    return f"{_describe(m.op, m.numbers())} on {', '.join(m.segments)}"


def _pull_hold(terminals: list[int], cuts: Sequence[int], pieces: list[Piece], name
               ) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """A grasped segment is pulled when it ends a knotted piece, else only held."""
    knotted_ends = {s for pc in pieces if pc.knotted for s in (pc.first, pc.last)}
    grasped = sorted(set(terminals) | set(cuts))
    pull = tuple(name(g) for g in grasped if name(g) in knotted_ends)
    hold = tuple(name(g) for g in grasped if name(g) not in knotted_ends)
    return pull, hold
