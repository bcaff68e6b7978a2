"""Re-check a program from what it carries: limits, continuity, table clearance, grasp points.

Everything is checked on the written samples, so a file can be verified by
anyone with its limits (they travel with every trajectory):

* **position, velocity, acceleration** of every joint at every point, against
  the limits (relative tolerance :data:`RTOL`);
* **jerk** as the divided difference of accelerations between consecutive
  points: the mean jerk over the interval, so it never exceeds the true peak
  (the least the written digits allow: a short last interval magnifies their rounding);
* **Cartesian** tool velocity, acceleration and jerk from forward kinematics,
  as first, second and third divided differences (each is a weighted mean of
  the true derivative, by the Peano kernel theorem, so they are necessary
  conditions with no false alarms);
* **continuity**: times strictly increase from 0; positions agree with the
  trapezoid integral of velocities within ``J dt^3 / 12`` (J the jerk limit) and
  velocities with that of accelerations within ``J dt^2 / 4``; the trajectory
  starts and ends at rest; trajectories of one program end together;
* **table clearance**: no point the backend's forward kinematics returns
  comes lower than ``table.z - table.clearance``;
* **grasp points**: at each grasp target's time the named tool is within
  :data:`GRASP_TOLERANCE` (1 mm) of the IR point.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .follow import divided_differences
from .types import CartesianLimits, JointTrajectory, Program

if TYPE_CHECKING:
    from ..backends.base import Backend
    from ..backends.robot import RobotModel

#: relative tolerance on limits (floating point, 12 written digits)
RTOL = 1e-6
#: largest relative rounding of a written number (12 significant digits: half a unit in the last)
ROUNDING = 5e-12
#: absolute tolerances of continuity checks on top of the analytic bounds
ATOL_POS = 1e-9
#: how close forward kinematics must bring the tool to each IR grasp point (m)
GRASP_TOLERANCE = 1e-3


@dataclass(frozen=True)
class Violation:
    """One failed check: ``check`` (position, velocity, ..., grasp), where, and by how much."""

    check: str
    trajectory: str
    where: str  # joint or tool name
    time: float
    value: float
    limit: float
    message: str

    def to_json(self) -> dict[str, Any]:
        return {"check": self.check, "trajectory": self.trajectory, "where": self.where,
                "time": self.time, "value": self.value, "limit": self.limit,
                "message": self.message}


@dataclass
class Report:
    """The outcome of :func:`verify`: violations (first few per check) and what was measured."""

    violations: list[Violation] = field(default_factory=list)
    counts: dict[str, int] = field(default_factory=dict)  # violations per check (all of them)
    peaks: dict[str, dict[str, float]] = field(default_factory=dict)  # joint -> usage (value/limit)
    grasp_errors: list[float] = field(default_factory=list)  # metres, per target
    checked: dict[str, int] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return not self.counts

    def add(self, v: Violation, keep: int = 5) -> None:
        n = self.counts.get(v.check, 0)
        self.counts[v.check] = n + 1
        if n < keep:
            self.violations.append(v)

    def to_json(self) -> dict[str, Any]:
        return {"ok": self.ok, "violations": [v.to_json() for v in self.violations],
                "counts": dict(sorted(self.counts.items())),
                "peaks": {k: dict(sorted(v.items())) for k, v in sorted(self.peaks.items())},
                "max_grasp_error": max(self.grasp_errors, default=0.0),
                "grasp_targets": len(self.grasp_errors),
                "checked": dict(sorted(self.checked.items()))}


def _worst(values: np.ndarray, limit: float) -> tuple[int, float]:
    i = int(np.argmax(values))
    return i, float(values[i])


def check_trajectory(tr: JointTrajectory, report: Report) -> None:
    """Limits and continuity of one trajectory's joint samples."""
    t = tr.times
    n = len(tr.joint_names)
    if len(t) == 0:
        report.add(Violation("continuity", tr.name, "", 0.0, 0.0, 0.0, "no points"))
        return
    if abs(t[0]) > 1e-12:
        report.add(Violation("continuity", tr.name, "", float(t[0]), float(t[0]), 0.0,
                             "the first point is not at time 0"))
    dt = np.diff(t)
    if np.any(dt <= 0):
        i = int(np.argmin(dt))
        report.add(Violation("continuity", tr.name, "", float(t[i + 1]), float(dt[i]), 0.0,
                             "time does not increase"))
        return
    q, v, a = tr.positions, tr.velocities, tr.accelerations
    for arr in (q, v, a):
        if arr.shape != (len(t), n) or not np.all(np.isfinite(arr)):
            report.add(Violation("continuity", tr.name, "", 0.0, 0.0, 0.0,
                                 "points do not all have finite positions, velocities and "
                                 "accelerations for every joint"))
            return
    report.checked[tr.name] = len(t)
    for k, name in enumerate(tr.joint_names):
        lim = tr.limits[name]
        lo, hi = lim.position
        span = max(hi - lo, 1e-12)
        under = lo - q[:, k]
        over = q[:, k] - hi
        out = np.maximum(under, over)
        i, worst = _worst(out, 0.0)
        if worst > RTOL * span:
            report.add(Violation("position", tr.name, name, float(t[i]), float(q[i, k]), lo if under[i] > 0 else hi,
                                 f"{name} at {q[i, k]:.6g} {tr.units.get(name, '')}, outside "
                                 f"[{lo:.6g}, {hi:.6g}]"))
        jerk = np.abs(np.diff(a[:, k])) / dt
        # the least jerk the written numbers allow: times and accelerations are rounded to
        # 12 significant digits (:data:`ROUNDING`), which over a short last interval (a few microseconds) moves the
        # divided difference by far more than RTOL
        da = np.maximum(np.abs(np.diff(a[:, k])) - ROUNDING * (np.abs(a[1:, k]) + np.abs(a[:-1, k])), 0.0)
        jerk_least = da / (dt + ROUNDING * (np.abs(t[1:]) + np.abs(t[:-1])))
        usage = {}
        for check, vals, least, limit, at in (("velocity", np.abs(v[:, k]), None, lim.velocity, t),
                                              ("acceleration", np.abs(a[:, k]), None, lim.acceleration, t),
                                              ("jerk", jerk, jerk_least, lim.jerk, t[1:])):
            if len(vals) == 0:
                continue
            i, worst = _worst(vals, limit)
            usage[check] = worst / limit
            if least is not None:
                i, worst = _worst(least, limit)
            if worst > limit * (1 + RTOL):
                report.add(Violation(check, tr.name, name, float(at[i]), worst, limit,
                                     f"{name} {check} {worst:.6g} exceeds {limit:.6g}"))
        report.peaks[f"{tr.name}.{name}"] = usage
        # continuity: positions vs velocities, velocities vs accelerations
        dq = np.diff(q[:, k]) - dt * (v[1:, k] + v[:-1, k]) / 2
        tol_q = lim.jerk * dt ** 3 / 12 + ATOL_POS + RTOL * span * 1e-3
        dv = np.diff(v[:, k]) - dt * (a[1:, k] + a[:-1, k]) / 2
        tol_v = lim.jerk * dt ** 2 / 4 + RTOL * lim.velocity
        for what, err, tol in (("position/velocity", dq, tol_q), ("velocity/acceleration", dv, tol_v)):
            excess = np.abs(err) - tol
            i = int(np.argmax(excess))
            if excess[i] > 0:
                report.add(Violation("continuity", tr.name, name, float(t[i + 1]), float(abs(err[i])),
                                     float(tol[i]), f"{name}: {what} jump of {abs(err[i]):.3g} "
                                     f"(allowed {tol[i]:.3g}) before t = {t[i + 1]:.4f} s"))
        for end, idx in (("start", 0), ("end", -1)):
            if abs(v[idx, k]) > RTOL * lim.velocity or abs(a[idx, k]) > RTOL * lim.acceleration:
                report.add(Violation("continuity", tr.name, name, float(t[idx]), float(abs(v[idx, k])),
                                     0.0, f"{name} is not at rest at the {end}"))


