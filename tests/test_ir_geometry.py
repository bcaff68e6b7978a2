"""Geometry of the IR: curvature-continuous paths, the kinematic rope, and realizations
that the topology core's projection confirms (or located refusals, never a wrong path)."""

from __future__ import annotations

import math
import random
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang import State
from knotlang.ir.geometry import g2_quintic, kpo_cubic, kpo_path
from knotlang.ir.layout import Layout
from knotlang.ir.realize import NotRealizable, PlanNotRealizable, realize, realize_plan
from knotlang.ir.rope_model import RopeTaut, crossings, drag, restack, straight
from knotlang.topology.projection import project

coord = st.floats(-0.3, 0.3, allow_nan=False)
angle = st.floats(0.0, 2 * math.pi, allow_nan=False)


def _dir(a: float) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


# --------------------------------------------------------------------------
# paths
# --------------------------------------------------------------------------

@settings(max_examples=150, deadline=None)
@given(st.tuples(coord, coord), angle, st.tuples(coord, coord), angle, st.floats(0.01, 0.1),
       st.lists(st.tuples(st.tuples(coord, coord), angle), max_size=2))
def test_kpo_path_is_curvature_continuous(g, ag, c, ac, d, via):
    grasp, cross = np.array(g), np.array(c)
    knots = [grasp, *(np.array(p) for p, _ in via), cross]
    if min(np.hypot(*(b - a)) for a, b in zip(knots, knots[1:])) < 1e-3:
        return
    path = kpo_path(grasp, _dir(ag), cross, _dir(ac), cross + d * _dir(ac),
                    via=[(np.array(p), _dir(a)) for p, a in via])
    assert path.pieces[-1].kind == "line"
    for before, after in path.curvature_at_joins():
        assert abs(before - after) < 1e-6 * max(1.0, abs(before))
        assert abs(before) < 1e-6  # zero, like the straight line it meets
    np.testing.assert_allclose(path.start, grasp)
    np.testing.assert_allclose(path.end, cross + d * _dir(ac))


@settings(max_examples=100, deadline=None)
@given(st.tuples(coord, coord), angle, st.tuples(coord, coord), angle)
def test_quintic_keeps_kpo_tangents_and_speed(g, ag, c, ac):
    p0, p1 = np.array(g), np.array(c)
    dist = float(np.hypot(*(p1 - p0)))
    if dist < 1e-3:
        return
    q = g2_quintic(p0, _dir(ag), p1, _dir(ac))
    k = kpo_cubic(p0, _dir(ag), p1, _dir(ac))
    # the cubic's handles are half the distance along the tangents (KPO 4.4) ...
    np.testing.assert_allclose(np.hypot(*(k[1] - k[0])), dist / 2)
    np.testing.assert_allclose(np.hypot(*(k[3] - k[2])), dist / 2)
    # ... and the quintic leaves and arrives with the cubic's velocity
    np.testing.assert_allclose(5 * (q[1] - q[0]), 3 * (k[1] - k[0]), atol=1e-12)
    np.testing.assert_allclose(5 * (q[5] - q[4]), 3 * (k[3] - k[2]), atol=1e-12)


# --------------------------------------------------------------------------
# the rope model
# --------------------------------------------------------------------------

def _rope(length: float = 0.8):
    return straight(["r"], ["rope"], [length], [0.006])


@settings(max_examples=60, deadline=None)
@given(st.floats(0.05, 0.35), st.floats(-1.0, 1.0), st.floats(0.05, 0.3), st.booleans())
def test_carried_end_is_inextensible_and_anchors_stay(dist, turn, depth, tail_side):
    sh = _rope()
    h = sh.spacing(0)
    n = len(sh.xy[0])
    k = n - 8 if tail_side else 7
    pin = n // 2
    start = sh.xy[0][k]
    out = np.array([1.0, 0.0]) if tail_side else np.array([-1.0, 0.0])
    side = np.array([0.0, 1.0])
    cross = start - dist * out + 0.1 * side
    path = kpo_path(start, _dir(math.pi / 2 + turn), cross, -out, cross - depth * out)
    pts, tans, _ = path.sample(h / 3)
    try:
        new = drag(sh, 0, k, pts, tans, [pin], "E_r" if tail_side else "E_l")
    except RopeTaut:  # only when the gripper ends farther from the anchor than the rope reaches
        reach = abs(k - pin) * h
        assert np.hypot(*(pts[-1] - sh.xy[0][pin])) > reach * (1 - 1e-6)
        return
    links = np.hypot(*np.diff(new, axis=0).T)
    assert links.max() <= h * (1 + 3e-3)
    np.testing.assert_array_equal(new[pin], sh.xy[0][pin])
    np.testing.assert_allclose(new[k], pts[-1])
    lo, hi = (0, pin) if tail_side else (pin + 1, n)
    np.testing.assert_array_equal(new[lo:hi], sh.xy[0][lo:hi])  # beyond the anchor nothing moves


