"""Crossing-state graphs (Wakamatsu §4): every state reachable by uncrossing moves.

The graph is stored compactly so that graphs of 10^5-10^6 states fit in memory:
a state is its canonical *flat* word (:func:`knotlang.topology.diagram.flatten`,
bytes up to 63 crossings), and the transitions of state ``s`` are the slice
``offsets[s]:offsets[s + 1]`` of two arrays (target state, operation), in the
order of :func:`knotlang.topology.moves.all_moves` -- so transition ``k`` of a
state *is* move ``k`` of ``State.moves()``, and the move on any edge is
recomputed exactly when it is asked for. Transitions are counted as distinct
moves (operation and place), semantics §4.

States are numbered in breadth-first order from the start state (0), which
makes every figure and file deterministic. Expansion is the pure function
:func:`knotlang.topology.moves.expand` over batches of states, so large graphs
run it in a pool of worker processes; the results are merged in submission
order, so the pool changes nothing but the time.
"""

from __future__ import annotations

import os
import sys
import time
from array import array
from collections import deque
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Callable, Iterator

from ..topology import moves as _moves
from ..topology.diagram import flatten, unflatten
from ..topology.moves import OPERATIONS
from ..topology.state import Component, State

if TYPE_CHECKING:  # networkx is imported lazily
    import networkx as nx

PARALLEL_AFTER = 3000  # states expanded in-process before a pool is worth starting
BATCH = 256  # states per pool task


@dataclass
class Limits:
    """Bounds on a search; ``None`` means unbounded. ``progress``: called with a
    one-line status about twice a second while a search runs (the CLI shows it
    on a terminal); it does not change any result."""

    max_states: int | None = None
    timeout: float | None = None
    progress: Callable[[str], None] | None = field(default=None, compare=False, repr=False)

    @property
    def bounded(self) -> bool:
        return self.max_states is not None or self.timeout is not None


