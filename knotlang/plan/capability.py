"""What a robot can do, for plan selection: hands, approach, motions, fixed ends, weights.

A capability is plain data so recipes and the command line can name a preset or
give a dict / YAML mapping::

    hands: 1
    approach: front           # front (the rope lies on a table) | rear | any
    motions: [T1, T2, T3, R3] # a SCARA arm
    fixed_ends: [E_r]         # clamped for the whole plan; or {E_r: clamp|weight|hold}
    op_weights: {CO_II: 2}    # cost of one move of an operation (default 1)
    weights: {transitions: 1, regrasps: 1, cost: 0}
    lexicographic: true       # order by N_t, then N_r, then cost (false: weighted sum)

A mapping may also say ``preset: scara`` and override single fields;
``front_only: true|false`` is accepted for ``approach: front|any``. A fixed end
never moves and anchors its terminal segment (a held grasp there needs no hand);
``clamp`` and ``weight`` cost nothing, ``hold`` (held by another hand, the
recipe language's ``fix r.E_r hold``) takes one of the hands for the whole plan.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from types import MappingProxyType
from typing import Any, Mapping

from ..diagnostics import Diagnostic, DiagnosticError
from .actions import MOTIONS

#: diagnostic code of an invalid capability description
BAD_CAPABILITY = "P001"

OPERATION_NAMES = ("UO_I", "UO_II", "UO_IV", "AO_III", "CO_I", "CO_II", "CO_IV")
CRITERIA = ("transitions", "regrasps", "cost")
APPROACH_MODES = ("front", "rear", "any")
FIX_KINDS = ("clamp", "weight", "hold")
_FIELDS = ("preset", "name", "hands", "approach", "front_only", "motions", "fixed_ends",
           "op_weights", "weights", "lexicographic")


class CapabilityError(DiagnosticError):
    """A capability description that is not valid; ``diagnostics`` say why."""


def _frozen(m: Mapping[str, float]) -> Mapping[str, float]:
    return MappingProxyType(dict(sorted(m.items())))


@dataclass(frozen=True)
class Capability:
    """A robot capability model.

    ``hands``: grasps it can hold at once. ``approach``: ``front`` (the rope lies
    on a table, so no gripper reaches it from the rear), ``rear`` or ``any``.
    ``motions``: the motions it can impose on a grasped point (a SCARA arm: T1,
    T2, T3, R3). ``fixed_ends``: end (``"E_r"``, or ``"rope.E_r"`` with several
    components) -> ``clamp`` | ``weight`` | ``hold``; a fixed end never moves and
    holds its terminal segment; ``hold`` uses up one hand.
    ``op_weights``: cost of one move of each operation; ``weights``: per-criterion
    weights (``transitions``, ``regrasps``, ``cost``) used when
    ``lexicographic`` is false; when true, plans are ordered by N_t, then N_r,
    then cost.
    """

    name: str = "custom"
    hands: int = 1
    approach: str = "front"
    motions: frozenset[str] = frozenset({"T1", "T2", "T3", "R3"})
    fixed_ends: Mapping[str, str] = field(default_factory=dict)
    op_weights: Mapping[str, float] = field(default_factory=dict)
    weights: Mapping[str, float] = field(default_factory=dict)
    lexicographic: bool = True

    def __post_init__(self) -> None:
        if self.approach not in APPROACH_MODES:
            raise ValueError(f"approach must be one of {APPROACH_MODES}, not {self.approach!r}")
        ends = self.fixed_ends
        if not isinstance(ends, Mapping):  # a plain collection of ends: all clamped
            ends = {e: "clamp" for e in ends}
        object.__setattr__(self, "motions", frozenset(self.motions))
        object.__setattr__(self, "fixed_ends", _frozen(ends))
        object.__setattr__(self, "op_weights", _frozen(self.op_weights))
        object.__setattr__(self, "weights", _frozen(self.weights))

    def __hash__(self) -> int:
        return hash((self.name, self.hands, self.approach, self.motions,
                     tuple(self.fixed_ends.items()), tuple(self.op_weights.items()),
                     tuple(self.weights.items()), self.lexicographic))

    @property
    def front_only(self) -> bool:
        return self.approach == "front"

    @property
    def sides(self) -> tuple[str, ...]:
        """The approach sides a gripper can take."""
        return {"front": ("front",), "rear": ("rear",), "any": ("front", "rear")}[self.approach]

    @property
    def free_hands(self) -> int:
        """Hands left for actions once the ``hold`` ends are held."""
        return self.hands - sum(1 for k in self.fixed_ends.values() if k == "hold")

    def op_weight(self, op: str) -> float:
        return float(self.op_weights.get(op, 1.0))

    def weight(self, criterion: str) -> float:
        return float(self.weights.get(criterion, 0.0 if criterion == "cost" else 1.0))

    def is_fixed(self, component: str, end: str, single: bool) -> bool:
        """Is ``end`` of ``component`` clamped? ``E_r`` alone names the only rope's end."""
        return f"{component}.{end}" in self.fixed_ends or (single and end in self.fixed_ends)

    def still_ends(self, components) -> frozenset[tuple[int, str]]:
        """The rope ends ``(component index, "E_l"|"E_r")`` of a state's ``components`` that
        this robot never moves: what a tying plan search must keep still."""
        single = len(components) == 1
        return frozenset((i, end) for i, c in enumerate(components) for end in ("E_l", "E_r")
                         if c.kind == "rope" and self.is_fixed(c.name, end, single))

    # -- construction -------------------------------------------------------
    @classmethod
    def preset(cls, name: str) -> "Capability":
        """``scara`` (one front-only hand), ``dual-arm``, ``hand``."""
        try:
            return PRESETS[name]
        except KeyError:
            raise CapabilityError([Diagnostic(
                BAD_CAPABILITY, f"unknown capability preset {name!r}",
                hint="presets: " + ", ".join(PRESET_NAMES))]) from None

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> "Capability":
        """Build from a mapping (see the module docstring); every problem is reported."""
        if not isinstance(data, Mapping):
            raise CapabilityError([_bad("a capability must be a mapping of fields")])
        diags: list[Diagnostic] = []
        for key in sorted(k for k in data if k not in _FIELDS):
            diags.append(_bad(f"unknown capability field {key!r}",
                              "fields: " + ", ".join(_FIELDS)))
        base = cls()
        if "preset" in data:
            if data["preset"] not in PRESETS:
                diags.append(_bad(f"unknown capability preset {data['preset']!r}",
                                  "presets: " + ", ".join(PRESET_NAMES)))
            else:
                base = PRESETS[data["preset"]]
        kw: dict[str, Any] = {}
        if "name" in data:
            kw["name"] = str(data["name"])
        elif "preset" not in data:
            kw["name"] = "custom"
        if "hands" in data:
            h = data["hands"]
            if isinstance(h, bool) or not isinstance(h, int) or h < 1:
                diags.append(_bad(f"hands must be a whole number >= 1, not {h!r}"))
            else:
                kw["hands"] = h
        for key in ("front_only", "lexicographic"):
            if key in data:
                if not isinstance(data[key], bool):
                    diags.append(_bad(f"{key} must be true or false, not {data[key]!r}"))
                elif key == "front_only":
                    kw["approach"] = "front" if data[key] else "any"
                else:
                    kw[key] = data[key]
        if "approach" in data:
            if data["approach"] not in APPROACH_MODES:
                diags.append(_bad(f"approach must be front, rear or any, not {data['approach']!r}"))
            elif "front_only" in data and kw.get("approach") != data["approach"]:
                diags.append(_bad("approach and front_only disagree"))
            else:
                kw["approach"] = data["approach"]
        if "motions" in data:
            ms = _str_list(data["motions"], "motions", diags)
            bad = [m for m in ms if m not in MOTIONS]
            if bad:
                diags.append(_bad(f"unknown motion(s) {', '.join(map(repr, bad))}",
                                  "motions: " + ", ".join(MOTIONS)))
            else:
                kw["motions"] = frozenset(ms)
        if "fixed_ends" in data:
            raw = data["fixed_ends"]
            if isinstance(raw, Mapping):
                ends = {str(k): v for k, v in raw.items()}
            else:
                ends = {e: "clamp" for e in _str_list(raw, "fixed_ends", diags)}
            bad = [e for e in ends if e.rsplit(".", 1)[-1] not in ("E_l", "E_r")]
            if bad:
                diags.append(_bad(f"fixed end(s) {', '.join(map(repr, bad))} are not ends",
                                  "write E_l, E_r, or <component>.E_r"))
            kinds = [k for k in ends.values() if k not in FIX_KINDS]
            if kinds:
                diags.append(_bad(f"fixed end kind(s) {', '.join(map(repr, kinds))} unknown",
                                  "kinds: " + ", ".join(FIX_KINDS)))
            if not bad and not kinds:
                kw["fixed_ends"] = ends
        if "op_weights" in data:
            kw["op_weights"] = _weights(data["op_weights"], "op_weights", OPERATION_NAMES, diags)
        if "weights" in data:
            kw["weights"] = _weights(data["weights"], "weights", CRITERIA, diags)
        if not diags:
            out = replace(base, **kw)
            if out.free_hands < 1:
                diags.append(_bad(f"{out.hands} hand(s) cannot hold "
                                  f"{out.hands - out.free_hands} end(s) and still move the rope"))
        if diags:
            raise CapabilityError(diags)
        return out

    @classmethod
    def from_yaml(cls, text: str) -> "Capability":
        """Parse YAML text; a bare preset name (``scara``) is accepted too."""
        import yaml  # lazy: only needed when a capability file is read

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            mark = getattr(exc, "problem_mark", None)
            line, col = (mark.line + 1, mark.column + 1) if mark else (1, 1)
            raise CapabilityError([Diagnostic(BAD_CAPABILITY, f"not valid YAML: "
                                              f"{getattr(exc, 'problem', None) or exc}",
                                              line, col)]) from None
        if isinstance(data, str):
            return cls.preset(data.strip())
        return cls.from_dict(data if data is not None else {})

    def to_dict(self) -> dict[str, Any]:
        return {"name": self.name, "hands": self.hands, "approach": self.approach,
                "motions": sorted(self.motions), "fixed_ends": dict(self.fixed_ends),
                "op_weights": dict(self.op_weights), "weights": dict(self.weights),
                "lexicographic": self.lexicographic}


