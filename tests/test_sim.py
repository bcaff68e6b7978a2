"""The simulator (issue 9): config, seeded layouts, observation, and short MuJoCo runs.

The physics tests need MuJoCo (the ``sim`` extra) and skip without it; they replay
one or two steps of the shipped overhand IR so the file stays well under 30 s.
"""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang.sim.config import BAD_CONFIG, ConfigError, SimConfig, load
from knotlang.sim.layout import initial_layouts, min_gap, perturb, resample
from knotlang.topology import Component, State
from knotlang.topology.projection import project

ROOT = Path(__file__).resolve().parents[1]
OVERHAND = ROOT / "recipes" / "overhand.knot"

try:
    import mujoco  # noqa: F401

    HAVE_MUJOCO = True
except ImportError:  # the sim extra is optional
    HAVE_MUJOCO = False
needs_mujoco = pytest.mark.skipif(not HAVE_MUJOCO, reason="MuJoCo is not installed (pip install 'knotlang[sim]')")


@pytest.fixture(scope="module")
def overhand_ir():
    from knotlang.backends.compile import recipe_ir

    doc, _ = recipe_ir(OVERHAND)
    return doc


@pytest.fixture(scope="module")
def overhand_ir_file(overhand_ir, tmp_path_factory):
    from knotlang.ir.serialize import dumps

    p = tmp_path_factory.mktemp("ir") / "overhand.ir.json"
    p.write_text(dumps(overhand_ir, "json"))
    return p


def knotc(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "knotlang", *args], capture_output=True, text=True, cwd=ROOT)


# --------------------------------------------------------------------------
# config
# --------------------------------------------------------------------------

def test_shipped_defaults_are_a_6mm_rope():
    cfg = load()
    assert cfg == SimConfig()  # the YAML and the dataclass defaults agree
    assert cfg.rope.mass_per_length == pytest.approx(0.025)
    assert cfg.gripper.under == "lift"


def test_override_keeps_unnamed_keys(tmp_path):
    f = tmp_path / "soft.yaml"
    f.write_text("rope:\n  bend_stiffness: 2.0e-5\ngripper:\n  under: literal\n")
    cfg = load(f)
    assert cfg.rope.bend_stiffness == 2e-5 and cfg.gripper.under == "literal"
    assert cfg.rope.segment == SimConfig().rope.segment and cfg.contact == SimConfig().contact


@pytest.mark.parametrize("text, line, words", [
    ("rope:\n  stiffnes: 1\n", 2, "unknown key rope.stiffnes"),
    ("rope:\n  segment: -0.01\n", 2, "must be > 0"),
    ("gripper:\n  under: sideways\n", 2, "must be one of lift, literal"),
    ("contact:\n  solref: [0.01]\n", 2, "list of 2 numbers"),
    ("ropes: {}\n", 1, "unknown section"),
    ("rope: [1, 2\n", 2, "not valid YAML"),
])
def test_bad_config_is_located(tmp_path, text, line, words):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as e:
        load(f)
    d = e.value.diagnostics[0]
    assert d.code == BAD_CONFIG and d.line == line and words in d.message


# --------------------------------------------------------------------------
# seeded layouts
# --------------------------------------------------------------------------

def _straight(n: int = 81, length: float = 0.8) -> np.ndarray:
    pts = np.zeros((n, 3))
    pts[:, 0] = np.linspace(-length / 2, length / 2, n)
    pts[:, 2] = 0.003
    return pts


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 31 - 1), amp=st.floats(0.002, 0.03))
def test_perturbation_keeps_length_and_bound(seed, amp):
    base = _straight()
    out = perturb(base, np.random.default_rng(seed), amp, 0.25)
    seg = np.linalg.norm(np.diff(out, axis=0), axis=1)
    assert np.allclose(seg, 0.01, atol=1e-12)  # inextensible: every edge keeps its length
    assert np.allclose(out[0], base[0])  # integrated from E_l (a clamp stays put)
    disp = np.linalg.norm(out[:, :2] - base[:, :2], axis=1).max()
    assert disp <= amp * (1 + 1e-9)
    turn = np.abs(np.diff(np.unwrap(np.arctan2(np.diff(out[:, 1]), np.diff(out[:, 0])))))
    assert turn.max() < 0.2  # smooth: no kink sharper than 0.2 rad per centimetre


