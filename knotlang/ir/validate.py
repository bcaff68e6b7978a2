"""Validation of IR documents, shared by ``knotc ir check`` and every backend.

Two layers. The shipped JSON Schema (``schema.json``) fixes the structure; it is
interpreted here (the subset it uses: ``$ref``, ``type``, ``enum``, ``const``,
``properties``, ``required``, ``additionalProperties``, ``items``,
``prefixItems``, ``minItems``/``maxItems``, ``minimum``/``maximum``/
``exclusiveMaximum``, ``anyOf``), so the file and the checks cannot drift apart.
Then the meaning: states that parse and follow each other, moves that lead
from one to the next, grasps on segments that exist at fractions that agree
with their arc lengths, paths inside the workspace and above the table, K-data
that fit their states (projected with the topology core when ``deep``).

Every problem is a :class:`knotlang.diagnostics.Diagnostic` placed on the line
and column of the offending value in the YAML or JSON text.
"""

from __future__ import annotations

import json
import math
from functools import lru_cache
from importlib import resources
from typing import Any, Callable, Iterator

from ..diagnostics import Diagnostic

READ_ERROR = "I001"
SCHEMA = "I002"
VERSION_ERROR = "I003"
BAD_STATE = "I010"
STATES_DISAGREE = "I011"
BAD_MOVE = "I012"
UNKNOWN_SEGMENT = "I020"
BAD_FRACTION = "I021"
BAD_ARC_LENGTH = "I022"
OUTSIDE_WORKSPACE = "I030"
BELOW_TABLE = "I031"
NO_CLEARANCE = "I032"
KDATA_STATE = "I040"
KDATA_SHAPE = "I041"
KDATA_CHAIN = "I042"

PathT = tuple  # a JSON path: keys and indices


@lru_cache(maxsize=1)
def schema() -> dict:
    """The shipped JSON Schema of the IR."""
    return json.loads(resources.files("knotlang.ir").joinpath("schema.json").read_text(encoding="utf-8"))


def show(path: PathT) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "the document"


# --------------------------------------------------------------------------
# the JSON Schema subset
# --------------------------------------------------------------------------

_TYPES: dict[str, Callable[[Any], bool]] = {
    "object": lambda v: isinstance(v, dict),
    "array": lambda v: isinstance(v, list),
    "string": lambda v: isinstance(v, str),
    "boolean": lambda v: isinstance(v, bool),
    "null": lambda v: v is None,
    "number": lambda v: isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v),
    "integer": lambda v: (isinstance(v, int) and not isinstance(v, bool))
    or (isinstance(v, float) and v.is_integer()),
}


def _resolve(ref: str, root: dict) -> dict:
    node: Any = root
    for part in ref.lstrip("#/").split("/"):
        node = node[part]
    return node


def schema_errors(value: Any, sch: Any, path: PathT = (), root: dict | None = None
                  ) -> Iterator[tuple[PathT, str, str]]:
    """``(path, message, code)`` for every way ``value`` breaks the schema."""
    root = root if root is not None else sch
    if sch is True:
        return
    if sch is False:
        yield path, "no value is allowed here", SCHEMA
        return
    if "$ref" in sch:
        yield from schema_errors(value, _resolve(sch["$ref"], root), path, root)
        return
    if "anyOf" in sch:
        if not any(not list(schema_errors(value, s, path, root)) for s in sch["anyOf"]):
            first = list(schema_errors(value, sch["anyOf"][0], path, root))
            yield from first or [(path, "matches none of the allowed forms", SCHEMA)]
        return
    if "type" in sch:
        types = sch["type"] if isinstance(sch["type"], list) else [sch["type"]]
        if not any(_TYPES[t](value) for t in types):
            yield path, f"expected {' or '.join(types)}, got {_kind(value)}", SCHEMA
            return
    if "const" in sch and value != sch["const"]:
        yield path, f"must be {json.dumps(sch['const'])}, not {json.dumps(value)}", SCHEMA
    if "enum" in sch and value not in sch["enum"]:
        yield path, f"{json.dumps(value)} is not one of {', '.join(json.dumps(e) for e in sch['enum'])}", SCHEMA
    if _TYPES["number"](value):
        lo, hi, xhi = sch.get("minimum"), sch.get("maximum"), sch.get("exclusiveMaximum")
        if (lo is not None and value < lo) or (hi is not None and value > hi) or (xhi is not None and value >= xhi):
            code = BAD_FRACTION if path and path[-1] in ("fraction", "position") else SCHEMA
            bound = (f"[{lo}, {hi}]" if hi is not None else f"[{lo}, {xhi})" if xhi is not None
                     else f">= {lo}")
            yield path, f"{value} is outside {bound}", code
    if isinstance(value, dict):
        props = sch.get("properties", {})
        for key in sch.get("required", []):
            if key not in value:
                yield path, f"missing key `{key}`", SCHEMA
        for key in sorted(value, key=str):
            if key in props:
                yield from schema_errors(value[key], props[key], path + (key,), root)
            elif sch.get("additionalProperties", True) is False:
                yield path + (key,), f"unknown key `{key}`", SCHEMA
    if isinstance(value, list):
        n = len(value)
        if "minItems" in sch and n < sch["minItems"]:
            yield path, f"needs at least {sch['minItems']} items, has {n}", SCHEMA
        if "maxItems" in sch and n > sch["maxItems"]:
            yield path, f"allows at most {sch['maxItems']} items, has {n}", SCHEMA
        prefix = sch.get("prefixItems", [])
        items = sch.get("items", True)
        surely = _plain_check(items, root) if not prefix else None
        for i, item in enumerate(value):
            if surely is not None and surely(item):
                continue  # the common case of a long array, without a generator per item
            sub = prefix[i] if i < len(prefix) else items
            yield from schema_errors(item, sub, path + (i,), root)