def check_cartesian(name: str, tool: str, t: np.ndarray, x: np.ndarray, lim: CartesianLimits,
                    report: Report) -> None:
    """Tool speed, acceleration and jerk by divided differences of forward kinematics."""
    for order, limit, check in ((1, lim.velocity, "tool velocity"),
                                (2, lim.acceleration, "tool acceleration"),
                                (3, lim.jerk, "tool jerk")):
        if len(t) <= order:
            continue
        d = np.linalg.norm(divided_differences(t, x, order), axis=1)
        i, worst = _worst(d, limit)
        report.peaks.setdefault(f"{name}.{tool}", {})[check] = worst / limit
        if worst > limit * (1 + RTOL):
            report.add(Violation(check, name, tool, float(t[i]), worst, limit,
                                 f"{tool} {check.split()[1]} {worst:.6g} exceeds {limit:.6g}"))


def _at_time(tr: JointTrajectory, time: float) -> np.ndarray | None:
    """Joint positions at a sample time (targets sit on samples; else None)."""
    i = int(np.searchsorted(tr.times, time))
    for j in (i - 1, i):
        if 0 <= j < len(tr.times) and abs(tr.times[j] - time) <= 1e-9:
            return tr.positions[j]
    return None


def verify(program: Program, backend: "Backend", robot: "RobotModel | None" = None) -> Report:
    """Check ``program``; with ``robot``, against that model's limits instead of the file's."""
    report = Report()
    trajs = program.trajectories
    model = robot if robot is not None else backend.model_from_json(program.robot)
    if robot is not None:  # re-check against this model's limits
        trajs = [JointTrajectory(tr.name, tr.joint_names, tr.times, tr.positions, tr.velocities,
                                 tr.accelerations,
                                 {j: robot.limits.get(j, tr.limits[j]) for j in tr.joint_names},
                                 tr.units, tr.segments) for tr in program.trajectories]
    cart, table = model.cartesian, model.table
    ends = sorted({round(tr.duration, 9) for tr in trajs})
    if len(ends) > 1:
        report.add(Violation("continuity", "", "", ends[-1], ends[-1] - ends[0], 0.0,
                             "the trajectories do not end together"))
    by_name = {tr.name: tr for tr in trajs}
    for tr in trajs:
        before = report.counts.get("continuity", 0)
        check_trajectory(tr, report)
        if report.counts.get("continuity", 0) > before and tr.name not in report.checked:
            continue
        pts = backend.forward_kinematics(model, tr, tr.positions)
        floor = table.z - table.clearance
        for key in sorted(pts):
            x = np.asarray(pts[key], dtype=float)
            low = x[:, 2] - floor
            i = int(np.argmin(low))
            if low[i] < 0:
                report.add(Violation("table", tr.name, key, float(tr.times[i]), float(x[i, 2]), floor,
                                     f"{key} goes {(-low[i]) * 1000:.2f} mm into the table "
                                     f"at t = {tr.times[i]:.3f} s"))
        for tool in sorted(backend.tools(model, tr)):
            check_cartesian(tr.name, tool, tr.times, np.asarray(pts[tool], dtype=float), cart, report)
    for g in program.targets:
        owner = [tr for tr in trajs if g.tool in backend.tools(model, tr)]
        if not owner:
            report.add(Violation("grasp", "", g.tool, g.time, float("inf"), GRASP_TOLERANCE,
                                 f"no trajectory moves tool {g.tool!r} ({g.label})"))
            continue
        tr = by_name[owner[0].name]
        q = _at_time(tr, g.time)
        if q is None:
            report.add(Violation("grasp", tr.name, g.tool, g.time, float("inf"), GRASP_TOLERANCE,
                                 f"no point at t = {g.time:.6f} s for {g.kind} {g.label}"))
            continue
        x = np.asarray(backend.forward_kinematics(model, tr, q[None, :])[g.tool], dtype=float)[0]
        err = float(np.linalg.norm(x - np.asarray(g.point)))
        report.grasp_errors.append(err)
        if err > GRASP_TOLERANCE:
            report.add(Violation("grasp", tr.name, g.tool, g.time, err, GRASP_TOLERANCE,
                                 f"step {'' if g.step is None else g.step + 1} {g.kind} {g.label}: "
                                 f"the tool is {err * 1000:.2f} mm from the IR point"))
    return report
