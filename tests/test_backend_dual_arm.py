"""The dual-arm backend: per-arm IK over the workspace, capsule clearance, grasp assignment,
synchronized holds and pulls on one time base, robot files, verification."""

from __future__ import annotations

import json
import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from knotlang.backends.base import BackendRefusal, get_backend
from knotlang.backends.compile import compile_ir
from knotlang.backends.kinematics.arms import ArmPair
from knotlang.backends.kinematics.bimanual import Grip, Task, assignments
from knotlang.backends.kinematics.capsules import clearance, segment_distance
from knotlang.backends.kinematics.frames import rotation_error
from knotlang.backends.robot import RobotError, builtin_robot_text, parse_robot
from knotlang.trajectory.verify import verify

SETTINGS = settings(max_examples=40, deadline=None)
BACKEND = get_backend("dual-arm")
ROBOT = BACKEND.load_robot()
PAIR = ArmPair.from_robot(ROBOT)
#: wrist centre (tool point + flange and jaws, 0.17 m up) to shoulder: the arms' reach band
BAND = (0.30, 0.53)


# --------------------------------------------------------------------------
# kinematics of one arm
# --------------------------------------------------------------------------

@SETTINGS
@given(st.sampled_from(["left", "right"]), st.floats(0.0, 1.0), st.floats(-0.15, 0.15),
       st.floats(0.0, 0.15), st.floats(-math.pi, math.pi))
def test_fk_of_ik_is_within_a_millimetre_over_the_workspace(arm, fx, y, z, yaw):
    """Jaws-down grasp poses on the arm's side of the table, wherever the wrist is in reach."""
    a = PAIR.arms[arm]
    x = -0.45 + 0.5 * fx if arm == "left" else 0.45 - 0.5 * fx
    p = np.array([x, y, z])
    wrist = p + [0.0, 0.0, 0.17]
    assume(BAND[0] <= float(np.linalg.norm(wrist - a.chain.base[:3, 3])) <= BAND[1])
    r = a.pose(p, yaw, [a.home])
    assert r.ok
    t = a.chain.fk(r.q)
    assert float(np.linalg.norm(t[:3, 3] - p)) < 1e-3
    assert t[2, 2] == pytest.approx(-1.0, abs=1e-6)  # jaws straight down
    # the jaw direction is the requested one, up to the gripper's half-turn symmetry
    jaw = math.atan2(t[1, 0], t[0, 0])
    assert abs(math.remainder(jaw - yaw, math.pi)) < 1e-4
    assert np.all(r.q >= a.chain.lower - 1e-12) and np.all(r.q <= a.chain.upper + 1e-12)


@SETTINGS
@given(st.lists(st.floats(-2.0, 2.0), min_size=7, max_size=7))
def test_jacobian_matches_finite_differences(q):
    chain = PAIR.arms["left"].chain
    q = np.array(q)
    jac = chain.jacobian(q)
    h = 1e-6
    for k in range(chain.dof):
        dq = np.zeros(chain.dof)
        dq[k] = h
        a, b = chain.fk(q - dq), chain.fk(q + dq)
        lin = (b[:3, 3] - a[:3, 3]) / (2 * h)
        ang = rotation_error(b[:3, :3], a[:3, :3]) / (2 * h)
        assert np.allclose(jac[:3, k], lin, atol=1e-6)
        assert np.allclose(jac[3:, k], ang, atol=1e-6)


def test_batched_and_single_forward_kinematics_agree():
    chain = PAIR.arms["right"].chain
    q = np.random.default_rng(3).uniform(-2, 2, size=(20, 7))
    rot, org = chain.poses(q)
    for i in range(len(q)):
        assert np.allclose(chain.fk(q[i])[:3, 3], org[i, -1])
        assert np.allclose(chain.fk(q[i])[:3, :3], rot[i, -1])


