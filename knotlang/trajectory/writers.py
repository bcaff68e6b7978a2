"""Program files: JSON (self-contained), ROS 2 JointTrajectory YAML, CSV with a JSON sidecar.

* ``json``: ``Program.to_json`` -- trajectories with joint names, points
  (positions, velocities, accelerations, time_from_start in s) and the limits
  used, gripper events, grasp targets, the robot model. ``knotc verify``
  re-checks it with nothing else.
* ``ros``: one ``trajectory_msgs/msg/JointTrajectory`` per YAML document
  (``header``, ``joint_names``, ``points`` with ``positions``, ``velocities``,
  ``accelerations``, ``effort: []``, ``time_from_start: {sec, nanosec}``);
  positions, velocities and accelerations are always present. Gripper events
  precede the documents as comments (a JointTrajectory has no place for them).
* ``csv``: one row per point, columns ``trajectory, time, <joint>...,
  <joint>_vel..., <joint>_acc...``; the sidecar ``OUT.json`` holds joint order,
  units, limits, gripper events, grasp targets and the robot model (the JSON
  form without points), so ``knotc verify OUT.csv`` works too.

Numbers are written with :func:`.types.num` (12 significant digits, shortest
repr), so files are byte-identical across runs.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from .types import Program, num

FORMATS = ("json", "ros", "csv")


def guess_format(path: str) -> str:
    """The format a file name implies: ``.yaml``/``.yml`` -> ros, ``.csv`` -> csv, else json."""
    low = path.lower()
    if low.endswith((".yaml", ".yml")):
        return "ros"
    if low.endswith(".csv"):
        return "csv"
    return "json"


def to_json_text(program: Program) -> str:
    """``Program.to_json`` as text: one line per trajectory point, everything else indented.

    The points are most of a file (thousands of rows of 3 x n numbers); they
    are written straight from the arrays, a row per line, with the numbers
    :func:`.types.num` gives, instead of through ``json.dumps(indent=...)``
    (pure Python, one line per number: 0.15 s and 3 MB for a 10 s hand
    program). ``json.loads`` of the text equals ``Program.to_json()``.
    """
    skeleton = program.to_json(points=False)
    rows = [_point_lines(tr) for tr in program.trajectories]
    return _dump(skeleton, 0, rows) + "\n"


def _rows(arr: Any, layout: str | None = None) -> list[str]:
    """Each row of an M x n array in ``layout`` (a ``{}`` per number; default ``{}, {}, ...``),
    every number exactly ``repr(num(x))``.

    ``"%.12g" % x`` has the digits of ``repr(num(x))`` (both the 12-digit
    rounding; no shorter decimal maps to the same double) and the same format,
    except that it drops the ``.0`` of whole numbers and writes an exponent
    from 1e12 up. So whole numbers below 1e12 (zeros above all) are written
    ``"%.1f"``, values that round to whole numbers or are that large take
    ``repr(num(x))``, the rest ``"%.12g"``: a row per C-level format call,
    with one template per pattern of the three.
    """
    a = np.asarray(arr, dtype=float)
    a = a.reshape(len(a), -1) + 0.0  # + 0.0: -0.0 becomes 0.0, as num() does
    if not len(a):
        return []
    if not np.all(np.isfinite(a)):
        raise ValueError("a trajectory holds a non-finite number")
    big = np.abs(a) >= 1e12
    exact = (a == np.rint(a)) & ~big
    slow = ~exact & (big | (np.abs(a - np.rint(a)) <= 1e-9 * np.maximum(1.0, np.abs(a))))
    kind = exact.astype(np.int8) + 2 * slow.astype(np.int8)
    patterns, which = _row_patterns(kind)
    formats = ("%.12g", "%.1f", "%s")
    shell = (layout if layout is not None else ", ".join(["{}"] * a.shape[1])).replace("%", "%%")
    templates = [shell.format(*(formats[c] for c in k)) for k in patterns.tolist()]
    rows = a.tolist()
    for i in np.nonzero(slow.any(axis=1))[0].tolist():
        rows[i] = [repr(num(x)) if c == 2 else x for x, c in zip(rows[i], kind[i].tolist())]
    return [templates[w] % tuple(r) for w, r in zip(which.reshape(-1).tolist(), rows)]


def _row_patterns(kind: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``np.unique(kind, axis=0, return_inverse=True)`` for rows of 0, 1, 2 (M x n, int8).

    Each row read as a base-3 number, first column most significant: the numbers sort as
    the rows do, and unique integers are found far faster than unique rows (a sort of
    row-sized records).
    """
    if not kind.shape[1] or kind.shape[1] > 39:  # an empty row; more digits than an int64 holds
        return np.unique(kind, axis=0, return_inverse=True)
    weights = 3 ** np.arange(kind.shape[1] - 1, -1, -1, dtype=np.int64)
    keys, first, which = np.unique(kind.astype(np.int64) @ weights, return_index=True,
                                   return_inverse=True)
    return kind[first], which


