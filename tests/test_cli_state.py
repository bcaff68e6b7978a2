"""`knotc state check|moves`: JSON shape, batches, stdin, exit codes, never a traceback."""

from __future__ import annotations

import contextlib
import io
import json
import os
import re
import subprocess
import sys

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from knotlang import State
from knotlang.cli import main
from knotlang.topology.moves import ARRANGING, CROSSING, UNCROSSING

OVERHAND = "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"
SLIPKNOT = "E_l - C1l- - C2u- - C3u+ - C4l+ - C5u+ - C3l+ - C2l- - C1u- - C4u+ - C5l+ - E_r"
NOT_A_ROPE = "E_l - C1u+ - C2u+ - C1l+ - C2l+ - E_r"
CHECK_KEYS = {"valid", "canonical", "crossings", "faces", "ends_same_face", "errors"}


def run(argv: list[str], stdin: str | None = None) -> tuple[int, str, str]:
    """``knotc`` in-process: (exit code, stdout, stderr); usage errors exit via SystemExit."""
    out, err = io.StringIO(), io.StringIO()
    old_stdin = sys.stdin
    sys.stdin = io.StringIO(stdin or "")  # a garbage word may be `-`
    try:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                code = main(argv)
            except SystemExit as exc:
                code = exc.code if isinstance(exc.code, int) else 2
    finally:
        sys.stdin = old_stdin
    return code, out.getvalue(), err.getvalue()


def json_lines(text: str) -> list[dict]:
    return [json.loads(line) for line in text.splitlines()]


# ---------------------------------------------------------------------------
# check
# ---------------------------------------------------------------------------

def test_check_valid_json():
    code, out, err = run(["state", "check", "--json", "E_l - C3u- - C1l- - C2u- - C3l- - C1u- - C2l- - E_r"])
    assert code == 0 and err == ""
    (obj,) = json_lines(out)
    assert obj == {"valid": True, "canonical": OVERHAND, "crossings": 3, "faces": 4,
                   "ends_same_face": True, "errors": []}


def test_check_reports_ends_in_different_faces():
    (obj,) = json_lines(run(["state", "check", "--json", "E_l - C1u+ - C2l+ - C1l+ - C2u+ - E_r"])[1])
    assert obj["valid"] and obj["ends_same_face"] is False and obj["faces"] == 3


@pytest.mark.parametrize("word, code, column", [
    ("E_l - C1u- - E_r", "S003", 7),
    (NOT_A_ROPE, "S007", 1),
    ("E_l - C1u- - X - C1l- - E_r", "S001", 14),
])
def test_check_invalid_json(word, code, column):
    rc, out, err = run(["state", "check", "--json", word])
    assert rc == 1 and "Traceback" not in err
    (obj,) = json_lines(out)
    assert set(obj) == CHECK_KEYS
    assert obj["valid"] is False
    assert obj["canonical"] is None and obj["faces"] is None
    assert obj["crossings"] == len({int(n) for n in re.findall(r"C(\d+)", word)})  # as written
    assert obj["ends_same_face"] is None
    assert obj["errors"][0]["code"] == code and obj["errors"][0]["column"] == column
    assert all(set(e) >= {"code", "message", "column"} for e in obj["errors"])


def test_check_text_mode():
    rc, out, err = run(["state", "check", "E_l - C2u- - C1l- - C2l- - C1u- - E_r"])
    assert rc == 0 and out.startswith("ok: E_l - C1u- - C2l- - C1l- - C2u- - E_r (2 crossings")
    rc, out, err = run(["state", "check", "E_l - C1u- - E_r"])
    assert rc == 1 and out == ""
    lines = err.splitlines()
    assert lines[0] == ("<args>:1:7: error[S003]: crossing C1 is visited once; every crossing has "
                        "two visits, one upper and one lower")
    assert lines[1] == "  E_l - C1u- - E_r" and lines[2] == "        ^^^^"


def test_several_words_one_line_each_in_order():
    words = [OVERHAND, "E_l - C1u- - E_r", "E_l - E_r", NOT_A_ROPE]
    rc, out, _ = run(["state", "check", "--json", *words])
    assert rc == 1
    objs = json_lines(out)
    assert [o["valid"] for o in objs] == [True, False, True, False]
    assert [o["canonical"] for o in objs] == [OVERHAND, None, "E_l - E_r", None]


def test_all_valid_words_exit_zero():
    assert run(["state", "check", OVERHAND, SLIPKNOT, "E_l - E_r"])[0] == 0


def test_words_from_stdin():
    stdin = f"{OVERHAND}\n\n# a comment\nE_l - C1u- - E_r\r\n  E_l - E_r\n"
    rc, out, _ = run(["state", "check", "--json", "-"], stdin)
    assert rc == 1
    assert [o["valid"] for o in json_lines(out)] == [True, False, True]
    rc, out, err = run(["state", "check", "-"], stdin)
    assert rc == 1
    assert err.startswith("<stdin>:4:7: error[S003]")  # located on its input line
    assert out.count("ok: ") == 2


def test_stdin_and_arguments_mix_in_order():
    rc, out, _ = run(["state", "check", "--json", "E_l - E_r", "-", OVERHAND], f"{SLIPKNOT}\n")
    assert rc == 0
    assert [o["crossings"] for o in json_lines(out)] == [0, 5, 3]


def test_empty_stdin_prints_nothing():
    assert run(["state", "check", "--json", "-"], "") == (0, "", "")


