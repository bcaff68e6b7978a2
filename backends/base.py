"""The backend interface: what every robot kind implements, and how ``knotc`` finds them.

A backend turns the robot-agnostic IR (``knotlang.ir``) into a
:class:`~knotlang.trajectory.types.Program` for one robot model, or refuses a
step with a located diagnostic that names it. Backends are found through the
``knotlang.backends`` entry-point group (``name = "package.module:Class"``), so a
third party adds a robot by shipping a package with such an entry point
(``docs/backends.md``). The shipped backends are listed there too, and also in
:data:`BUILTIN` so that a source checkout that was never installed still finds
them.

Contract of :meth:`Backend.lower`:

* it returns a program whose trajectories respect the robot's limits (the
  compiler re-checks with ``knotlang.trajectory.verify`` before writing);
* every IR grasp point the robot touches becomes a ``GraspTarget`` (tool,
  time, point), checked by forward kinematics to 1 mm;
* it never sets ruckig intermediate waypoints (the free build sends those to
  a cloud service); use ``knotlang.trajectory.follow``;
* a step it cannot do raises :class:`BackendRefusal` (:func:`refuse`).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, ClassVar, Mapping

from ..diagnostics import Diagnostic, DiagnosticError
from ..recipe.ast import SKILLS
from .robot import BAD_ROBOT, RobotError, RobotModel, read_robot

if TYPE_CHECKING:  # heavy or not-yet-imported types, for annotations only
    import numpy as np

    from ..trajectory.types import JointTrajectory, Program

#: entry-point group through which backends are found
GROUP = "knotlang.backends"
#: diagnostic codes (docs/diagnostics.md)
UNKNOWN_BACKEND = "B002"
REFUSED = "B010"  # the robot cannot do a step (hands, approach, motion)
UNREACHABLE = "B011"  # a point lies outside the workspace or the joint limits
BAD_INPUT = "B012"  # the IR lacks something the backend needs

#: the shipped backends (also registered as entry points in pyproject.toml)
BUILTIN: dict[str, str] = {
    "dual-arm": "knotlang.backends.dual_arm:DualArmBackend",
    "hand": "knotlang.backends.hand:HandBackend",
    "scara": "knotlang.backends.scara:ScaraBackend",
}


class BackendError(DiagnosticError):
    """No such backend, or it cannot be loaded."""


class BackendRefusal(DiagnosticError):
    """The backend cannot realize a step; the diagnostic names the step and says why."""


def refuse(message: str, *, step: int | None = None, line: int = 1, column: int = 1,
           code: str = REFUSED, hint: str | None = None, length: int = 1) -> BackendRefusal:
    """A refusal to raise: ``step`` (0-based) is named in the message as ``step N``.

    ``line``/``column`` locate the step in the recipe when the IR carries the
    source position of its steps.
    """
    msg = message if step is None else f"step {step + 1}: {message}"
    return BackendRefusal([Diagnostic(code, msg, line, column, length=length, hint=hint)])


def work_centre(points) -> tuple[float, float]:
    """The middle of the box round the table points ``points`` (arrays, x and y first): where
    a backend whose robot may be placed (``auto``) puts the work in the robot's reach."""
    import numpy as np

    xy = np.vstack([np.asarray(p, dtype=float).reshape(-1, np.shape(p)[-1])[:, :2] for p in points])
    mid = 0.5 * (xy.min(axis=0) + xy.max(axis=0))
    return float(mid[0]), float(mid[1])


@dataclass(frozen=True)
class LowerOptions:
    """Options of one compilation that a backend may honour."""

    sample_period: float | None = None  # override the robot model's
    verify: bool = True
    figures: bool = False  # also compute stop-and-go baselines and curved bounds (benchmark)


