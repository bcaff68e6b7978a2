"""Knot planning from observation (KPO): a demonstration in, a checked recipe out.

1. every frame -> its crossing state and K-data (:mod:`.observe`), jitter removed;
2. states held for ``min_frames`` frames in a row (:mod:`.hold`);
3. between consecutive held states, the shortest explanation (:mod:`.explain`),
   its moves named and measured (:mod:`.primitives`);
4. the recipe written (:mod:`.writer`) and checked by :func:`knotlang.recipe.check_text`.

Problems are located diagnostics (code L0xx, ``docs/diagnostics.md``); no
recipe comes out of a demonstration with any of them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

from ..diagnostics import Diagnostic, DiagnosticError
from ..topology import State
from .explain import Unexplained, explain
from .formats import Demo
from .hold import Held, hold
from .observe import FrameError, Observation, observe
from .primitives import Labels, LearnedStep, learned_steps

NOT_REALIZABLE = "L003"  # a frame no rope can be in
NOTHING_HELD = "L010"  # no state lasts min_frames frames
UNEXPLAINED = "L020"  # a change no short sequence of moves explains
BAD_OPTION = "L030"  # an option that makes no sense for this demonstration

DEFAULT_MIN_FRAMES = 3
DEFAULT_MAX_MOVES = 3
#: without a diameter from the file or the command line: this fraction of the rope's length
DEFAULT_DIAMETER_FRACTION = 0.01
#: most frame diagnostics listed (the rest are counted)
MAX_REPORTED = 20


class LearnError(DiagnosticError):
    """The demonstration cannot be learned; ``diagnostics`` say where and why."""


@dataclass
class Learned:
    """Everything learned from one demonstration."""

    demo: Demo
    diameter: float
    length: float  # the rope's length (median over a held state's frames, the longest)
    min_frames: int
    held: list[Held]
    start: State
    steps: list[LearnedStep]
    observations: list[Observation] = field(repr=False, default_factory=list)
    dropped: int = 0  # jitter crossings removed, over all frames
    fixed: tuple[str, ...] = ()  # ends that never moved
    text: str = ""  # the recipe

    @property
    def final(self) -> State:
        return self.steps[-1].move.result if self.steps else self.start

    def frame_id(self, k: int) -> int:
        return self.demo.ids[k]


def learn(demo: Demo, *, min_frames: int = DEFAULT_MIN_FRAMES, diameter: float | None = None,
          max_moves: int = DEFAULT_MAX_MOVES, name: str | None = None) -> Learned:
    """Learn a recipe from a demonstration; :class:`LearnError` if it cannot be."""
    import numpy as np

    if min_frames < 1:
        raise LearnError([Diagnostic(BAD_OPTION, f"--min-frames must be at least 1, got {min_frames}")])
    if diameter is None:
        diameter = demo.diameter
    if diameter is None:
        lengths = [float(np.linalg.norm(np.diff(f, axis=0), axis=1).sum()) for f in demo.frames]
        diameter = DEFAULT_DIAMETER_FRACTION * float(np.median(lengths))
    if not diameter > 0:
        raise LearnError([Diagnostic(BAD_OPTION, f"the rope diameter must be positive, got {diameter}")])
    obs, diags = _observe_all(demo, diameter)
    if diags:
        raise LearnError(diags)
    held = hold([o.state for o in obs], min_frames)
    if not held:
        raise LearnError([Diagnostic(NOTHING_HELD, f"no state is seen for {min_frames} frames in a row in "
                                     f"the {len(obs)} frames", hint="lower --min-frames, or check the tracker")])
    start = held[0].state
    labels = Labels(start.labels)
    steps: list[LearnedStep] = []
    state = start
    for prev, cur in zip(held, held[1:]):
        try:
            expl = explain(state, cur.state, max_moves)
        except Unexplained as e:
            raise LearnError([_unexplained(demo, prev, cur, e)]) from None
        after = [obs[k] for k in cur.confirm]
        new = learned_steps(expl, state, labels, obs[prev.last], after, diameter, (prev.last, cur.first))
        steps += new
        state = new[-1].move.result
    # the rope's length: smoothing the tracker's noise cuts the corners of a tight knot (the
    # double overhand's last frames measure 3.5 % short), so it is read where the rope lies
    # least curled: the held state whose frames measure longest (their median)
    length = max(float(np.median([o.length for o in obs[hd.first:hd.last + 1]])) for hd in held)
    learned = Learned(demo, diameter, length, min_frames, held, start, steps, obs,
                      sum(o.dropped for o in obs), _fixed_ends(obs, steps, diameter))
    from .writer import recipe_text, verify

    learned.text = recipe_text(learned, name)
    verify(learned)
    return learned


def _observe_all(demo: Demo, diameter: float) -> tuple[list[Observation], list[Diagnostic]]:
    obs: list[Observation] = []
    diags: list[Diagnostic] = []
    bad = 0
    for k, pts in enumerate(demo.frames):
        try:
            obs.append(observe(k, pts, diameter))
        except FrameError as e:
            bad += 1
            if bad <= MAX_REPORTED:
                diags.append(demo.frame_diag(NOT_REALIZABLE, k, f"no rope can lie like this: {e}",
                                             hint="a tracker without depth gives strands at one height where "
                                                  "they cross; each crossing needs an upper and a lower strand"))
    if bad > MAX_REPORTED:
        diags.append(Diagnostic(NOT_REALIZABLE, f"... and {bad - MAX_REPORTED} more frames that no rope can lie "
                                "like", 1, 1))
    return obs, diags


def _unexplained(demo: Demo, prev: Held, cur: Held, e: Unexplained) -> Diagnostic:
    why = (f"the shortest sequence of basic operations that does it has {e.needs} moves"
           if e.needs is not None else f"no sequence of at most {e.max_moves} basic operations does it")
    return demo.frame_diag(
        UNEXPLAINED, cur.first,
        f"the rope changes from `{prev.state}` (frames {demo.ids[prev.first]}-{demo.ids[prev.last]}) to "
        f"`{cur.state}` and {why}",
        hint=f"a demonstration changes by a few moves between frames; raise --max-moves (now {e.max_moves}) "
             "if frames were dropped, or check the tracker at this frame")


def _fixed_ends(obs: Sequence[Observation], steps: Sequence[LearnedStep], diameter: float) -> tuple[str, ...]:
    """The ends that no step moves and that stay within one diameter of their median
    place (in 95% of the frames: the tracker's noise moves every point a little)."""
    import numpy as np

    moved = {s.move.end[1] for s in steps if s.move.end}
    out = []
    for end, k in (("E_l", 0), ("E_r", -1)):
        if end in moved:
            continue
        pts = np.array([o.points[k] for o in obs])
        spread = np.linalg.norm(pts - np.median(pts, axis=0), axis=1)
        if float(np.percentile(spread, 95)) < diameter:
            out.append(end)
    return tuple(out)
