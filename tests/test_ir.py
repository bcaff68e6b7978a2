"""The IR document: round trip, determinism, schema, and the validator's rejections."""

from __future__ import annotations

import copy
import json
import os
import subprocess
import sys
from functools import lru_cache
from pathlib import Path

import pytest

from knotlang.ir.schema import Document, from_data, to_data
from knotlang.ir.serialize import dumps, loads
from knotlang.ir.validate import check_data, schema, schema_errors, validate, validate_text
from knotlang.recipe import check_text

ROOT = Path(__file__).resolve().parents[1]
OVERHAND = ROOT / "recipes" / "overhand.knot"


@lru_cache(maxsize=None)
def compiled(path: Path = OVERHAND) -> Document:
    from knotlang.ir.lower import lower

    text = path.read_text(encoding="utf-8")
    rep = check_text(text, str(path.relative_to(ROOT)))
    assert rep.ok, [d.message for d in rep.diagnostics]
    return lower(rep.recipes[0], str(path.relative_to(ROOT)), text)


def data() -> dict:
    return copy.deepcopy(to_data(compiled()))


# --------------------------------------------------------------------------
# round trip and determinism
# --------------------------------------------------------------------------

@pytest.mark.parametrize("fmt", ["yaml", "json"])
def test_round_trip_is_exact(fmt):
    doc = compiled()
    text = dumps(doc, fmt)
    back = from_data(loads(text))
    assert back == doc
    assert dumps(back, fmt) == text


def test_yaml_and_json_carry_the_same_data():
    doc = compiled()
    assert loads(dumps(doc, "yaml")) == loads(dumps(doc, "json")) == json.loads(json.dumps(to_data(doc)))


def test_document_has_version_and_steps_and_sorted_keys():
    d = loads(dumps(compiled(), "json"))
    assert d["format"] == "knotlang-ir" and d["version"] == 1
    assert [s["index"] for s in d["steps"]] == list(range(1, len(d["steps"]) + 1))
    text = dumps(compiled(), "yaml")
    top = [line.split(":")[0] for line in text.splitlines() if line and not line[0].isspace() and line[0] != "-"]
    assert top == sorted(top)


def test_byte_identical_across_hash_seeds(tmp_path):
    outs = []
    for seed in ("0", "12345"):
        out = tmp_path / f"o{seed}.yaml"
        env = dict(os.environ, PYTHONHASHSEED=seed)
        r = subprocess.run([sys.executable, "-m", "knotlang", "compile", "recipes/overhand.knot", "-o", str(out)],
                           env=env, capture_output=True, text=True, cwd=ROOT)
        assert r.returncode == 0, r.stderr
        outs.append(out.read_bytes())
    assert outs[0] == outs[1]
    assert outs[0] == dumps(compiled(), "yaml").encode()


# --------------------------------------------------------------------------
# the schema file
# --------------------------------------------------------------------------

def test_schema_is_shipped_json_schema():
    sch = schema()
    assert sch["$schema"].startswith("https://json-schema.org/draft/2020-12")
    assert {"version", "steps"} <= set(sch["required"])


def test_compiled_document_meets_the_schema():
    assert list(schema_errors(data(), schema())) == []


def test_standard_json_schema_validator_agrees_when_installed():
    jsonschema = pytest.importorskip("jsonschema")
    jsonschema.Draft202012Validator.check_schema(schema())
    jsonschema.validate(data(), schema())


def test_compiled_document_is_valid_deeply():
    assert validate(data(), deep=True) == []


# --------------------------------------------------------------------------
# rejections, with their location in the text
# --------------------------------------------------------------------------

def _first_grasp(d: dict) -> dict:
    return d["steps"][1]["action"]["grasps"][0]


def _errors(d: dict) -> list[tuple[str, str]]:
    text = dumps(d, "yaml")
    _, diags = validate_text(text)
    return [(x.code, x.message) for x in diags], text, diags