def test_free_rope_trails_along_the_gripper_path():
    sh = _rope(0.5)
    h = sh.spacing(0)
    k = 60  # a bight: E_r's side is free and trails, E_l's hangs from the gripper
    start = sh.xy[0][k]
    path = kpo_path(start, np.array([0.0, 1.0]), start + [0.0, 0.04], np.array([0.0, 1.0]), start + [0.0, 0.06])
    pts, tans, _ = path.sample(h / 3)
    new = drag(sh, 0, k, pts, tans, [], None, hang="E_l")
    trail = new[k + 1:k + 12]
    d = np.hypot(trail[:, None, 0] - pts[None, :, 0], trail[:, None, 1] - pts[None, :, 1]).min(axis=1)
    assert d.max() < 1e-3  # the rope lies where the gripper went


def test_gripper_farther_than_the_rope_reaches_is_taut():
    sh = _rope()
    n = len(sh.xy[0])
    start = sh.xy[0][n - 1]
    path = kpo_path(start, np.array([1.0, 0.0]), start + [0.2, 0.0], np.array([1.0, 0.0]), start + [0.25, 0.0])
    pts, tans, _ = path.sample(0.002)
    with pytest.raises(RopeTaut):
        drag(sh, 0, n - 3, pts, tans, [0], "E_r")