@dataclass
class StateGraph:
    """The uncrossing (and, with ``arrange``, AO_III) graph of a start state."""

    components: tuple[Component, ...]
    arrange: bool
    flats: list = field(default_factory=list)  # canonical flat word of each state
    index: dict = field(default_factory=dict)  # flat word -> state id
    offsets: array = field(default_factory=lambda: array("q", [0]))
    targets: array = field(default_factory=lambda: array("i"))
    ops: array = field(default_factory=lambda: array("b"))
    complete: bool = False
    stopped: str | None = None  # "max-states" | "timeout" when a bound stopped it
    seconds: float = 0.0

    # -- figures ------------------------------------------------------------
    @property
    def n_states(self) -> int:
        return len(self.flats)

    @property
    def n_transitions(self) -> int:
        return len(self.targets)

    @property
    def n_expanded(self) -> int:
        return len(self.offsets) - 1

    @property
    def movable(self) -> tuple[bool, ...]:
        return tuple(c.movable for c in self.components)

    def figures(self) -> dict:
        """``{"states", "transitions", "seconds"}`` as ``knotc graph --json`` prints them."""
        return {"states": self.n_states, "transitions": self.n_transitions,
                "seconds": round(self.seconds, 6)}

    def op_counts(self) -> dict[str, int]:
        counts = [0] * len(OPERATIONS)
        for op in self.ops:
            counts[op] += 1
        return {OPERATIONS[i]: n for i, n in enumerate(counts) if n}

    # -- structure ----------------------------------------------------------
    def state(self, s: int) -> State:
        """The :class:`State` of state ``s`` (canonical labels ``C1..Cn``)."""
        return State(unflatten(self.flats[s]), self.components)

    def crossings(self, s: int) -> int:
        flat = self.flats[s]
        return (len(flat) - flat.count(0)) // 2

    def out_edges(self, s: int) -> Iterator[tuple[int, int, int]]:
        """``(move index, target, operation index)`` of an expanded state."""
        a, b = self.offsets[s], self.offsets[s + 1]
        for e in range(a, b):
            yield e - a, self.targets[e], self.ops[e]

    @property
    def unknot(self) -> int | None:
        """Id of the unknotted state, if it was reached."""
        return self.index.get(flatten(((),) * len(self.components)))

    def moves(self, s: int) -> list:
        """The exact moves (:class:`knotlang.Move`) of state ``s``, aligned with its edges."""
        return self.state(s).moves(arrange=self.arrange)

    def descriptors(self, s: int) -> list[tuple]:
        """Raw move descriptors (op, crossings, segments, ...) of state ``s``, aligned with edges."""
        return _moves.scan(self.flats[s], self.movable, self.arrange)

    # -- export ---------------------------------------------------------------
    def _segment_names(self, flat) -> list[str]:
        names = [c.name for c in self.components]
        out, comp, index = [], 0, 0
        for code in flat:
            out.append(f"S{index}" if len(names) == 1 else f"{names[comp]}.S{index}")
            if code:
                index += 1
            else:
                comp, index = comp + 1, 0
        out.append(f"S{index}" if len(names) == 1 else f"{names[comp]}.S{index}")
        return out

    def edge_records(self, s: int) -> list[dict]:
        """Each transition of state ``s`` as plain data: ``key`` (move index),
        ``target``, ``op``, ``crossings`` (numbers in ``s``), ``segments``, and
        ``end`` / ``over`` where they apply."""
        names = self._segment_names(self.flats[s])
        comps = self.components
        out = []
        for (k, t, _), (op, xs, segs, end, over, _) in zip(self.out_edges(s), self.descriptors(s)):
            rec = {"key": k, "target": t, "op": op, "crossings": list(xs),
                   "segments": [names[g] for g in segs]}
            if end is not None:
                rec["end"] = end[1] if len(comps) == 1 else f"{comps[end[0]].name}.{end[1]}"
            if over is not None:
                rec["over"] = over
            out.append(rec)
        return out

    def texts(self) -> list[str]:
        """Canonical text of every state, by id."""
        return [self.state(s).text for s in range(self.n_states)]

    def to_json(self) -> str:
        """Node-link JSON: ``states`` (id, state, crossings) and ``transitions``."""
        import json

        texts = self.texts()
        lines = ['{"directed": true, "multigraph": true, '
                 f'"arrange": {json.dumps(self.arrange)}, "complete": {json.dumps(self.complete)}, '
                 f'"start": 0, "unknot": {json.dumps(self.unknot)},', ' "states": [']
        lines.append(",\n".join(json.dumps({"id": s, "state": t, "crossings": self.crossings(s)},
                                            ensure_ascii=False) for s, t in enumerate(texts)))
        lines.append(' ],\n "transitions": [')
        recs = (json.dumps({"source": s, **r}, ensure_ascii=False)
                for s in range(self.n_expanded) for r in self.edge_records(s))
        lines.append(",\n".join(recs))
        lines.append(" ]}\n")
        return "\n".join(lines)

    def to_dot(self) -> str:
        """Graphviz DOT: nodes labelled with their state, edges with op and crossings."""
        texts = self.texts()
        out = ["digraph states {", "  node [shape=box, fontname=monospace];"]
        for s, t in enumerate(texts):
            out.append(f'  s{s} [label="{_dot_escape(t)}"];')
        for s in range(self.n_expanded):
            for r in self.edge_records(s):
                label = r["op"] + " " + ",".join(f"C{x}" for x in r["crossings"])
                out.append(f'  s{s} -> s{r["target"]} [key={r["key"]}, label="{label}"];')
        out.append("}")
        return "\n".join(out) + "\n"

    def to_graphml(self) -> str:
        """GraphML (networkx's writer) with scalar attributes: node ``state`` and
        ``crossings``; edge ``op``, ``crossings``, ``segments`` (comma-separated)."""
        import networkx as nx

        g = nx.MultiDiGraph()
        for s, t in enumerate(self.texts()):
            g.add_node(f"s{s}", state=t, crossings=self.crossings(s))
        for s in range(self.n_expanded):
            for r in self.edge_records(s):
                g.add_edge(f"s{s}", f"s{r['target']}", key=r["key"], op=r["op"],
                           crossings=",".join(map(str, r["crossings"])),
                           segments=",".join(r["segments"]))
        return "\n".join(nx.generate_graphml(g)) + "\n"

    def to_networkx(self) -> "nx.MultiDiGraph":
        """A networkx MultiDiGraph: node ``s`` has ``state`` (canonical text) and
        ``crossings``; edge ``(s, t, k)`` is move ``k`` of ``s`` with ``op`` and
        ``move`` (the :class:`knotlang.Move`)."""
        import networkx as nx

        g = nx.MultiDiGraph(arrange=self.arrange, complete=self.complete)
        states = [self.state(s) for s in range(self.n_states)]
        for s, st in enumerate(states):
            g.add_node(s, state=st.text, crossings=st.n_crossings)
        for s in range(self.n_expanded):
            mvs = states[s].moves(arrange=self.arrange)
            for (k, t, op), mv in zip(self.out_edges(s), mvs):
                g.add_edge(s, t, key=k, op=OPERATIONS[op], move=mv)
        return g


def _dot_escape(text: str) -> str:
    return text.replace("\\", "\\\\").replace('"', '\\"')


# --------------------------------------------------------------------------
# building
# --------------------------------------------------------------------------

def _start_flat(state: State):
    return flatten(state.word)


class _Progress:
    """Progress on stderr, only when it is a terminal -- or to the limits'
    ``progress`` callback when there is one."""

    def __init__(self, enabled: bool | None = None, callback: Callable[[str], None] | None = None):
        self.callback = callback
        self.enabled = callback is not None or (sys.stderr.isatty() if enabled is None else enabled)
        self.last = time.monotonic()
        self.t0 = self.last

    def __call__(self, g: StateGraph, force: bool = False) -> None:
        if not self.enabled:
            return
        now = time.monotonic()
        if force or now - self.last >= 0.5:
            self.last = now
            rate = g.n_expanded / max(now - self.t0, 1e-9)
            text = f"{g.n_states} states, {g.n_transitions} transitions, {rate:,.0f} states/s"
            if self.callback is not None:
                self.callback(f"graph: {text}")
                return
            sys.stderr.write(f"\r  {text} ")
            sys.stderr.flush()

    def done(self) -> None:
        if self.enabled and self.callback is None:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


