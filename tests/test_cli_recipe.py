"""`knotc check`, `knotc lint`, `knotc fmt`: exit codes, JSON, several files, stdin, atomic
writes, and output that does not depend on PYTHONHASHSEED."""

from __future__ import annotations

import contextlib
import io
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from knotlang.cli import main

ROOT = Path(__file__).resolve().parents[1]
FIXTURES = Path(__file__).resolve().parent / "fixtures" / "diagnostics"
RECIPES = sorted((ROOT / "recipes").glob("*.knot"))
OVERHAND = ROOT / "recipes" / "overhand.knot"
ILLEGAL = FIXTURES / "K020_bad.knot"  # K020 at 5:5
WARNS = FIXTURES / "K107_bad.knot"  # one warning (K107 at 1:1), no error
SYNTAX = FIXTURES / "K001_bad.knot"  # K001 at 3:10
UNFORMATTED = "knot k {\nsteps{\n\tloop r  sign -   first over   # a kink\n}}\n"
FORMATTED = "knot k {\n  steps {\n    loop r sign - first over  # a kink\n  }\n}\n"


def run(argv: list[str], stdin: bytes | None = None, monkeypatch=None) -> tuple[int, str, str]:
    """knotc in this process: (exit code, stdout, stderr)."""
    out, err = io.StringIO(), io.StringIO()
    if stdin is not None:
        monkeypatch.setattr(sys, "stdin", io.TextIOWrapper(io.BytesIO(stdin), encoding="utf-8"))
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            rc = main(argv)
        except SystemExit as e:  # argparse
            rc = e.code
    return rc, out.getvalue(), err.getvalue()


def knotc(*args: str, env: dict | None = None, stdin: bytes | None = None) -> subprocess.CompletedProcess:
    """knotc as a user runs it: a fresh interpreter."""
    return subprocess.run([sys.executable, "-m", "knotlang", *args], input=stdin, capture_output=True,
                          env={**os.environ, **(env or {})}, cwd=ROOT, timeout=120)


# -- exit codes ------------------------------------------------------------------------

def test_exit_codes_of_a_real_process(tmp_path):
    assert knotc("check", str(OVERHAND)).returncode == 0
    assert knotc("check", str(ILLEGAL)).returncode == 1
    assert knotc("check", str(tmp_path / "missing.knot")).returncode == 2
    assert knotc("check").returncode == 2
    p = knotc("lint", "--deny", "warnings", str(WARNS))
    assert p.returncode == 1 and b"Traceback" not in p.stderr


@pytest.mark.parametrize("argv", [["check"], ["lint"], ["fmt"], ["check", "--format", "xml", "x.knot"],
                                  ["check", "--deny", "warnings", "x.knot"], ["lint", "--deny", "errors", "x.knot"],
                                  ["fmt", "--frobnicate", "x.knot"]])
def test_usage_errors_exit_2(argv):
    rc, out, err = run(argv)
    assert rc == 2 and "usage:" in err and out == ""


def test_ok_file_exits_0_and_says_ok():
    rc, out, err = run(["check", str(OVERHAND)])
    assert (rc, out, err) == (0, f"{OVERHAND}: ok (1 recipe)\n", "")


def test_rejected_file_exits_1_with_rendered_diagnostics():
    rc, out, err = run(["check", str(ILLEGAL)])
    assert rc == 1 and out == ""
    lines = err.splitlines()
    assert lines[0].startswith(f"{ILLEGAL}:5:5: error[K020]: the end `r.E_r` cannot be laid over")
    assert lines[1] == "      move r.E_r over A.over -> A sign + as B"
    assert lines[2] == "      " + "^" * len("move r.E_r over A.over -> A sign + as B")
    assert lines[3] == "  hint: the rope is now `E_l - C1u- - C1l- - E_r`"
    assert lines[-1] == "1 file: 1 error, 0 warnings"


