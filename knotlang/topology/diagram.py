"""The combinatorial map of a crossing state (semantics §3).

Vertices are crossings (degree 4) and rope ends (degree 1); edges are the
segments. Every segment ``g`` (numbered globally, component after component)
has two darts: ``2g`` leaves its start (towards ``E_r``) and ``2g + 1`` leaves
its end (towards ``E_l``). The signs fix the counter-clockwise order of the four
darts at each crossing, so the faces are the orbits of ``phi(d) = sigma(d ^ 1)``;
each orbit is the face on the *right* of the darts in it. Hence the right face of
segment ``g`` (looking along the rope) is ``face_of[2g]`` and its left face is
``face_of[2g + 1]``.

A state is realizable iff every connected part satisfies ``V - E + F = 2``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Sequence

from .word import Word


def rotation(word: Word) -> tuple[list[int], list[int], dict[int, list[int]]]:
    """Return ``(sigma, seg_base, darts)`` of a *well-formed* word.

    ``sigma[d]`` is the next dart counter-clockwise at the vertex of ``d``
    (ends are fixed points); ``seg_base[c]`` is the global index of segment
    ``S0`` of component ``c``; ``darts[id] = [over_in, over_out, under_in,
    under_out, positive]``.
    """
    seg_base = []
    base = 0
    darts: dict[int, list[int]] = {}
    for comp in word:
        seg_base.append(base)
        for p, code in enumerate(comp):
            g = base + p
            entry = darts.get(code >> 2)
            if entry is None:
                entry = darts[code >> 2] = [0, 0, 0, 0, code & 1]
            if code & 2:
                entry[0] = 2 * g + 1
                entry[1] = 2 * g + 2
            else:
                entry[2] = 2 * g + 1
                entry[3] = 2 * g + 2
        base += len(comp) + 1
    sigma = list(range(2 * base))
    for oi, oo, ui, uo, positive in darts.values():
        if positive:  # ccw: over-out, under-out, over-in, under-in
            sigma[oo] = uo
            sigma[uo] = oi
            sigma[oi] = ui
            sigma[ui] = oo
        else:  # ccw: over-out, under-in, over-in, under-out
            sigma[oo] = ui
            sigma[ui] = oi
            sigma[oi] = uo
            sigma[uo] = oo
    return sigma, seg_base, darts


def trace_faces(sigma: list[int]) -> tuple[list[int], int]:
    """Face index of every dart, and the number of faces."""
    n = len(sigma)
    face_of = [-1] * n
    f = 0
    for start in range(n):
        if face_of[start] >= 0:
            continue
        d = start
        while face_of[d] < 0:
            face_of[d] = f
            d = sigma[d ^ 1]
        f += 1
    return face_of, f


def parts(word: Word) -> list[list[int]]:
    """Connected parts of the diagram, as lists of component indices."""
    parent = list(range(len(word)))

    def find(i: int) -> int:
        while parent[i] != i:
            parent[i] = parent[parent[i]]
            i = parent[i]
        return i

    first: dict[int, int] = {}
    for c, comp in enumerate(word):
        for code in comp:
            other = first.setdefault(code >> 2, c)
            a, b = find(other), find(c)
            if a != b:
                parent[max(a, b)] = min(a, b)
    groups: dict[int, list[int]] = {}
    for c in range(len(word)):
        groups.setdefault(find(c), []).append(c)
    return list(groups.values())


# --------------------------------------------------------------------------
# flat words: the face walk without building the map (hot loops)
# --------------------------------------------------------------------------
#
# A *flat* word is the components' visit codes concatenated with a 0 between
# components (codes are >= 4, so 0 is free): ``bytes`` when every code fits in a
# byte (up to 63 crossings), else a tuple. Slot ``q`` of the flat word is the
# visit between global segments ``q`` and ``q + 1`` (a 0 slot is where one
# component ends and the next begins), so segment ``g`` runs from slot ``g - 1``
# to slot ``g`` and the dart numbering of :func:`rotation` carries over. The two
# visits of a crossing differ only in the upper bit, and every code occurs once,
# so the partner of slot ``q`` is ``pos[flat[q] ^ 2]``. Working the rotation
# rules of semantics §3 through gives the face step ``phi(d) = sigma(d ^ 1)``
# in closed form: arriving at a visit with code ``c`` whose partner is at slot
# ``r``, a walk turns onto the partner strand, backwards (dart ``2r + 1``) or
# forwards (dart ``2r + 2``). Coming forwards it goes backwards iff ``c`` is
# upper-positive or lower-negative (low bits 00 or 11), coming backwards the
# reverse: the two tables below.

FORWARD_TURN = (1, 2, 2, 1)
"""Arriving forwards at a visit with code ``c``: ``phi = 2 * partner_slot + FORWARD_TURN[c & 3]``."""
BACKWARD_TURN = (2, 1, 1, 2)
"""Arriving backwards: ``phi = 2 * partner_slot + BACKWARD_TURN[c & 3]``."""


def flatten(word: Word) -> bytes | tuple[int, ...]:
    """The flat form of a word (see above): bytes up to 63 crossings."""
    if len(word) == 1:
        comp = word[0]
        return bytes(comp) if not comp or max(comp) < 256 else comp
    out: list[int] = []
    for c, comp in enumerate(word):
        if c:
            out.append(0)
        out.extend(comp)
    return bytes(out) if not out or max(out) < 256 else tuple(out)


def unflatten(flat: bytes | Sequence[int]) -> Word:
    """Inverse of :func:`flatten`."""
    if isinstance(flat, bytes):
        return tuple(tuple(part) for part in flat.split(b"\0"))
    out: list[tuple[int, ...]] = []
    cur: list[int] = []
    for code in flat:
        if code:
            cur.append(code)
        else:
            out.append(tuple(cur))
            cur = []
    out.append(tuple(cur))
    return tuple(out)


def face_counts(word: Word) -> tuple[int, int]:
    """``(faces found, faces expected)`` for a well-formed word.

    Each connected part must satisfy V - E + F = 2, with V = n + 2k and
    E = 2n + k (n crossings, k components), so F = n + 2 - k. A connected map
    has at most that many faces (genus >= 0), so comparing totals is exact.
    """
    sigma, _, _ = rotation(word)
    _, found = trace_faces(sigma)
    n = sum(len(comp) for comp in word) // 2
    n_parts = 1 if len(word) == 1 else len(parts(word))
    return found, n + 2 * n_parts - len(word)


def is_realizable(word: Word) -> bool:
    found, expected = face_counts(word)
    return found == expected


@dataclass(frozen=True)
class SegmentRef:
    """Segment ``index`` (``S<index>``) of component ``component``."""

    component: int
    index: int


class Diagram:
    """Faces of a well-formed word, with the queries later layers need.

    Build it once per state (it is cached on :class:`knotlang.State`).
    """

    def __init__(self, word: Word):
        self.word = word
        self.sigma, self.seg_base, self.darts = rotation(word)
        self.face_of, self.n_faces = trace_faces(self.sigma)
        self._seg_owner = []
        for c, comp in enumerate(word):
            self._seg_owner.extend(SegmentRef(c, s) for s in range(len(comp) + 1))

    # -- segments ---------------------------------------------------------
    @property
    def n_segments(self) -> int:
        return len(self._seg_owner)

    def segment(self, g: int) -> SegmentRef:
        return self._seg_owner[g]

    def global_index(self, component: int, index: int) -> int:
        return self.seg_base[component] + index

    def is_terminal(self, g: int) -> bool:
        ref = self._seg_owner[g]
        return ref.index == 0 or ref.index == len(self.word[ref.component])

    def endpoints(self, g: int) -> tuple[int | None, int | None]:
        """Visit codes at the start and end of segment ``g`` (None at an end)."""
        ref = self._seg_owner[g]
        comp = self.word[ref.component]
        start = comp[ref.index - 1] if ref.index > 0 else None
        end = comp[ref.index] if ref.index < len(comp) else None
        return start, end

    # -- faces ------------------------------------------------------------
    def right_face(self, g: int) -> int:
        return self.face_of[2 * g]

    def left_face(self, g: int) -> int:
        return self.face_of[2 * g + 1]

    def faces_of_segment(self, g: int) -> tuple[int, int]:
        """``(left, right)`` faces looking along the rope from ``E_l``."""
        return self.face_of[2 * g + 1], self.face_of[2 * g]

    @cached_property
    def faces(self) -> list[list[int]]:
        """Each face as the cyclic list of darts on its boundary."""
        out: list[list[int]] = [[] for _ in range(self.n_faces)]
        seen = [False] * len(self.sigma)
        for start in range(len(self.sigma)):
            if seen[start]:
                continue
            d = start
            cycle = out[self.face_of[start]]
            while not seen[d]:
                seen[d] = True
                cycle.append(d)
                d = self.sigma[d ^ 1]
        return out

    def end_segment(self, component: int, end: str) -> int:
        """The global index of a component's terminal segment at ``E_l`` or ``E_r``."""
        return self.seg_base[component] + (0 if end == "E_l" else len(self.word[component]))

    def end_face(self, component: int, end: str) -> int:
        """The face around ``E_l`` or ``E_r`` of a component."""
        g = self.end_segment(component, end)
        return self.face_of[2 * g] if end == "E_l" else self.face_of[2 * g + 1]

    @property
    def outer_face(self) -> int:
        """The table around the knot: the face holding the first ``E_l``."""
        return self.end_face(0, "E_l")

    def ends_same_face(self, component: int = 0) -> bool:
        return self.end_face(component, "E_l") == self.end_face(component, "E_r")

    @cached_property
    def table_faces(self) -> frozenset[int]:
        """The outer face of every connected part: separate parts lie side by side on
        the table, so these faces are one region of it (semantics §3)."""
        return frozenset(self.end_face(part[0], "E_l") for part in self.parts)

    def region(self, f: int) -> int:
        """Face ``f`` with the parts' outer faces merged into one region, ``-1``."""
        return -1 if f in self.table_faces else f

    @cached_property
    def parts(self) -> list[list[int]]:
        return parts(self.word)

    @cached_property
    def expected_faces(self) -> int:
        n = sum(len(comp) for comp in self.word) // 2
        return n + 2 * len(self.parts) - len(self.word)

    @property
    def realizable(self) -> bool:
        """Euler's formula on every connected part (semantics §3)."""
        return self.n_faces == self.expected_faces

    def total_faces(self) -> int:
        """Faces of the drawing with separate parts laid side by side on the table
        (their outer faces merge)."""
        return self.n_faces - (len(self.parts) - 1)
