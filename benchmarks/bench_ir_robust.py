#!/usr/bin/env python3
"""Is each recipe's IR outcome robust to the last bits of floating point?

The IR's search makes thousands of geometric decisions (a crossing on this edge or the next, a
clearance above or below a threshold). A decision taken by a rounding error makes the outcome
depend on the machine: session 9 found the clove and cow hitches compiling on an AVX-512 machine
and refused on an AVX-2 one (numpy rounds some array operations differently), because a
crossing that lay exactly on a rod vertex was matched per edge. This benchmark looks for such
knife edges without a second machine: it lowers every recipe (or ``--recipes``) once as the
compiler does, then ``--runs`` more times with the start layout moved by a seeded random
``--noise`` (default 1e-9 m: a thousand times finer than anything the IR writes, far coarser
than a rounding error), and prints per recipe the outcome (compiled, or refused at step N),
how many jittered runs gave the same outcome, and how many gave byte-identical IR. A robust
recipe scores ``runs/runs`` on the outcome; the IR itself may differ in its last written
digits. Not a timed test; several minutes for the shipped recipes.

    python benchmarks/bench_ir_robust.py [--recipes clove-hitch cow-hitch] [--runs 3]
        [--noise 1e-9] [--front]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))

from knotlang.backends.base import get_backend  # noqa: E402
from knotlang.ir import lower as lowering  # noqa: E402
from knotlang.ir.serialize import dumps  # noqa: E402
from knotlang.recipe import check_text  # noqa: E402
from test_ir_robust import jittered  # noqa: E402  (the one jitter, shared with the test)

_STRAIGHT = lowering.straight


def _outcome(path: Path, front: bool, noise: float, seed: int | None) -> tuple[str, str | None, float]:
    """(outcome, IR text or None, seconds) of lowering ``path``; ``seed``: jitter the start."""
    text = path.read_text(encoding="utf-8")
    (checked,) = check_text(text, path.name).recipes
    if seed is not None:
        lowering.straight = jittered(_STRAIGHT, noise, seed)
    opts = lowering.Options(front=get_backend("scara").front_skills) if front else lowering.Options()
    t = time.perf_counter()
    try:
        doc = lowering.lower(checked, path.name, text, opts)
        out, ir = "compiled", dumps(doc, "yaml")
    except lowering.LoweringError as e:
        d = e.diagnostics[0]
        out, ir = f"refused at line {d.line} ({d.code})", None
    finally:
        lowering.straight = _STRAIGHT
    return out, ir, time.perf_counter() - t


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--recipes", nargs="*", help="recipe names (default: every shipped recipe)")
    ap.add_argument("--runs", type=int, default=3, help="jittered runs per recipe (default 3)")
    ap.add_argument("--noise", type=float, default=1e-9, help="largest jitter of a rope point, m")
    ap.add_argument("--front", action="store_true", help="the IR from the front (SCARA, dual-arm)")
    args = ap.parse_args()
    names = args.recipes or sorted(p.stem for p in (ROOT / "recipes").glob("*.knot"))
    print(f"## IR outcome under a {args.noise:g} m jitter of the start layout, {args.runs} runs"
          f"{' (from the front)' if args.front else ''}\n")
    print("| recipe | outcome | s | same outcome | identical IR |")
    print("| --- | --- | ---: | ---: | ---: |")
    for name in names:
        path = ROOT / "recipes" / f"{name}.knot"
        base, ir, secs = _outcome(path, args.front, args.noise, None)
        same = identical = 0
        for k in range(args.runs):
            out, ir_k, _ = _outcome(path, args.front, args.noise, k + 1)
            same += out == base
            identical += ir is not None and ir_k == ir
        ident = f"{identical}/{args.runs}" if ir is not None else "-"
        print(f"| {name} | {base} | {secs:.1f} | {same}/{args.runs} | {ident} |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
