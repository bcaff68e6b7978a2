"""Drawings (knotlang.draw): the drawn rope is the state, its outer face is the
table, and it is readable.

The round trip is the real check: lift the drawn K-data polyline into 3D (each
strand raised a little at its upper crossing points, lowered at its lower ones,
flat elsewhere) and project it back with the topology core's exact projection.
A drawing that crossed itself anywhere else, put a crossing in the wrong order
along the rope, or turned a crossing (wrong sign) would come back as a
different state, or meet itself in 3D.
"""

from __future__ import annotations

import json
import math
import os
import random
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from knotlang import State
from knotlang.draw import layout
from knotlang.topology.projection import project
from strategies import random_walks, rope_and_rod

OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
FIGURE_EIGHT = "E_l - C1u+ - C2l+ - C3u- - C4l- - C2u+ - C1l+ - C4u- - C3l- - E_r"
SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
ROD_WRAP = "r: E_l - C1u+ - C2l+ - E_r; object rod: E_l - C1l+ - C2u+ - E_r"
NAMED = {
    "unknot": "E_l - E_r",
    "kink": "E_l - C1u+ - C1l+ - E_r",
    "end_inside_loop": "E_l - C1u+ - C2l+ - C1l+ - C2u+ - E_r",
    "overhand": OVERHAND,
    "figure_eight": FIGURE_EIGHT,
    "slipknot": SLIPKNOT,
    "rod_wrap": ROD_WRAP,
    "two_loose_pieces": "r: E_l - C1u+ - C1l+ - E_r; object rod: E_l - E_r",
}

SETTINGS = settings(max_examples=25, deadline=None, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


# ---------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------

def lift(lay) -> list[np.ndarray]:
    """3D polylines of a drawing: each strand at height +1 / -1 at its upper /
    lower crossing points, ramping to 0 halfway to the neighbouring visit."""
    out = []
    for comp in lay.components:
        pts = comp.points
        s = np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))]
        marks = [s[v.index] for v in comp.visits]
        z = np.zeros(len(pts))
        for i, v in enumerate(comp.visits):
            gaps = [abs(marks[i] - m) for j, m in enumerate(marks) if j != i and m != marks[i]]
            gaps += [s[v.index], s[-1] - s[v.index]]
            w = 0.5 * min(g for g in gaps if g > 0)
            ramp = np.clip(1.0 - np.abs(s - s[v.index]) / w, 0.0, 1.0)
            z += (1.0 if v.upper else -1.0) * ramp
        out.append(np.column_stack([pts, z]))
    return out


def round_trip(state: State) -> State:
    lay = layout(state)
    return project(lift(lay), [c.kind for c in state.components], [c.name for c in state.components])


def random_move_state(choices: list[int]) -> State:
    """Tie a rope by random crossing moves from the unknot (``choices`` pick them)."""
    s = State.unknot()
    for k in choices:
        moves = s.moves(uncrossing=False, crossing=True)
        s = moves[k % len(moves)].result
    return s


def outer_face_of_drawing(lay, part: list[int]) -> int:
    """The face (of ``lay.state.diagram``) the leftmost drawn point of ``part`` borders
    on its outside: the unbounded face of that part's drawing."""
    dg = lay.state.diagram
    best = None
    for c in part:
        pts = lay.components[c].points
        k = int(np.lexsort((pts[:, 1], pts[:, 0]))[0])
        if best is None or tuple(pts[k]) < best[0]:
            best = (tuple(pts[k]), c, k)
    _, c, k = best
    pts = lay.components[c].points
    comp = lay.components[c]
    if k == 0:
        return dg.end_face(c, "E_l")
    if k == len(pts) - 1:
        return dg.end_face(c, "E_r")
    assert k not in {v.index for v in comp.visits}, "a crossing point cannot be leftmost"
    g = dg.global_index(c, int(comp.segment[k]))
    p, a, b = pts[k], pts[k - 1], pts[k + 1]
    tb = math.atan2(*(b - p)[::-1])
    ta = math.atan2(*(a - p)[::-1])
    # the ray to -x lies to the left of the rope iff it comes first turning ccw from p->b
    left = (math.pi - tb) % (2 * math.pi) < (ta - tb) % (2 * math.pi)
    return dg.left_face(g) if left else dg.right_face(g)