def test_unreadable_file_exits_2_and_the_others_are_still_checked(tmp_path):
    rc, out, err = run(["check", str(tmp_path / "missing.knot"), str(OVERHAND)])
    assert rc == 2
    assert f"cannot read {tmp_path / 'missing.knot'}" in err and f"{OVERHAND}: ok" in out
    rc, _, err = run(["check", str(tmp_path)])  # a directory is not a file
    assert rc == 2 and "cannot read" in err


def test_check_ignores_warnings_and_lint_reports_them():
    assert run(["check", str(WARNS)]) == (0, f"{WARNS}: ok (1 recipe)\n", "")
    rc, out, err = run(["lint", str(WARNS)])
    assert rc == 0 and out == f"{WARNS}: ok (1 recipe, 1 warning)\n"
    assert err.startswith(f"{WARNS}:1:1: warning[K107]: ")
    rc, out, _ = run(["lint", "--deny", "warnings", str(WARNS)])
    assert rc == 1 and out == f"{WARNS}: fails (warnings denied) (1 recipe, 1 warning)\n"
    assert run(["lint", "--deny", "warnings", str(OVERHAND)])[0] == 0


# -- several files, stdin, JSON ---------------------------------------------------------

def test_several_files_in_one_run():
    rc, out, err = run(["check", *map(str, RECIPES), str(ILLEGAL), str(SYNTAX)])
    assert rc == 1
    assert out.splitlines() == [f"{p}: ok (1 recipe)" for p in RECIPES]
    assert f"{ILLEGAL}:5:5: error[K020]" in err and f"{SYNTAX}:3:10: error[K001]" in err
    assert err.splitlines()[-1] == f"{len(RECIPES) + 2} files: 2 errors, 0 warnings"


def test_stdin_is_read_for_dash(monkeypatch):
    rc, out, err = run(["check", "-"], stdin=ILLEGAL.read_bytes(), monkeypatch=monkeypatch)
    assert rc == 1 and err.startswith("<stdin>:5:5: error[K020]")
    rc, out, _ = run(["check", "-"], stdin=OVERHAND.read_bytes(), monkeypatch=monkeypatch)
    assert (rc, out) == (0, "<stdin>: ok (1 recipe)\n")
    rc, _, err = run(["check", "-"], stdin=b"knot k {\xff}", monkeypatch=monkeypatch)
    assert rc == 1 and err.startswith("<stdin>:1:9: error[K000]")


def test_json_report_structure():
    rc, out, err = run(["lint", "--format", "json", str(OVERHAND), str(ILLEGAL), str(WARNS)])
    assert rc == 1 and err == ""
    doc = json.loads(out)
    assert set(doc) == {"files", "errors", "warnings", "unreadable"}
    assert (doc["errors"], doc["warnings"], doc["unreadable"]) == (1, 1, 0)
    assert [f["path"] for f in doc["files"]] == [str(OVERHAND), str(ILLEGAL), str(WARNS)]
    ok, bad, warn = doc["files"]
    assert set(ok) == {"path", "ok", "recipes", "diagnostics"}
    assert ok["ok"] and ok["diagnostics"] == []
    assert ok["recipes"] == [{"name": "overhand", "ok": True, "steps": 3, "planned": False,
                              "final": "E_l - C1u- - C2l- - C3u- - C1l- - C2u- - C3l- - E_r"}]
    assert not bad["ok"] and bad["recipes"][0]["final"] is None
    (d,) = bad["diagnostics"]
    assert {k: d[k] for k in ("code", "severity", "line", "column")} == \
        {"code": "K020", "severity": "error", "line": 5, "column": 5}
    assert d["hint"] == "the rope is now `E_l - C1u- - C1l- - E_r`" and d["message"]
    assert warn["ok"] and [(x["code"], x["severity"]) for x in warn["diagnostics"]] == [("K107", "warning")]
    assert "hint" in warn["diagnostics"][0]


def test_json_flag_is_the_same_as_format_json():
    assert run(["check", "--json", str(ILLEGAL)]) == run(["check", "--format", "json", str(ILLEGAL)])