def test_carried_over_lies_on_top():
    sh = _rope()
    lay = Layout(sh)
    n = len(sh.xy[0])
    k = n - 6
    start = sh.xy[0][k]
    # lay the end back across the rope's middle, from above (over) and from below (under)
    for level, upper_is_end in (("over", True), ("under", False)):
        cross = np.array([0.0, 0.0])
        path = kpo_path(start, np.array([-1.0, 1.0]) / math.sqrt(2), cross, np.array([0.0, -1.0]),
                        np.array([0.0, -0.06]), via=[(np.array([0.15, 0.12]), np.array([-1.0, 0.0]))])
        pts, tans, _ = path.sample(sh.spacing(0) / 3)
        new = drag(sh, 0, k, pts, tans, [n // 4], "E_r")
        after = Layout(restack(sh, 0, new, level, k, lay.found))
        assert after.state.n_crossings == 1
        (c, s_up, _), = [v for v in after.crossing_s(1) if v[2]]
        assert (s_up > 0.5) == upper_is_end
        assert project([p for p, _ in after.polylines]) == after.state


@settings(max_examples=60, deadline=None)
@given(st.one_of(st.floats(-0.05, 0.05), st.integers(-10, 10).map(lambda i: i * 0.005)),
       st.floats(-0.0049, 0.0049), st.sampled_from(["rope", "rod"]),
       st.booleans(), st.sampled_from(["over", "under"]))
def test_a_crossing_slid_past_a_vertex_keeps_who_is_on_top(x0, dx, kind, moved_on_top, level):
    # a rope lying across a strand that stays put (a rope or a rod, discretized every 5 mm) is
    # shifted along it by less than a vertex spacing; the crossing slides, often past one of the
    # strand's vertices, or starts on one (either edge may report it): it is the same crossing, so
    # the order stays whatever the carry's level. (Matched per edge, it took the carry's level: a
    # clove hitch's tuck flipped its rope over the rod on one CPU and not on another.)
    n = 41
    base = np.column_stack([np.linspace(-0.1, 0.1, n), np.zeros(n)])
    moved = np.column_stack([np.full(n, x0), np.linspace(-0.1, 0.1, n)])
    sh0 = straight(["a", "b"], [kind, "rope"], [0.2, 0.2], [0.006, 0.006])
    sh = type(sh0)(sh0.names, sh0.kinds, sh0.lengths, sh0.diameters, sh0.base_z, (base, moved), {})
    (x,) = crossings(sh.xy)
    sh.upper[x.key] = x.b if moved_on_top else x.a
    new = moved + np.array([dx, 0.0])
    after = restack(sh, 1, new, level, n // 2)
    (y,) = crossings(after.xy)
    assert (after.upper[y.key][0] == 1) == moved_on_top


# --------------------------------------------------------------------------
# realizations, checked by projection
# --------------------------------------------------------------------------

def _random_plan(rng: random.Random, n: int) -> list:
    s, plan = State.unknot(), []
    for _ in range(n):
        ms = s.moves(uncrossing=False, crossing=True)
        m = ms[rng.randrange(len(ms))]
        plan.append(m)
        s = m.result
    return plan


def _check_layout(lay: Layout, state: State) -> None:
    assert lay.state == state
    again = project([p for p, _ in lay.polylines])
    assert again == state


@settings(max_examples=24, deadline=None)
@given(st.integers(0, 10_000))
def test_single_crossing_moves_from_the_unknot(seed):
    rng = random.Random(seed)
    move = _random_plan(rng, 1)[0]
    lay = Layout(straight(["r"], ["rope"], [1.0], [0.006]))
    try:
        r = realize(lay, move)
    except NotRealizable as e:
        assert e.reason
        return
    _check_layout(r.after, move.result)
    m = r.manipulation
    if move.op == "CO_IV":  # the destination lies beyond the crossed segment
        assert r.before.region_at(m.dest) != r.before.region_at(m.path.start) or m.own


@settings(max_examples=6, deadline=None)
@given(st.integers(0, 10_000), st.integers(2, 3))
def test_random_plans_realize_or_refuse_a_step(seed, n):
    plan = _random_plan(random.Random(seed), n)
    lay = Layout(straight(["r"], ["rope"], [1.0], [0.006]))
    try:
        rs = realize_plan(lay, plan, nodes=8)
    except PlanNotRealizable as e:
        assert 0 <= e.index < n and e.reason
        return
    for r, m in zip(rs, plan):
        _check_layout(r.after, m.result)
    for a, b in zip(rs, rs[1:]):
        assert a.after is b.before  # each step starts where the one before left the rope


def test_fixed_end_is_never_moved():
    lay = Layout(straight(["r"], ["rope"], [0.8], [0.006]))
    move = next(m for m in State.unknot().moves(uncrossing=False, crossing=True)
                if m.op == "CO_IV" and m.raw.end == (0, "E_l"))
    with pytest.raises(NotRealizable, match="fixes"):
        realize(lay, move, fixed=frozenset({(0, "E_l")}))


def test_a_bight_of_a_loop_is_laid_across_the_loop_s_other_side():
    # CO_II with both crossings on one segment: the loop an end made is folded, a bight of one
    # side laid across the other (it bends round, so the bight's legs can cross it)
    s0 = State.parse("E_l - E_r")
    (m1,) = [m for m in s0.moves(uncrossing=False, crossing=True)
             if m.op == "CO_IV" and m.result.text == "E_l - C1l+ - C1u+ - E_r" and m.raw.end == (0, "E_r")]
    (m2,) = [m for m in m1.result.moves(uncrossing=False, crossing=True)
             if m.op == "CO_II" and m.raw.segments == (1, 1) and m.raw.over
             and m.result.text == "E_l - C1l+ - C2u+ - C3u- - C3l- - C2l+ - C1u+ - E_r"]
    lay = Layout(straight(["r"], ["rope"], [0.8], [0.006]))
    first, second = realize_plan(lay, [m1, m2])
    _check_layout(second.after, m2.result)
    m = second.manipulation
    assert m.family == "bight" and m.level == "over"
    # the part crossed stayed where it lay: outside the lifted span, at least FOLD_GAP from it
    from knotlang.ir.realize import FOLD_GAP

    lo, hi = m.moving
    assert not (lo - FOLD_GAP <= m.target[1] <= hi + FOLD_GAP)


def test_the_k_data_rope_is_as_long_as_the_rope():
    """Rope does not shrink: every step's K-data polyline on the table is the rope's length (to
    within 1 %: the rises over crossings add a little, a leg pulled straight gives 0.2 %)."""
    from knotlang.backends.compile import recipe_ir

    doc, _ = recipe_ir(Path(__file__).resolve().parents[1] / "recipes" / "double-overhand.knot")
    for st in doc.steps:
        if st.kind != "move":
            continue
        (c,) = st.kdata_after.components
        P = np.asarray(c.points, dtype=float)
        assert float(np.linalg.norm(np.diff(P, axis=0), axis=1).sum()) >= 0.99 * c.length, st.index