def test_the_arms_are_mirror_images_and_home_is_jaws_down():
    for name in ("left", "right"):
        t = PAIR.arms[name].chain.fk(PAIR.arms[name].home)
        assert t[2, 2] == pytest.approx(-1.0, abs=1e-6)
    tl = PAIR.arms["left"].chain.fk(PAIR.arms["left"].home)[:3, 3]
    tr = PAIR.arms["right"].chain.fk(PAIR.arms["right"].home)[:3, 3]
    assert np.allclose(tl * [-1, 1, 1], tr, atol=1e-6)


# --------------------------------------------------------------------------
# capsules
# --------------------------------------------------------------------------

_pt = st.tuples(st.floats(-1, 1), st.floats(-1, 1), st.floats(-1, 1))


@settings(max_examples=200, deadline=None)
@given(_pt, _pt, _pt, _pt, st.booleans(), st.booleans())
def test_segment_distance_is_the_minimum_over_both_segments(a, b, c, d, point1, point2):
    p1, q1, p2, q2 = (np.array(v, dtype=float) for v in (a, b, c, d))
    if point1:
        q1 = p1.copy()
    if point2:
        q2 = p2.copy()
    dist = float(segment_distance(p1, q1, p2, q2))
    u = np.linspace(0.0, 1.0, 201)
    s1 = p1 + np.outer(u, q1 - p1)
    s2 = p2 + np.outer(u, q2 - p2)
    brute = float(np.min(np.linalg.norm(s1[:, None] - s2[None], axis=2)))
    grid = 0.5 * (np.linalg.norm(q1 - p1) + np.linalg.norm(q2 - p2)) / 200
    assert dist <= brute + 1e-9  # never more than any pair of points
    assert dist >= brute - grid - 1e-9  # and attained (up to the grid)


def test_clearance_subtracts_radii_and_names_the_closest_links():
    a = np.array([[[0, 0, 0], [1, 0, 0], [1, 1, 0]]], dtype=float)
    b = np.array([[[0, 0, 0.5], [0, 0, 2], [0, 0, 3]]], dtype=float)
    gap, which = clearance(a, np.array([0.1, 0.1]), b, np.array([0.05, 0.2]))
    assert gap[0] == pytest.approx(0.5 - 0.1 - 0.05)
    assert which[0].tolist() == [0, 0]


# --------------------------------------------------------------------------
# tasks: holds, carries, pulls
# --------------------------------------------------------------------------

def _carry(p0, p1, lift=0.11, bend=0.05, n=40):
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    up = np.vstack([p0, [p0[0], p0[1], lift]])
    u = np.linspace(0.0, 1.0, n)
    mid = np.array([p0[0], p0[1], lift]) + np.outer(u, [p1[0] - p0[0], p1[1] - p0[1], 0.0])
    mid[:, 1] += bend * np.sin(np.pi * u)
    down = np.vstack([[p1[0], p1[1], lift], p1])
    pieces = (up, mid, down)
    return pieces, tuple(np.full(len(p), math.pi / 2) for p in pieces)


def _pull(p, d):
    p = np.asarray(p, float)
    piece = np.vstack([p, p + d])
    return (piece,), (np.full(2, math.pi / 2),)


def _tasks():
    pieces, yaws = _carry([0.35, 0.0, 0.003], [0.05, 0.08, 0.003])
    hold = Grip(np.array([-0.15, 0.0, 0.003]), math.pi / 2, label="hold")
    carry = Grip(np.array([0.35, 0.0, 0.003]), math.pi / 2, pieces, yaws, "E_r", "carry E_r")
    left = Grip(np.array([-0.1, 0.0, 0.003]), math.pi / 2, *_pull([-0.1, 0.0, 0.003], [-0.05, 0, 0]), "E_l")
    right = Grip(np.array([0.1, 0.0, 0.003]), math.pi / 2, *_pull([0.1, 0.0, 0.003], [0.07, 0, 0]), "E_r")
    return [Task(0, "move r.E_r over A", (carry, hold), 3, 5), Task(None, "tighten", (left, right), 9, 3)]