def test_json_of_a_syntax_error_has_no_recipes(monkeypatch):
    rc, out, _ = run(["check", "--json", "-"], stdin=SYNTAX.read_bytes(), monkeypatch=monkeypatch)
    doc = json.loads(out)
    assert rc == 1 and doc["files"][0]["recipes"] == [] and doc["files"][0]["path"] == "<stdin>"
    assert [(d["code"], d["line"], d["column"]) for d in doc["files"][0]["diagnostics"]] == [("K001", 3, 10)]


# -- fmt -------------------------------------------------------------------------------

def test_fmt_rewrites_in_place(tmp_path):
    p = tmp_path / "k.knot"
    p.write_text(UNFORMATTED, encoding="utf-8")
    rc, out, err = run(["fmt", str(p)])
    assert rc == 0 and p.read_text(encoding="utf-8") == FORMATTED and f"{p}: formatted" in err
    assert sorted(os.listdir(tmp_path)) == ["k.knot"]
    before = os.stat(p)
    assert run(["fmt", str(p)])[:2] == (0, "")
    after = os.stat(p)
    assert (after.st_ino, after.st_mtime_ns) == (before.st_ino, before.st_mtime_ns)  # not rewritten


def test_fmt_check_exits_1_and_changes_nothing(tmp_path):
    p = tmp_path / "k.knot"
    p.write_text(UNFORMATTED, encoding="utf-8")
    before = os.stat(p)
    rc, out, err = run(["fmt", "--check", str(p)])
    assert rc == 1 and f"{p}: would reformat" in err
    assert p.read_text(encoding="utf-8") == UNFORMATTED and os.stat(p).st_mtime_ns == before.st_mtime_ns
    rc, _, err = run(["fmt", "--check", "--diff", str(p)])
    assert rc == 1 and f"--- {p}\n" in err and "+  steps {\n" in err and "-steps{\n" in err
    p.write_text(FORMATTED, encoding="utf-8")
    assert run(["fmt", "--check", str(p)]) == (0, "", "")


@pytest.mark.parametrize("bad", [SYNTAX, FIXTURES / "K000_bad.knot", FIXTURES / "K003_bad.knot"],
                         ids=lambda p: p.name)
def test_fmt_leaves_a_rejected_file_untouched(tmp_path, bad):
    p = tmp_path / "bad.knot"
    data = bad.read_bytes() + b"\n\n\n   "  # also unformatted
    p.write_bytes(data)
    rc, out, err = run(["fmt", str(p)])
    assert rc == 1 and "error[K00" in err
    assert p.read_bytes() == data and sorted(os.listdir(tmp_path)) == ["bad.knot"]


def test_fmt_several_files_formats_the_good_ones(tmp_path):
    good, bad = tmp_path / "a.knot", tmp_path / "b.knot"
    good.write_text(UNFORMATTED, encoding="utf-8")
    bad.write_bytes(SYNTAX.read_bytes())
    rc, _, err = run(["fmt", str(bad), str(good)])
    assert rc == 1
    assert good.read_text(encoding="utf-8") == FORMATTED and bad.read_bytes() == SYNTAX.read_bytes()


def test_fmt_stdin_to_stdout(monkeypatch):
    rc, out, err = run(["fmt", "-"], stdin=UNFORMATTED.encode(), monkeypatch=monkeypatch)
    assert (rc, out) == (0, FORMATTED)
    rc, out, err = run(["fmt", "-"], stdin=SYNTAX.read_bytes(), monkeypatch=monkeypatch)
    assert rc == 1 and out == "" and err.startswith("<stdin>:3:10: error[K001]")


