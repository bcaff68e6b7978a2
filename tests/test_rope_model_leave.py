"""Where a hanging leg leaves its old course: the closed form agrees with the definition."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.ir.rope_model import RopeTaut, _bisect, _old_course, leave_point


@settings(max_examples=150, deadline=None)
@given(st.integers(3, 80), st.integers(0, 2**32 - 1), st.floats(0.05, 1.2))
def test_leave_point_is_where_the_straight_leg_has_the_rope_it_took(n, seed, reach):
    """A real rope course (a smooth random walk with 5 mm links), the gripper anywhere within
    reach: the leg from the gripper to the leave point is straight and uses exactly the rope
    between the grasp and there (f(q) = q - |old(q) - grip| = 0), as bisection finds it."""
    rng = np.random.default_rng(seed)
    h = 0.005
    ang = np.cumsum(rng.normal(0.0, 0.25, n - 1))
    chain = np.vstack([np.zeros(2), np.cumsum(np.column_stack([np.cos(ang), np.sin(ang)]) * h, axis=0)])
    ell = (n - 1) * h
    grip = chain[-1] + rng.normal(0.0, 1.0, 2) * reach * ell
    try:
        sig, pt = leave_point(chain, h, grip)
    except RopeTaut:
        assert float(np.hypot(*(grip - chain[-1]))) > ell
        return
    old = _old_course(chain, h)
    ref = _bisect(lambda q: q - float(np.hypot(*(old(q)[0] - grip))), 0.0, ell)
    assert abs(sig - ref) < 1e-9
    assert float(np.hypot(*(pt - old(sig)[0]))) < 1e-9
    if 0.0 < sig < ell:
        assert abs(sig - float(np.hypot(*(pt - grip)))) < 1e-9


@settings(max_examples=60, deadline=None)
@given(st.floats(0.6, 1.6), st.floats(0.2, 0.8), st.floats(0.005, 0.06), st.floats(0.0, 6.3),
       st.booleans())
def test_rope_a_drag_leaves_on_its_old_course_stays_exactly_there(length, at, dist, heading, pinned):
    """A bight lifted from the straight start layout and set down a few centimetres away: every
    material point either moved by more than :data:`STILL` or lies bit for bit where it was. The
    rope left on its old course is recomputed by interpolation along it, which rounds; whether a
    point moved decides which crossings keep their order (restack), so it must not be a rounding
    error (session 10: up to 629 points of the slipknot's first carry moved by less than 1e-12 m,
    and a nanometre shift of the start changed which did)."""
    from knotlang.ir.geometry import kpo_path
    from knotlang.ir.rope_model import STILL, drag, straight

    sh = straight(["r"], ["rope"], [length], [0.006])
    X = sh.xy[0]
    n = len(X)
    k = int(at * (n - 1))
    u = np.array([np.cos(heading), np.sin(heading)])
    path = kpo_path(X[k], u, X[k] + 0.5 * dist * u, u, X[k] + dist * u)
    pts, tans, _ = path.sample(sh.spacing(0) / 3)
    try:
        new = drag(sh, 0, k, pts, tans, [0, n - 1] if pinned else [0], None, hang=None if pinned else "E_r")
    except RopeTaut:
        return
    moved = np.abs(new - X).max(axis=1)
    assert np.all((moved == 0.0) | (moved > STILL))