def _point_lines(tr: Any) -> list[str]:
    """One JSON object per trajectory point, as ``JointTrajectory.to_json`` writes it."""
    n = len(tr.joint_names)
    nums = ", ".join(["{}"] * n)
    layout = (f'{{{{"positions": [{nums}], "velocities": [{nums}], "accelerations": [{nums}], '
              f'"time_from_start": {{}}}}}}')
    table = np.hstack([np.reshape(tr.positions, (-1, n)), np.reshape(tr.velocities, (-1, n)),
                       np.reshape(tr.accelerations, (-1, n)), np.reshape(tr.times, (-1, 1))])
    return _rows(table, layout)


def _dump(obj: Any, level: int, rows: list[list[str]]) -> str:
    """JSON with one-space indentation; lists of numbers on one line; ``points`` from ``rows``."""
    pad, inner = " " * level, " " * (level + 1)
    if isinstance(obj, dict):
        if not obj:
            return "{}"
        items = []
        for k, v in obj.items():
            key = _KEY.encode(k)
            if k == "points" and v is None:  # a trajectory's points, in file order
                pts = rows.pop(0)
                body = (" [\n" + ",\n".join(inner + " " + r for r in pts) + "\n" + inner + "]"
                        if pts else " []")
                items.append(f"{inner}{key}:{body}")
            else:
                items.append(f"{inner}{key}: {_dump(v, level + 1, rows)}")
        return "{\n" + ",\n".join(items) + "\n" + pad + "}"
    if isinstance(obj, list) and any(isinstance(x, (dict, list)) for x in obj):
        return "[\n" + ",\n".join(inner + _dump(x, level + 1, rows) for x in obj) + "\n" + pad + "]"
    return _VALUE.encode(obj)


#: what ``json.dumps(x, ensure_ascii=False)`` and ``json.dumps(x, ensure_ascii=False,
#: allow_nan=False)`` use, made once (``json.dumps`` builds an encoder per call when given options)
_KEY = json.JSONEncoder(ensure_ascii=False)
_VALUE = json.JSONEncoder(ensure_ascii=False, allow_nan=False)


def _f(x: float) -> str:
    return repr(num(x))


def _duration(t: float) -> str:
    ns = int(round(num(t) * 1e9))
    sec, nanosec = divmod(ns, 1_000_000_000)
    return f"{{sec: {sec}, nanosec: {nanosec}}}"


def to_ros_yaml(program: Program, frame_id: str = "table") -> str:
    """ROS 2 ``trajectory_msgs/msg/JointTrajectory`` messages as a YAML stream."""
    meta = program.metadata
    lines = [f"# knotlang {program.backend} program for robot {program.robot.get('name', '?')}"
             f"{' -- recipe ' + str(meta['recipe']) if meta.get('recipe') else ''}",
             "# trajectory_msgs/msg/JointTrajectory, one per document; SI units (rad, m, s)"]
    if program.events:
        lines.append("# gripper events (time s, tool, action, step):")
        for e in sorted(program.events, key=lambda e: (e.time, e.tool)):
            lines.append(f"#   {_f(e.time)} {e.tool} {e.action}"
                         f"{'' if e.step is None else f' step {e.step + 1}'} {e.label}")
    for tr in program.trajectories:
        lines.append("---")
        lines.append(f"# {tr.name}")
        lines.append("header:")
        lines.append("  stamp: {sec: 0, nanosec: 0}")
        lines.append(f"  frame_id: {json.dumps(frame_id)}")
        lines.append("joint_names: [" + ", ".join(json.dumps(j) for j in tr.joint_names) + "]")
        lines.append("points:")
        n = len(tr.joint_names)
        nums = ", ".join(["{}"] * n)
        layout = (f"  - positions: [{nums}]\n    velocities: [{nums}]\n"
                  f"    accelerations: [{nums}]\n    effort: []\n    time_from_start: ")
        table = np.hstack([np.reshape(tr.positions, (-1, n)), np.reshape(tr.velocities, (-1, n)),
                           np.reshape(tr.accelerations, (-1, n))])
        for text, t in zip(_rows(table, layout), tr.times.tolist()):
            lines.append(text + _duration(t))
    return "\n".join(lines) + "\n"