class _DiskFull:
    """A file object that writes half of what it is given, then fails (the disk is full)."""

    def __init__(self, f):
        self.f = f

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.f.close()
        return False

    def write(self, data):
        self.f.write(data[: len(data) // 2])
        self.f.flush()
        raise OSError(28, "No space left on device")


def test_fmt_write_is_atomic_when_the_disk_fills_up(tmp_path, monkeypatch):
    p = tmp_path / "k.knot"
    p.write_text(UNFORMATTED, encoding="utf-8")
    real_fdopen = os.fdopen
    monkeypatch.setattr(os, "fdopen", lambda *a, **k: _DiskFull(real_fdopen(*a, **k)))
    rc, _, err = run(["fmt", str(p)])
    assert rc != 0 and "Traceback" not in err
    assert p.read_text(encoding="utf-8") == UNFORMATTED  # whole old file, not half a new one
    assert sorted(os.listdir(tmp_path)) == ["k.knot"]  # the temporary file is gone


def test_fmt_write_is_atomic_when_the_rename_fails(tmp_path, monkeypatch):
    p = tmp_path / "k.knot"
    p.write_text(UNFORMATTED, encoding="utf-8")

    def refuse(*a, **k):
        raise PermissionError(13, "Permission denied")

    monkeypatch.setattr(os, "replace", refuse)
    rc, _, err = run(["fmt", str(p)])
    assert rc != 0 and p.read_text(encoding="utf-8") == UNFORMATTED
    assert sorted(os.listdir(tmp_path)) == ["k.knot"]


def test_fmt_unwritable_file_is_a_plain_error(tmp_path, monkeypatch):
    p = tmp_path / "k.knot"
    p.write_text(UNFORMATTED, encoding="utf-8")
    monkeypatch.setattr(os, "replace", lambda *a, **k: (_ for _ in ()).throw(PermissionError(13, "Permission denied")))
    rc, _, err = run(["fmt", str(p)])
    assert rc == 2 and "internal error" not in err and str(p) in err


def test_fmt_check_on_stdin_checks(monkeypatch):
    rc, out, err = run(["fmt", "--check", "-"], stdin=UNFORMATTED.encode(), monkeypatch=monkeypatch)
    assert rc == 1 and out == ""


# -- determinism ------------------------------------------------------------------------

def test_output_does_not_depend_on_the_hash_seed():
    files = [str(p.relative_to(ROOT)) for p in RECIPES + sorted(FIXTURES.glob("*.knot"))]
    for argv in (["check", "--json", *files], ["lint", "--json", *files], ["lint", *files]):
        a = knotc(*argv, env={"PYTHONHASHSEED": "0"})
        b = knotc(*argv, env={"PYTHONHASHSEED": "4242"})
        assert a.returncode == b.returncode == 1
        assert a.stdout == b.stdout and a.stderr == b.stderr
        assert b"Traceback" not in a.stderr
        if "--json" in argv:
            doc = json.loads(a.stdout)
            assert [f["path"] for f in doc["files"]] == files
            assert doc["errors"] >= 30 and all(f["diagnostics"] or f["ok"] for f in doc["files"])


def test_output_to_a_device_or_through_a_link_keeps_them(tmp_path):
    """`-o /dev/null` must not replace the device with a file (knotc may run as root: it did),
    and `-o link` replaces the file the link points to, not the link. A FIFO stands in for
    the device here, so a regression cannot break the test machine's /dev/null."""
    import os
    import stat

    from knotlang.cli.common import write_atomic

    real = tmp_path / "real.txt"
    real.write_text("old")
    link = tmp_path / "link.txt"
    link.symlink_to(real)
    write_atomic(link, "new")
    assert link.is_symlink() and real.read_text() == "new"
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    import threading

    got = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()), daemon=True)
    reader.start()
    write_atomic(fifo, "through")
    reader.join(5)
    assert got == ["through"] and stat.S_ISFIFO(os.stat(fifo).st_mode)


@pytest.mark.parametrize("command", [["compile", "{f}", "--emit", "ir", "-o", "{o}"], ["report", "{f}", "-o", "{o}"],
                                     ["simulate", "{f}", "--json"]])