def test_seeded_layouts_are_deterministic_and_the_same_state(overhand_ir):
    cfg = load()
    a = initial_layouts(overhand_ir, cfg, 7)
    b = initial_layouts(overhand_ir, cfg, 7)
    c = initial_layouts(overhand_ir, cfg, 8)
    plain = initial_layouts(overhand_ir, cfg, None)
    assert np.array_equal(a[0].points, b[0].points)
    assert not np.array_equal(a[0].points, c[0].points)
    assert not np.array_equal(a[0].points, plain[0].points)
    for lay in (a, c, plain):
        assert project([lay[0].points]) == State.parse(overhand_ir.steps[0].state_before)
        assert min_gap(lay[0].points, 0.018) >= 0.006


def test_resample_follows_the_kdata(overhand_ir):
    k = overhand_ir.steps[1].kdata_before.components[0]
    pts = resample(k.points, k.s, k.length, 0.01)
    assert len(pts) == 81
    # the resampled loop has the K-data's state: the polyline is the same rope
    assert project([pts]) == State.parse(overhand_ir.steps[1].state_before)


# --------------------------------------------------------------------------
# observation: the K-data of every compiled step reads as its planned state
# --------------------------------------------------------------------------

def test_observe_reads_every_planned_state_from_kdata(overhand_ir):
    from knotlang.sim.observe import matches, observe, planned_state

    comps = [Component("r")]
    for step in overhand_ir.steps:
        k = step.kdata_after.components[0]
        pts = resample(k.points, k.s, k.length, 0.01)
        seen = observe([pts], comps, 0.006)
        assert matches(planned_state(step.state_after, comps), seen), step.index
        # and not the state before, when the step changed it
        if step.state_before != step.state_after:
            assert not matches(planned_state(step.state_before, comps), seen)


def test_observe_reports_ropes_that_meet():
    from knotlang.sim.observe import observe

    pts = np.array([[0, 0, 0.003], [0.1, 0, 0.003], [0.1, 0.1, 0.003], [0.05, -0.05, 0.003]], float)
    seen = observe([pts], [Component("r")], 0.006)
    assert seen.state is None and "meet" in seen.error


# --------------------------------------------------------------------------
# frames without GL
# --------------------------------------------------------------------------

def test_png_bytes_round_trip():
    import zlib

    from knotlang.sim.frames import png_bytes

    img = (np.arange(4 * 5 * 3) % 256).astype(np.uint8).reshape(4, 5, 3)
    data = png_bytes(img)
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    idat = data.index(b"IDAT")
    n = int.from_bytes(data[idat - 4:idat], "big")
    raw = zlib.decompress(data[idat + 4:idat + 4 + n])
    rows = [raw[r * 16 + 1:(r + 1) * 16] for r in range(4)]
    assert b"".join(rows) == img.tobytes()


# --------------------------------------------------------------------------
# MuJoCo runs (short)
# --------------------------------------------------------------------------

@needs_mujoco
def test_scene_builds_the_recipe(overhand_ir):
    from knotlang.sim.model import build

    cfg = load()
    lay = initial_layouts(overhand_ir, cfg, None)
    scene = build(overhand_ir, lay, cfg)
    m = scene.model
    assert scene.ropes == ["r"]
    # E_l is clamped: its two vertices are pinned to the world, the rest are bodies
    assert scene.vertex_body["r"][:2] == [-1, -1] and min(scene.vertex_body["r"][2:]) > 0
    assert m.flex_radius[scene.flex["r"]] == pytest.approx(0.003)
    total = sum(m.body_mass[b] for b in scene.vertex_body["r"] if b >= 0)
    assert total == pytest.approx(0.025 * 0.8 * 79 / 81, rel=0.02)


@needs_mujoco
def test_rope_lies_still_and_keeps_its_state(overhand_ir):
    """A rope left on the table stays where it is (no drift, no stretch)."""
    from knotlang.sim.run import _setup

    cfg = load()
    layouts, sim = _setup(overhand_ir, cfg, 3, None, None, 0.1)
    before = sim.rope_points("r")
    sim.wait(0.5)
    after = sim.rope_points("r")
    assert np.linalg.norm(after[:, :2] - before[:, :2], axis=1).max() < 0.002
    seg = np.linalg.norm(np.diff(after, axis=0), axis=1)
    assert np.allclose(seg, 0.01, rtol=0.02)


