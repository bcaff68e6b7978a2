"""The dual-arm backend: two 7-DOF arms (YuMi-like by default) over the table, one time line.

What differs from the one-armed SCARA: a second hand. The two-hand
realization of the plan comes from ``knotlang.plan.select.realize`` with the
``dual-arm`` capability, so a part the SCARA must weigh down is held by the
other arm; tightening pulls with both hands at once. The arms share one
configuration vector and therefore one time base; grasps go to the arm on
their side and end of the rope; every sample keeps the arms' capsules apart
(``kinematics/bimanual.py``). IK is damped least squares per arm
(``kinematics/serial.py``). Timing, writers and verification are the shared
ones (``knotlang.trajectory``).
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Any, Mapping, Sequence

from ..diagnostics import Diagnostic
from .base import Backend, LowerOptions, refuse
from .robot import RobotModel

if TYPE_CHECKING:
    import numpy as np

    from ..trajectory.types import JointTrajectory, Program
    from .kinematics.bimanual import Task


class DualArmBackend(Backend):
    """Two arms, left and right, each with a parallel gripper pointing down."""

    name = "dual-arm"
    robot_file = "dual_arm.yaml"
    capability = "dual-arm"
    description = "two 7-DOF arms over the table (YuMi-like joint ranges by default)"

    def check_robot(self, robot: RobotModel) -> list[Diagnostic]:
        from .kinematics.arms import check

        return check(robot)

    #: robot models whose arms are kept built (each compile with ``placement: auto`` makes a new
    #: model, so an unbounded cache would grow with every compile of a long-lived process)
    PAIRS_KEPT = 4

    def pair(self, robot: RobotModel):
        """The two arms of ``robot`` (built once per model: verification asks often)."""
        from .kinematics.arms import ArmPair

        cache = self.__dict__.setdefault("_pairs", {})
        hit = cache.pop(id(robot), None)
        if hit is None or hit[0] is not robot:
            hit = (robot, ArmPair.from_robot(robot))
        cache[id(robot)] = hit  # most recently used last
        while len(cache) > self.PAIRS_KEPT:
            del cache[next(iter(cache))]
        return hit[1]

    def forward_kinematics(self, robot: RobotModel, trajectory: "JointTrajectory",
                           positions: "np.ndarray") -> Mapping[str, "np.ndarray"]:
        return self.pair(robot).points(positions)

    def tools(self, robot: RobotModel, trajectory: "JointTrajectory") -> list[str]:
        return ["left", "right"]

    # -- lowering ---------------------------------------------------------
    def program_from_tasks(self, tasks: Sequence["Task"], robot: RobotModel,
                           metadata: Mapping[str, Any] | None = None,
                           options: LowerOptions = LowerOptions()) -> "Program":
        """Plan and time the tasks on ``robot`` (the part of lowering that does not read the IR)."""
        from ..trajectory.assemble import assemble
        from ..trajectory.types import Program
        from .kinematics.bimanual import TaskError, plan

        if not tasks:
            raise ValueError("nothing to do: no step moves rope")
        pair = self.pair(robot)
        try:
            p = plan(tasks, pair)
        except TaskError as exc:
            t = exc.task  # type: ignore[attr-defined]
            raise refuse(f"{t.label}: {exc.reason}", step=t.step, line=t.line, column=t.column,
                         code=exc.code) from None
        by_name = robot.limits
        names = pair.joint_names
        out = assemble(p.items, name="arms", tool="left", joint_names=names,
                       limits=[by_name[j] for j in names], units=robot.units(),
                       cartesian=robot.cartesian, period=options.sample_period or robot.sample_period,
                       close_time=robot.gripper.close_time, open_time=robot.gripper.open_time,
                       start=p.start, fk=pair.leading_tool, baseline=options.figures)
        # assemble records events and targets in item order, one per gripper action
        events = [replace(e, tool=t) for e, t in zip(out.events, p.tools)]
        with_point = [t for it, t in zip((i for i in p.items if not hasattr(i, "q")), p.tools)
                      if it.point is not None]
        targets = [replace(g, tool=t) for g, t in zip(out.targets, with_point)]
        meta = dict(metadata or {})
        meta.update({"timing": out.summary(), "moves": [m.to_json() for m in out.moves],
                     "arms": p.log, "min_arm_gap": p.min_gap, "fixtures": p.fixtures,
                     "clearance": pair.clearance})
        return Program(self.name, robot.to_json(), [out.trajectory], events, targets, meta)

    def tasks_from_ir(self, ir: Any) -> tuple[list["Task"], dict]:
        """The arms' tasks for every IR step, after the two-hand plan realization.

        The plan is realized with ``knotlang.plan.select.try_realize`` and the
        ``dual-arm`` capability with the recipe's fixed ends; a plan it rejects
        is refused at the step and with the reason it gives. Each move step's
        grips are the IR's carried point (along its pieces) and its held
        points; an end the recipe fixes with ``hold`` is held by an arm in
        every step; tightening pulls every free pulled segment at once and
        holds the held ones (clamped ends hold themselves).
        """
        import numpy as np

        from ..plan.capability import Capability
        from ..plan.select import Rejection, try_realize
        from .base import BAD_INPUT
        from .kinematics import ir_paths as P
        from .kinematics.bimanual import Grip, Task

        doc = P.document(ir)
        steps = [st for st in doc.steps if st.kind == "move"]
        try:
            moves = P.moves(doc)
        except ValueError as exc:
            raise refuse(f"the IR is inconsistent: {exc}", code=BAD_INPUT) from None
        fixed = {f.point: f.how for f in doc.fixed}
        cap = Capability.from_dict({"preset": self.capability, "fixed_ends": fixed})
        real = try_realize(moves, cap)
        if isinstance(real, Rejection):
            src = steps[real.step].source
            raise refuse(real.reason.split(": ", 1)[-1], step=real.step,
                         line=src.line if src else 1, column=src.column if src else 1)
        held_ends = [self._end_grip(doc, f) for f in doc.fixed if f.how == "hold"]
        tasks: list[Task] = []
        for st in doc.steps:
            line, col = (st.source.line, st.source.column) if st.source else (1, 1)
            label = st.source.text if st.source else (st.move.text if st.move else "tighten")
            grips: list[Grip] = []
            if st.kind == "move":
                pieces, yaws = P.carry(st)
                for g in st.action.grasps:
                    yaw = P.across(st.kdata_before, g.component, g.arc_length)
                    if g.role == "carry":
                        grips.append(Grip(np.asarray(g.point, float), yaw, pieces, yaws,
                                          self._side(doc, g.component, g.arc_length), f"carry {g.segment}",
                                          P.joins(st)))
                    else:
                        grips.append(Grip(np.asarray(g.point, float), yaw, label=f"hold {g.segment}"))
                grips += held_ends
            else:
                for cmd in st.commands:
                    if cmd.op not in ("pull", "hold") or P.clamped_hold(doc, st, cmd):
                        continue
                    p = np.asarray(cmd.point, float)
                    comp = st.kdata_before.segments[[k.name for k in st.kdata_before.segments].index(cmd.segment)].component
                    yaw = P.across(st.kdata_before, comp, float(cmd.arc_length))
                    if cmd.op == "pull" and (cmd.distance or 0.0) > 0.0:
                        d = np.array([*cmd.direction, 0.0]) * float(cmd.distance)
                        grips.append(Grip(p, yaw, (np.vstack([p, p + d]),), (np.full(2, yaw),),
                                          self._side(doc, comp, float(cmd.arc_length)), f"pull {cmd.segment}"))
                    else:
                        grips.append(Grip(p, yaw, label=f"{cmd.op} {cmd.segment}"))
            if grips:
                tasks.append(Task(st.index - 1, label, tuple(grips), line, col))
        meta = {"recipe": doc.recipe.name, "file": doc.recipe.file,
                "plan": {"n_t": real.n_t, "n_r": real.n_r,
                         "actions": [s.action.key for s in real.steps]}}
        return tasks, meta

    @staticmethod
    def _side(doc: Any, component: str, s: float) -> str:
        """The end of the rope a point is nearer to (which arm it prefers)."""
        length = next(c.length for c in doc.components if c.name == component)
        return "E_l" if s < 0.5 * float(length) else "E_r"

    @staticmethod
    def _end_grip(doc: Any, fixed: Any):
        """An arm holding an end the recipe fixes with ``hold``: 3 cm in from the end."""
        import numpy as np

        from ..ir.kdata import point_at
        from .kinematics import ir_paths as P
        from .kinematics.bimanual import Grip

        comp, _, end = fixed.point.rpartition(".")
        comp = comp or doc.components[0].name
        length = float(next(c.length for c in doc.components if c.name == comp))
        s = 0.03 if end == "E_l" else length - 0.03
        kd = doc.initial.kdata
        return Grip(np.asarray(point_at(kd, comp, s), float), P.across(kd, comp, s), end=end,
                    label=f"hold {fixed.point}")

    def check_approach(self, ir: Any) -> None:
        """Refuse a step whose carried part the IR passes *under* rope lying on the table.

        The IR marks such a grasp ``rear`` (from below the table plane). Both
        arms' grippers point down at the table, so neither can carry rope
        beneath rope that lies on it (Wakamatsu's front approach, as for the
        SCARA); the refusal names the two-hand action plan selection found.
        """
        from .kinematics import ir_paths as P

        doc = P.document(ir)
        for st in doc.steps:
            if st.kind != "move":
                continue
            g = next((x for x in st.action.grasps if x.role == "carry"), None)
            if g is not None and g.approach == "rear":
                line, col = (st.source.line, st.source.column) if st.source else (1, 1)
                raise refuse(f"the IR carries {g.segment} {st.action.level} the rope it crosses, a grasp "
                             "from below the table; both arms' grippers point down at the table, so "
                             "neither can pass rope beneath rope lying on it", step=st.index - 1,
                             line=line, column=col,
                             hint="the plan layer has a front action for such a step (knotc plan); "
                                  "the IR would have to realize its geometry")

    def place(self, robot: RobotModel, tasks: Sequence["Task"]) -> RobotModel:
        """The robot as placed for these tasks: with ``placement: auto`` both shoulders move
        together on the table so the work's centre lies at ``work_centre`` from the point
        between them (the program records the offset; the SCARA's ``base: auto`` likewise)."""
        from .base import work_centre

        kin = robot.kinematics
        if kin.get("placement", [0.0, 0.0]) != "auto":
            return robot
        pts = [g.point for t in tasks for g in t.grips] + [pc for t in tasks for g in t.grips for pc in g.pieces]
        cx, cy = work_centre(pts)
        mx, my = (sum(float(kin["arms"][a]["base"]["xyz"][i]) for a in ("left", "right")) / 2 for i in (0, 1))
        wc = kin.get("work_centre", [0.0, 0.25])
        offset = [round(cx - mx - float(wc[0]), 6), round(cy - my - float(wc[1]), 6)]
        return replace(robot, kinematics=dict(kin, placement=offset))

    def lower(self, ir: Any, robot: RobotModel, options: LowerOptions = LowerOptions()) -> "Program":
        self.check_approach(ir)
        tasks, meta = self.tasks_from_ir(ir)
        if not tasks:
            raise refuse("the recipe has no step that moves rope")
        return self.program_from_tasks(tasks, self.place(robot, tasks), meta, options)
