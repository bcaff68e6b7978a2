"""Two serial arms in one table frame: the dual-arm robot model, IK along paths, clearance.

Built from the ``kinematics`` section of a dual-arm robot file (see
``backends/robots/dual_arm.yaml``): one chain shared by both arms, a mount
(``base``) and ``home`` posture per arm, capsules wrapping the links, the
clearance the arms must keep. :func:`check` reports every problem of that
section as a located ``B001`` diagnostic.

Tool poses are *grasp poses*: the jaws point straight down and close across
the rope, so a pose is a point and a yaw (:func:`.frames.tool_down`). A
parallel gripper is symmetric, so a yaw and the yaw plus pi are the same
grasp; :meth:`Arm.follow` picks, per path, the one its flange can turn to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping, Sequence

import numpy as np

from ...diagnostics import Diagnostic
from ..robot import BAD_ROBOT, RobotModel
from .capsules import clearance
from .frames import rpy, tool_down, transform
from .serial import Joint, SerialChain

ARMS = ("left", "right")
#: largest joint change between consecutive path samples: more is a posture flip (rad)
MAX_JOINT_STEP = 0.2
#: null-space iterations per path sample: the posture relaxes towards home as the arm moves
SETTLE = 3


class PathIKError(ValueError):
    """A path the arm cannot follow: ``index`` of the first sample it misses, and why."""

    def __init__(self, message: str, index: int):
        super().__init__(message)
        self.index = index


@dataclass(frozen=True)
class Arm:
    """One arm: its chain (world = table frame), home posture and capsules."""

    name: str
    chain: SerialChain
    home: np.ndarray
    capsule_points: tuple[int, ...]  # indices into SerialChain.points (skeleton)
    radii: np.ndarray

    @property
    def joint_names(self) -> list[str]:
        return self.chain.joint_names

    def skeleton(self, q: np.ndarray) -> np.ndarray:
        """Capsule axis points (M x (k + 1) x 3) for configurations ``q`` (M x n)."""
        return self.chain.points_many(np.atleast_2d(q))[:, list(self.capsule_points)]

    def tool_points(self, q: np.ndarray) -> np.ndarray:
        return self.chain.poses(np.atleast_2d(q))[1][:, -1]

    def pose(self, point: Sequence[float], yaw: float, seeds: Sequence[np.ndarray]):
        """IK of one grasp pose (point, jaw yaw), trying ``yaw`` and ``yaw + pi``."""
        best = None
        for y in _yaws(yaw):
            r = self.chain.solve(transform(point, tool_down(y)), list(seeds) + [self.home],
                                 rest=self.home)
            if r.ok:
                return r
            if best is None or r.position_error < best.position_error:
                best = r
        return best

    def follow(self, points: np.ndarray, yaws: np.ndarray, q0: np.ndarray) -> np.ndarray:
        """IK along a densely sampled path (N x 3 points, N yaws), starting at configuration ``q0``.

        Each sample is solved from the previous solution, so the joints move
        continuously; the yaw branch (yaw or yaw + pi) is the one ``q0``'s tool
        has. Raises :class:`PathIKError` at the first sample it cannot reach
        or where the joints would jump.
        """
        yaw0 = _tool_yaw(self.chain.fk(q0))
        shift = 0.0 if abs(_wrap(yaws[0] - yaw0)) <= math.pi / 2 else math.pi
        out = np.empty((len(points), self.chain.dof))
        q = np.asarray(q0, dtype=float)
        for i, (p, y) in enumerate(zip(points, yaws)):
            if i == 0:  # a path starts where the arm is: keep its configuration exactly
                r0 = self.chain.ik(transform(p, tool_down(float(y) + shift)), q, max_iter=1)
                if r0.ok and r0.iterations == 1:
                    out[0] = q
                    continue
            # tight tolerances: the joint spline through these samples must not jitter
            r = self.chain.ik(transform(p, tool_down(float(y) + shift)), q, rest=self.home, max_iter=60,
                              settle=SETTLE, pos_tol=1e-8, rot_tol=1e-7)
            if not r.ok:
                raise PathIKError(f"the {self.name} arm cannot reach ({p[0]:.3f}, {p[1]:.3f}, "
                                  f"{p[2]:.3f}) m with the jaws down", i)
            if i and float(np.abs(r.q - q).max()) > MAX_JOINT_STEP:
                raise PathIKError(f"the {self.name} arm would have to flip its posture near "
                                  f"({p[0]:.3f}, {p[1]:.3f}, {p[2]:.3f}) m", i)
            q = r.q
            out[i] = q
        return out


def _wrap(a: float) -> float:
    return (a + math.pi) % (2 * math.pi) - math.pi


def _yaws(yaw: float) -> tuple[float, float]:
    return (yaw, yaw + math.pi) if yaw <= 0 else (yaw, yaw - math.pi)


def _tool_yaw(t: np.ndarray) -> float:
    """Jaw direction of a tool pose (angle of tool x in the table plane)."""
    return math.atan2(float(t[1, 0]), float(t[0, 0]))


@dataclass(frozen=True)
class ArmPair:
    """The two arms, the clearance they keep, and the travel height."""

    arms: dict[str, Arm]
    clearance: float
    travel_height: float

    @property
    def joint_names(self) -> list[str]:
        return self.arms["left"].joint_names + self.arms["right"].joint_names

    def split(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(left, right) parts of configurations ``q`` (M x 14)."""
        n = self.arms["left"].chain.dof
        q = np.atleast_2d(q)
        return q[:, :n], q[:, n:]

    def gap(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Smallest capsule gap between the arms (M) and the link pair attaining it (M x 2)."""
        ql, qr = self.split(q)
        a, b = self.arms["left"], self.arms["right"]
        return clearance(a.skeleton(ql), a.radii, b.skeleton(qr), b.radii)

    def points(self, q: np.ndarray) -> dict[str, np.ndarray]:
        """Tool points and every capsule axis point of both arms (for FK checks and clearance)."""
        ql, qr = self.split(q)
        out: dict[str, np.ndarray] = {}
        for name, qa in (("left", ql), ("right", qr)):
            arm = self.arms[name]
            sk = arm.skeleton(qa)
            out[name] = arm.tool_points(qa)
            for k in range(sk.shape[1] - 1):  # the last capsule point is the tool itself
                out[f"{name}_link{k}"] = sk[:, k]
        return out

    def leading_tool(self, q: np.ndarray) -> np.ndarray:
        """Tool points (M x 3) of the arm whose tool travels further over the rows ``q``.

        The timing core checks the Cartesian limits on one tool point per move.
        A move either moves one arm (the other rests: its tool is still) or
        both along straight lines parametrized together, where the other tool
        follows the same profile scaled by its shorter length; so the limits
        hold for both tools when they hold for the one that travels further.
        """
        ql, qr = self.split(q)
        tl = self.arms["left"].tool_points(ql)
        tr = self.arms["right"].tool_points(qr)
        dl = float(np.sum(np.linalg.norm(np.diff(tl, axis=0), axis=1))) if len(tl) > 1 else 0.0
        dr = float(np.sum(np.linalg.norm(np.diff(tr, axis=0), axis=1))) if len(tr) > 1 else 0.0
        return tl if dl >= dr else tr

    @classmethod
    def from_robot(cls, robot: RobotModel) -> "ArmPair":
        kin = robot.kinematics
        limits = robot.limits
        tool_spec = kin.get("tool", {})
        tool = transform(tool_spec.get("xyz", (0, 0, 0)),
                         rpy(*(math.radians(v) for v in tool_spec.get("rpy", (0, 0, 0)))))
        arms = {}
        shift = placement_offset(robot)
        for name in ARMS:
            spec = kin["arms"][name]
            base = transform(np.asarray(spec["base"]["xyz"], dtype=float) + [shift[0], shift[1], 0.0],
                             rpy(*(math.radians(v) for v in spec["base"].get("rpy", (0, 0, 0)))))
            joints = []
            for link in kin["chain"]:
                jn = f"{name}_{link['joint']}"
                lo, hi = limits[jn].position
                ax = np.asarray(link["axis"], dtype=float)
                joints.append(Joint(jn, transform(link["xyz"], rpy(*(math.radians(v) for v in
                                                                    link.get("rpy", (0, 0, 0))))),
                                    ax / np.linalg.norm(ax), lo, hi))
            weights = np.asarray(kin.get("posture_weights", [1.0] * len(joints)), dtype=float)
            chain = SerialChain(name, base, tuple(joints), tool, weights)
            names = ["base"] + [str(link["joint"]) for link in kin["chain"]] + ["tool"]
            caps = kin["capsules"]
            idx = [names.index(str(caps[0]["from"]))] + [names.index(str(c["to"])) for c in caps]
            home = np.radians(np.asarray(spec["home"], dtype=float))
            # the written home is rounded: polish it to the exact jaws-down pose it is near,
            # so every path starts from a pose the path IK reproduces
            t = chain.fk(home)
            polished = chain.ik(transform(t[:3, 3], tool_down(_tool_yaw(t))), home, rest=home)
            if polished.ok:
                home = polished.q
            arms[name] = Arm(name, chain, home, tuple(idx),
                             np.array([float(c["radius"]) for c in caps]))
        return cls(arms, float(kin.get("clearance", 0.01)), float(kin.get("travel_height", 0.12)))


# --------------------------------------------------------------------------
# checking the kinematics section
# --------------------------------------------------------------------------

def _vec(v: Any, n: int = 3) -> bool:
    return (isinstance(v, list) and len(v) == n
            and all(isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) for x in v))


def placement_offset(robot: RobotModel) -> tuple[float, float]:
    """How far both shoulders are moved on the table from where the model puts them (m): the
    resolved ``kinematics.placement`` (``auto`` is resolved by the backend, per program)."""
    got = robot.kinematics.get("placement", [0.0, 0.0])
    return (0.0, 0.0) if got == "auto" else (float(got[0]), float(got[1]))


def check(robot: RobotModel) -> list[Diagnostic]:
    """Every problem of a dual-arm ``kinematics`` section, located on its YAML line."""
    kin = robot.kinematics
    diags: list[Diagnostic] = []

    def bad(msg: str, *path: Any, hint: str | None = None) -> None:
        line, col = robot.mark("kinematics", *path)
        diags.append(Diagnostic(BAD_ROBOT, msg, line, col, hint=hint))

    fields = ("chain", "tool", "posture_weights", "arms", "capsules", "clearance", "travel_height",
              "placement", "work_centre")
    for key in sorted((k for k in kin if k not in fields), key=str):
        bad(f"unknown dual-arm kinematics field {key!r}", key, hint="fields: " + ", ".join(fields))
    placement = kin.get("placement", [0.0, 0.0])
    if placement != "auto" and not _vec(placement, 2):
        bad(f"kinematics.placement must be auto or [dx, dy] (m), not {placement!r}", "placement")
    if "work_centre" in kin and not _vec(kin["work_centre"], 2):
        bad("kinematics.work_centre must be [x, y] (m)", "work_centre")
    chain = kin.get("chain")
    jnames: list[str] = []
    if not isinstance(chain, list) or not chain:
        bad("kinematics.chain must list the arm's joints", "chain")
        chain = []
    for i, link in enumerate(chain):
        if not isinstance(link, Mapping) or not isinstance(link.get("joint"), str):
            bad("a chain entry needs joint (its name without the arm prefix)", "chain", i)
            continue
        jnames.append(link["joint"])
        if not _vec(link.get("xyz")):
            bad(f"chain joint {link['joint']}: xyz must be [x, y, z] in metres", "chain", i)
        ax = link.get("axis")
        if not _vec(ax) or float(np.linalg.norm(ax)) < 1e-9:
            bad(f"chain joint {link['joint']}: axis must be a non-zero [x, y, z]", "chain", i)
        if "rpy" in link and not _vec(link["rpy"]):
            bad(f"chain joint {link['joint']}: rpy must be [roll, pitch, yaw] in degrees", "chain", i)
    pw = kin.get("posture_weights")
    if pw is not None and (not _vec(pw, len(jnames)) or min(pw) < 0):
        bad(f"posture_weights must give {len(jnames)} numbers >= 0", "posture_weights")
    tool = kin.get("tool", {})
    if not isinstance(tool, Mapping) or ("xyz" in tool and not _vec(tool["xyz"])) or \
            ("rpy" in tool and not _vec(tool["rpy"])):
        bad("tool must be {xyz: [m, m, m], rpy: [deg, deg, deg]}", "tool")
    arms = kin.get("arms")
    if not isinstance(arms, Mapping) or sorted(arms) != sorted(ARMS):
        bad("kinematics.arms must have exactly a left and a right arm", "arms")
        arms = {k: v for k, v in (arms or {}).items() if k in ARMS} if isinstance(arms, Mapping) else {}
    known = set(robot.joint_names)
    for name in ARMS:
        spec = arms.get(name)
        if spec is None:
            continue
        if not isinstance(spec, Mapping):
            bad(f"arms.{name} must be a mapping with base and home", "arms", name)
            continue
        base = spec.get("base")
        if not isinstance(base, Mapping) or not _vec(base.get("xyz")) or \
                ("rpy" in base and not _vec(base["rpy"])):
            bad(f"arms.{name}.base must be {{xyz: [m, m, m], rpy: [deg, deg, deg]}}", "arms", name, "base")
        if not _vec(spec.get("home"), len(jnames)):
            bad(f"arms.{name}.home must give {len(jnames)} joint values (deg)", "arms", name, "home")
        missing = [f"{name}_{j}" for j in jnames if f"{name}_{j}" not in known]
        if missing:
            bad(f"the joints list lacks {', '.join(missing)}", "arms", name,
                hint="every chain joint needs <arm>_<joint> in joints, with its limits")
        elif _vec(spec.get("home"), len(jnames)):
            for j, v in zip(jnames, spec["home"]):
                lo, hi = robot.limits[f"{name}_{j}"].position
                if not lo <= math.radians(v) <= hi:
                    bad(f"arms.{name}.home: {name}_{j} = {v} deg is outside its range", "arms", name, "home")
    extra = sorted(known - {f"{a}_{j}" for a in ARMS for j in jnames})
    if extra and jnames:
        line, col = robot.mark("joints")
        diags.append(Diagnostic(BAD_ROBOT, f"joints {', '.join(extra)} belong to no arm's chain", line, col))
    caps = kin.get("capsules")
    names = ["base"] + jnames + ["tool"]
    if not isinstance(caps, list) or not caps:
        bad("kinematics.capsules must list the links' capsules", "capsules")
    else:
        prev = None
        for i, c in enumerate(caps):
            if not isinstance(c, Mapping) or c.get("from") not in names or c.get("to") not in names:
                bad("a capsule needs from and to (base, a chain joint or tool)", "capsules", i,
                    hint="points: " + ", ".join(names))
                continue
            r = c.get("radius")
            if not isinstance(r, (int, float)) or isinstance(r, bool) or not r > 0:
                bad("a capsule radius must be a number > 0 (m)", "capsules", i)
            if prev is not None and c["from"] != prev:
                bad("capsules must join up: each starts where the previous one ends", "capsules", i)
            prev = c["to"]
    for key, lo in (("clearance", 0.0), ("travel_height", 0.0)):
        v = kin.get(key)
        if v is not None and (not isinstance(v, (int, float)) or isinstance(v, bool) or not v > lo):
            bad(f"kinematics.{key} must be a number > 0 (m)", key)
    return diags