def to_csv(program: Program) -> str:
    """All trajectories' points as CSV (a ``trajectory`` column tells them apart)."""
    names: list[str] = []
    for tr in program.trajectories:
        names += [j for j in tr.joint_names if j not in names]
    head = ["trajectory", "time"] + names + [f"{j}_vel" for j in names] + [f"{j}_acc" for j in names]
    rows = [",".join(head)]
    for tr in program.trajectories:
        col = {j: i for i, j in enumerate(tr.joint_names)}
        cols = [tr.times.reshape(-1, 1)]
        layout = [tr.name.replace("{", "{{").replace("}", "}}"), "{}"]
        for arr in (tr.positions, tr.velocities, tr.accelerations):
            for j in names:
                if j in col:
                    cols.append(np.reshape(arr, (len(tr.times), -1))[:, col[j]:col[j] + 1])
                layout.append("{}" if j in col else "")
        rows += _rows(np.hstack(cols), ",".join(layout))
    return "\n".join(rows) + "\n"


def csv_sidecar(program: Program, csv_name: str) -> str:
    """The JSON sidecar of a CSV file: everything but the points."""
    d = program.to_json()
    d["points_file"] = csv_name
    for t in d["trajectories"]:
        t["points"] = []
        t["points_in_csv"] = True
    return json.dumps(d, indent=1, ensure_ascii=False, allow_nan=False) + "\n"


def sidecar_path(path: str) -> str:
    return path + ".json"


def render(program: Program, fmt: str) -> str:
    """The text of ``program`` in ``fmt`` (csv: the CSV only; see :func:`csv_sidecar`)."""
    if fmt == "json":
        return to_json_text(program)
    if fmt == "ros":
        return to_ros_yaml(program)
    if fmt == "csv":
        return to_csv(program)
    raise ValueError(f"unknown format {fmt!r}")


# --------------------------------------------------------------------------
# reading back (knotc verify)
# --------------------------------------------------------------------------

class ProgramFileError(ValueError):
    """A trajectory file that cannot be read; the message says why (and where)."""


def read_program(path: str, text: str) -> Program:
    """A program from a JSON file or a CSV file with its sidecar."""
    fmt = guess_format(path)
    if fmt == "csv":
        return _read_csv(path, text)
    if fmt == "ros":
        raise ProgramFileError("a ROS YAML file carries no limits or robot model; verify the "
                               "JSON or CSV output (compile with --format json)")
    try:
        data = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ProgramFileError(f"not valid JSON: {exc.msg} (line {exc.lineno}, column {exc.colno})") from None
    return _program(data)


def _program(data: Any) -> Program:
    from .types import FORMAT

    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise ProgramFileError(f"not a knotlang trajectory file (no \"format\": \"{FORMAT}\")")
    try:
        prog = Program.from_json(data)
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ProgramFileError(f"malformed trajectory file: {type(exc).__name__}: {exc}") from None
    for tr in prog.trajectories:
        if not all(math.isfinite(float(x)) for x in tr.times):
            raise ProgramFileError(f"trajectory {tr.name}: non-finite time")
    return prog


def _read_csv(path: str, text: str) -> Program:
    side = sidecar_path(path)
    try:
        with open(side, encoding="utf-8") as f:
            data = json.load(f)
    except OSError as exc:
        raise ProgramFileError(f"cannot read the sidecar {side}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ProgramFileError(f"the sidecar {side} is not valid JSON: {exc}") from None
    lines = [ln for ln in text.splitlines() if ln.strip()]
    if not lines:
        raise ProgramFileError("empty CSV file")
    head = lines[0].split(",")
    if head[:2] != ["trajectory", "time"]:
        raise ProgramFileError("line 1: the CSV header must start with trajectory,time")
    rows: dict[str, list[list[str]]] = {}
    for n, ln in enumerate(lines[1:], 2):
        cells = ln.split(",")
        if len(cells) != len(head):
            raise ProgramFileError(f"line {n}: {len(cells)} cells, the header has {len(head)}")
        rows.setdefault(cells[0], []).append(cells)
    if not isinstance(data, dict) or not isinstance(data.get("trajectories"), list):
        raise ProgramFileError(f"the sidecar {side} is not a knotlang trajectory sidecar")
    for t in data["trajectories"]:
        if not isinstance(t, dict):
            raise ProgramFileError(f"the sidecar {side} is malformed")
        name = t.get("name")
        joints = t.get("joint_names", [])
        try:
            col = {h: i for i, h in enumerate(head)}
            pts = []
            for cells in rows.get(name, []):
                pts.append({"time_from_start": float(cells[1]),
                            "positions": [float(cells[col[j]]) for j in joints],
                            "velocities": [float(cells[col[f"{j}_vel"]]) for j in joints],
                            "accelerations": [float(cells[col[f"{j}_acc"]]) for j in joints]})
        except (KeyError, ValueError) as exc:
            raise ProgramFileError(f"trajectory {name}: bad or missing CSV column/value ({exc})") from None
        t["points"] = pts
    return _program(data)
