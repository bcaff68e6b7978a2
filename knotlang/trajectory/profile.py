"""The one place that talks to ruckig: time-optimal rest-to-rest 1-D profiles, evaluated with numpy.

Only one degree of freedom is ever given to ruckig (the arc length along a
path), from rest to rest, with velocity, acceleration and jerk limits. We
never set ``intermediate_positions``: the free ruckig build sends
trajectories with intermediate waypoints to a cloud service, and a path is
followed by mapping the 1-D profile onto it instead (``follow.py``). The
test suite wraps ``ruckig.InputParameter`` to fail if any code path sets them,
so ruckig is looked up as ``ruckig.InputParameter`` at call time, never
imported by name.

Free ruckig ignores position limits; a rest-to-rest move from 0 to L never
leaves [0, L] (time-optimal profiles are monotone), and joint position
limits are checked by the caller.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np


class ProfileError(RuntimeError):
    """ruckig could not compute a profile (bad limits or a numerical failure)."""


@dataclass(frozen=True)
class Profile1D:
    """A jerk-limited profile from 0 to ``length``: seven phases of constant jerk.

    It starts with velocity ``v_start`` and ends with ``v_end`` (both 0: rest to
    rest), accelerations 0 at both ends.
    """

    length: float
    durations: np.ndarray  # phase durations (7)
    jerks: np.ndarray  # jerk of each phase (7)
    p0: np.ndarray  # position at each phase start (7)
    v0: np.ndarray
    a0: np.ndarray
    limits: tuple[float, float, float] = (0.0, 0.0, 0.0)  # velocity, acceleration, jerk used
    v_start: float = 0.0
    v_end: float = 0.0

    @cached_property
    def duration(self) -> float:
        """Total time (s); computed once, the followers ask for it thousands of times."""
        return float(self.durations.sum())

    @cached_property
    def starts(self) -> np.ndarray:
        """Start time of each phase (7)."""
        return np.concatenate([[0.0], np.cumsum(self.durations)[:-1]])

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Position, velocity, acceleration and jerk at times ``t`` (clamped to the profile)."""
        t = np.clip(np.asarray(t, dtype=float), 0.0, self.duration)
        if self.duration == 0.0:
            z = np.zeros_like(t)
            return z + self.length, z + self.v_start, z.copy(), z.copy()
        starts = self.starts
        # the phase; in 0..6 since starts[0] == 0 <= t (a NaN sorts past every start: 6)
        k = np.searchsorted(starts, t, side="right") - 1
        tau = t - starts[k]
        j, a, v, p = self.jerks[k], self.a0[k], self.v0[k], self.p0[k]
        pos = p + tau * (v + tau * (a / 2.0 + tau * j / 6.0))
        vel = v + tau * (a + tau * j / 2.0)
        acc = a + tau * j
        # the end is exact: the profile reaches its target state
        end = t >= self.duration
        pos = np.where(end, self.length, pos)
        vel = np.where(end, self.v_end, vel)
        acc = np.where(end, 0.0, acc)
        return pos, vel, acc, np.where(end, 0.0, j)