#: above this many runnable processes per core (the 1-minute load average), one process is
#: faster than a pool: measured on the 2-core machine, two workers built rosette-9's graph
#: 1.43x faster at load 2 but 1.17x slower at load 4-5 (the pool's merging then waits)
BUSY_LOAD = 1.5


def default_jobs() -> int:
    """Worker processes to use: the cores this process may run on (at most 4), or 1 when the
    machine is already busy (:data:`BUSY_LOAD`). The graph is the same either way."""
    try:
        n = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        n = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except (AttributeError, OSError):  # not available here
        load = 0.0
    return 1 if load > BUSY_LOAD * n else max(1, min(n, 4))


def build_graph(state: State, *, arrange: bool = False, limits: Limits | None = None,
                jobs: int | None = None, progress: bool | None = None,
                parallel_after: int = PARALLEL_AFTER) -> StateGraph:
    """Breadth-first graph of every state reachable from ``state`` by the
    uncrossing moves (and AO_III when ``arrange``).

    ``jobs``: worker processes (default :func:`default_jobs`; 1 = in-process).
    A pool starts only once ``parallel_after`` states are expanded and a few
    batches wait (below that it does not pay). ``limits``
    stop it early: then ``complete`` is False, ``stopped`` says which bound, and
    the figures count the states found and the transitions of the states
    expanded (every expanded state has all of its transitions).
    """
    limits = limits or Limits()
    jobs = default_jobs() if jobs is None else max(1, jobs)
    g = StateGraph(tuple(state.components), arrange)
    movable = None if all(g.movable) else g.movable
    show = _Progress(progress, limits.progress)
    t0 = time.perf_counter()
    deadline = None if limits.timeout is None else t0 + limits.timeout
    start = _start_flat(state)
    g.flats.append(start)
    g.index[start] = 0
    flats, index, offsets, targets, ops = g.flats, g.index, g.offsets, g.targets, g.ops
    cap = limits.max_states

    def merge(results) -> bool:
        """Add one expanded state's successors; False when a bound stops the build."""
        succ, op_codes = results
        if cap is not None:
            new = sum(1 for f in set(succ) if f not in index)
            if len(flats) + new > cap:
                g.stopped = "max-states"
                return False
        for f in succ:
            t = index.get(f)
            if t is None:
                t = index[f] = len(flats)
                flats.append(f)
            targets.append(t)
        ops.frombytes(op_codes)
        offsets.append(len(targets))
        return True

    def timed_out() -> bool:
        if deadline is not None and time.perf_counter() > deadline:
            g.stopped = "timeout"
            return True
        return False

    expand_one = _moves.successors
    pool = None
    clean = False
    try:
        stopped = False
        # in-process until the frontier is big enough to share out
        while g.n_expanded < len(flats):
            s = g.n_expanded
            if jobs > 1 and s >= parallel_after and len(flats) - s >= 2 * BATCH:
                break
            if not merge(expand_one(flats[s], movable, arrange)) or (s & 255 == 0 and timed_out()):
                stopped = True
                break
            if s & 1023 == 0:
                show(g)
        if not stopped and g.n_expanded < len(flats):
            pool = _pool(jobs)
            stopped = _expand_parallel(g, pool, merge, timed_out, show, movable, arrange)
        g.complete = not stopped and g.n_expanded == len(flats)
        clean = True
    finally:
        if pool is not None:
            if clean:  # every task was collected: a plain close cannot hang
                pool.close()
            else:
                pool.terminate()
            pool.join()
        show.done()
    g.seconds = time.perf_counter() - t0
    return g


def _pool(jobs: int):
    import multiprocessing as mp

    # fork shares the parent's imported modules, so workers start in milliseconds
    ctx = mp.get_context("fork") if "fork" in mp.get_all_start_methods() else mp.get_context()
    return ctx.Pool(jobs)


def _expand_parallel(g: StateGraph, pool, merge: Callable, timed_out: Callable, show: Callable,
                     movable, arrange: bool) -> bool:
    """Expand the rest of the graph in batches on the pool; merge in order.
    Returns True when a bound stopped it."""
    pending: deque = deque()
    submitted = g.n_expanded
    depth = 4 * pool._processes  # keep every worker busy while the parent merges
    while True:
        while len(pending) < depth and submitted < len(g.flats):
            batch = g.flats[submitted:submitted + BATCH]
            pending.append(pool.apply_async(_moves.expand, (batch, movable, arrange)))
            submitted += len(batch)
        if not pending:
            return False
        for results in pending.popleft().get():
            if not merge(results):
                _drain(pending)
                return True
        show(g)
        if timed_out():
            _drain(pending)
            return True


def _drain(pending: deque) -> None:
    """Collect the tasks still running (terminating a pool mid-task can hang)."""
    while pending:
        pending.popleft().wait()