@needs_mujoco
def test_first_overhand_step_ties_its_loop(overhand_ir):
    """The swing loop with the crossed strand lifted makes the planned kink; flown literally
    (carried part over the strand it should pass under) it cannot."""
    from knotlang.sim.run import simulate

    cfg = load()
    res = simulate(overhand_ir, cfg, max_steps=1)
    s = res.steps[0]
    assert s.match and s.observed == overhand_ir.steps[0].state_after
    lit = simulate(overhand_ir, replace(cfg, gripper=replace(cfg.gripper, under="literal")), max_steps=1)
    assert not lit.steps[0].match


@needs_mujoco
def test_cli_json_and_determinism(overhand_ir_file):
    a = knotc("simulate", str(overhand_ir_file), "--steps", "1", "--seed", "5", "--json")
    b = knotc("simulate", str(overhand_ir_file), "--steps", "1", "--seed", "5", "--json")
    assert a.returncode in (0, 1), a.stderr
    ja, jb = json.loads(a.stdout), json.loads(b.stdout)
    for j in (ja, jb):
        j.pop("wall_time")
    assert ja == jb
    assert set(ja) >= {"success", "steps", "seed", "backend"} and ja["seed"] == 5
    s = ja["steps"][0]
    assert set(s) >= {"planned", "observed", "match"} and isinstance(ja["success"], bool)
    assert (a.returncode == 0) == ja["success"]


@needs_mujoco
def test_step_limit_stops_with_a_clear_message(overhand_ir_file, tmp_path):
    f = tmp_path / "short.yaml"
    f.write_text("simulation:\n  max_steps: 300\n")
    r = knotc("simulate", str(overhand_ir_file), "--sim-config", str(f))
    assert r.returncode == 1
    assert "error[M020]: step limit reached (300 physics steps" in r.stderr
    assert "Traceback" not in r.stderr


@needs_mujoco
def test_frames_are_written(overhand_ir_file, tmp_path):
    d = tmp_path / "frames"
    r = knotc("simulate", str(overhand_ir_file), "--steps", "1", "--frames", str(d), "--frame-period", "1",
              "--json")
    j = json.loads(r.stdout)
    files = sorted(d.glob("frame_*.png"))
    assert j["frames"]["count"] == len(files) >= 5
    assert files[0].read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_cli_usage_and_rejections(tmp_path, overhand_ir_file):
    r = knotc("simulate", str(overhand_ir_file), "--timeout", "0")
    assert r.returncode == 2 and "--timeout: expected a number > 0" in r.stderr
    r = knotc("simulate", str(overhand_ir_file), "--video", "out.mp4")
    assert r.returncode == 2 and "--frames" in r.stderr
    bad = tmp_path / "bad.yaml"
    bad.write_text("rope:\n  friction: lots\n")
    r = knotc("simulate", str(overhand_ir_file), "--sim-config", str(bad))
    assert r.returncode == 1 and f"{bad}:2:3: error[M001]: rope.friction must be a number" in r.stderr
    r = knotc("simulate", str(overhand_ir_file), "--sim-config", str(tmp_path / "missing.yaml"))
    assert r.returncode == 2 and "cannot read the sim config" in r.stderr  # unreadable: a usage error
    broken = tmp_path / "broken.knot"
    broken.write_text("knot k {\n  rope r length 0.8 m\n  steps { loop q }\n}\n")
    r = knotc("simulate", str(broken))
    assert r.returncode == 1 and "broken.knot:" in r.stderr and "Traceback" not in r.stderr


@needs_mujoco
def test_backend_that_refuses_is_reported_at_the_step():
    # the figure-eight's second step passes the end under the standing part, far from its tip:
    # a gripper above the table cannot, so the IR for the SCARA is refused at that step
    eight = OVERHAND.with_name("figure-eight.knot")
    r = knotc("simulate", str(eight), "--backend", "scara")
    assert r.returncode == 1
    assert "figure-eight.knot:17:5: error[I100]" in r.stderr and "above the table" in r.stderr
    assert "Traceback" not in r.stderr
    r = knotc("simulate", str(OVERHAND), "--backend", "no-such-robot")
    assert r.returncode == 2 and "B002" in r.stderr