def _plain_check(sch: Any, root: dict) -> Callable[[Any], bool] | None:
    """For an item schema that is a plain number (optionally with a minimum) or a fixed-length
    vector of plain numbers (the K-data's points): a quick test that is true only when an item
    certainly conforms; an item it rejects gets the full check and its messages. ``None`` for
    any other schema."""
    while isinstance(sch, dict) and set(sch) == {"$ref"}:
        sch = _resolve(sch["$ref"], root)
    if not isinstance(sch, dict):
        return None
    keys = set(sch) - {"description"}
    number = _TYPES["number"]
    if keys <= {"type", "minimum"} and sch.get("type") == "number":
        lo = sch.get("minimum")
        return number if lo is None else (lambda v: number(v) and v >= lo)
    plain = {"type": "number"}
    if (keys == {"type", "prefixItems", "items", "minItems", "maxItems"} and sch["type"] == "array"
            and sch["items"] is False and all(p == plain for p in sch["prefixItems"])
            and sch["minItems"] == sch["maxItems"] == len(sch["prefixItems"])):
        n = len(sch["prefixItems"])
        return lambda v: isinstance(v, list) and len(v) == n and all(number(x) for x in v)
    return None


def _kind(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "boolean"
    if isinstance(v, (int, float)):
        return "number"
    return {dict: "object", list: "array", str: "string"}.get(type(v), type(v).__name__)


# --------------------------------------------------------------------------
# meaning
# --------------------------------------------------------------------------

def _states(data: dict, out: list) -> dict[PathT, Any]:
    """Parse every state string once; report the ones that do not parse."""
    from ..topology import State

    parsed: dict[PathT, Any] = {}
    spots = [(("initial", "state"), data["initial"]["state"]), (("final", "state"), data["final"]["state"])]
    for i, st in enumerate(data["steps"]):
        spots += [(("steps", i, "state_before"), st["state_before"]), (("steps", i, "state_after"), st["state_after"])]
    for path, text in spots:
        state, diags = State.check(text)
        if state is None:
            out.append((path, f"not a valid crossing state: {diags[0].message}", BAD_STATE))
        parsed[path] = state
    return parsed


def _segment_names(state) -> set[str]:
    return {state.segment_name(g) for g in range(state.diagram.n_segments)}


def _points(step: dict, i: int) -> Iterator[tuple[PathT, list]]:
    """Every gripper position a step names (path poses, waypoints, command targets)."""
    base = ("steps", i)
    p = step.get("path")
    if p:
        for key in ("grasp", "cross", "destination"):
            yield base + ("path", key, "point"), p[key]["point"]
        for j, w in enumerate(p["waypoints"]):
            yield base + ("path", "waypoints", j), w
    for j, c in enumerate(step.get("commands", [])):
        if "point" in c:
            yield base + ("commands", j, "point"), c["point"]
        for k, w in enumerate(c.get("along") or []):
            yield base + ("commands", j, "along", k), w


def meaning_errors(data: dict, deep: bool = True) -> list[tuple[PathT, str, str]]:
    """Problems of a document that has the schema's structure."""
    out: list[tuple[PathT, str, str]] = []
    states = _states(data, out)
    table = data["table"]
    (x0, x1), (y0, y1), (z0, z1) = table["x"], table["y"], table["z"]
    kinds = {c["name"]: c["kind"] for c in data["components"]}
    lengths = {c["name"]: c["length"] for c in data["components"]}
    prev = states.get(("initial", "state"))
    prev_path: PathT = ("initial", "state")
    prev_k = data["initial"]["kdata"]
    prev_k_path: PathT = ("initial", "kdata")
    for i, st in enumerate(data["steps"]):
        here: PathT = ("steps", i)
        if st["index"] != i + 1:
            out.append((here + ("index",), f"step {i + 1} is numbered {st['index']}", SCHEMA))
        before, after = states.get(here + ("state_before",)), states.get(here + ("state_after",))
        if before is not None and prev is not None and before != prev:
            out.append((here + ("state_before",), f"step {i + 1} starts in `{before}`, but the rope is in "
                        f"`{prev}` after {show(prev_path)}", STATES_DISAGREE))
        if st["kdata_before"] != prev_k:
            out.append((here + ("kdata_before",), f"the K-data before step {i + 1} are not those of "
                        f"{show(prev_k_path)}", KDATA_CHAIN))
        if before is not None and after is not None:
            _check_move(st, here, before, after, out)
            _check_grasps(st, here, before, after, out)
        for path, pt in _points(st, i):
            x, y, z = pt
            if z < z0:
                out.append((path, f"the path dips below the table (z = {z} < {z0})", BELOW_TABLE))
            elif not (x0 <= x <= x1 and y0 <= y <= y1 and z <= z1):
                out.append((path, f"({x}, {y}, {z}) leaves the workspace x {table['x']}, y {table['y']}, "
                            f"z {table['z']}", OUTSIDE_WORKSPACE))
        p = st.get("path")
        if p and p["clearance"] < 0:
            out.append((here + ("path", "clearance"), f"the path passes {-p['clearance']} m below rope it "
                        "should clear", NO_CLEARANCE))
        for key, state in (("kdata_before", before), ("kdata_after", after)):
            _check_kdata(st[key], here + (key,), state, kinds, lengths, deep, out)
        prev, prev_path = after, here + ("state_after",)
        prev_k, prev_k_path = st["kdata_after"], here + ("kdata_after",)
    first = states.get(("initial", "state"))
    _check_kdata(data["initial"]["kdata"], ("initial", "kdata"), first, kinds, lengths, deep, out)
    final = states.get(("final", "state"))
    if final is not None and prev is not None and final != prev:
        out.append((("final", "state"), f"the final state `{final}` is not the last step's `{prev}`",
                    STATES_DISAGREE))
    if data["final"]["kdata"] != prev_k:
        out.append((("final", "kdata"), f"the final K-data are not those of {show(prev_k_path)}", KDATA_CHAIN))
    return out


def _check_move(st: dict, here: PathT, before, after, out: list) -> None:
    mv = st.get("move")
    if st["kind"] == "tighten":
        if before != after:
            out.append((here + ("state_after",), "tightening must not change the crossing state", BAD_MOVE))
        return
    if mv is None:
        out.append((here + ("move",), "a move step needs its move", SCHEMA))
        return
    ops = [m for m in before.moves(uncrossing=True, arrange=True, crossing=True) if m.op == mv["op"]]
    if not any(m.result == after for m in ops):
        out.append((here + ("move", "op"), f"no {mv['op']} leads from `{before}` to `{after}`", BAD_MOVE))


def _check_grasps(st: dict, here: PathT, before, after, out: list) -> None:
    act = st.get("action")
    if not act:
        return
    names_b, names_a = _segment_names(before), _segment_names(after)
    spans = {sg["name"]: sg for sg in st["kdata_before"]["segments"]}
    for j, g in enumerate(act["grasps"]):
        gp = here + ("action", "grasps", j)
        if g["segment"] not in names_b:
            out.append((gp + ("segment",), f"`{g['segment']}` is not a segment of `{before}` "
                        f"(it has {', '.join(sorted(names_b, key=_seg_key))})", UNKNOWN_SEGMENT))
            continue
        if g["segment_after"] not in names_a:
            out.append((gp + ("segment_after",), f"`{g['segment_after']}` is not a segment of `{after}`",
                        UNKNOWN_SEGMENT))
        sp = spans.get(g["segment"])
        if sp is None:
            continue
        s, lo, hi = g["arc_length"], sp["start"], sp["end"]
        if not (lo - 1e-6 <= s <= hi + 1e-6):
            out.append((gp + ("arc_length",), f"arc length {s} is not on {g['segment']} "
                        f"({lo} .. {hi} m from E_l)", BAD_ARC_LENGTH))
        elif hi > lo and abs(lo + g["fraction"] * (hi - lo) - s) > 2e-4:
            out.append((gp + ("fraction",), f"fraction {g['fraction']} of {g['segment']} is at "
                        f"{lo + g['fraction'] * (hi - lo):.6f} m, not at the arc length {s}", BAD_FRACTION))


def _seg_key(name: str) -> tuple:
    comp, _, idx = name.rpartition("S")
    return (comp, int(idx) if idx.isdigit() else 0)


def _check_kdata(k: dict, here: PathT, state, kinds: dict, lengths: dict, deep: bool, out: list) -> None:
    ok = True
    for j, comp in enumerate(k["components"]):
        cp = here + ("components", j)
        pts, ss = comp["points"], comp["s"]
        if len(pts) != len(ss):
            out.append((cp + ("s",), f"{len(pts)} points but {len(ss)} arc lengths", KDATA_SHAPE))
            ok = False
            continue
        if any(b < a for a, b in zip(ss, ss[1:])) or abs(ss[0]) > 1e-6 or abs(ss[-1] - comp["length"]) > 1e-5:
            out.append((cp + ("s",), f"arc lengths must rise from 0 to the length {comp['length']}", KDATA_SHAPE))
            ok = False
        if comp["name"] in lengths and abs(comp["length"] - lengths[comp["name"]]) > 1e-6:
            out.append((cp + ("length",), f"{comp['name']} is {lengths[comp['name']]} m long, not "
                        f"{comp['length']}", KDATA_SHAPE))
        for m, p in enumerate(pts):
            if p[2] < 0:
                out.append((cp + ("points", m), f"rope below the table (z = {p[2]})", BELOW_TABLE))
                ok = False
                break
    if state is None:
        return
    if sorted(sg["name"] for sg in k["segments"]) != sorted(_segment_names(state)):
        out.append((here + ("segments",), f"the segments are not those of `{state}`", KDATA_SHAPE))
    if deep and ok:
        from .kdata import project_kdata
        from .schema import _build, KData

        names = [c["name"] for c in k["components"]]
        try:
            seen = project_kdata(_build(KData, k), [kinds.get(n, "rope") for n in names], names)
        except ValueError as e:
            out.append((here, f"the K-data are not a rope shape: {e}", KDATA_STATE))
            return
        if [c.name for c in seen.components] == [c.name for c in state.components] and seen != state:
            out.append((here, f"the rope in these K-data lies as `{seen}`, not as `{state}`", KDATA_STATE))


# --------------------------------------------------------------------------
# entry points
# --------------------------------------------------------------------------

def check_data(data: Any, deep: bool = True) -> list[tuple[PathT, str, str]]:
    """Every problem of already-parsed IR data, as ``(path, message, code)``."""
    if not isinstance(data, dict):
        return [((), f"an IR document is a mapping, not {_kind(data)}", SCHEMA)]
    if data.get("format") != "knotlang-ir" or data.get("version") != 1:
        return [((("version",) if data.get("format") == "knotlang-ir" else ("format",)),
                 f"not a knotlang IR version 1 document (format {data.get('format')!r}, version "
                 f"{data.get('version')!r}); this knotc reads version 1", VERSION_ERROR)]
    found = list(schema_errors(data, schema()))
    if found:
        return found
    return meaning_errors(data, deep)


def validate(data: Any, deep: bool = True) -> list[Diagnostic]:
    """Diagnostics for parsed IR data (no text to place them in: line 1). For backends."""
    return [Diagnostic(code, f"{show(path)}: {msg}") for path, msg, code in check_data(data, deep)]


def validate_text(text: str, deep: bool = True) -> tuple[Any, list[Diagnostic]]:
    """Parse and validate YAML or JSON IR text; diagnostics are placed on the offending values."""
    from .serialize import ReadError, loads

    try:
        data = loads(text)
    except ReadError as e:
        return None, [Diagnostic(READ_ERROR, e.message, e.line, e.column)]
    problems = check_data(data, deep)
    if not problems:
        return data, []
    marks = _marks(text)
    diags = []
    for path, msg, code in problems:
        line, col = _locate(marks, path)
        diags.append(Diagnostic(code, f"{show(path)}: {msg}", line, col))
    return data, sorted(diags, key=lambda d: (d.line, d.column, d.code))


def _marks(text: str) -> dict[PathT, tuple[int, int]]:
    """Line and column (1-based) of every value of a YAML/JSON text, by its path."""
    import yaml

    try:
        root = yaml.compose(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError:
        return {}
    out: dict[PathT, tuple[int, int]] = {}
    todo = [((), root)]
    while todo:
        path, node = todo.pop()
        if node is None:
            continue
        out[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
        if isinstance(node, yaml.MappingNode):
            for k, v in node.value:
                out.setdefault(path + (k.value,) + ("<key>",), (k.start_mark.line + 1, k.start_mark.column + 1))
                todo.append((path + (k.value,), v))
        elif isinstance(node, yaml.SequenceNode):
            for i, v in enumerate(node.value):
                todo.append((path + (i,), v))
    return out


def _locate(marks: dict, path: PathT) -> tuple[int, int]:
    while path and path not in marks:
        path = path[:-1]
    return marks.get(path, (1, 1))
