"""`knotc state draw`: SVG file, JSON coordinates, stdout, located diagnostics,
usage errors, never a traceback, no file written on a bad word."""

from __future__ import annotations

import contextlib
import io
import json
import sys
import xml.etree.ElementTree as ET

import pytest

from knotlang import State
from knotlang.cli import main
from knotlang.draw import layout

OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
ROD_WRAP = "r: E_l - C1u+ - C2l+ - E_r; object rod: E_l - C1l+ - C2u+ - E_r"
NOT_A_ROPE = "E_l - C1u+ - C2u+ - C1l+ - C2l+ - E_r"
BAD_TOKEN = "E_l - C1u- - Cx - E_r"


def run(argv: list[str], stdin: str | None = None) -> tuple[int, str, str]:
    out, err = io.StringIO(), io.StringIO()
    old = sys.stdin
    if stdin is not None:
        sys.stdin = io.StringIO(stdin)
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        sys.stdin = old
    return code, out.getvalue(), err.getvalue()


def test_svg_file(tmp_path):
    target = tmp_path / "x.svg"
    code, out, err = run(["state", "draw", OVERHAND, "-o", str(target)])
    assert (code, out, err) == (0, "", "")
    root = ET.fromstring(target.read_text())
    labels = {t.text for t in root.iter("{http://www.w3.org/2000/svg}text")}
    assert {"C1", "C2", "C3", "S0", "S6", "E_l", "E_r"} <= labels
    assert [p.name for p in tmp_path.iterdir()] == ["x.svg"]  # no temp file left behind


def test_json_coordinates_are_the_layout():
    code, out, _ = run(["state", "draw", ROD_WRAP, "--json"])
    assert code == 0
    data = json.loads(out)
    assert data == json.loads(json.dumps(layout(State.parse(ROD_WRAP)).to_json()))
    assert [c["kind"] for c in data["components"]] == ["rope", "object"]


def test_json_and_file(tmp_path):
    target = tmp_path / "k.svg"
    code, out, _ = run(["state", "draw", OVERHAND, "--json", "-o", str(target)])
    assert code == 0 and json.loads(out)["svg"] == str(target) and target.exists()


def test_svg_to_stdout():
    code, out, _ = run(["state", "draw", OVERHAND, "-o", "-"])
    assert code == 0 and out.startswith("<svg") and out.rstrip().endswith("</svg>")
    ET.fromstring(out)


def test_word_from_stdin():
    code, out, _ = run(["state", "draw", "-", "--json"], stdin="# a kink\nE_l - C1u+ - C1l+ - E_r\n")
    assert code == 0 and json.loads(out)["state"] == "E_l - C1u+ - C1l+ - E_r"


def test_length_in_metres():
    code, out, _ = run(["state", "draw", OVERHAND, "--json", "--length", "0.8"])
    assert code == 0
    assert json.loads(out)["components"][0]["length"] == pytest.approx(0.8, abs=1e-3)


@pytest.mark.parametrize("word", [NOT_A_ROPE, BAD_TOKEN, "E_l - C1u+ - E_r"])
def test_bad_word_same_diagnostics_as_check_and_no_file(word, tmp_path):
    target = tmp_path / "x.svg"
    code, out, err = run(["state", "draw", word, "-o", str(target)])
    check_code, _, check_err = run(["state", "check", word])
    assert code == check_code == 1
    assert out == "" and err == check_err and "error[S00" in err
    assert not target.exists() and list(tmp_path.iterdir()) == []


def test_bad_word_json():
    code, out, err = run(["state", "draw", NOT_A_ROPE, "--json"])
    assert code == 1 and err == ""
    data = json.loads(out)
    assert data["state"] is None and data["errors"][0]["code"] == "S007"


@pytest.mark.parametrize("argv", [
    ["state", "draw", OVERHAND],  # nothing to do
    ["state", "draw", OVERHAND, "--json", "-o", "-"],  # both on stdout
    ["state", "draw", OVERHAND, "--json", "--length", "-1"],
    ["state", "draw", OVERHAND, "--json", "--length", "abc"],
    ["state", "draw", "--json"],  # no word
])
def test_usage_errors_exit_2(argv):
    code, out, err = run(argv)
    assert code == 2 and out == "" and "usage:" in err and "Traceback" not in err


def test_unwritable_output(tmp_path):
    code, out, err = run(["state", "draw", OVERHAND, "-o", str(tmp_path / "no" / "x.svg")])
    assert code == 2 and out == "" and "cannot write" in err and "Traceback" not in err