class Backend(ABC):
    """One robot kind. Subclasses set the class attributes and implement two methods.

    ``name``: the ``--backend`` name; ``robot_file``: the default model in
    ``knotlang/backends/robots/``; ``capability``: the
    ``knotlang.plan.capability`` preset used to realize plans.
    """

    name: ClassVar[str]
    robot_file: ClassVar[str]
    capability: ClassVar[str]
    description: ClassVar[str] = ""
    #: skills whose carried rope the IR must pass *over* what it crosses (the gripper works
    #: from above the table: Wakamatsu's front approach); the IR is lowered with these
    #: (``knotlang.ir.lower.Options.front``). Default: every skill.
    front_skills: ClassVar[frozenset[str]] = frozenset(SKILLS)

    # -- robot model ------------------------------------------------------
    def load_robot(self, path: str | Path | None = None) -> RobotModel:
        """The model in ``path`` or the shipped default, checked by :meth:`check_robot`."""
        robot = read_robot(path, self.robot_file)
        diags = []
        if robot.backend != self.name:
            line, col = robot.mark("backend")
            diags.append(Diagnostic(BAD_ROBOT, f"this robot model is for backend "
                                    f"{robot.backend!r}, not {self.name!r}", line, col))
        diags += self.check_robot(robot)
        if diags:
            raise RobotError(diags, robot.source, _text_of(path))
        return robot

    def check_robot(self, robot: RobotModel) -> list[Diagnostic]:
        """Backend-specific checks (kinematics keys, joint set); located via ``robot.mark``."""
        return []

    # -- lowering ---------------------------------------------------------
    @abstractmethod
    def lower(self, ir: Any, robot: RobotModel, options: LowerOptions = LowerOptions()) -> "Program":
        """The program for ``ir`` on ``robot``; raise :class:`BackendRefusal` for a step it cannot do."""

    # -- kinematics for verification -------------------------------------
    @abstractmethod
    def forward_kinematics(self, robot: RobotModel, trajectory: "JointTrajectory",
                           positions: "np.ndarray") -> Mapping[str, "np.ndarray"]:
        """Named points (M x 3, metres, table frame) at joint ``positions`` (M x n).

        Keys include every tool name used by the program's grasp targets and
        gripper events; every returned point is also checked for table
        clearance, so return the points that must stay above the table
        (tool tip, finger tips, link ends that can come low).
        """

    def tools(self, robot: RobotModel, trajectory: "JointTrajectory") -> list[str]:
        """Tool names that ``trajectory`` moves (keys of :meth:`forward_kinematics`).

        Their Cartesian velocity, acceleration and jerk are checked against
        ``robot.cartesian``, and grasp targets naming them are checked on this
        trajectory. Default: the robot's one gripper.
        """
        return [robot.gripper.name]

    def model_from_json(self, data: Mapping[str, Any]) -> RobotModel:
        """The model a program file carries (``RobotModel.to_json``), for ``knotc verify``."""
        from .robot import model_from_json

        return model_from_json(data)


def _text_of(path: str | Path | None) -> str | None:
    if path is None:
        return None
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return None


# --------------------------------------------------------------------------
# discovery
# --------------------------------------------------------------------------

def registered() -> dict[str, str]:
    """Backend name -> ``module:Class``: built-ins, then entry points (which may add or replace)."""
    from importlib.metadata import entry_points

    out = dict(BUILTIN)
    for ep in entry_points(group=GROUP):
        out[ep.name] = ep.value
    return dict(sorted(out.items()))


def get_backend(name: str) -> Backend:
    """An instance of the backend called ``name``; :class:`BackendError` (B002) if none loads."""
    from importlib import import_module

    table = registered()
    if name not in table:
        raise BackendError([Diagnostic(UNKNOWN_BACKEND, f"unknown backend {name!r}",
                                       hint="backends: " + ", ".join(table))])
    target = table[name]
    mod_name, _, attr = target.partition(":")
    try:
        obj = import_module(mod_name)
        for part in attr.split(".") if attr else ():
            obj = getattr(obj, part)
    except (ImportError, AttributeError) as exc:
        raise BackendError([Diagnostic(UNKNOWN_BACKEND, f"backend {name!r} ({target}) cannot be "
                                       f"loaded: {exc}")]) from None
    backend = obj() if isinstance(obj, type) else obj
    if not isinstance(backend, Backend):
        raise BackendError([Diagnostic(UNKNOWN_BACKEND, f"backend {name!r} ({target}) is not a "
                                       "knotlang.backends.base.Backend")])
    return backend


def available() -> list[str]:
    """Names of the backends that load (for help texts and ``--backend`` choices)."""
    out = []
    for name in registered():
        try:
            get_backend(name)
        except BackendError:
            continue
        out.append(name)
    return out
