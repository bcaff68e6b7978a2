"""Simulation parameters: the rope, contacts, the grippers' motion and the run's bounds.

The shipped defaults (``rope_6mm.yaml`` next to this module) behave like a 6 mm
braided rope; ``knotc simulate --sim-config FILE`` reads a file of the same
shape in which every key is optional (left-out keys keep the defaults). A bad
file is a located diagnostic (``M001``), never a traceback. ``docs/simulation.md``
explains every key.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

from ..diagnostics import Diagnostic, DiagnosticError

#: diagnostic codes of the simulator (docs/simulation.md)
BAD_CONFIG = "M001"
NO_MUJOCO = "M010"
BAD_INPUT = "M011"
OUT_OF_TIME = "M020"
DEFAULTS_FILE = Path(__file__).with_name("rope_6mm.yaml")


class ConfigError(DiagnosticError):
    """A sim config that cannot be used; ``source``/``text`` locate its diagnostics."""

    def __init__(self, diagnostics: list[Diagnostic], source: str, text: str | None, status: int = 1):
        super().__init__(diagnostics, status)
        self.source, self.text = source, text


@dataclass(frozen=True)
class Rope:
    segment: float = 0.01
    diameter: float | None = None
    mass_per_length: float = 0.025
    bend_stiffness: float = 1.0e-4
    twist_stiffness: float = 5.0e-5
    damping: float = 0.002
    friction: float = 0.4


@dataclass(frozen=True)
class Contact:
    table_friction: float = 0.5
    solref: tuple[float, float] = (0.004, 1.0)


@dataclass(frozen=True)
class Gripper:
    speed: float = 0.15
    lift_speed: float = 0.10
    settle: float = 0.6
    grasp_time: float = 0.15
    under_lift: float = 0.06
    under_pass: float = 0.012
    under: str = "lift"
    release_height: float | None = None
    overshoot: float = 0.0


@dataclass(frozen=True)
class Weight:
    mass: float = 0.2


@dataclass(frozen=True)
class Simulation:
    timestep: float = 0.002
    max_steps: int = 400000
    perturbation: float = 0.01
    wavelength: float = 0.25


@dataclass(frozen=True)
class SimConfig:
    rope: Rope = Rope()
    contact: Contact = Contact()
    gripper: Gripper = Gripper()
    weight: Weight = Weight()
    simulation: Simulation = Simulation()

    def to_json(self) -> dict[str, Any]:
        return {f.name: {g.name: (list(v) if isinstance(v := getattr(getattr(self, f.name), g.name), tuple)
                                  else v)
                         for g in fields(getattr(self, f.name))}
                for f in fields(self)}


#: keys whose value may be null
_NULLABLE = {("rope", "diameter"), ("gripper", "release_height")}
#: keys that must be > 0 (the rest of the numbers must be >= 0)
_POSITIVE = {("rope", "segment"), ("rope", "diameter"), ("rope", "mass_per_length"),
             ("gripper", "speed"), ("gripper", "lift_speed"), ("weight", "mass"),
             ("simulation", "timestep"), ("simulation", "max_steps"), ("simulation", "wavelength"),
             ("gripper", "under_lift"), ("gripper", "under_pass")}
_CHOICES = {("gripper", "under"): ("lift", "literal")}


def _number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def load(path: str | Path | None = None) -> SimConfig:
    """The shipped defaults, overridden by the file at ``path`` when given."""
    base = _parse(DEFAULTS_FILE.read_text(encoding="utf-8"), str(DEFAULTS_FILE), SimConfig())
    if path is None:
        return base
    try:
        text = Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError([Diagnostic(BAD_CONFIG, f"cannot read the sim config: {exc}")],
                          str(path), None, status=2) from None
    return _parse(text, str(path), base)


def _parse(text: str, source: str, base: SimConfig) -> SimConfig:
    from ..backends.robot import RobotError, _compose

    try:
        data, marks = _compose(text, source)
    except RobotError as exc:  # YAML syntax: same location, the simulator's code
        raise ConfigError([replace(d, code=BAD_CONFIG) for d in exc.diagnostics], source, text) from None
    diags: list[Diagnostic] = []

    def bad(msg: str, *key: Any) -> None:
        p = tuple(key)
        while p and p not in marks:
            p = p[:-1]
        line, col = marks.get(p, (1, 1))
        diags.append(Diagnostic(BAD_CONFIG, msg, line, col))

    if data is None:
        return base
    if not isinstance(data, dict):
        raise ConfigError([Diagnostic(BAD_CONFIG, "a sim config is a mapping of sections "
                                      "(rope, contact, gripper, weight, simulation)")], source, text)
    sections = {f.name: getattr(base, f.name) for f in fields(base)}
    for name in sorted(data, key=str):
        if name not in sections:
            bad(f"unknown section {name!r} (sections: {', '.join(sections)})", name)
            continue
        body = data[name]
        if body is None:
            continue
        if not isinstance(body, dict):
            bad(f"section {name!r} must be a mapping of keys", name)
            continue
        cur = sections[name]
        known = {f.name: f for f in fields(cur)}
        changes: dict[str, Any] = {}
        for key in sorted(body, key=str):
            val = body[key]
            where = (name, key)
            if key not in known:
                bad(f"unknown key {name}.{key} (keys: {', '.join(known)})", *where)
                continue
            default = getattr(cur, key)
            if val is None:
                if where in _NULLABLE:
                    changes[key] = None
                else:
                    bad(f"{name}.{key} must be given a value", *where)
                continue
            if where in _CHOICES:
                if val not in _CHOICES[where]:
                    bad(f"{name}.{key} must be one of {', '.join(_CHOICES[where])}", *where)
                else:
                    changes[key] = val
                continue
            if isinstance(default, tuple):
                if not (isinstance(val, list) and len(val) == len(default) and all(map(_number, val))
                        and all(v > 0 for v in val)):
                    bad(f"{name}.{key} must be a list of {len(default)} numbers > 0", *where)
                else:
                    changes[key] = tuple(float(v) for v in val)
                continue
            if not _number(val):
                bad(f"{name}.{key} must be a number", *where)
                continue
            if where in _POSITIVE and val <= 0 or val < 0:
                bad(f"{name}.{key} must be {'> 0' if where in _POSITIVE else '>= 0'}", *where)
                continue
            changes[key] = int(val) if key == "max_steps" else float(val)
        sections[name] = replace(cur, **changes)
    if diags:
        raise ConfigError(diags, source, text)
    cfg = SimConfig(**sections)
    if cfg.gripper.under_pass >= cfg.gripper.under_lift:
        raise ConfigError([Diagnostic(BAD_CONFIG, "gripper.under_pass must be below gripper.under_lift "
                                      "(the carried rope passes beneath the lifted strand)",
                                      *marks.get(("gripper", "under_pass"), (1, 1)))], source, text)
    return cfg
