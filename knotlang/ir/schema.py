"""The robot-agnostic IR: a compiled recipe as plain, versioned data.

A document (:class:`Document`) is a list of :class:`Step` s. Each step holds the
move and the crossing states around it, the action (grasp points in rope
coordinates, approach side, movement axes, what is held, fixed or weighted),
the metric path on the table, robot commands in KPO's vocabulary, and the
rope's K-data before and after. ``schema.json`` (next to this module) is the
same structure as a JSON Schema; ``docs/ir.md`` explains every field.

Values are SI (metres, kilograms) and degrees. Floats are rounded when a
document is built (:func:`rnd`), so writing it is exact and deterministic.
"""

from __future__ import annotations

import dataclasses
import types
import typing
from dataclasses import dataclass, field
from typing import Any, Union

FORMAT = "knotlang-ir"
VERSION = 1

#: decimals kept: 1 micrometre for lengths, fractions and heights
LENGTH_DECIMALS = 6
#: decimals kept for angles in degrees
ANGLE_DECIMALS = 4

Vec2 = tuple[float, float]
Vec3 = tuple[float, float, float]


def rnd(x: float, decimals: int = LENGTH_DECIMALS) -> float:
    """Round for the document; ``-0.0`` becomes ``0.0`` (byte-identical output)."""
    v = round(float(x), decimals)
    return 0.0 if v == 0 else v


def vec(p, decimals: int = LENGTH_DECIMALS) -> tuple[float, ...]:
    return tuple(rnd(c, decimals) for c in p)


def ang(x: float) -> float:
    return rnd(x, ANGLE_DECIMALS)


def bearing(deg: float) -> float:
    """An angle in [0, 360) as written: a direction a hair below 360 deg rounds to 0, not to
    360 (which the validator rightly rejects)."""
    v = ang(deg % 360.0)
    return 0.0 if v >= 360.0 else v


# --------------------------------------------------------------------------
# the document
# --------------------------------------------------------------------------

@dataclass(frozen=True)
class Source:
    """Where a step comes from in the recipe (``None`` for a planned step)."""

    line: int
    column: int
    text: str


@dataclass(frozen=True)
class Component:
    name: str
    kind: str  # "rope" | "rod" | "ring" | "post"
    length: float
    diameter: float


@dataclass(frozen=True)
class Fixed:
    """A recipe ``fix`` line: an end the robot does not move."""

    point: str  # "r.E_l"
    how: str  # "clamp" | "weight" | "hold"
    amount: float | None = None  # kg for a weight


@dataclass(frozen=True)
class Table:
    """The workspace box in the table frame (origin at the initial rope's centre, z up)."""

    x: Vec2
    y: Vec2
    z: Vec2


@dataclass(frozen=True)
class KVisit:
    component: str
    s: float  # arc length from E_l


@dataclass(frozen=True)
class KCrossing:
    number: int  # canonical crossing number in the state
    label: str
    point: Vec2
    sign: int
    over: KVisit
    under: KVisit


@dataclass(frozen=True)
class KSegment:
    name: str  # "S3" (or "rod.S3" with several components)
    component: str
    start: float
    end: float


@dataclass(frozen=True)
class KComponent:
    """One component's polyline: ``points[i]`` lies at arc length ``s[i]`` from E_l."""

    name: str
    length: float
    points: list[Vec3]
    s: list[float]


@dataclass(frozen=True)
class KData:
    """KPO's K-data: the rope on the table, its crossings and segments."""

    components: list[KComponent]
    crossings: list[KCrossing]
    segments: list[KSegment]


@dataclass(frozen=True)
class Move:
    op: str
    crossings: list[str]  # labels (created ones for crossing moves)
    segments: list[str]  # named in state_before
    end: str | None
    over: bool | None
    sign: int | None  # of the (first) crossing made, for crossing moves
    text: str  # readable one-liner


@dataclass(frozen=True)
class Grasp:
    """A point of the rope the robot takes: the moving grasp, or one held still."""

    role: str  # "carry" | "hold"
    component: str
    segment: str  # in state_before
    segment_after: str  # the segment holding the same rope point in state_after
    fraction: float  # along the segment, 0 at its start
    arc_length: float  # from E_l
    point: Vec3
    approach: str  # "front" | "rear" | "either"
    motion: list[str]  # axes T1-T3 / R1-R3 ([] when held still)


@dataclass(frozen=True)
class Action:
    """How the move is done (Wakamatsu §3)."""

    key: str | None  # the actions layer's key when one matches exactly
    family: str  # geometric realization: "end" | "bight" | "loop" | "swing" | "twist"
    mode: str  # "carry"
    part: str  # the moving part: "end", "bight", "loop"
    level: str  # the carried part passes "over" | "under" the others
    grasps: list[Grasp]
    fixed: list[str]  # clamped ends
    weighted: list[str]  # ends held down by a weight
    admissible: list[str]  # every action the actions layer allows for this move


