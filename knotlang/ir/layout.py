"""A rope shape read against its crossing state: where each segment lies, which face a point is in.

:class:`Layout` ties the geometry (:class:`.rope_model.RopeShape`) to the
combinatorics: it projects the shape with the topology core, so its
``state`` is the ground truth, and maps every segment of that state to an
interval of rope (material arc length), every point of the table to a face of
the state's diagram. Two states with equal canonical words number their
crossings, segments and faces alike, so a layout whose state equals a planned
state answers questions about the planned state's faces.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import numpy as np

from ..topology import State
from ..topology.projection import Projection, project_shape
from .rope_model import Crossing2D, RopeShape, crossings, heights

#: tolerance on a polyline parameter: a crossing exactly at a vertex of the tested
#: polyline counts once, on the edge that leaves the vertex
_EPS = 1e-9
#: direction of the point-location ray: irrational, so it never runs along a rope edge
_RAY = (math.cos(0.3183098861837907), math.sin(0.3183098861837907))


@dataclass(frozen=True)
class SegmentSpan:
    """Segment ``index`` of component ``component`` lies between arc lengths ``start`` and ``end``."""

    component: int
    index: int
    start: float
    end: float

    @property
    def length(self) -> float:
        return self.end - self.start


class Layout:
    """A shape, its 3D polylines and projection, and the segment/face queries on them."""

    def __init__(self, shape: RopeShape, found: list[Crossing2D] | None = None):
        self.shape = shape
        self.found = crossings(shape.xy) if found is None else found
        self.polylines = heights(shape, self.found)
        kinds = list(shape.kinds)
        self.projection: Projection = project_shape([p for p, _ in self.polylines],
                                                    ["rope" if k == "rope" else "object" for k in kinds],
                                                    list(shape.names))
        self.state: State = self.projection.state

    # -- material positions -------------------------------------------------
    @cached_property
    def visit_s(self) -> list[list[float]]:
        """Material arc length of every visit, per component, in word order."""
        out = []
        for c, vs in enumerate(self.projection.visits):
            _, s_all = self.polylines[c]
            out.append([float(s_all[v.edge] + v.t * (s_all[v.edge + 1] - s_all[v.edge])) for v in vs])
        return out

    def span(self, g: int) -> SegmentSpan:
        """Where global segment ``g`` of ``state`` lies."""
        ref = self.state.diagram.segment(g)
        vs = self.visit_s[ref.component]
        start = vs[ref.index - 1] if ref.index > 0 else 0.0
        end = vs[ref.index] if ref.index < len(vs) else self.shape.lengths[ref.component]
        return SegmentSpan(ref.component, ref.index, start, end)

    def end_span(self, c: int, end: str) -> SegmentSpan:
        """Where the terminal segment at end ``end`` ("E_l" or "E_r") of component ``c`` lies."""
        return self.span(self.state.diagram.end_segment(c, end))

    def segment_at(self, c: int, s: float) -> int:
        """Global segment holding arc length ``s`` of component ``c``."""
        idx = sum(1 for v in self.visit_s[c] if v < s)
        return self.state.diagram.global_index(c, idx)

    def crossing_s(self, number: int) -> list[tuple[int, float, bool]]:
        """``(component, arc length, upper)`` of both visits of crossing ``number``."""
        out = []
        for c, vs in enumerate(self.projection.visits):
            for v, s in zip(vs, self.visit_s[c]):
                if v.crossing == number:
                    out.append((c, s, v.upper))
        return out

    # -- the table ------------------------------------------------------------
    @cached_property
    def _edges(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """All table edges ``a -> b`` with their component and arc lengths at ``a`` and ``b``."""
        A, B, C, S = [], [], [], []
        for c, (pts, s) in enumerate(self.polylines):
            A.append(pts[:-1, :2])
            B.append(pts[1:, :2])
            C.append(np.full(len(pts) - 1, c))
            S.append(np.column_stack([s[:-1], s[1:]]))
        return np.vstack(A), np.vstack(B), np.concatenate(C), np.vstack(S)

    def face_at(self, p: np.ndarray) -> int:
        """The face of ``state``'s diagram that holds table point ``p`` (not on the rope)."""
        A, B, C, S = self._edges
        dx, dy = _RAY
        ex, ey = B[:, 0] - A[:, 0], B[:, 1] - A[:, 1]
        den = dx * ey - dy * ex  # ray x edge
        ok = np.abs(den) > 1e-300
        den = np.where(ok, den, 1.0)
        wx, wy = A[:, 0] - p[0], A[:, 1] - p[1]
        t = (wx * ey - wy * ex) / den  # along the ray
        u = (wx * dy - wy * dx) / den  # along the edge
        hit = ok & (t > 0) & (u >= 0) & (u < 1)
        if not np.any(hit):
            return self.state.diagram.outer_face
        j = int(np.argmin(np.where(hit, t, np.inf)))
        c = int(C[j])
        s = float(S[j, 0] + u[j] * (S[j, 1] - S[j, 0]))
        g = self.segment_at(c, s)
        left = ex[j] * (p[1] - A[j, 1]) - ey[j] * (p[0] - A[j, 0]) > 0
        dg = self.state.diagram
        return dg.left_face(g) if left else dg.right_face(g)

    def region_at(self, p: np.ndarray) -> int:
        """:meth:`face_at` with the outer faces of separate parts taken as one region of the
        table (``Diagram.region``): a rope can be laid across a rod lying beside it."""
        return self.state.diagram.region(self.face_at(p))

    def _edges_except(self, skip: tuple[int, float, float] | None):
        """The rope's edges (start, end, component, arc lengths) less those of ``skip =
        (component, s0, s1)``, the part that moves."""
        A, B, C, S = self._edges
        if skip is None:
            return A, B, C, S
        c, s0, s1 = skip
        keep = ~((C == c) & (S[:, 1] > s0) & (S[:, 0] < s1))
        return A[keep], B[keep], C[keep], S[keep]

    def clearance(self, pts: np.ndarray, skip: tuple[int, float, float] | None = None) -> np.ndarray:
        """Distance from each point to the nearest rope (leaving out arc lengths
        ``skip = (component, s0, s1)``, the part that moves)."""
        A, B = self._edges_except(skip)[:2]
        if len(A) == 0:
            return np.full(len(pts), np.inf)
        d = B - A
        den = np.maximum((d * d).sum(axis=1), 1e-300)
        out = np.empty(len(pts))
        for lo in range(0, len(pts), 256):
            P = pts[lo:lo + 256]
            w = P[:, None, :] - A[None, :, :]
            t = np.clip((w * d[None]).sum(axis=2) / den[None], 0.0, 1.0)
            q = w - t[..., None] * d[None]
            out[lo:lo + 256] = np.sqrt((q * q).sum(axis=2)).min(axis=1)
        return out

    def hits(self, poly: np.ndarray, skip: tuple[int, float, float] | None = None
             ) -> list[tuple[float, int, float]]:
        """Where a table polyline crosses the rope: ``(polyline parameter, component, arc length)``
        sorted along the polyline (parameter ``i + t`` on edge ``i``)."""
        A, B, C, S = self._edges_except(skip)
        P, Q = poly[:-1], poly[1:]
        r = Q - P
        e = B - A
        den = r[:, None, 0] * e[None, :, 1] - r[:, None, 1] * e[None, :, 0]
        w0 = A[None, :, 0] - P[:, None, 0]
        w1 = A[None, :, 1] - P[:, None, 1]
        safe = np.where(np.abs(den) > 1e-300, den, 1.0)
        t = (w0 * e[None, :, 1] - w1 * e[None, :, 0]) / safe
        u = (w0 * r[:, None, 1] - w1 * r[:, None, 0]) / safe
        ok = (np.abs(den) > 1e-300) & (t >= -_EPS) & (t < 1 - _EPS) & (u >= 0) & (u < 1)
        out = []
        for i, j in zip(*np.nonzero(ok)):
            out.append((float(i + t[i, j]), int(C[j]), float(S[j, 0] + u[i, j] * (S[j, 1] - S[j, 0]))))
        out.sort()
        return out

    def chord_hits(self, origin: np.ndarray, targets: np.ndarray,
                   skip: tuple[int, float, float] | None = None, near: float = 0.0
                   ) -> list[list[tuple[int, float]]]:
        """For each target point, where the straight chord from ``origin`` to it crosses
        the rope: ``(component, arc length)`` per hit, hits within ``near`` of the
        origin left out (the rope an anchor sits on)."""
        A, B, C, S = self._edges_except(skip)
        r = targets - origin[None, :]  # (M, 2)
        e = B - A  # (E, 2)
        den = r[:, None, 0] * e[None, :, 1] - r[:, None, 1] * e[None, :, 0]
        w0 = A[None, :, 0] - origin[0]
        w1 = A[None, :, 1] - origin[1]
        safe = np.where(np.abs(den) > 1e-300, den, 1.0)
        t = (w0 * e[None, :, 1] - w1 * e[None, :, 0]) / safe
        u = (w0 * r[:, None, 1] - w1 * r[:, None, 0]) / safe
        length = np.hypot(r[:, 0], r[:, 1])[:, None]
        ok = (np.abs(den) > 1e-300) & (t >= 0) & (t <= 1) & (u >= 0) & (u < 1) & (t * length > near)
        out: list[list[tuple[int, float]]] = [[] for _ in range(len(targets))]
        for i, j in zip(*np.nonzero(ok)):
            out[i].append((int(C[j]), float(S[j, 0] + u[i, j] * (S[j, 1] - S[j, 0]))))
        return out

    def ray_reach(self, origin: np.ndarray, angles: np.ndarray,
                  skip: tuple[int, float, float] | None = None, near: float = 1e-6,
                  far: float = 10.0) -> np.ndarray:
        """Distance from ``origin`` along each direction to the first rope it meets
        (``far`` where none): the visibility polygon of a point."""
        targets = origin[None, :] + far * np.column_stack([np.cos(angles), np.sin(angles)])
        A, B = self._edges_except(skip)[:2]
        r = targets - origin[None, :]
        e = B - A
        den = r[:, None, 0] * e[None, :, 1] - r[:, None, 1] * e[None, :, 0]
        w0 = A[None, :, 0] - origin[0]
        w1 = A[None, :, 1] - origin[1]
        safe = np.where(np.abs(den) > 1e-300, den, 1.0)
        t = (w0 * e[None, :, 1] - w1 * e[None, :, 0]) / safe
        u = (w0 * r[:, None, 1] - w1 * r[:, None, 0]) / safe
        ok = (np.abs(den) > 1e-300) & (t >= 0) & (t <= 1) & (u >= 0) & (u < 1) & (t * far > near)
        return np.where(ok, t, np.inf).min(axis=1).clip(max=1.0) * far

    def bounds(self) -> tuple[float, float, float, float]:
        pts = np.vstack([p[:, :2] for p, _ in self.polylines])
        return (float(pts[:, 0].min()), float(pts[:, 1].min()), float(pts[:, 0].max()),
                float(pts[:, 1].max()))