@dataclass(frozen=True)
class Chain:
    """Profiles one after another along consecutive stretches of a path (s continuous, s' too).

    Each joins the next at the same velocity with zero acceleration, so the
    arc length is twice continuously differentiable, like a single profile.
    """

    parts: tuple[Profile1D, ...]

    @cached_property
    def duration(self) -> float:
        return float(sum(p.duration for p in self.parts))

    @property
    def length(self) -> float:
        return float(sum(p.length for p in self.parts))

    @cached_property
    def _table(self) -> dict[str, Any]:
        """Every part's phases, one after another (7 per part), with part start times and arc lengths.

        Built once so that :meth:`__call__` evaluates all parts in one pass
        (the speed-limit search evaluates a chain on grids of thousands of
        points, many times) with exactly the arithmetic of :meth:`Profile1D.__call__`.
        Every part is a :class:`Profile1D` as this module makes them (ruckig's or all zero):
        seven phases, none of negative duration, so the phase starts are sorted.
        """
        ps = self.parts
        if any(len(p.durations) != 7 or np.any(p.durations < 0) for p in ps):
            raise ValueError("a chain's parts must be seven-phase profiles with no negative phase duration")
        return {
            "t0": np.cumsum([0.0] + [p.duration for p in ps]),
            "s0": np.cumsum([0.0] + [p.length for p in ps]),
            "dur": np.array([p.duration for p in ps], dtype=float),
            "length": np.array([p.length for p in ps], dtype=float),
            "v_start": np.array([p.v_start for p in ps], dtype=float),
            "v_end": np.array([p.v_end for p in ps], dtype=float),
            "starts": np.array([p.starts for p in ps], dtype=float).reshape(7 * len(ps)),
            "phase_starts": [np.array([p.starts[i] for p in ps], dtype=float) for i in range(1, 7)],
            "jerks": np.array([p.jerks for p in ps], dtype=float).reshape(7 * len(ps)),
            "a0": np.array([p.a0 for p in ps], dtype=float).reshape(7 * len(ps)),
            "v0": np.array([p.v0 for p in ps], dtype=float).reshape(7 * len(ps)),
            "p0": np.array([p.p0 for p in ps], dtype=float).reshape(7 * len(ps)),
        }

    def __call__(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Arc length, speed, acceleration and jerk at times ``t``: each time evaluated by the
        part it falls in, in that part's own clock, as :meth:`Profile1D.__call__` does."""
        t = np.asarray(t, dtype=float)
        if not self.parts:  # nothing to run: at rest at the start
            return tuple(np.zeros_like(t) for _ in range(4))
        tab = self._table
        shape, t = t.shape, t.ravel()
        k = np.clip(np.searchsorted(tab["t0"], t, side="right") - 1, 0, len(self.parts) - 1)
        dur = tab["dur"][k]
        tc = np.clip(t - tab["t0"][k], 0.0, dur)
        # the phase: how many of phases 1..6 start at or before tc (what searchsorted "right"
        # finds in the sorted starts, a NaN past them all), one phase at a time
        at = 7 * k  # (part, phase) in the flattened tables
        for col in tab["phase_starts"]:
            at += ~(col[k] > tc)
        tau = tc - tab["starts"][at]
        j, a, v, p = tab["jerks"][at], tab["a0"][at], tab["v0"][at], tab["p0"][at]
        pos = p + tau * (v + tau * (a / 2.0 + tau * j / 6.0))
        vel = v + tau * (a + tau * j / 2.0)
        acc = a + tau * j
        end = tc >= dur
        still = dur == 0.0  # a part of no duration rests at its end (at its start speed)
        pos = np.where(end, tab["length"][k], pos)
        vel = np.where(still, tab["v_start"][k], np.where(end, tab["v_end"][k], vel))
        acc = np.where(end, 0.0, acc)
        jerk = np.where(end, 0.0, j)
        pos = tab["s0"][k] + pos
        return pos.reshape(shape), vel.reshape(shape), acc.reshape(shape), jerk.reshape(shape)


def rest_to_rest(length: float, velocity: float, acceleration: float, jerk: float) -> Profile1D:
    """The time-optimal profile over ``length`` >= 0 from rest to rest (ruckig, one DoF)."""
    return moving(length, velocity, acceleration, jerk, 0.0, 0.0)


def moving(length: float, velocity: float, acceleration: float, jerk: float,
           v_start: float, v_end: float) -> Profile1D:
    """The time-optimal profile over ``length`` from speed ``v_start`` to ``v_end`` (never backwards).

    Accelerations are 0 at both ends; the speed stays in [0, ``velocity``]
    (ruckig's ``min_velocity`` 0), so the path is never run backwards. Raises
    :class:`ProfileError` when ruckig finds no such profile (too short a
    stretch to change speed that much).
    """
    import ruckig  # lazy, and looked up at call time (see the module docstring)

    if length < 0 or not np.isfinite(length):
        raise ProfileError(f"path length must be finite and >= 0, not {length}")
    if not (velocity > 0 and acceleration > 0 and jerk > 0):
        raise ProfileError("limits must be > 0")
    if not (0.0 <= v_start <= velocity and 0.0 <= v_end <= velocity):
        raise ProfileError("boundary speeds must lie in [0, velocity]")
    zero7 = np.zeros(7)
    lims = (float(velocity), float(acceleration), float(jerk))
    if length == 0.0:
        if v_start or v_end:
            raise ProfileError("a stretch of length 0 cannot be passed at speed")
        return Profile1D(0.0, zero7, zero7, zero7, zero7, zero7, lims)
    inp = ruckig.InputParameter(1)
    inp.current_position = [0.0]
    inp.current_velocity = [float(v_start)]
    inp.current_acceleration = [0.0]
    inp.target_position = [float(length)]
    inp.target_velocity = [float(v_end)]
    inp.target_acceleration = [0.0]
    inp.max_velocity = [float(velocity)]
    inp.max_acceleration = [float(acceleration)]
    inp.max_jerk = [float(jerk)]
    if v_start or v_end:
        inp.min_velocity = [0.0]
    traj = ruckig.Trajectory(1)
    try:
        result = ruckig.Ruckig(1).calculate(inp, traj)
    except (RuntimeError, ruckig.RuckigError) as exc:  # raised for some infeasible inputs
        raise ProfileError(f"ruckig: {str(exc).strip().splitlines()[0]}") from None
    if result not in (ruckig.Result.Working, ruckig.Result.Finished):
        raise ProfileError(f"ruckig failed ({result}) for length {length}")
    prof = traj.profiles[0][0]
    out = Profile1D(float(length), np.array(prof.t, dtype=float), np.array(prof.j, dtype=float),
                    np.array(prof.p[:7], dtype=float), np.array(prof.v[:7], dtype=float),
                    np.array(prof.a[:7], dtype=float), lims, float(v_start), float(v_end))
    if v_start or v_end:  # never backwards, never past the end
        tt = np.linspace(0.0, out.duration, 200)
        pos, vel, _, _ = out(tt)
        if vel.min() < -1e-9 * velocity or pos.max() > length * (1 + 1e-9) + 1e-12:
            raise ProfileError("the profile would run the path backwards")
    return out


def rest_to_rest_time(length: float, velocity: float, acceleration: float, jerk: float) -> float:
    """Duration of :func:`rest_to_rest` (the jerk-limited lower bound for a straight move)."""
    return rest_to_rest(abs(length), velocity, acceleration, jerk).duration
