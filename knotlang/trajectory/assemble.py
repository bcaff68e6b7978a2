"""Chain timed moves and gripper dwells into one joint trajectory, with events, targets and figures.

A backend solves its inverse kinematics and hands over a list of
:class:`JointPath` (a path in joint space with its arc-length parameter and
tool points, rest to rest) and :class:`GripperAction` (close or open, at rest,
with the IR point the tool must be at). :func:`assemble` times every path with
:func:`.follow.follow`, holds still while a gripper acts, and returns the
trajectory, gripper events, grasp targets and per-move figures (duration,
jerk-limited lower bound, stop-and-go baseline, what limit bound the timing).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable, Sequence

import numpy as np

from .bounds import path_bound, simple_bounds
from .follow import follow, sample_times
from .types import (CartesianLimits, GraspTarget, GripperEvent, JointLimits, JointTrajectory,
                    Segment)


@dataclass(frozen=True)
class JointPath:
    """A rest-to-rest move: arc lengths ``s`` (N), joints ``q`` (N x n), tool points (N x 3).

    ``stops``: indices of the path points a stop-and-go robot would rest at
    (the IR's waypoints, KPO's repeated moveRope), for the baseline figure;
    the ends are always stops. ``joins``: indices where the path's curve
    pieces meet (the IR's Bezier and line pieces), as the backend knows them;
    the timing does not need them (it finds its stretches from the local
    speed limit, :mod:`.speed`).
    """

    s: np.ndarray
    q: np.ndarray
    tool: np.ndarray
    label: str
    step: int | None = None
    kind: str = "move"
    stops: tuple[int, ...] = ()
    joins: tuple[int, ...] = ()


@dataclass(frozen=True)
class GripperAction:
    """The gripper closes or opens at rest; ``point`` is the IR point it must be at (or None)."""

    action: str  # close | open
    label: str
    step: int | None = None
    point: tuple[float, float, float] | None = None
    kind: str = "grasp"  # the target kind: grasp | release | hold


@dataclass
class MoveFigures:
    label: str
    step: int | None
    length: float
    duration: float
    bound: float
    baseline: float | None  # stop-and-go duration, when asked for
    scale: float
    binding: str

    def to_json(self) -> dict:
        from .types import num

        return {"label": self.label, "step": self.step, "length": num(self.length),
                "duration": num(self.duration), "lower_bound": num(self.bound),
                "stop_and_go": None if self.baseline is None else num(self.baseline),
                "scale": num(self.scale),
                "binding": self.binding}


@dataclass
class Assembled:
    trajectory: JointTrajectory
    events: list[GripperEvent]
    targets: list[GraspTarget]
    moves: list[MoveFigures] = field(default_factory=list)
    dwell: float = 0.0

    def summary(self) -> dict:
        """Totals for the program metadata and the benchmark."""
        from .types import num

        motion = sum(m.duration for m in self.moves)
        bound = sum(m.bound for m in self.moves)
        base = (None if any(m.baseline is None for m in self.moves)
                else num(sum(m.baseline for m in self.moves)))
        return {"duration": num(self.trajectory.duration), "motion_time": num(motion),
                "dwell_time": num(self.dwell), "lower_bound": num(bound),
                "stop_and_go": base, "moves": len(self.moves),
                "ratio_to_bound": num(motion / bound) if bound > 0 else 1.0}


def stop_and_go(path: JointPath, cart: CartesianLimits, limits: Sequence[JointLimits],
                period: float, fk=None) -> float:
    """Duration of the same path with a rest at every one of its points (``stops``).

    Each piece between two stops is followed with the same core
    (:func:`.follow.follow`), so the difference to the real move is exactly the
    cost of stopping.
    """
    stops = sorted({0, len(path.s) - 1, *path.stops})
    total = 0.0
    for a, b in zip(stops, stops[1:]):
        if b - a < 1:
            continue
        m = follow(path.s[a:b + 1], path.q[a:b + 1], limits, cart, tool=path.tool[a:b + 1],
                   period=period, fk=fk)
        total += m.duration
    return total


def assemble(items: Sequence[JointPath | GripperAction], *, name: str, tool: str,
             joint_names: Sequence[str], limits: Sequence[JointLimits], units: dict[str, str],
             cartesian: CartesianLimits, period: float, close_time: float, open_time: float,
             start: np.ndarray, baseline: bool = False,
             fk: Callable[[np.ndarray], np.ndarray] | None = None) -> Assembled:
    """Time ``items`` in order from configuration ``start`` (the robot rests between items).

    ``baseline``: also time every path stop-and-go (:func:`stop_and_go`) and
    add the curvature-aware bound (:func:`.bounds.path_bound`) -- the
    benchmark's figures; they cost a second timing of every path.

    ``fk`` maps joint rows to the tool point (M x 3) so that the Cartesian
    limits are checked as verification measures them (see :func:`.follow.follow`).
    A path must start where the previous item left the robot (within 1e-9);
    the caller inserts the moves in between.
    """
    n = len(joint_names)
    times: list[np.ndarray] = [np.array([0.0])]
    qs: list[np.ndarray] = [np.asarray(start, dtype=float).reshape(1, n)]
    vs: list[np.ndarray] = [np.zeros((1, n))]
    acs: list[np.ndarray] = [np.zeros((1, n))]
    segments: list[Segment] = []
    events: list[GripperEvent] = []
    targets: list[GraspTarget] = []
    figures: list[MoveFigures] = []
    t_now = 0.0
    q_now = qs[0][0].copy()
    dwell_total = 0.0
    for item in items:
        if isinstance(item, GripperAction):
            dur = close_time if item.action == "close" else open_time
            events.append(GripperEvent(t_now, tool, item.action, item.step, item.label))
            if item.point is not None:
                targets.append(GraspTarget(t_now, tool, tuple(float(c) for c in item.point),
                                           item.kind, item.step, item.label))
            if dur > 0:
                tt = sample_times(dur, period)[1:]
                times.append(t_now + tt)
                qs.append(np.tile(q_now, (len(tt), 1)))
                vs.append(np.zeros((len(tt), n)))
                acs.append(np.zeros((len(tt), n)))
                segments.append(Segment(t_now, t_now + dur, "dwell", item.label, item.step))
                t_now += dur
                dwell_total += dur
            continue
        q0 = np.asarray(item.q[0], dtype=float)
        if np.max(np.abs(q0 - q_now)) > 1e-9:
            raise ValueError(f"{item.label}: starts at {q0.tolist()}, the robot is at {q_now.tolist()}")
        m = follow(item.s, item.q, limits, cartesian, tool=item.tool, joint_names=joint_names,
                   period=period, fk=fk)
        if m.duration > 0:
            times.append(t_now + m.times[1:])
            qs.append(m.positions[1:])
            vs.append(m.velocities[1:])
            acs.append(m.accelerations[1:])
        if baseline:
            bound = path_bound(item.s, item.q, limits, item.tool, cartesian, fk)["bound"]
        else:
            bound = simple_bounds(item.q, limits, item.tool, cartesian)["bound"]
        figures.append(MoveFigures(item.label, item.step, m.length, m.duration, bound,
                                   stop_and_go(item, cartesian, limits, period, fk) if baseline else None,
                                   m.scale, m.binding))
        segments.append(Segment(t_now, t_now + m.duration, item.kind, item.label, item.step))
        t_now += m.duration
        q_now = np.asarray(item.q[-1], dtype=float).copy()
    traj = JointTrajectory(name, tuple(joint_names), np.concatenate(times), np.vstack(qs),
                           np.vstack(vs), np.vstack(acs),
                           {j: lim for j, lim in zip(joint_names, limits)}, dict(units),
                           tuple(segments))
    return Assembled(traj, events, targets, figures, dwell_total)
