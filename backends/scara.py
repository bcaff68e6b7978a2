"""The SCARA backend: one 4-axis arm over the table, one hand (Wakamatsu §3.4, §6).

Wakamatsu's Theorem 2: a SCARA arm (translations T1-T3, rotation R3) can do
every action of a plan on a table, one grasp at a time, when the parts that
must be held still are held by something else -- in their experiments a
clamped end and a weight. So the one-hand realization comes from
``knotlang.plan.select.realize`` with the ``scara`` capability and the
recipe's fixed ends; an action that needs a held grasp no fixture provides
gets a weight on that rope part (recorded in the program's ``fixtures``), and
a plan that needs more than one moving grasp or a rear approach is refused
with the step and the reason.

Each step is one carry (``scara_motion``): descend, close, the IR's pieces
(lift, table path, lower), open, ascend; travel between steps at the carry
height. Analytic IK (``scara_arm``), one elbow branch per carry, roll
unwrapped. Timing by ``knotlang.trajectory``.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from ..diagnostics import Diagnostic
from .base import Backend, LowerOptions
from .robot import BAD_ROBOT, RobotModel

if TYPE_CHECKING:
    import numpy as np

    from ..trajectory.types import JointTrajectory, Program
    from .scara_motion import Carry

_KIN_KEYS = ("link1", "link2", "tip_z_top", "base", "work_centre", "roll_offset", "elbow")
_JOINT_TYPES = ("revolute", "revolute", "prismatic", "revolute")


def _num(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _pair(v: Any) -> bool:
    return isinstance(v, (list, tuple)) and len(v) == 2 and all(map(_num, v))


class ScaraBackend(Backend):
    """A 4-axis SCARA arm (J1, J2 revolute, J3 prismatic z, J4 roll) with one gripper."""

    name = "scara"
    robot_file = "scara.yaml"
    capability = "scara"
    description = "one SCARA arm over the table (Epson LS6-B602-like by default)"

    # -- robot model ------------------------------------------------------
    def check_robot(self, robot: RobotModel) -> list[Diagnostic]:
        out: list[Diagnostic] = []
        kin = robot.kinematics

        def bad(msg: str, *path: Any) -> None:
            line, col = robot.mark(*path)
            out.append(Diagnostic(BAD_ROBOT, msg, line, col))

        for k in sorted((k for k in kin if k not in _KIN_KEYS), key=str):
            bad(f"unknown SCARA kinematics field {k!r} (fields: {', '.join(_KIN_KEYS)})",
                "kinematics", k)
        for k in ("link1", "link2"):
            if not (_num(kin.get(k)) and kin[k] > 0):
                bad(f"kinematics.{k} must be a length > 0 (m), not {kin.get(k)!r}", "kinematics", k)
        if not _num(kin.get("tip_z_top")):
            bad(f"kinematics.tip_z_top must be a height (m), not {kin.get('tip_z_top')!r}",
                "kinematics", "tip_z_top")
        base = kin.get("base", "auto")
        if base != "auto" and not _pair(base):
            bad(f"kinematics.base must be auto or [x, y] (m), not {base!r}", "kinematics", "base")
        if "work_centre" in kin and not _pair(kin["work_centre"]):
            bad("kinematics.work_centre must be [x, y] (m)", "kinematics", "work_centre")
        if "roll_offset" in kin and not _num(kin["roll_offset"]):
            bad("kinematics.roll_offset must be an angle (rad)", "kinematics", "roll_offset")
        if kin.get("elbow", "auto") not in ("auto", "left", "right"):
            bad(f"kinematics.elbow must be auto, left or right, not {kin.get('elbow')!r}",
                "kinematics", "elbow")
        types = tuple(j.type for j in robot.joints)
        if types != _JOINT_TYPES:
            bad("a SCARA has four joints: revolute, revolute, prismatic, revolute (J1, J2, z, roll); "
                f"this model has {', '.join(types) or 'none'}", "joints")
        return out

    # -- kinematics -------------------------------------------------------
    def arm(self, robot: RobotModel, base: Sequence[float] | None = None):
        from .scara_arm import ScaraArm

        return ScaraArm.from_kinematics(robot.kinematics, None if base is None else tuple(base))

    def forward_kinematics(self, robot: RobotModel, trajectory: "JointTrajectory",
                           positions: "np.ndarray") -> Mapping[str, "np.ndarray"]:
        arm = self.arm(robot)
        x = arm.fk(positions)
        return {robot.gripper.name: x[:, :3], "elbow": arm.elbow(positions)}

    # -- lowering ---------------------------------------------------------
    def place(self, robot: RobotModel, carries: Sequence["Carry"]) -> tuple[float, float]:
        """The J1 axis in the table frame: given, or so the work's centre sits at ``work_centre``."""
        from .base import work_centre

        base = robot.kinematics.get("base", "auto")
        if base != "auto":
            return float(base[0]), float(base[1])
        centre = work_centre(pc for c in carries for pc in c.pieces)
        wc = robot.kinematics.get("work_centre", [0.0, 0.40])
        return float(centre[0] - wc[0]), float(centre[1] - wc[1])

    def program_from_carries(self, carries: Sequence["Carry"], robot: RobotModel,
                             metadata: Mapping[str, Any] | None = None,
                             options: LowerOptions = LowerOptions()) -> "Program":
        """Time the carries on ``robot`` (the part of lowering that does not read the IR)."""
        import numpy as np

        from ..trajectory.assemble import assemble
        from ..trajectory.types import Program
        from .scara_motion import plan

        if not carries:
            raise ValueError("nothing to do: no step moves rope")
        base = self.place(robot, carries)
        arm = self.arm(robot, base)
        travel_z = max(float(np.max(pc[:, 2])) for c in carries for pc in c.pieces)
        items, start, log = plan(carries, robot, arm, str(robot.kinematics.get("elbow", "auto")),
                                 travel_z)
        period = options.sample_period or robot.sample_period
        out = assemble(items, name="arm", tool=robot.gripper.name, joint_names=robot.joint_names,
                       limits=[j.limits for j in robot.joints], units=robot.units(),
                       cartesian=robot.cartesian, period=period,
                       close_time=robot.gripper.close_time, open_time=robot.gripper.open_time,
                       start=start, baseline=options.figures, fk=lambda q: arm.fk(q)[:, :3])
        model = robot.to_json()
        model["kinematics"] = dict(model["kinematics"], base=[base[0], base[1]])
        meta = dict(metadata or {})
        meta.update({"timing": out.summary(), "moves": [m.to_json() for m in out.moves],
                     "elbow": log, "travel_height": travel_z,
                     "fixtures": [dict(h, step=c.step) for c in carries for h in c.held]})
        return Program(self.name, model, [out.trajectory], out.events, out.targets, meta)

    def lower(self, ir: Any, robot: RobotModel, options: LowerOptions = LowerOptions()) -> "Program":
        from .scara_ir import carries_from_ir

        carries, metadata = carries_from_ir(ir, robot)
        return self.program_from_carries(carries, robot, metadata, options)