def test_a_file_without_a_knot_is_a_located_rejection(tmp_path, capsys, command):
    from knotlang.cli import main

    f = tmp_path / "empty.knot"
    f.write_text("# nothing here\n")
    argv = [a.format(f=f, o=tmp_path / "out") for a in command]
    if command[0] == "simulate":
        pytest.importorskip("mujoco")
    assert main(argv) == 1
    captured = capsys.readouterr()
    assert "K111" in captured.err + captured.out and "Traceback" not in captured.err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("bad", [["--seed", "-1"], ["--timeout", "nan"], ["--frame-period", "0"]])
def test_simulate_number_options_are_usage_errors(tmp_path, capsys, bad):
    from knotlang.cli import main

    recipe = Path(__file__).resolve().parents[1] / "recipes" / "overhand.knot"
    with pytest.raises(SystemExit) as e:
        main(["simulate", str(recipe), *bad])
    assert e.value.code == 2 and "Traceback" not in capsys.readouterr().err


def test_fmt_json_reports_every_file(tmp_path, capsys):
    ugly = tmp_path / "ugly.knot"
    ugly.write_text("knot k {\n      steps { loop r sign - first over }\n}\n")
    bad = tmp_path / "bad.knot"
    bad.write_bytes(b"\xff\xfe")
    rc = main(["fmt", "--check", "--json", str(OVERHAND), str(ugly), str(bad), str(tmp_path / "missing.knot")])
    out = json.loads(capsys.readouterr().out)
    assert rc == 2 and out["ok"] is False
    assert [f["status"] for f in out["files"]] == ["unchanged", "would reformat", "error", "unreadable"]
    assert out["files"][2]["diagnostics"][0]["code"] == "K000"
    assert "cannot read" in out["files"][3]["message"]
    assert main(["fmt", "--json", str(ugly)]) == 0
    assert json.loads(capsys.readouterr().out)["files"][0]["status"] == "formatted"
    assert main(["fmt", "--check", str(ugly)]) == 0


@pytest.mark.parametrize("argv", [["compile", "{missing}", "--emit", "ir", "-o", "{o}", "--json"],
                                  ["compile", "{ok}", "--emit", "ir", "-o", "{nodir}", "--json"],
                                  ["compile", "{ok}", "--backend", "no-such", "-o", "{o}", "--json"]])
def test_compile_json_reports_usage_errors_too(tmp_path, capsys, argv):
    args = [a.format(missing=tmp_path / "missing.knot", o=tmp_path / "o.json", ok=OVERHAND,
                     nodir=tmp_path / "no" / "o.json") for a in argv]
    assert main(args) == 2
    out = json.loads(capsys.readouterr().out)
    assert out["ok"] is False and out["diagnostics"] and out["file"] == args[1]


def test_json_report_lists_unreadable_files_in_order(tmp_path):
    """A file that cannot be read is in the JSON too (not only on stderr), and the run is a usage error."""
    rc, out, err = run(["check", "--json", str(tmp_path), str(OVERHAND), str(tmp_path / "missing.knot")])
    assert rc == 2 and err == ""
    doc = json.loads(out)
    assert [f["path"] for f in doc["files"]] == [str(tmp_path), str(OVERHAND), str(tmp_path / "missing.knot")]
    assert doc["unreadable"] == 2 and not doc["files"][0]["ok"] and doc["files"][1]["ok"]
    assert "No such file" in doc["files"][2]["unreadable"]


def test_not_utf8_shows_its_line_and_caret(tmp_path):
    f = tmp_path / "latin.knot"
    f.write_bytes('knot k {\n  note "ça '.encode() + b"\xe7a" + b'"\n}\n')
    rc, out, err = run(["check", str(f)])
    lines = err.splitlines()
    assert rc == 1 and lines[0] == f"{f}:2:12: error[K000]: the file is not UTF-8 text (byte 0xe7)"
    assert lines[1] == '    note "ça \ufffda"' and lines[2] == "  " + " " * 11 + "^"