@pytest.fixture(scope="module")
def program():
    return BACKEND.program_from_tasks(_tasks(), ROBOT)


def test_program_passes_verification(program):
    rep = verify(program, BACKEND)
    assert rep.ok, rep.violations
    assert len(rep.grasp_errors) == len(program.targets) == 8
    assert max(rep.grasp_errors) < 1e-6


def test_one_trajectory_carries_both_arms_on_one_time_base(program):
    (tr,) = program.trajectories
    assert tr.joint_names == tuple(PAIR.joint_names) and len(tr.joint_names) == 14
    assert np.all(np.diff(tr.times) > 0)


def test_grips_go_to_the_arm_on_their_side_and_end(program):
    arms = program.metadata["arms"]
    assert arms[0]["arms"] == {"left": "hold", "right": "carry E_r"}
    closes = [(e.tool, e.label) for e in program.events if e.action == "close"]
    assert closes[0][0] == "left" and "hold" in closes[0][1]  # the hold is taken first
    # the right arm grasps the point near E_r
    tgt = [g for g in program.targets if g.step == 0 and g.kind == "grasp"]
    assert [g.tool for g in tgt] == ["right"] and tgt[0].point[0] == pytest.approx(0.35)


def test_the_holding_arm_is_still_while_the_other_carries(program):
    (tr,) = program.trajectories
    carry = [s for s in tr.segments if s.kind == "carry" and s.step == 0]
    assert len(carry) == 3
    inside = (tr.times >= carry[0].start) & (tr.times <= carry[-1].end)
    left = tr.positions[inside, :7]
    right = tr.positions[inside, 7:]
    assert np.ptp(left, axis=0).max() < 1e-12
    assert np.ptp(right, axis=0).max() > 0.1


