"""Robot models: YAML files with kinematics, joint limits, Cartesian limits, gripper and table.

Format (``docs/backends.md`` has the full reference)::

    name: epson-ls6-b602-like
    backend: scara                 # the backend this model is for
    kinematics: {link1: 0.325, ...}  # backend-specific; the backend checks it
    joints:
      - {name: j1, type: revolute, unit: deg, position: [-132, 132],
         velocity: 300, acceleration: 1500, jerk: 15000}
    cartesian: {velocity: 0.5, acceleration: 2.5, jerk: 25}   # tool path, m/s...
    gripper: {name: gripper, close_time: 0.25, open_time: 0.2}
    table: {z: 0.0, clearance: 0.002}  # table height; how far into it nothing may go
    sample_period: 0.01                # s between written trajectory points

Joint values are given in the joint's ``unit`` (``deg`` | ``rad`` for revolute,
``m`` | ``mm`` for prismatic joints) and its derivatives per s, s^2, s^3; the
loaded model is SI. Every problem is a located diagnostic (``B001``) on the
YAML line that causes it.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

from ..diagnostics import Diagnostic, DiagnosticError
from ..trajectory.types import CartesianLimits, JointLimits

#: diagnostic code of a malformed robot model
BAD_ROBOT = "B001"

_UNITS = {"revolute": {"deg": math.pi / 180.0, "rad": 1.0},
          "prismatic": {"m": 1.0, "mm": 1e-3}}
_TOP = ("name", "backend", "description", "kinematics", "joints", "cartesian", "gripper",
        "table", "sample_period")


class RobotError(DiagnosticError):
    """A robot model file that cannot be used; ``source`` names it, ``text`` is its content."""

    def __init__(self, diagnostics: list[Diagnostic], source: str = "<robot>", text: str | None = None,
                 status: int = 1):
        super().__init__(diagnostics, status)
        self.source = source
        self.text = text


@dataclass(frozen=True)
class JointSpec:
    """One joint: its kind, SI limits, and the unit the user wrote it in."""

    name: str
    type: str  # revolute | prismatic
    limits: JointLimits
    unit: str  # as written in the file

    @property
    def si_unit(self) -> str:
        return "rad" if self.type == "revolute" else "m"


@dataclass(frozen=True)
class GripperSpec:
    name: str = "gripper"
    close_time: float = 0.25
    open_time: float = 0.2


@dataclass(frozen=True)
class TableSpec:
    z: float = 0.0
    clearance: float = 0.002  # tolerance: how far below z a checked point may go (m)


@dataclass(frozen=True)
class RobotModel:
    """A loaded robot model (SI). ``kinematics`` is backend-specific and already checked."""

    name: str
    backend: str
    joints: tuple[JointSpec, ...]
    kinematics: Mapping[str, Any]
    cartesian: CartesianLimits
    gripper: GripperSpec = GripperSpec()
    table: TableSpec = TableSpec()
    sample_period: float = 0.01
    description: str = ""
    source: str = "<builtin>"
    digest: str = ""
    marks: Mapping[tuple, tuple[int, int]] = field(default_factory=dict, compare=False, repr=False)

    @property
    def joint_names(self) -> tuple[str, ...]:
        return tuple(j.name for j in self.joints)

    @property
    def limits(self) -> dict[str, JointLimits]:
        return {j.name: j.limits for j in self.joints}

    def units(self) -> dict[str, str]:
        return {j.name: j.si_unit for j in self.joints}

    def mark(self, *path: Any) -> tuple[int, int]:
        """(line, column) of a key in the file, for located diagnostics; (1, 1) if unknown."""
        while path:
            if path in self.marks:
                return self.marks[path]
            path = path[:-1]
        return (1, 1)

    def to_json(self) -> dict[str, Any]:
        """The SI model as plain data: it travels inside every program file."""
        return {"name": self.name, "backend": self.backend, "description": self.description,
                "source": self.source, "digest": self.digest,
                "kinematics": _plain(self.kinematics),
                "joints": [{"name": j.name, "type": j.type, "unit": j.si_unit,
                            **j.limits.to_json()} for j in self.joints],
                "cartesian": self.cartesian.to_json(),
                "gripper": {"name": self.gripper.name, "close_time": self.gripper.close_time,
                            "open_time": self.gripper.open_time},
                "table": {"z": self.table.z, "clearance": self.table.clearance},
                "sample_period": self.sample_period}


def _plain(v: Any) -> Any:
    if isinstance(v, Mapping):
        return {str(k): _plain(v[k]) for k in sorted(v, key=str)}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


# --------------------------------------------------------------------------
# YAML with line marks
# --------------------------------------------------------------------------

def _compose(text: str, source: str) -> tuple[Any, dict[tuple, tuple[int, int]]]:
    """Safe-load YAML and remember (line, col) of every mapping key and sequence item."""
    import yaml  # lazy

    # libyaml's parser when PyYAML has it: the same nodes and marks, 15x faster
    loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    try:
        node = yaml.compose(text, Loader=loader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
        raise RobotError([Diagnostic(BAD_ROBOT, "not valid YAML: "
                                     f"{getattr(exc, 'problem', None) or exc}", line, col)],
                         source, text) from None
    marks: dict[tuple, tuple[int, int]] = {}
    constructor = yaml.SafeLoader("")

    def build(n: Any, path: tuple) -> Any:
        marks.setdefault(path, (n.start_mark.line + 1, n.start_mark.column + 1))
        if isinstance(n, yaml.MappingNode):
            out = {}
            for k, v in n.value:
                key = constructor.construct_object(k, deep=True)
                if not isinstance(key, (str, int, float)):
                    key = str(key)
                marks[path + (key,)] = (k.start_mark.line + 1, k.start_mark.column + 1)
                out[key] = build(v, path + (key,))
            return out
        if isinstance(n, yaml.SequenceNode):
            return [build(v, path + (i,)) for i, v in enumerate(n.value)]
        return constructor.construct_object(n, deep=True)

    return (None if node is None else build(node, ())), marks


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def parse_robot(text: str, source: str = "<robot>") -> RobotModel:
    """Parse and check a robot model (generic part); raise :class:`RobotError` with every problem."""
    data, marks = _compose(text, source)
    diags: list[Diagnostic] = []

    def bad(msg: str, *path: Any, hint: str | None = None) -> None:
        p = tuple(path)
        while p and p not in marks:
            p = p[:-1]
        line, col = marks.get(p, (1, 1))
        diags.append(Diagnostic(BAD_ROBOT, msg, line, col, hint=hint))

    if not isinstance(data, dict):
        raise RobotError([Diagnostic(BAD_ROBOT, "a robot model must be a mapping of fields",
                                     hint="fields: " + ", ".join(_TOP))], source, text)
    for k in sorted((k for k in data if k not in _TOP), key=str):
        bad(f"unknown robot field {k!r}", k, hint="fields: " + ", ".join(_TOP))
    for k in ("name", "backend", "kinematics", "joints", "cartesian"):
        if k not in data:
            bad(f"missing field {k!r}")
    name = data.get("name", "")
    if "name" in data and not isinstance(name, str):
        bad("name must be text", "name")
    backend = data.get("backend", "")
    if "backend" in data and not isinstance(backend, str):
        bad("backend must be a backend name", "backend")
    kin = data.get("kinematics", {})
    if not isinstance(kin, dict):
        bad("kinematics must be a mapping", "kinematics")
        kin = {}

    joints: list[JointSpec] = []
    raw_joints = data.get("joints", [])
    if not isinstance(raw_joints, list) or ("joints" in data and not raw_joints):
        bad("joints must be a non-empty list", "joints")
        raw_joints = []
    seen: set[str] = set()
    for i, j in enumerate(raw_joints):
        if not isinstance(j, dict):
            bad("a joint must be a mapping", "joints", i)
            continue
        for k in sorted((k for k in j if k not in ("name", "type", "unit", "position", "velocity",
                                                    "acceleration", "jerk")), key=str):
            bad(f"unknown joint field {k!r}", "joints", i, k,
                hint="fields: name, type, unit, position, velocity, acceleration, jerk")
        jn = j.get("name")
        if not isinstance(jn, str) or not jn:
            bad("a joint needs a name", "joints", i)
            continue
        if jn in seen:
            bad(f"joint {jn!r} is named twice", "joints", i, "name")
        seen.add(jn)
        jt = j.get("type")
        if jt not in _UNITS:
            bad(f"joint {jn}: type must be revolute or prismatic, not {jt!r}", "joints", i, "type")
            continue
        unit = j.get("unit", "rad" if jt == "revolute" else "m")
        if unit not in _UNITS[jt]:
            bad(f"joint {jn}: unit of a {jt} joint must be {' or '.join(_UNITS[jt])}, not {unit!r}",
                "joints", i, "unit")
            continue
        f = _UNITS[jt][unit]
        pos = j.get("position")
        ok = True
        if not (isinstance(pos, list) and len(pos) == 2 and all(map(_number, pos)) and pos[0] < pos[1]):
            bad(f"joint {jn}: position must be [min, max] with min < max", "joints", i, "position")
            ok = False
        rates = []
        for k in ("velocity", "acceleration", "jerk"):
            v = j.get(k)
            if not (_number(v) and v > 0):
                bad(f"joint {jn}: {k} must be a number > 0 ({unit} per s"
                    f"{'' if k == 'velocity' else '^2' if k == 'acceleration' else '^3'}), not {v!r}",
                    "joints", i, k if k in j else "name")
                ok = False
            else:
                rates.append(float(v) * f)
        if ok:
            joints.append(JointSpec(jn, jt, JointLimits((pos[0] * f, pos[1] * f), *rates), unit))

    cart = data.get("cartesian", {})
    cl = None
    if not isinstance(cart, dict):
        bad("cartesian must be a mapping of velocity, acceleration, jerk", "cartesian")
    else:
        vals = []
        for k in ("velocity", "acceleration", "jerk"):
            v = cart.get(k)
            if not (_number(v) and v > 0):
                bad(f"cartesian {k} must be a number > 0, not {v!r}", "cartesian", k)
            else:
                vals.append(float(v))
        for k in sorted((k for k in cart if k not in ("velocity", "acceleration", "jerk")), key=str):
            bad(f"unknown cartesian field {k!r}", "cartesian", k)
        if len(vals) == 3:
            cl = CartesianLimits(*vals)

    gripper = GripperSpec()
    g = data.get("gripper", {})
    if not isinstance(g, dict):
        bad("gripper must be a mapping", "gripper")
    else:
        kw: dict[str, Any] = {}
        for k, v in g.items():
            if k == "name":
                if not isinstance(v, str) or not v:
                    bad("gripper name must be text", "gripper", k)
                else:
                    kw[k] = v
            elif k in ("close_time", "open_time"):
                if not (_number(v) and v >= 0):
                    bad(f"gripper {k} must be a number >= 0 (s), not {v!r}", "gripper", k)
                else:
                    kw[k] = float(v)
            else:
                bad(f"unknown gripper field {k!r}", "gripper", k,
                    hint="fields: name, close_time, open_time")
        gripper = GripperSpec(**kw)

    table = TableSpec()
    t = data.get("table", {})
    if not isinstance(t, dict):
        bad("table must be a mapping", "table")
    else:
        kw = {}
        for k, v in t.items():
            if k == "z" and _number(v):
                kw[k] = float(v)
            elif k == "clearance" and _number(v) and v >= 0:
                kw[k] = float(v)
            elif k in ("z", "clearance"):
                bad(f"table {k} must be a number{' >= 0' if k == 'clearance' else ''} (m), not {v!r}",
                    "table", k)
            else:
                bad(f"unknown table field {k!r}", "table", k, hint="fields: z, clearance")
        table = TableSpec(**kw)

    period = data.get("sample_period", 0.01)
    if not (_number(period) and 0 < period <= 1):
        bad(f"sample_period must be a number in (0, 1] s, not {period!r}", "sample_period")
        period = 0.01

    if diags or cl is None:
        raise RobotError(diags or [Diagnostic(BAD_ROBOT, "robot model incomplete")], source, text)
    digest = hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]
    return RobotModel(name, backend, tuple(joints), kin, cl, gripper, table, float(period),
                      str(data.get("description", "")), source, digest, marks)


def builtin_robot_text(filename: str) -> str:
    """The text of a shipped robot model in ``knotlang/backends/robots/``."""
    from importlib.resources import files

    return (files("knotlang.backends.robots") / filename).read_text(encoding="utf-8")


def read_robot(path: str | Path | None, default_file: str) -> RobotModel:
    """Load ``path`` (a YAML file) or, when ``None``, the shipped ``default_file``."""
    if path is None:
        return parse_robot(builtin_robot_text(default_file), f"<builtin>/{default_file}")
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise RobotError([Diagnostic(BAD_ROBOT, "the robot file is not UTF-8 text")], str(p), status=2) from None
    except OSError as exc:
        raise RobotError([Diagnostic(BAD_ROBOT, f"cannot read robot file: {exc.strerror}")],
                         str(p), status=2) from None
    return parse_robot(text, str(p))


def model_from_json(d: Mapping[str, Any]) -> RobotModel:
    """Rebuild a model from :meth:`RobotModel.to_json` (SI), e.g. the one inside a program file.

    Raises :class:`RobotError` when the mapping is not such a model.
    """
    try:
        joints = tuple(JointSpec(str(j["name"]), str(j["type"]),
                                 JointLimits((float(j["position"][0]), float(j["position"][1])),
                                             float(j["velocity"]), float(j["acceleration"]),
                                             float(j["jerk"])),
                                 str(j.get("unit", "rad" if j["type"] == "revolute" else "m")))
                       for j in d["joints"])
        c = d["cartesian"]
        g = d.get("gripper", {})
        t = d.get("table", {})
        return RobotModel(str(d["name"]), str(d["backend"]), joints, dict(d.get("kinematics", {})),
                          CartesianLimits(float(c["velocity"]), float(c["acceleration"]),
                                          float(c["jerk"])),
                          GripperSpec(str(g.get("name", "gripper")), float(g.get("close_time", 0.25)),
                                      float(g.get("open_time", 0.2))),
                          TableSpec(float(t.get("z", 0.0)), float(t.get("clearance", 0.002))),
                          float(d.get("sample_period", 0.01)), str(d.get("description", "")),
                          str(d.get("source", "<program>")), str(d.get("digest", "")))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise RobotError([Diagnostic(BAD_ROBOT, f"the robot model in the program is incomplete: "
                                     f"{type(exc).__name__} {exc}")], "<program>") from None
