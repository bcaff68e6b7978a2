"""``knotc verify``: passes compiled programs in every format, catches tampering, never a traceback."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
from test_backend_scara import kpo_carry  # noqa: E402

from knotlang.backends.base import get_backend  # noqa: E402
from knotlang.cli import main  # noqa: E402
from knotlang.trajectory.writers import csv_sidecar, render  # noqa: E402


@pytest.fixture(scope="module")
def program():
    b = get_backend("scara")
    cs = [kpo_carry(0, (0, 0), (1, 0), (0.15, 0.1), (0, 1), (0.15, 0.2)),
          kpo_carry(1, (0.3, 0.0), (-1, 0.2), (0.1, 0.15), (-1, 0), (-0.05, 0.15))]
    return b.program_from_carries(cs, b.load_robot(), {"recipe": "test"})


def _write(tmp_path: Path, program, fmt: str) -> Path:
    name = {"json": "p.json", "csv": "p.csv", "ros": "p.yaml"}[fmt]
    p = tmp_path / name
    p.write_text(render(program, fmt), encoding="utf-8")
    if fmt == "csv":
        (tmp_path / "p.csv.json").write_text(csv_sidecar(program, name), encoding="utf-8")
    return p


@pytest.mark.parametrize("fmt", ["json", "csv"])
def test_a_compiled_program_verifies(tmp_path, program, fmt, capsys):
    p = _write(tmp_path, program, fmt)
    assert main(["verify", str(p), "--json"]) == 0
    rep = json.loads(capsys.readouterr().out)
    assert rep["ok"] and rep["grasp_targets"] == 4 and rep["max_grasp_error"] < 1e-6
    assert rep["peaks"]["arm.j1"]["velocity"] <= 1.0


def test_tampering_is_caught(tmp_path, program, capsys):
    d = json.loads(render(program, "json"))
    pts = d["trajectories"][0]["points"]
    k = len(pts) // 2
    pts[k]["velocities"][0] = 10.0  # j1 far above 200 deg/s
    pts[k + 5]["positions"][2] += 0.01  # a 1 cm jump of z
    d["grasp_targets"][1]["point"][0] += 0.002  # 2 mm off
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d), encoding="utf-8")
    assert main(["verify", str(p)]) == 1
    err = capsys.readouterr().err
    assert "error[B030]: velocity: j1 velocity 10" in err
    assert "continuity" in err and "grasp" in err and "2.00 mm" in err


def test_a_robot_with_lower_limits_rejects_the_program(tmp_path, program, capsys):
    p = _write(tmp_path, program, "json")
    text = (Path(__file__).parents[1] / "backends/robots/scara.yaml").read_text()
    slow = tmp_path / "slow.yaml"
    slow.write_text(text.replace("velocity: 500,", "velocity: 100,"), encoding="utf-8")  # j3
    assert main(["verify", str(p), "--robot", str(slow)]) == 1
    assert "j3 velocity" in capsys.readouterr().err
    assert main(["verify", str(p), "--robot", str(Path(__file__).parents[1] / "backends/robots/scara.yaml")]) == 0


@pytest.mark.parametrize("content, expect", [
    ("{not json", "not valid JSON"),
    ('{"format": "other"}', "not a knotlang trajectory file"),
    ('{"format": "knotlang-trajectory", "backend": "scara", "trajectories": [{"x": 1}]}', "malformed"),
    ('{"format": "knotlang-trajectory", "backend": "nope", "trajectories": []}', "unknown backend"),
])
def test_bad_files_are_diagnosed_without_traceback(tmp_path, capsys, content, expect):
    p = tmp_path / "x.json"
    p.write_text(content, encoding="utf-8")
    assert main(["verify", str(p)]) == 1
    err = capsys.readouterr().err
    assert expect in err and "Traceback" not in err and "internal error" not in err


def test_ros_yaml_has_all_three_fields_per_point(tmp_path, program, capsys):
    import yaml

    docs = [d for d in yaml.safe_load_all(render(program, "ros")) if d]
    assert len(docs) == 1
    msg = docs[0]
    assert msg["joint_names"] == ["j1", "j2", "j3", "j4"]
    for pt in msg["points"][:50]:
        assert len(pt["positions"]) == len(pt["velocities"]) == len(pt["accelerations"]) == 4
        assert set(pt["time_from_start"]) == {"sec", "nanosec"}
    last = msg["points"][-1]["time_from_start"]
    assert last["sec"] + last["nanosec"] * 1e-9 == pytest.approx(program.duration, abs=1e-9)
    p = _write(tmp_path, program, "ros")
    assert main(["verify", str(p)]) == 1  # a ROS file carries no limits: said so, no traceback
    assert "carries no limits" in capsys.readouterr().err


def _jerk_violations(a1: float) -> int:
    """One joint whose last interval is 6 microseconds long: the numbers as a hand
    program's file had them (12 significant digits), at the jerk limit."""
    import numpy as np

    from knotlang.trajectory.types import JointLimits, JointTrajectory
    from knotlang.trajectory.verify import Report, check_trajectory

    t = np.array([0.0, 11.7202610945, 11.7222610945, 11.7222673521])
    a = np.array([[0.0], [-490.22121597], [a1], [0.0]])
    lim = JointLimits((-10.0, 10.0), 100.0, 1000.0, 244346.095279)
    tr = JointTrajectory("hand", ("j",), t, np.zeros((4, 1)), np.zeros((4, 1)), a, {"j": lim}, {"j": "rad"})
    rep = Report()
    check_trajectory(tr, rep)
    return rep.counts.get("jerk", 0)


def test_jerk_over_a_microsecond_interval_allows_for_the_written_digits():
    # |0 - a1| / 6.2576e-6 s is 244,346.94 from the written digits, 3.5e-6 over the limit,
    # while the unrounded program is within it: a file compile verified must verify
    assert _jerk_violations(-1.52902541165) == 0
    assert _jerk_violations(-1.52902541165 * 1.001) == 1  # a real excess is still caught
