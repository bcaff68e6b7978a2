"""The basic operations of Wakamatsu §2.2 with the face rule of semantics §4.

Everything here works on raw words (see :mod:`.word`) so the planner can call it
in its inner loop; :meth:`knotlang.State.moves` wraps the results with labels.

* Uncrossing moves and AO_III are found from the faces of the diagram: UO_II
  needs a 2-sided face, AO_III a 3-sided one, so a move that only matches the
  visit pattern but has other rope in between is never produced.
* Crossing moves are defined as inverses: a CO result is any *realizable* word
  from which the matching valid uncrossing move leads back. They are generated
  by inserting visits and filtering with the realizability check (and the bigon
  face for CO_II), with a face-sharing pre-filter that is a necessary condition.

``movable[c]`` is False for a rigid object: its segments are never the moved
strand and its ends never move.

Speed: :func:`scan` finds every uncrossing/arranging move of a *flat* word
(:func:`knotlang.topology.diagram.flatten`) in one pass plus O(1) per candidate
face, and :func:`successors` / :func:`expand` give the canonical results
directly (byte translate tables: removing crossings from a canonical word keeps
first-visit order), which is the planner's inner loop. The public generators
below are thin wrappers over the same scan, so there is one move finder.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import product
from typing import Iterator, Sequence

from .diagram import BACKWARD_TURN, FORWARD_TURN, Diagram, flatten, is_realizable, unflatten
from .word import Word, remove_crossings, visit

UNCROSSING = ("UO_I", "UO_II", "UO_IV")
ARRANGING = ("AO_III",)
CROSSING = ("CO_I", "CO_II", "CO_IV")
OPERATIONS = UNCROSSING + ARRANGING + CROSSING
INVERSE = {"UO_I": "CO_I", "UO_II": "CO_II", "UO_IV": "CO_IV", "AO_III": "AO_III",
           "CO_I": "UO_I", "CO_II": "UO_II", "CO_IV": "UO_IV"}


@dataclass(frozen=True)
class RawMove:
    """One transition on a raw word.

    ``crossings``: ids removed or permuted (in the source word) or created (in
    ``result``). ``segments``: global segment indices in the *source* word: the
    target segment(s) of an uncrossing or arranging move (for UO_II the upper
    one first; for AO_III upper, lower, mixed), or where new crossings are laid
    by a crossing move (CO_II: the strand that goes over first; CO_IV: the
    segment the end is laid across). ``end``: ``(component, "E_l"|"E_r")`` for
    UO_IV / CO_IV. ``over``: whether the end (IV), or the first visit (CO_I),
    is the upper strand.
    """

    op: str
    crossings: tuple[int, ...]
    segments: tuple[int, ...]
    result: Word
    end: tuple[int, str] | None = None
    over: bool | None = None


def _all_movable(word: Word) -> tuple[bool, ...]:
    return (True,) * len(word)


def _seg_base(word: Word) -> list[int]:
    out, base = [], 0
    for comp in word:
        out.append(base)
        base += len(comp) + 1
    return out


# --------------------------------------------------------------------------
# uncrossing and arranging: one scan of the flat word, no map built
# --------------------------------------------------------------------------
#
# UO_II needs a 2-sided face and AO_III a 3-sided one, and each such face has
# exactly one upper-upper segment, so walking the face step ``phi`` (see
# :mod:`.diagram`, flat words) from the two darts of every upper-upper segment
# finds every candidate face in O(1) each: no full face tracing. Faces are
# reported in the order of their smallest dart, which is the order in which
# :class:`Diagram` numbers them.

_FT, _BT = FORWARD_TURN, BACKWARD_TURN

# A descriptor is (op, crossings, segments, end, over, swaps): ids and global
# segment indices of the word scanned, as in RawMove; ``end`` is (component,
# "E_l"|"E_r"); ``swaps`` are AO_III's segments in face order.
Descriptor = tuple


def _segment_components(flat) -> list[int]:
    """Component index of every global segment."""
    out, c = [], 0
    for code in flat:
        out.append(c)
        if not code:
            c += 1
    out.append(c)
    return out


def scan(flat, movable: Sequence[bool] | None = None, arrange: bool = False, *,
         kinks: bool = True, bigons: bool = True, ends: bool = True,
         upper_segments: Sequence[int] | None = None) -> list[Descriptor]:
    """Every UO_I, UO_II, UO_IV (and AO_III) move of a flat word, in the order of
    :func:`all_moves`. ``movable`` None means every component is a rope.
    ``upper_segments``: look for faces only beside these upper-upper segments
    (with ``kinks=False``), for a local question such as "is there a bigon here"."""
    L = len(flat)
    if movable is not None and all(movable):
        movable = None
    comp_of = _segment_components(flat) if movable is not None else None
    out: list[Descriptor] = []
    uu: list[int] = []
    kink_segs: list[int] = []
    if upper_segments is not None:
        uu = [g for g in upper_segments if 0 < g < L and flat[g - 1] & flat[g] & 2]
    else:
        for g, (a, b) in enumerate(zip(flat, flat[1:]), 1):
            if a & b & 2:
                uu.append(g)
            elif a ^ b == 2:
                kink_segs.append(g)
    if kinks:
        for g in kink_segs:
            if comp_of is None or movable[comp_of[g]]:
                out.append(("UO_I", (flat[g] >> 2,), (g,), None, bool(flat[g - 1] & 2), None))
    pos = dict(zip(flat, range(L))) if uu and (bigons or arrange) else None

    def phi(e: int) -> int:
        h = e >> 1
        if e & 1:
            c = flat[h - 1] if h else 0
            return 2 * pos[c ^ 2] + _BT[c & 3] if c else e - 1
        c = flat[h] if h < L else 0
        return 2 * pos[c ^ 2] + _FT[c & 3] if c else e + 1

    faces2: list[tuple[int, tuple[int, int], int, int]] = []
    faces3: list[tuple[int, tuple[int, int, int]]] = []
    if pos is not None:
        for g in uu:
            for d in (2 * g, 2 * g + 1):
                e1 = phi(d)
                if e1 == d:
                    continue
                e2 = phi(e1)
                if e2 == d:
                    if bigons:
                        h = e1 >> 1
                        if h != g and 0 < h < L:
                            a0, a1, b0, b1 = flat[g - 1], flat[g], flat[h - 1], flat[h]
                            if b0 and b1 and not (b0 | b1) & 2 and \
                                    {a0 >> 2, a1 >> 2} == {b0 >> 2, b1 >> 2}:
                                faces2.append((min(d, e1), (g, h), a0 >> 2, a1 >> 2))
                elif arrange and phi(e2) == d:
                    faces3.append((min(d, e1, e2), (d, e1, e2)))
    if bigons and faces2:
        faces2.sort()
        seen: set[tuple[int, int]] = set()
        for _, (upper, lower), i, j in faces2:
            if comp_of is not None and not (movable[comp_of[upper]] or movable[comp_of[lower]]):
                continue
            key = (i, j) if i < j else (j, i)
            if key in seen:
                continue
            seen.add(key)
            out.append(("UO_II", key, (upper, lower), None, None, None))
    if ends:
        start = 0
        stops = [q for q, code in enumerate(flat) if not code] if 0 in flat else []
        stops.append(L)
        for c, stop in enumerate(stops):
            if stop > start and (comp_of is None or movable[c]):
                out.append(("UO_IV", (flat[start] >> 2,), (start,), (c, "E_l"),
                            bool(flat[start] & 2), None))
                out.append(("UO_IV", (flat[stop - 1] >> 2,), (stop,), (c, "E_r"),
                            bool(flat[stop - 1] & 2), None))
            start = stop + 1
    if arrange and faces3:
        faces3.sort()
        for m, orbit in faces3:
            k = orbit.index(m)
            segs = [orbit[(k + t) % 3] >> 1 for t in range(3)]
            if len(set(segs)) != 3:
                continue
            kinds: dict[str, int] = {}
            pairs = set()
            ok = True
            for h in segs:
                s_, e_ = (flat[h - 1], flat[h]) if 0 < h < L else (0, 0)
                if not s_ or not e_ or s_ >> 2 == e_ >> 2:
                    ok = False
                    break
                pairs.add(frozenset((s_ >> 2, e_ >> 2)))
                kinds["upper" if s_ & e_ & 2 else ("lower" if not (s_ | e_) & 2 else "mixed")] = h
            if not ok or len(pairs) != 3 or len(kinds) != 3:
                continue
            if comp_of is not None and not any(movable[comp_of[h]] for h in segs):
                continue
            xs = tuple(sorted({x for pair in pairs for x in pair}))
            out.append(("AO_III", xs, (kinds["upper"], kinds["lower"], kinds["mixed"]), None, None,
                        tuple(segs)))
    return out


def _swapped(flat, swaps: Sequence[int]):
    b = bytearray(flat) if isinstance(flat, bytes) else list(flat)
    for h in swaps:
        b[h - 1], b[h] = b[h], b[h - 1]
    return bytes(b) if isinstance(flat, bytes) else tuple(b)


def _raw(word: Word, flat, d: Descriptor) -> RawMove:
    op, xs, segs, end, over, swaps = d
    if op == "AO_III":
        result = unflatten(_swapped(flat, swaps))
    else:
        result = remove_crossings(word, set(xs))
    return RawMove(op, xs, segs, result, end, over)


def _raw_moves(word: Word, movable, arrange: bool = False, **which) -> list[RawMove]:
    flat = flatten(word)
    return [_raw(word, flat, d) for d in scan(flat, movable, arrange, **which)]


def uo1(word: Word, movable: Sequence[bool] | None = None) -> Iterator[RawMove]:
    """A kink: two consecutive visits of one crossing (always valid)."""
    yield from _raw_moves(word, movable or None, bigons=False, ends=False)


def uo4(word: Word, movable: Sequence[bool] | None = None) -> Iterator[RawMove]:
    """Pull an end out through the crossing on its terminal segment (always valid)."""
    yield from _raw_moves(word, movable or None, kinks=False, bigons=False)


def _seg_component(base: list[int], g: int) -> int:
    c = 0
    while c + 1 < len(base) and base[c + 1] <= g:
        c += 1
    return c


def uo2(word: Word, movable: Sequence[bool] | None = None,
        diagram: Diagram | None = None) -> Iterator[RawMove]:
    """Two crossings whose upper visits and lower visits are consecutive and whose
    connecting segments bound a 2-sided face. (``diagram`` is accepted for
    compatibility; the faces needed are walked directly.)"""
    yield from _raw_moves(word, movable or None, kinks=False, ends=False)


def ao3(word: Word, movable: Sequence[bool] | None = None,
        diagram: Diagram | None = None) -> Iterator[RawMove]:
    """Reidemeister III across a 3-sided face with one upper-upper, one lower-lower
    and one mixed segment: each segment swaps the order of its two visits."""
    yield from _raw_moves(word, movable or None, True, kinks=False, bigons=False, ends=False)


def uncrossing_moves(word: Word, movable: Sequence[bool] | None = None,
                     arrange: bool = False) -> list[RawMove]:
    """Every UO_I, UO_II and UO_IV move (and AO_III when ``arrange``)."""
    return _raw_moves(word, movable or None, arrange)


# --------------------------------------------------------------------------
# the planner's inner loop: canonical results of canonical flat words
# --------------------------------------------------------------------------

_DROP: dict[tuple[int, ...], tuple[bytes, bytes]] = {}
_IDENTITY = bytes(range(256))
OP_INDEX = {op: i for i, op in enumerate(OPERATIONS)}


def _drop_table(xs: tuple[int, ...]) -> tuple[bytes, bytes]:
    """Translate table and deleted bytes that remove crossings ``xs`` from a
    canonical flat word and renumber the rest (those after a removed one move
    down: first-visit order is unchanged)."""
    t = _DROP.get(xs)
    if t is None:
        table = bytearray(_IDENTITY)
        for code in range(4, 256):
            x = code >> 2
            table[code] = code - 4 * sum(1 for i in xs if i < x) if x not in xs else 0
        t = _DROP[xs] = (bytes(table), bytes(4 * i + k for i in xs for k in range(4)))
    return t


def _normal(codes):
    """Flat form of a code sequence: bytes whenever every code fits in one."""
    return bytes(codes) if not codes or max(codes) < 256 else tuple(codes)


def canonical_flat(flat):
    """Renumber crossings 1, 2, ... by first visit (semantics §1) in a flat word."""
    mapping: dict[int, int] = {}
    out = []
    for code in flat:
        if code:
            x = code >> 2
            n = mapping.get(x)
            if n is None:
                n = mapping[x] = len(mapping) + 1
            out.append((n << 2) | (code & 3))
        else:
            out.append(0)
    return _normal(out)


def _canonical_result(flat, d: Descriptor):
    """The canonical flat result of a move on a canonical flat word."""
    op, xs, _, _, _, swaps = d
    if op != "AO_III":
        if isinstance(flat, bytes):
            table, delete = _drop_table(xs)
            return flat.translate(table, delete)
        # codes of crossing x are 4x .. 4x + 3: drop them, shift the later ones down
        lo = 4 * xs[0]
        if len(xs) == 1:
            return _normal([c if c < lo else c - 4 for c in flat if not lo <= c < lo + 4])
        lo2 = 4 * xs[1]
        return _normal([c if c < lo else (c - 4 if c < lo2 else c - 8) for c in flat
                        if not (lo <= c < lo + 4 or lo2 <= c < lo2 + 4)])
    res = _swapped(flat, swaps)
    if not isinstance(res, bytes):
        return canonical_flat(res)
    # Only the three crossings' first visits can change order, among themselves.
    firsts = []
    for x in xs:
        a, b = res.find(4 * x), res.find(4 * x + 1)
        c, e = res.find(4 * x + 2), res.find(4 * x + 3)
        firsts.append(min(p for p in (a, b, c, e) if p >= 0))
    order = sorted(range(3), key=firsts.__getitem__)
    if order == [0, 1, 2]:
        return res
    table = bytearray(_IDENTITY)
    for rank, k in enumerate(order):
        old, new = xs[k], xs[rank]
        for low in range(4):
            table[4 * old + low] = 4 * new + low
    return res.translate(table)


def successors(flat, movable: Sequence[bool] | None = None, arrange: bool = False,
               still: frozenset = frozenset()) -> tuple[list, bytes]:
    """Canonical flat results of every uncrossing (and arranging) move of a
    canonical flat word, in :func:`all_moves` order, and each move's
    :data:`OPERATIONS` index. Pure, so it runs in worker processes.

    ``still``: ends ``(component, "E_l"|"E_r")`` that must not move: their UO_IV
    gets ``None`` in place of a result (the list keeps every move's index)."""
    descs = scan(flat, movable, arrange)
    return ([_result(flat, d, still) for d in descs], bytes(OP_INDEX[d[0]] for d in descs))


def _result(flat, d: Descriptor, still: frozenset):
    return None if still and d[0] == "UO_IV" and d[3] in still else _canonical_result(flat, d)


def successor_moves(flat, movable: Sequence[bool] | None = None, arrange: bool = False,
                    still: frozenset = frozenset(), on: frozenset | None = None
                    ) -> list[tuple[object, str, tuple[int, ...]]]:
    """:func:`successors` with each move's operation and crossings: ``(result,
    operation, crossing numbers of flat)``. The crossings of an AO_III keep their
    set of numbers in its result (only their first visits can change order,
    among themselves), which lets a search follow them across the move.
    ``on``: only moves on one of these crossings get a result (the others None)."""
    return [(None if on is not None and on.isdisjoint(d[1]) else _result(flat, d, still), d[0], d[1])
            for d in scan(flat, movable, arrange)]


def expand(batch: Sequence, movable: Sequence[bool] | None = None, arrange: bool = False
           ) -> list[tuple[list, bytes]]:
    """:func:`successors` of a batch of states (one task of a worker pool)."""
    return [successors(flat, movable, arrange) for flat in batch]


# --------------------------------------------------------------------------
# crossing moves (inverses)
# --------------------------------------------------------------------------

def _fresh(word: Word) -> int:
    return max((code >> 2 for comp in word for code in comp), default=0) + 1


def _insert(word: Word, inserts: list[tuple[int, int, tuple[int, ...]]]) -> Word:
    """Insert visit runs; ``inserts`` holds ``(component, index, codes)`` with
    indices into the *original* component (stable under several inserts)."""
    comps = [list(comp) for comp in word]
    for c, idx, codes in sorted(inserts, key=lambda t: (t[0], t[1]), reverse=True):
        comps[c][idx:idx] = codes
    return tuple(tuple(lst) for lst in comps)


def co1(word: Word, movable: Sequence[bool] | None = None) -> Iterator[RawMove]:
    """Make a kink in any rope segment, with either sign and either visit order.

    A kink adds one vertex, two edges and one face (its loop is a 1-sided face
    whatever the sign and order), so each result is realizable exactly when the
    word is: one check for all of them."""
    movable = movable or _all_movable(word)
    if not is_realizable(word):
        return
    x = _fresh(word)
    base = _seg_base(word)
    for c, comp in enumerate(word):
        if not movable[c]:
            continue
        for s in range(len(comp) + 1):
            for first_upper, sg in product((True, False), (1, -1)):
                res = _insert(word, [(c, s, (visit(x, first_upper, sg), visit(x, not first_upper, sg)))])
                yield RawMove("CO_I", (x,), (base[c] + s,), res, over=first_upper)


def _bigon_between(word: Word, x: int, y: int) -> bool:
    """A UO_II move removes exactly ``x`` and ``y`` (its upper segment joins their
    upper visits, so only that segment needs looking at)."""
    flat = flatten(word)
    ux = [q for q, c in enumerate(flat) if c >> 2 in (x, y) and c & 2]
    if len(ux) != 2 or ux[1] - ux[0] != 1:
        return False
    return any(set(d[1]) == {x, y}
               for d in scan(flat, kinks=False, ends=False, upper_segments=(ux[1],)))


def _finger_layouts(dg: Diagram, a: int, b: int) -> set[tuple[int, bool]]:
    """``(sign of x, same order)`` of the realizable ways to lay segment ``a``
    over a different segment ``b`` in a face they share.

    Push a finger of ``a`` into a shared face f until it crosses ``b`` twice. Its
    first crossing x is positive iff f lies on the left of ``b``; the two
    crossings come in the same order along ``b`` as along ``a`` iff f lies on
    different sides of ``a`` and ``b`` (the finger's sides are non-crossing
    chords of the disk f). Every layout not listed gives a non-planar map. For
    segments of one connected part only (:func:`co2` tries every layout for two
    separate parts: one may lie in any face of the other)."""
    out = set()
    la, ra = dg.faces_of_segment(a)
    lb, rb = dg.faces_of_segment(b)
    for fa, side_a in ((la, 0), (ra, 1)):
        for fb, side_b in ((lb, 0), (rb, 1)):
            if fa == fb:
                out.add((1 if side_b == 0 else -1, side_a != side_b))
    return out


def co2(word: Word, movable: Sequence[bool] | None = None) -> Iterator[RawMove]:
    """Lay one strand across another in a face they share (two new crossings).

    A result is realizable only if the word is (its UO_II leads back, and
    uncrossing keeps realizability), so a non-realizable word has none. For two
    different segments only the layouts of :func:`_finger_layouts` are tried;
    each is still checked."""
    movable = movable or _all_movable(word)
    if not is_realizable(word):
        return
    dg = Diagram(word)
    x, y = _fresh(word), _fresh(word) + 1
    n = dg.n_segments
    face_segs: dict[int, set[int]] = {}
    for g in range(n):
        for f in dg.faces_of_segment(g):
            face_segs.setdefault(dg.region(f), set()).add(g)
    pairs: set[tuple[int, int]] = set()
    for segs in face_segs.values():
        for a in segs:
            for b in segs:
                pairs.add((a, b))
    # a separate part may lie in any face of another (the word does not say which): its
    # segments can be laid across any of the other part's, each layout tried (the UO_II of
    # every such result leads back here, which is what a crossing move is, semantics §4)
    apart: set[tuple[int, int]] = set()
    if len(dg.parts) > 1:
        part_of = {c: k for k, part in enumerate(dg.parts) for c in part}
        seg_part = [part_of[dg.segment(g).component] for g in range(n)]
        apart = {(a, b) for a in range(n) for b in range(n) if seg_part[a] != seg_part[b]}
    pairs |= apart
    every = set(product((1, -1), (True, False)))
    for a, b in sorted(pairs):
        ra, rb = dg.segment(a), dg.segment(b)
        if not (movable[ra.component] or movable[rb.component]):
            continue
        layouts = (every if (a, b) in apart else _finger_layouts(dg, a, b)) if a != b else None
        for sg in (1, -1):
            if a == b:
                for lvl, same_order in product((True, False), (True, False)):
                    first = (visit(x, lvl, sg), visit(y, lvl, -sg))
                    second = ((visit(x, not lvl, sg), visit(y, not lvl, -sg)) if same_order
                              else (visit(y, not lvl, -sg), visit(x, not lvl, sg)))
                    res = _insert(word, [(ra.component, ra.index, first + second)])
                    if is_realizable(res) and _bigon_between(res, x, y):
                        yield RawMove("CO_II", (x, y), (a, a), res, over=lvl)
                continue
            for same_order in (True, False):
                if (sg, same_order) not in layouts:
                    continue
                up = (visit(x, True, sg), visit(y, True, -sg))
                low = ((visit(x, False, sg), visit(y, False, -sg)) if same_order
                       else (visit(y, False, -sg), visit(x, False, sg)))
                res = _insert(word, [(ra.component, ra.index, up), (rb.component, rb.index, low)])
                if is_realizable(res) and _bigon_between(res, x, y):
                    yield RawMove("CO_II", (x, y), (a, b), res, over=True)


def co4(word: Word, movable: Sequence[bool] | None = None) -> Iterator[RawMove]:
    """Lay a rope end across a segment of the face it lies in (one new crossing).

    Within one connected part only segments on the end's face are tried (a
    necessary condition: UO_IV of the result brings the end back into a face
    beside the segment); and only for a realizable word (uncrossing keeps
    realizability)."""
    movable = movable or _all_movable(word)
    if not is_realizable(word):
        return
    dg = Diagram(word)
    part_of = {c: k for k, part in enumerate(dg.parts) for c in part}
    x = _fresh(word)
    base = _seg_base(word)
    total = base[-1] + len(word[-1]) + 1 if word else 0
    for c, comp in enumerate(word):
        if not movable[c]:
            continue
        for end in ("E_l", "E_r"):
            home = dg.end_face(c, end)
            for g in range(total):
                oc = _seg_component(base, g)
                if part_of[oc] == part_of[c] and home not in dg.faces_of_segment(g):
                    continue
                s = g - base[oc]
                for over, sg in product((True, False), (1, -1)):
                    comps = [list(k) for k in word]
                    comps[oc][s:s] = [visit(x, not over, sg)]
                    if end == "E_l":
                        comps[c].insert(0, visit(x, over, sg))
                    else:
                        comps[c].append(visit(x, over, sg))
                    res = tuple(tuple(k) for k in comps)
                    if is_realizable(res):
                        yield RawMove("CO_IV", (x,), (g,), res, end=(c, end), over=over)


def inverse(word: Word, move: RawMove) -> RawMove:
    """The move on ``move.result`` that leads back to ``word`` (Theorem 1).

    For an uncrossing move this is the matching crossing move, exactly as
    :func:`crossing_moves` lists it on ``move.result`` except that the crossings
    it creates keep their ids in ``word`` (``result`` is ``word`` itself); for
    AO_III it is the AO_III across the same three crossings. Found from the
    slots of the removed visits, without generating the crossing moves.
    """
    flat = flatten(word)
    op = move.op
    if op == "UO_I":
        (g,) = move.segments
        return RawMove("CO_I", move.crossings, (g - 1,), word, over=move.over)
    if op == "UO_IV":
        (x,) = move.crossings
        c, end = move.end
        e = move.segments[0] if end == "E_l" else move.segments[0] - 1
        q = next(p for p, code in enumerate(flat) if code and code >> 2 == x and p != e)
        return RawMove("CO_IV", move.crossings, (q - 1 if e < q else q,), word, end=move.end,
                       over=move.over)
    if op == "UO_II":
        up, low = move.segments
        a = up - 1 - (2 if low < up else 0)
        b = low - 1 - (2 if up < low else 0)
        if a == b:  # the two pairs are adjacent along one strand of the result
            first = min(up, low)
            xs = (flat[first - 1] >> 2, flat[first] >> 2)
            return RawMove("CO_II", xs, (a, a), word, over=first == up)
        return RawMove("CO_II", (flat[up - 1] >> 2, flat[up] >> 2), (a, b), word, over=True)
    if op == "AO_III":
        back = flatten(move.result)
        for d in scan(back, arrange=True, kinks=False, bigons=False, ends=False):
            if d[1] == move.crossings and _swapped(back, d[5]) == flat:
                return RawMove("AO_III", d[1], d[2], word)
        raise ValueError("no AO_III leads back: the move is not one of this word's")
    raise ValueError(f"{op} is not an uncrossing or arranging move")


def crossing_moves(word: Word, movable: Sequence[bool] | None = None) -> list[RawMove]:
    """Every CO_I, CO_II and CO_IV move."""
    out = list(co1(word, movable))
    out.extend(co2(word, movable))
    out.extend(co4(word, movable))
    return out


def all_moves(word: Word, movable: Sequence[bool] | None = None, *, uncrossing: bool = True,
              arrange: bool = False, crossing: bool = False) -> list[RawMove]:
    out: list[RawMove] = []
    if uncrossing or arrange:
        out = _raw_moves(word, movable or None, arrange, kinks=uncrossing, bigons=uncrossing,
                         ends=uncrossing)
    if crossing:
        out.extend(crossing_moves(word, movable))
    return out