def test_both_hands_pull_at_once(program):
    (tr,) = program.trajectories
    (pull,) = [s for s in tr.segments if s.kind == "carry" and s.step is None]
    inside = (tr.times >= pull.start) & (tr.times <= pull.end)
    pts = PAIR.points(tr.positions[inside])
    dl = pts["left"][-1] - pts["left"][0]
    dr = pts["right"][-1] - pts["right"][0]
    assert dl == pytest.approx([-0.05, 0.0, 0.0], abs=1e-6)
    assert dr == pytest.approx([0.07, 0.0, 0.0], abs=1e-6)
    # they start and stop together: both move in the first and the last tenth of the pull
    n = int(inside.sum())
    for part in (slice(1, n // 10), slice(n - n // 10, n - 1)):
        sub = {k: v[part] for k, v in pts.items()}
        assert np.ptp(sub["left"][:, 0]) > 0 and np.ptp(sub["right"][:, 0]) > 0
    # the shorter pull is the longer one scaled: the same profile, 5/7 of the way
    frac_l = (pts["left"][:, 0] - pts["left"][0, 0]) / -0.05
    frac_r = (pts["right"][:, 0] - pts["right"][0, 0]) / 0.07
    assert np.allclose(frac_l, frac_r, atol=1e-4)


def test_no_sampled_configuration_brings_the_arms_closer_than_the_margin(program):
    (tr,) = program.trajectories
    gap, _ = PAIR.gap(tr.positions)
    assert gap.min() >= PAIR.clearance
    assert program.metadata["min_arm_gap"] >= PAIR.clearance


def test_arms_that_would_collide_are_refused_with_the_step_located():
    # two pulls side by side: no two grippers fit there, and a moving grip takes no weight
    a = Grip(np.array([0.0, 0.05, 0.003]), math.pi / 2, *_pull([0.0, 0.05, 0.003], [0.0, 0.02, 0.0]), label="a")
    b = Grip(np.array([0.01, 0.05, 0.003]), math.pi / 2, *_pull([0.01, 0.05, 0.003], [0.0, 0.02, 0.0]),
             label="b")
    with pytest.raises(BackendRefusal) as err:
        BACKEND.program_from_tasks([Task(2, "move s3", (a, b), 7, 9)], ROBOT)
    d = err.value.diagnostics[0]
    assert (d.line, d.column, d.code) == (7, 9, "B010")
    assert "step 3" in d.message and "within" in d.message


def test_a_hold_the_arms_cannot_share_goes_to_a_weight():
    """Where both arms would meet, the held point lies still under a weight (as the SCARA's)."""
    hold = Grip(np.array([0.0, 0.05, 0.003]), 0.0, label="hold at A")
    pull = Grip(np.array([0.01, 0.05, 0.003]), math.pi / 2, *_pull([0.01, 0.05, 0.003], [0.0, 0.02, 0.0]),
                label="pull")
    prog = BACKEND.program_from_tasks([Task(2, "move s3", (hold, pull), 7, 9)], ROBOT)
    (fx,) = prog.metadata["fixtures"]
    assert fx["kind"] == "weight" and fx["point"] == pytest.approx([0.0, 0.05, 0.003])
    assert "within" in fx["why"]
    assert [a["arms"] for a in prog.metadata["arms"]] == [{"right": "pull"}]  # x > 0: the right arm
    assert verify(prog, BACKEND).ok


def test_out_of_reach_is_refused_as_unreachable():
    far = Grip(np.array([0.0, 0.6, 0.003]), 0.0, label="far")
    with pytest.raises(BackendRefusal) as err:
        BACKEND.program_from_tasks([Task(0, "move", (far,), 4, 2)], ROBOT)
    assert err.value.diagnostics[0].code == "B011"


def test_three_grips_need_three_hands():
    g = Grip(np.array([0.0, 0.0, 0.003]), 0.0)
    with pytest.raises(BackendRefusal) as err:
        BACKEND.program_from_tasks([Task(0, "hold three", (g, g, g), 1, 1)], ROBOT)
    assert "two arms" in err.value.diagnostics[0].message


@SETTINGS
@given(st.floats(-0.4, 0.4), st.floats(-0.4, 0.4), st.sampled_from([None, "E_l", "E_r"]))
def test_assignment_prefers_each_arm_on_its_own_side(x1, x2, end):
    assume(abs(x1 - x2) > 0.05)
    g1 = Grip(np.array([x1, 0.0, 0.0]), 0.0)
    g2 = Grip(np.array([x2, 0.0, 0.0]), 0.0)
    first = assignments(Task(0, "t", (g1, g2)))[0]
    assert first["left"].point[0] < first["right"].point[0]
    single = assignments(Task(0, "t", (Grip(np.array([x1, 0.0, 0.0]), 0.0, end=end),)))[0]
    if end is None and x1 != 0.0:
        assert list(single) == ["left" if x1 < 0 else "right"]
    elif end is not None and abs(x1) < 0.2:  # near the middle the end decides
        assert list(single) == ["left" if end == "E_l" else "right"]


def test_program_json_is_deterministic(program):
    again = BACKEND.program_from_tasks(_tasks(), ROBOT)
    assert json.dumps(program.to_json(), sort_keys=True) == json.dumps(again.to_json(), sort_keys=True)


# --------------------------------------------------------------------------
# robot files
# --------------------------------------------------------------------------

def _variant(old: str, new: str) -> str:
    text = builtin_robot_text("dual_arm.yaml")
    assert old in text
    return text.replace(old, new, 1)


@pytest.mark.parametrize("old,new,needle", [
    ("    - {joint: j5, xyz: [0, 0.18, 0], axis: [-1, 0, 0]}", "    - {joint: j5, xyz: [0, 0.18, 0], axis: [0, 0, 0]}",
     "axis"),
    ("    - {from: j3, to: j5, radius: 0.040}", "    - {from: j4, to: j6, radius: 0.040}", "join up"),
    ("  clearance: 0.010", "  clearance: -1", "clearance"),
    ("      home: [-66, 3, 37, -100, -99, 37, 38]", "      home: [-66, 3, 37, -100, -99, 37]", "home"),
    ("  - {name: right_j6,", "  - {name: right_j9,", "lacks right_j6"),
    ("  placement: auto", "  placement: left", "placement"),
    ("  work_centre: [0.0, 0.25]", "  work_centre: [0.0]", "work_centre"),
])
def test_bad_robot_files_are_located_diagnostics(old, new, needle):
    text = _variant(old, new)
    robot = parse_robot(text, "bad.yaml")
    diags = BACKEND.check_robot(robot)
    assert diags and any(needle in d.message for d in diags), [d.message for d in diags]
    assert all(d.code == "B001" and d.line > 1 for d in diags)


def test_the_shipped_model_cites_the_abb_ranges():
    limits = ROBOT.limits
    deg = lambda v: round(math.degrees(v), 1)  # noqa: E731
    assert [deg(x) for x in limits["left_j2"].position] == [-143.5, 43.5]
    assert [deg(x) for x in limits["right_j3"].position] == [-123.5, 80.0]
    assert [deg(x) for x in limits["left_j5"].position] == [-88.0, 138.0]
    assert deg(limits["left_j1"].velocity) == 180.0 and deg(limits["left_j6"].velocity) == 400.0


def test_a_model_for_another_backend_is_refused(tmp_path):
    f = tmp_path / "r.yaml"
    f.write_text(_variant("backend: dual-arm", "backend: scara"), encoding="utf-8")
    with pytest.raises(RobotError) as err:
        BACKEND.load_robot(f)
    assert "scara" in err.value.diagnostics[0].message


# --------------------------------------------------------------------------
# real rope shapes: recipes through the IR
# --------------------------------------------------------------------------

RECIPES = Path(__file__).resolve().parent.parent / "recipes"


def _ir(text: str, name: str = "t.knot"):
    from knotlang.ir.lower import lower
    from knotlang.recipe import check_text

    rep = check_text(text, name)
    assert rep.ok, [d.message for d in rep.diagnostics]
    return lower(rep.recipes[0], name, text)


@pytest.fixture(scope="module")
def overhand_ir():
    text = (RECIPES / "overhand.knot").read_text(encoding="utf-8")
    return text, _ir(text, "overhand.knot")


def test_a_carry_under_rope_on_the_table_is_refused_at_its_step(overhand_ir):
    text, doc = overhand_ir
    with pytest.raises(BackendRefusal) as err:
        compile_ir(doc, BACKEND)
    d = err.value.diagnostics[0]
    line = text.splitlines().index("    loop r at 0.5 sign - first over as A") + 1
    assert (d.code, d.line, d.column) == ("B010", line, 5)
    assert d.message.startswith("step 1:") and "below the table" in d.message


def test_the_refusal_is_a_located_diagnostic_on_the_command_line(overhand_ir, capsys):
    from types import SimpleNamespace

    from knotlang.cli.compile_backend import run

    text, doc = overhand_ir
    args = SimpleNamespace(backend="dual-arm", robot=None, output="-", format=None, plot=None)
    assert run(args, doc, "recipes/overhand.knot", text) == 1
    err = capsys.readouterr().err
    assert "recipes/overhand.knot:15:5: error[B010]: step 1:" in err
    assert "Traceback" not in err


def test_real_ir_steps_give_verified_two_arm_trajectories(overhand_ir):
    """The overhand's IR steps, rear grasps aside: every grasp point is reached, arms apart."""
    _, doc = overhand_ir
    tasks, meta = BACKEND.tasks_from_ir(doc)
    assert [t.label for t in tasks][:3] == [st.source.text for st in doc.steps[:3]]
    prog = BACKEND.program_from_tasks(tasks, ROBOT, meta)
    rep = verify(prog, BACKEND)
    assert rep.ok, rep.violations
    ir_points = {tuple(g.point) for st in doc.steps if st.kind == "move" for g in st.action.grasps}
    grasped = {tuple(round(v, 6) for v in g.point) for g in prog.targets if g.kind in ("grasp", "hold")}
    carried = {tuple(g.point) for st in doc.steps if st.kind == "move" for g in st.action.grasps
               if g.role == "carry"}
    assert carried <= grasped and grasped <= ir_points | {tuple(round(v, 6) for v in c.point)
                                                          for c in doc.steps[-1].commands}
    assert max(rep.grasp_errors) < 1e-6
    assert float(PAIR.gap(prog.trajectories[0].positions)[0].min()) >= PAIR.clearance
    assert meta["plan"]["n_t"] == 3


def _free_overhand() -> str:
    """The overhand with both ends free, its loop made a little right of the rope's middle: the knot
    then lies where both arms reach its ends (tied left of the middle, the right arm cannot reach the
    pull, which the backend refuses, B011)."""
    text = (RECIPES / "overhand.knot").read_text(encoding="utf-8")
    assert "  fix r.E_l clamp\n" in text and "loop r at 0.5 " in text
    return text.replace("  fix r.E_l clamp\n", "").replace("loop r at 0.5 ", "loop r at 0.6 ")


def test_tightening_with_both_hands_on_a_real_knot():
    """Both ends free: the two pulls of `tighten pull r.E_l, r.E_r` run at once, one per arm."""
    text = _free_overhand()
    doc = _ir(text)
    tasks, meta = BACKEND.tasks_from_ir(doc)
    pull = tasks[-1]
    assert len(pull.grips) == 2 and all(g.moves for g in pull.grips)
    prog = BACKEND.program_from_tasks(tasks[-1:], ROBOT, meta)
    assert verify(prog, BACKEND).ok
    assert prog.metadata["arms"][-1]["arms"] == {"left": "pull S0", "right": "pull S6"}
    (tr,) = prog.trajectories
    (seg,) = [s for s in tr.segments if s.kind == "carry"]
    inside = (tr.times >= seg.start) & (tr.times <= seg.end)
    pts = PAIR.points(tr.positions[inside])
    for arm in ("left", "right"):
        moved = np.linalg.norm(pts[arm] - pts[arm][0], axis=1)
        assert moved[1] > 0 and moved[-2] < moved[-1]  # each moves from the first sample to the last
    d = doc.steps[-1].commands
    want = {c.segment: c.distance for c in d if c.op == "pull"}
    got_l = float(np.linalg.norm(pts["left"][-1] - pts["left"][0]))
    got_r = float(np.linalg.norm(pts["right"][-1] - pts["right"][0]))
    assert got_l == pytest.approx(want["S0"], abs=1e-6) and got_r == pytest.approx(want["S6"], abs=1e-6)


def test_output_does_not_depend_on_the_hash_seed(tmp_path):
    import os
    import subprocess
    import sys

    script = (
        "import sys\n"
        "from knotlang.recipe import check_text\n"
        "from knotlang.ir.lower import lower\n"
        "from knotlang.backends.base import get_backend\n"
        "from knotlang.backends.compile import write_program\n"
        "from knotlang.trajectory.verify import verify\n"
        "text = open(sys.argv[1], encoding='utf-8').read()\n"
        "doc = lower(check_text(text, 'o.knot').recipes[0], 'o.knot', text)\n"
        "b = get_backend('dual-arm')\n"
        "tasks, meta = b.tasks_from_ir(doc)\n"
        "prog = b.program_from_tasks(tasks[-1:], b.load_robot(), meta)\n"
        "assert verify(prog, b).ok\n"
        "write_program(prog, sys.argv[2])\n")
    src = tmp_path / "o.knot"
    src.write_text(_free_overhand(), encoding="utf-8")
    outs = []
    for seed in ("1", "2"):
        out = tmp_path / f"o{seed}.json"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        subprocess.run([sys.executable, "-c", script, str(src), str(out)], check=True, env=env)
        outs.append(out.read_bytes())
    assert outs[0] == outs[1] and len(outs[0]) > 1000


# --------------------------------------------------------------------------
# where the robot stands (kinematics.placement)
# --------------------------------------------------------------------------

def _overhand_at(at: float) -> str:
    text = (RECIPES / "overhand.knot").read_text(encoding="utf-8")
    assert "loop r at 0.5 sign" in text
    return text.replace("loop r at 0.5 sign", f"loop r at {at} sign")


def _front_ir(text: str):
    from knotlang.ir.lower import Options, lower
    from knotlang.recipe import check_text

    rep = check_text(text, "o.knot")
    return lower(rep.recipes[0], "o.knot", text, Options(front=BACKEND.front_skills))


@pytest.mark.parametrize("at", [0.5, 0.54, 0.57])
def test_the_robot_stands_where_the_knot_is_tied(at):
    """`placement: auto` moves both shoulders so the work is centred between them: the overhand
    compiles wherever along the rope its loop is made. Kept where the model file puts them
    (`placement: [0, 0]`), the knot tied 3 cm further along leaves a grasp out of reach."""
    ir = _front_ir(_overhand_at(at))
    got = compile_ir(ir, BACKEND)
    assert got.report.ok
    dx, dy = got.program.robot["kinematics"]["placement"]
    centre = [0.5 * (ROBOT.kinematics["arms"]["left"]["base"]["xyz"][i]
                     + ROBOT.kinematics["arms"]["right"]["base"]["xyz"][i]) for i in (0, 1)]
    pts = np.array([t.point[:2] for t in got.program.targets])
    # every grasp lies within the arms' reach of the placed shoulders' midpoint
    assert float(np.max(np.hypot(pts[:, 0] - centre[0] - dx, pts[:, 1] - centre[1] - dy))) < 0.45
    if at == 0.54:
        fixed = parse_robot(_variant("  placement: auto", "  placement: [0, 0]"), "fixed.yaml")
        program = None
        with pytest.raises(BackendRefusal) as err:
            program = BACKEND.lower(ir, fixed)
        assert program is None and err.value.diagnostics[0].code == "B011"


def test_verify_keeps_the_placement_the_compiler_chose(tmp_path, capsys):
    """`knotc verify --robot FILE` with a model that says `placement: auto` checks the program
    where the compiler placed the robot (as for the SCARA's `base: auto`)."""
    from knotlang.backends.compile import write_program
    from knotlang.cli import main

    got = compile_ir(_front_ir(_overhand_at(0.57)), BACKEND)
    out = tmp_path / "o.json"
    write_program(got.program, str(out))
    model = tmp_path / "robot.yaml"
    model.write_text(builtin_robot_text(BACKEND.robot_file), encoding="utf-8")
    assert main(["verify", str(out), "--robot", str(model)]) == 0
    capsys.readouterr()
    # the same model standing elsewhere does not reach the program's grasp points
    model.write_text(_variant("  placement: auto", "  placement: [0.3, 0]"), encoding="utf-8")
    assert main(["verify", str(out), "--robot", str(model)]) == 1


def test_the_arms_are_built_once_per_model_and_not_kept_for_every_model():
    """Verification asks for the arms of one model many times (built once); a long-lived process
    that compiles with `placement: auto` makes a new model each time, and the arms of old ones
    are let go (the cache is bounded)."""
    backend = type(BACKEND)()
    first = backend.pair(ROBOT)
    assert backend.pair(ROBOT) is first
    models = [replace(ROBOT, kinematics=dict(ROBOT.kinematics, placement=[0.01 * k, 0.0]))
              for k in range(10)]
    for m in models:
        backend.pair(m)
    assert len(backend._pairs) <= backend.PAIRS_KEPT
    assert backend.pair(models[-1]) is backend.pair(models[-1])