@pytest.mark.parametrize("argv", [
    [], ["state"], ["state", "check"], ["state", "moves"], ["state", "check", "--bogus", "E_l - E_r"],
    ["state", "frobnicate", "E_l - E_r"], ["nope"],
])
def test_usage_errors_exit_two(argv):
    rc, out, err = run(argv)
    assert rc == 2 and "usage:" in err and "Traceback" not in err


# ---------------------------------------------------------------------------
# moves
# ---------------------------------------------------------------------------

def _moves(word: str, *flags: str) -> dict:
    rc, out, err = run(["state", "moves", "--json", *flags, word])
    assert rc == 0 and err == ""
    (obj,) = json_lines(out)
    return obj


def test_moves_default_is_uncrossing_only():
    obj = _moves(SLIPKNOT)
    assert obj["state"] == SLIPKNOT
    assert sorted(m["op"] for m in obj["moves"]) == ["UO_II", "UO_IV", "UO_IV"]
    for m in obj["moves"]:
        assert {"op", "crossings", "segments", "result"} <= set(m)


@pytest.mark.parametrize("flags, ops", [
    ((), set(UNCROSSING)),
    (("--arrange",), set(UNCROSSING) | set(ARRANGING)),
    (("--crossing",), set(UNCROSSING) | set(CROSSING)),
    (("--arrange", "--crossing", "--no-uncrossing"), set(ARRANGING) | set(CROSSING)),
])
def test_moves_flags_select_operations_and_match_the_api(flags, ops):
    word = "E_l - C1u- - C2l- - C1l- - C2u- - E_r"
    obj = _moves(word, *flags)
    assert {m["op"] for m in obj["moves"]} <= ops
    api = State.parse(word).moves(uncrossing="--no-uncrossing" not in flags, arrange="--arrange" in flags,
                                  crossing="--crossing" in flags)
    assert obj["moves"] == [m.to_json() for m in api]
    for m in obj["moves"]:
        result = State.parse(m["result"])  # printed as semantics §1 prints states
        assert m["result"] == str(result) and result.realizable


def test_moves_with_arrange_finds_ao3():
    # strand a over b and c, which cross each other beside it: a can slide past (R3)
    word = "a: E_l - C1u+ - C2u+ - E_r; b: E_l - C1l+ - C3u+ - E_r; c: E_l - C2l+ - C3l+ - E_r"
    assert [m["op"] for m in _moves(word)["moves"]].count("AO_III") == 0
    (ao3,) = [m for m in _moves(word, "--arrange")["moves"] if m["op"] == "AO_III"]
    assert ao3["crossings"] == [1, 2, 3] and sorted(ao3["segments"]) == ["a.S1", "b.S1", "c.S1"]
    assert ao3["result"] == ("a: E_l - C1u+ - C2u+ - E_r; b: E_l - C3u+ - C2l+ - E_r; "
                             "c: E_l - C3l+ - C1l+ - E_r")


def test_moves_text_and_bad_word():
    rc, out, err = run(["state", "moves", OVERHAND])
    assert rc == 0 and out.splitlines()[0] == f"{OVERHAND}: 2 moves"
    assert out.splitlines()[1] == "  UO_IV C1 on S0 end E_l over -> E_l - C1l- - C2u- - C1u- - C2l- - E_r"
    rc, out, err = run(["state", "moves", "--json", "E_l - C1u- - E_r", OVERHAND])
    assert rc == 1
    bad, good = json_lines(out)
    assert bad["state"] is None and bad["moves"] == [] and bad["errors"][0]["code"] == "S003"
    assert good["state"] == OVERHAND and len(good["moves"]) == 2


# ---------------------------------------------------------------------------
# garbage never makes a traceback
# ---------------------------------------------------------------------------

def _garbage_text():
    raw = st.binary(max_size=30).map(lambda b: os.fsdecode(b))  # undecodable bytes, as argv gets them
    near = st.text(alphabet=st.sampled_from(list("EClru_^{}+-; 0123456789:objectx")), max_size=40)
    return st.one_of(st.text(max_size=30), raw, near)


@settings(max_examples=150, deadline=None)
@given(st.lists(_garbage_text(), min_size=1, max_size=3), st.sampled_from(["check", "moves"]),
       st.booleans(), st.booleans())
def test_garbage_words_are_diagnosed_not_crashed(words, command, as_json, via_stdin):
    argv = ["state", command] + (["--json"] if as_json else [])
    if via_stdin:
        rc, out, err = run(argv + ["-"], "\n".join(words) + "\n")
    else:
        rc, out, err = run(argv + words)
    assert rc in (0, 1, 2), err
    assert "Traceback" not in err and "internal error" not in err
    if as_json and rc != 2:
        for line in out.splitlines():
            json.loads(line)  # every line is one JSON object
        if not via_stdin:  # one object per word (a `-` word reads the empty stdin)
            assert len(out.splitlines()) == sum(w != "-" for w in words)


@pytest.mark.parametrize("argv, stdin", [
    ([b"state", b"check", b"E_l - \xff\xfe - E_r"], None),
    ([b"state", b"moves", b"--json", b"\xed\xa0\x80 C1u-"], None),
    ([b"state", b"check", b"--json", b"-"], b"E_l - E_r\n\xff\xfe\nE_l - C1u- - E_r\n"),
])
def test_undecodable_bytes_in_a_real_process(argv, stdin):
    env = dict(os.environ, PYTHONIOENCODING="", LC_ALL="C.UTF-8")
    proc = subprocess.run([sys.executable, "-m", "knotlang", *argv], input=stdin, capture_output=True,
                          env=env, timeout=60)
    assert proc.returncode == 1, proc.stderr
    assert b"Traceback" not in proc.stderr and b"internal error" not in proc.stderr