def readability(lay) -> dict[str, float]:
    """Figures a reader notices, in units of the strand spacing."""
    unit = lay.scale
    pts = [c.points for c in lay.components]
    arc = [np.r_[0.0, np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))] for p in pts]
    P, S = np.vstack(pts), np.concatenate(arc)
    C = np.concatenate([np.full(len(p), i) for i, p in enumerate(pts)])
    cross = np.array(list(lay.crossings.values())).reshape(-1, 2)
    away = np.ones(len(P), dtype=bool)
    if len(cross):
        away = np.linalg.norm(P[:, None] - cross[None], axis=2).min(axis=1) > 0.45 * unit
    far = (C[:, None] != C[None, :]) | (np.abs(S[:, None] - S[None, :]) > 1.5 * unit)
    mask = far & away[:, None] & away[None, :]
    D = np.linalg.norm(P[:, None] - P[None], axis=2)
    clearance = float(D[mask].min()) / unit if mask.any() else math.inf
    angles = []
    for number in lay.crossings:
        dirs = [c.points[min(v.index + 1, len(c.points) - 1)] - c.points[max(v.index - 1, 0)]
                for c in lay.components for v in c.visits if v.crossing == number]
        u, w = dirs
        cos = abs(float(np.dot(u, w))) / (np.linalg.norm(u) * np.linalg.norm(w))
        angles.append(math.degrees(math.acos(min(1.0, cos))))
    steps = np.concatenate([np.linalg.norm(np.diff(p, axis=0), axis=1) for p in pts])
    return {"clearance": clearance, "min_angle": min(angles, default=90.0),
            "step_ratio": float(steps.max() / np.median(steps))}


# ---------------------------------------------------------------------------
# the drawing is the state
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(NAMED))
def test_named_states_round_trip(name):
    state = State.parse(NAMED[name])
    assert round_trip(state) == state


@settings(SETTINGS, max_examples=15)
@given(st.lists(st.integers(0, 10**9), min_size=1, max_size=8))
def test_random_move_states_round_trip(choices):
    state = random_move_state(choices)
    lay = layout(state)
    assert project(lift(lay)) == state
    assert outer_face_of_drawing(lay, [0]) == state.diagram.outer_face


@SETTINGS
@given(random_walks(min_points=8, max_points=36))
def test_projected_walks_round_trip(walk):
    try:
        state = project([walk])
    except ValueError:  # the walk meets itself: not a rope shape
        return
    if state.n_crossings > 30:
        return
    assert round_trip(state) == state


@settings(max_examples=12, deadline=None, database=None)
@given(rope_and_rod())
def test_rope_around_rod_round_trip(shape):
    polylines, kinds = shape
    try:
        state = project(polylines, kinds)
    except ValueError:
        return
    lay = layout(state)
    assert project(lift(lay), kinds, [c.name for c in state.components]) == state
    assert lay.components[1].kind == "object"


@pytest.mark.parametrize("n, seed", [(20, 1), (25, 2), (30, 3)])
def test_large_random_states_round_trip(n, seed):
    """Up to 30 crossings, tied by random crossing moves."""
    rng = random.Random(seed)
    s = State.unknot()
    while s.n_crossings < n:
        s = rng.choice(s.moves(uncrossing=False, crossing=True)).result
    lay = layout(s)
    assert project(lift(lay)) == s
    assert outer_face_of_drawing(lay, [0]) == s.diagram.outer_face
    r = readability(lay)
    assert r["clearance"] > 0.15 and r["min_angle"] > 60 and r["step_ratio"] < 4, r


# ---------------------------------------------------------------------------
# outer face, K-data, scale
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", sorted(NAMED))
def test_outer_face_is_outside(name):
    state = State.parse(NAMED[name])
    lay = layout(state)
    for part in state.diagram.parts:
        assert outer_face_of_drawing(lay, part) == state.diagram.end_face(min(part), "E_l")


