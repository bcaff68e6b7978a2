#!/usr/bin/env python3
"""Identification time against the crossings of the closed diagram (3 to 40+).

Prints a table (not a timed test). Four families:

* ``random``: ropes from seeded random 3D walks, projected; binned by the number of
  crossings of the over-closure before simplification. Simplification usually
  removes many of them.
* ``chain``: connected sums of overhand and figure-eight knots tied one after the
  other along one rope (3 or 4 crossings each, nothing to simplify), named as sums
  of any number of factors.
* ``overhands`` / ``fig8s``: k overhand knots (or figure-eights) of one kind in a
  row, the worst case of the factor search (many ways to split the Jones
  polynomial: 4_1#4_1 and 8_9 share one).
* ``torus``: the (2, n) torus knot words, which no move simplifies: the Jones
  polynomial of the full n-crossing diagram is computed (a 2^n state sum could not).

Each time is the median of ``--repeats`` runs of :func:`knotlang.identify.identify`
(both closures, simplification, Jones, table look-up, Alexander); ``jones`` is the
median time of the bracket alone on the unsimplified closed diagram, ``alexander``
that of the Alexander polynomial of the same diagram (a knot; ``-`` for a link).

    python benchmarks/bench_identify.py [--repeats 5] [--per-bin 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from knotlang.identify import close, identify, jones_of_word  # noqa: E402
from knotlang.identify.alexander import alexander_of_word  # noqa: E402
from knotlang.topology import State  # noqa: E402

BINS = [3, 5, 8, 10, 13, 16, 20, 25, 30, 35, 40, 45]


def median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def torus_word(n: int) -> State:
    first = [f"C{i}{'u' if i % 2 else 'l'}+" for i in range(1, n + 1)]
    second = [f"C{i}{'l' if i % 2 else 'u'}+" for i in range(1, n + 1)]
    return State.parse(" - ".join(["E_l", *first, *second, "E_r"]))


OVERHAND = ["u-", "l-", "u-", "l-", "u-", "l-"], [0, 1, 2, 0, 1, 2]
FIGURE_EIGHT = ["u-", "l+", "u+", "l-", "u-", "l+", "u+", "l-"], [0, 1, 2, 0, 3, 2, 1, 3]


def chain_word(k: int) -> State:
    """k knots in a row: overhand, figure-eight, mirrored overhand, ... (3-4 crossings each)."""
    visits = []
    base = 0
    for i in range(k):
        levels, ids = FIGURE_EIGHT if i % 3 == 1 else OVERHAND
        flip = i % 3 == 2
        for lv, x in zip(levels, ids):
            lv = lv.translate(str.maketrans("ul+-", "lu-+")) if flip else lv
            visits.append(f"C{base + x + 1}{lv}")
        base += max(ids) + 1
    return State.parse(" - ".join(["E_l", *visits, "E_r"]))


def repeat_word(k: int, pattern) -> State:
    """k copies of one knot in a row (OVERHAND or FIGURE_EIGHT)."""
    levels, ids = pattern
    visits = []
    for i in range(k):
        base = i * (max(ids) + 1)
        visits += [f"C{base + x + 1}{lv}" for lv, x in zip(levels, ids)]
    return State.parse(" - ".join(["E_l", *visits, "E_r"]))


def alexander_ms(closed, repeats: int) -> str:
    if len(closed) != 1:
        return f"{'-':>9}"
    return f"{1000 * median_time(lambda: alexander_of_word(closed), repeats):9.2f}"


def random_states(per_bin: int, seed: int = 7) -> dict[int, list[State]]:
    import numpy as np

    from knotlang.topology.projection import project

    rng = np.random.default_rng(seed)
    out: dict[int, list[State]] = {b: [] for b in BINS}
    tries = 0
    while any(len(v) < per_bin for v in out.values()) and tries < 20000:
        tries += 1
        n = int(rng.integers(5, 40))
        pts = np.cumsum(rng.normal(size=(n, 3)), axis=0)
        try:
            state = project([pts])
        except ValueError:
            continue
        c = sum(len(comp) for comp in close(state.word).word) // 2
        for b in BINS:
            if b <= c < b + max(1, b // 8 + 1) and len(out[b]) < per_bin:
                out[b].append(state)
                break
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--per-bin", type=int, default=5)
    args = ap.parse_args()

    print(f"{'family':9} {'closure':>8} {'simplified':>10} {'states':>6} {'identify ms':>12} "
          f"{'jones ms':>9} {'alex ms':>9}")
    for b, states in random_states(args.per_bin).items():
        if not states:
            continue
        rows = []
        for s in states:
            closed = close(s.word).word
            t_id = median_time(lambda: identify(s), args.repeats)
            t_j = median_time(lambda: jones_of_word(closed), args.repeats)
            t_a = median_time(lambda: alexander_of_word(closed), args.repeats) if len(closed) == 1 else None
            rows.append((sum(len(c) for c in closed) // 2, identify(s).over.crossings, t_id, t_j, t_a))
        knots = [r[4] for r in rows if r[4] is not None]
        alex = f"{1000 * statistics.median(knots):9.2f}" if knots else f"{'-':>9}"
        print(f"{'random':9} {statistics.median(r[0] for r in rows):8.0f} "
              f"{statistics.median(r[1] for r in rows):10.0f} {len(rows):6d} "
              f"{1000 * statistics.median(r[2] for r in rows):12.2f} "
              f"{1000 * statistics.median(r[3] for r in rows):9.2f} {alex}")
    named = ([("chain", chain_word(k)) for k in (1, 2, 3, 5, 7, 9, 11)]
             + [("overhands", repeat_word(k, OVERHAND)) for k in (4, 6)]
             + [("fig8s", repeat_word(k, FIGURE_EIGHT)) for k in (4, 8)])
    for family, s in named:
        closed = close(s.word).word
        t_id = median_time(lambda: identify(s), args.repeats)
        t_j = median_time(lambda: jones_of_word(closed), args.repeats)
        r = identify(s).over
        print(f"{family:9} {s.n_crossings:8d} {r.crossings:10d} {1:6d} {1000 * t_id:12.2f} "
              f"{1000 * t_j:9.2f} {alexander_ms(closed, args.repeats)}  {r.name or '(unnamed)'}")
    for n in (3, 5, 11, 21, 31, 41):
        s = torus_word(n)
        closed = close(s.word).word
        t_id = median_time(lambda: identify(s), args.repeats)
        t_j = median_time(lambda: jones_of_word(closed), args.repeats)
        print(f"{'torus':9} {n:8d} {identify(s).over.crossings:10d} {1:6d} {1000 * t_id:12.2f} "
              f"{1000 * t_j:9.2f} {alexander_ms(closed, args.repeats)}  {identify(s).over.name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