def _bad(msg: str, hint: str | None = None) -> Diagnostic:
    return Diagnostic(BAD_CAPABILITY, msg, hint=hint)


def _str_list(v: Any, key: str, diags: list[Diagnostic]) -> list[str]:
    if isinstance(v, str):
        v = [v]
    if not isinstance(v, (list, tuple)) or not all(isinstance(x, str) for x in v):
        diags.append(_bad(f"{key} must be a list of names, not {v!r}"))
        return []
    return list(v)


def _weights(v: Any, key: str, names: tuple[str, ...], diags: list[Diagnostic]) -> dict[str, float]:
    if not isinstance(v, Mapping):
        diags.append(_bad(f"{key} must map names to numbers, not {v!r}"))
        return {}
    out = {}
    for k, w in v.items():
        if k not in names:
            diags.append(_bad(f"unknown {key} entry {k!r}", "names: " + ", ".join(names)))
        elif isinstance(w, bool) or not isinstance(w, (int, float)) or w < 0:
            diags.append(_bad(f"{key}[{k}] must be a number >= 0, not {w!r}"))
        else:
            out[k] = float(w)
    return out


PRESET_NAMES = ("scara", "dual-arm", "hand")

PRESETS: dict[str, Capability] = {
    # Wakamatsu §3.4 / §6: one SCARA arm over a table: planar motions plus lift
    "scara": Capability("scara", hands=1, approach="front",
                        motions=frozenset({"T1", "T2", "T3", "R3"})),
    # two 6-DOF arms holding the rope above the table: both sides reachable
    "dual-arm": Capability("dual-arm", hands=2, approach="any", motions=frozenset(MOTIONS)),
    # Yamakawa's one-handed high-speed hand: knots in the air, wrist rotations
    "hand": Capability("hand", hands=1, approach="any", motions=frozenset(MOTIONS)),
}