@pytest.mark.parametrize("name", ["slipknot", "rod_wrap", "two_loose_pieces"])
def test_kdata_matches_state(name):
    """Visits in word order; each crossing point shared by its two visits; segments
    tile the rope from E_l to E_r."""
    state = State.parse(NAMED[name])
    lay = layout(state)
    for c, comp in enumerate(lay.components):
        word = state.word[c]
        assert [(v.crossing, v.upper, v.sign) for v in comp.visits] == \
            [(code >> 2, bool(code & 2), 1 if code & 1 else -1) for code in word]
        assert [v.index for v in comp.visits] == sorted(v.index for v in comp.visits)
        assert len(comp.bounds) == len(word) + 1
        assert comp.bounds[0][0] == 0 and comp.bounds[-1][1] == len(comp.points) - 1
        for (a0, b0), (a1, b1) in zip(comp.bounds, comp.bounds[1:]):
            assert b0 == a1
        for i, (a, b) in enumerate(comp.bounds):
            assert set(comp.segment[a:b].tolist()) == {i}
    for number, point in lay.crossings.items():
        at = [tuple(c.points[v.index]) for c in lay.components for v in c.visits if v.crossing == number]
        assert len(at) == 2 and np.allclose(at[0], at[1]) and np.allclose(at[0], point)


def test_length_scales_to_metres():
    state = State.parse(SLIPKNOT)
    plain = layout(state)
    metres = layout(state, length=1.5)
    assert metres.components[0].length == pytest.approx(1.5, rel=1e-9)
    k = 1.5 / plain.components[0].length
    assert np.allclose(metres.components[0].points, plain.components[0].points * k)
    assert metres.scale == pytest.approx(plain.scale * k)
    # the first rope, not the object, is the one scaled
    rod = layout(State.parse(ROD_WRAP), length=2.0)
    assert rod.components[0].length == pytest.approx(2.0, rel=1e-9)
    with pytest.raises(ValueError):
        layout(state, length=0)


def test_not_realizable_is_refused():
    state = State.parse("E_l - C1u+ - C2u+ - C1l+ - C2l+ - E_r", require_realizable=False)
    with pytest.raises(ValueError, match="realizable"):
        layout(state)


def test_json_is_kdata():
    lay = layout(State.parse(OVERHAND))
    data = json.loads(json.dumps(lay.to_json()))
    assert data["state"] == OVERHAND
    (comp,) = data["components"]
    assert len(comp["points"]) == len(comp["segment"])
    assert [v["crossing"] for v in comp["visits"]] == [1, 2, 3, 1, 2, 3]
    assert [s["name"] for s in comp["segments"]] == [f"S{i}" for i in range(7)]
    assert comp["ends"]["E_l"] == comp["points"][0] and comp["ends"]["E_r"] == comp["points"][-1]
    assert sorted(c["number"] for c in data["crossings"]) == [1, 2, 3]


# ---------------------------------------------------------------------------
# readable
# ---------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["overhand", "figure_eight", "slipknot", "rod_wrap"])
def test_named_drawings_are_readable(name):
    """Strands keep apart, cross near right angles, evenly sampled; the ends
    stick out (they are not buried against other rope)."""
    lay = layout(State.parse(NAMED[name]))
    r = readability(lay)
    assert r["clearance"] > 0.5, r
    assert r["min_angle"] > 80, r
    assert r["step_ratio"] < 2.5, r


def test_objects_stay_straighter_than_rope():
    lay = layout(State.parse(ROD_WRAP))
    rope, rod = lay.components

    def straightness(p):
        return np.linalg.norm(p[-1] - p[0]) / np.linalg.norm(np.diff(p, axis=0), axis=1).sum()

    assert straightness(rod.points) > 0.9
    assert straightness(rod.points) > straightness(rope.points)


def test_deterministic_across_hash_seeds():
    code = ("import json; from knotlang import State; from knotlang.draw import layout; "
            f"print(json.dumps(layout(State.parse({SLIPKNOT!r})).to_json()))")
    outs = set()
    for seed in ("0", "12345"):
        env = dict(os.environ, PYTHONHASHSEED=seed)
        outs.add(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                text=True, check=True).stdout)
    assert len(outs) == 1


def test_merging_a_bend_next_to_a_crossing_keeps_its_arms_in_order():
    """Found by hypothesis in CI: removing the bend next to a crossing pointed that arm past
    another arm lying just outside the (empty) triangle, and the drawing turned the crossing."""
    state = random_move_state([0, 230, 408331527, 656356, 134217727, 6486212])
    assert state.n_crossings == 10
    lay = layout(state)
    assert project(lift(lay)) == state