@dataclass(frozen=True)
class ObjectLevel:
    """KPO §4.2's parameters (``None`` where a parameter has no meaning for the move)."""

    terminal: str | None  # "start_terminal" | "end_terminal"
    segment: str | None  # the segment crossed (state_before)
    position: float | None  # where along it, 0..1
    direction: str | None  # "over" | "under"
    argument: float | None  # deg, of the moved part's direction to the crossed segment
    length: float | None  # new segment's length over the rope's length


@dataclass(frozen=True)
class Pose:
    point: Vec3
    theta: float  # gripper direction about z (deg), along the rope there


@dataclass(frozen=True)
class Piece:
    kind: str  # "bezier" | "line"
    degree: int
    control_points: list[Vec2]


@dataclass(frozen=True)
class Path:
    """The metric path of the carried point (planar pieces, flown at ``height``)."""

    grasp: Pose
    cross: Pose
    destination: Pose
    height: float  # z of the gripper while it carries
    lift_height: float  # above the highest rope point
    clearance: float  # least height of the path over rope it passes (not the carried part)
    length: float
    pieces: list[Piece]
    kpo_cubic: list[Vec2]  # KPO's cubic for the last curve, for reference
    waypoints: list[Vec3]  # the path sampled every centimetre (KPO's repeated moveRope)


@dataclass(frozen=True)
class Command:
    """A robot command (KPO §4.1.2 graspRope / moveRope / releaseRope, plus hold and pull)."""

    op: str  # "grasp" | "move" | "release" | "hold" | "pull"
    id: str  # the gripper or holder it concerns ("g1", "h1", ...)
    point: Vec3 | None = None  # target (grasp, hold, move) or grasp point (pull)
    theta: float | None = None
    approach: str | None = None
    along: list[Vec3] | None = None  # waypoints of a move along the path
    direction: Vec2 | None = None  # pull direction
    distance: float | None = None  # pull distance
    segment: str | None = None
    arc_length: float | None = None
    note: str | None = None


@dataclass(frozen=True)
class Step:
    index: int  # 1-based
    kind: str  # "move" | "tighten"
    source: Source | None
    move: Move | None
    state_before: str
    state_after: str
    labels_before: list[str]
    labels_after: list[str]
    action: Action | None
    object_level: ObjectLevel | None
    path: Path | None
    commands: list[Command]
    kdata_before: KData
    kdata_after: KData


@dataclass(frozen=True)
class Recipe:
    name: str
    title: str | None
    file: str
    closure: str | None


@dataclass(frozen=True)
class Stage:
    """A state with its K-data (the rope before the first step, after the last)."""

    state: str
    labels: list[str]
    kdata: KData


@dataclass(frozen=True)
class Document:
    format: str
    version: int
    recipe: Recipe
    units: dict[str, str]
    table: Table
    lift_height: float
    components: list[Component]
    fixed: list[Fixed]
    initial: Stage
    steps: list[Step]
    final: Stage
    notes: list[str] = field(default_factory=list)


# --------------------------------------------------------------------------
# plain data <-> dataclasses
# --------------------------------------------------------------------------

def to_data(obj: Any) -> Any:
    """JSON-ready data: dataclasses become dicts (every field, ``None`` included, except
    in commands, whose optional fields are left out where unused)."""
    if dataclasses.is_dataclass(obj):
        sparse = isinstance(obj, Command)
        return {f.name: to_data(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if not (sparse and getattr(obj, f.name) is None)}
    if isinstance(obj, (list, tuple)):
        return [to_data(x) for x in obj]
    if isinstance(obj, dict):
        return {str(k): to_data(v) for k, v in obj.items()}
    return obj


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(cls: type) -> dict[str, Any]:
    if cls not in _HINTS:
        _HINTS[cls] = typing.get_type_hints(cls)
    return _HINTS[cls]


def _build(tp: Any, data: Any) -> Any:
    origin = typing.get_origin(tp)
    if origin in (Union, types.UnionType):
        args = [a for a in typing.get_args(tp) if a is not type(None)]
        if data is None:
            return None
        return _build(args[0], data)
    if dataclasses.is_dataclass(tp):
        hints = _hints(tp)
        kw = {}
        for f in dataclasses.fields(tp):
            if f.name in data:
                kw[f.name] = _build(hints[f.name], data[f.name])
        return tp(**kw)
    if origin is list:
        (arg,) = typing.get_args(tp)
        return [_build(arg, x) for x in data]
    if origin is tuple:
        args = typing.get_args(tp)
        return tuple(_build(a, x) for a, x in zip(args, data))
    if origin is dict:
        _, vt = typing.get_args(tp)
        return {k: _build(vt, v) for k, v in data.items()}
    if tp is float:
        return float(data)
    return data


def from_data(data: dict) -> Document:
    """Rebuild a :class:`Document` from :func:`to_data` output (validate it first)."""
    return _build(Document, data)