def test_unknown_segment_is_rejected_at_its_line():
    d = data()
    _first_grasp(d)["segment"] = "S9"
    errs, text, diags = _errors(d)
    assert [c for c, _ in errs] == ["I020"]
    line = text.splitlines()[diags[0].line - 1]
    assert "S9" in line and diags[0].column == line.index("S9") + 1


@pytest.mark.parametrize("value", [-0.25, 1.5])
def test_fraction_outside_unit_interval_is_rejected(value):
    d = data()
    _first_grasp(d)["fraction"] = value
    errs, _, _ = _errors(d)
    assert ("I021", f"steps[1].action.grasps[0].fraction: {value} is outside [0, 1]") in errs


def test_fraction_that_disagrees_with_the_arc_length_is_rejected():
    d = data()
    g = _first_grasp(d)
    g["fraction"] = round(min(1.0, g["fraction"] + 0.3), 6) if g["fraction"] < 0.6 else round(g["fraction"] - 0.3, 6)
    errs, _, _ = _errors(d)
    assert [c for c, _ in errs] == ["I021"]


def test_path_leaving_the_workspace_is_rejected():
    d = data()
    d["table"]["x"] = [-0.05, 0.05]
    errs, _, _ = _errors(d)
    assert errs and {c for c, _ in errs} <= {"I030"}


def test_path_dipping_below_the_table_is_rejected():
    d = data()
    w = d["steps"][0]["path"]["waypoints"][3]
    w[2] = -0.01
    errs, _, _ = _errors(d)
    assert ("I031", "steps[0].path.waypoints[3]: the path dips below the table (z = -0.01 < 0.0)") in errs


def test_states_that_do_not_follow_each_other_are_rejected():
    d = data()
    d["steps"][1]["state_before"] = d["steps"][0]["state_before"]
    codes = [c for c, _ in _errors(d)[0]]
    assert "I011" in codes


def test_kdata_that_do_not_have_their_state_are_rejected():
    d = data()
    d["steps"][2]["state_after"] = d["steps"][2]["state_before"]
    d["final"]["state"] = d["steps"][2]["state_before"]
    codes = {c for c, _ in _errors(d)[0]}
    assert {"I012", "I040"} <= codes  # no such move; the rope does not lie like that


def test_moved_kdata_point_breaks_the_chain():
    d = data()
    d["steps"][1]["kdata_before"]["components"][0]["points"][5][0] += 0.001
    codes = {c for c, _ in _errors(d)[0]}
    assert "I042" in codes


def test_schema_breaks_are_located():
    d = data()
    d["steps"][0]["path"]["height"] = "high"
    del d["steps"][0]["move"]["op"]
    d["steps"][0]["extra"] = 1
    errs, text, diags = _errors(d)
    msgs = {m for _, m in errs}
    assert "steps[0].path.height: expected number, got string" in msgs
    assert "steps[0].move: missing key `op`" in msgs
    assert "steps[0].extra: unknown key `extra`" in msgs
    assert all(x.line > 1 for x in diags)


def test_other_versions_are_refused():
    d = data()
    d["version"] = 2
    assert [(p, c) for p, _, c in check_data(d)] == [(("version",), "I003")]


def test_not_yaml_is_a_located_read_error():
    _, diags = validate_text("steps: [1, 2\nversion: 1\n")
    assert diags[0].code == "I001" and diags[0].line == 2


def test_a_direction_just_below_a_full_turn_is_written_as_zero():
    # a bearing a hair under 360 deg rounds to 0, inside the schema's [0, 360)
    from knotlang.ir.schema import bearing

    assert bearing(-1e-9) == 0.0 and bearing(359.9999999) == 0.0 and bearing(360.0) == 0.0
    assert bearing(-90.0) == 270.0 and bearing(450.0) == 90.0
    assert all(0.0 <= bearing(x) < 360.0 for x in (-1e-12, 1e-12, 359.99999, 719.999999, -359.9999999))
