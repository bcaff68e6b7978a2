#!/usr/bin/env python3
"""Regenerate ``knotlang/data/knots.tsv``: prime knots up to 10 crossings from KnotInfo.

Build-time only: needs the PyPI package ``database_knotinfo`` (the KnotInfo
database of C. Livingston and A. H. Moore as Python data; GPL-2.0-or-later),
which knotlang does not depend on at run time::

    pip install database_knotinfo
    python tools/make_knot_table.py            # writes knotlang/data/knots.tsv
    python tools/make_knot_table.py --check    # exit 1 if the shipped file differs

Every row is checked before it is written: the Jones polynomial knotlang's own
bracket computes from KnotInfo's PD code must equal KnotInfo's Jones column, and the
Alexander polynomial knotlang computes from it (Fox calculus) KnotInfo's Alexander
column.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from knotlang.identify.alexander import alexander  # noqa: E402
from knotlang.identify.jones import PD, jones, signs_from_labels  # noqa: E402

OUT = ROOT / "knotlang" / "data" / "knots.tsv"
MAX_CROSSINGS = 10
COLUMNS = ("name", "crossings", "symmetry", "adequate", "jones", "alexander", "pd")


def _jones_from_vector(vec: str) -> dict[int, int]:
    """KnotInfo's ``jones_polynomial_vector``: ``[lowest, highest, coefficients...]`` in t."""
    nums = [int(v) for v in vec.strip("[] ").split(",")] if vec.strip() != "1" else [0, 0, 1]
    lo, hi, coeffs = nums[0], nums[1], nums[2:]
    if len(coeffs) != hi - lo + 1:
        raise ValueError(f"bad Jones vector {vec!r}")
    return {2 * (lo + k): c for k, c in enumerate(coeffs) if c}  # in s = t^(1/2)


def _alexander_from_vector(vec: str) -> dict[int, int]:
    """KnotInfo's ``alexander_polynomial_vector`` (``[lowest, highest, coefficients...]``,
    lowest power 0), normalised as knotlang has it: symmetric, ``Delta(1) = 1``."""
    if vec.strip() in ("", "1"):
        return {0: 1}
    nums = [int(v) for v in vec.strip("[] ").split(",")]
    lo, hi, coeffs = nums[0], nums[1], nums[2:]
    if len(coeffs) != hi - lo + 1 or (hi - lo) % 2:
        raise ValueError(f"bad Alexander vector {vec!r}")
    mid = (lo + hi) // 2
    out = {lo + k - mid: c for k, c in enumerate(coeffs) if c}
    return out if sum(out.values()) > 0 else {e: -c for e, c in out.items()}


def _coefficients(p: dict[int, int]) -> str:
    """``lowest power, then every coefficient from there up`` (powers of one variable)."""
    lo = min(p)
    return " ".join(str(v) for v in [lo, *(p.get(e, 0) for e in range(lo, max(p) + 1))])


def _parse_pd(text: str) -> list[tuple[int, int, int, int]]:
    import json

    return [tuple(x) for x in json.loads(text)] if text.strip() else []


def build() -> str:
    from importlib.metadata import version

    from database_knotinfo import link_list

    rows = []
    for rec in link_list()[1:]:  # row 0 holds the column titles
        if not rec["crossing_number"].isdigit() or int(rec["crossing_number"]) > MAX_CROSSINGS:
            continue
        name = rec["name"]
        pd = _parse_pd(rec["pd_notation"])
        want = _jones_from_vector(rec["jones_polynomial_vector"])
        code = PD(tuple(pd), signs_from_labels(pd)) if pd else None
        got = jones(code) if code else {0: 1}
        if got != want:
            raise SystemExit(f"{name}: Jones from the PD code {got} differs from KnotInfo's {want}")
        want_a = _alexander_from_vector(rec["alexander_polynomial_vector"])
        got_a = alexander(code) if code else {0: 1}
        if got_a != want_a:
            raise SystemExit(f"{name}: Alexander from the PD code {got_a} differs from KnotInfo's {want_a}")
        sym = rec["symmetry_type"].strip().replace(" ", "-") or "-"
        jones_txt = _coefficients({e // 2: c for e, c in want.items()})
        alex_txt = _coefficients(want_a)
        pd_txt = ";".join(",".join(str(e) for e in x) for x in pd) or "-"
        rows.append((name, rec["crossing_number"], sym, rec["adequate"].strip() or "-", jones_txt, alex_txt,
                     pd_txt))
    header = [
        "# Prime knots up to 10 crossings (Rolfsen table order), one chirality each.",
        "# Source: KnotInfo, C. Livingston and A. H. Moore, https://knotinfo.org, as packaged by",
        f"#   the PyPI package database_knotinfo {version('database_knotinfo')} (GPL-2.0-or-later);",
        "#   see README.md beside this file. Regenerate: python tools/make_knot_table.py",
        "# jones: lowest power of t, then the coefficients of V(t) from that power up;",
        "#   V is KnotInfo's (the chirality of KnotInfo's diagram; 3_1: t + t^3 - t^4).",
        "# alexander: KnotInfo's Alexander polynomial, the same way, normalised symmetric with",
        "#   Delta(1) = 1 (3_1: t^-1 - 1 + t, written -1 1 -1 1).",
        "# pd: KnotInfo's PD code, crossings ';'-separated, edges ccw from the incoming under-strand.",
        "# symmetry: KnotInfo's symmetry type; adequate: KnotInfo's Y/N.",
        "\t".join(COLUMNS),
    ]
    return "\n".join(header + ["\t".join(r) for r in rows]) + "\n"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with the shipped file, write nothing")
    args = ap.parse_args()
    text = build()
    if args.check:
        same = OUT.exists() and OUT.read_text(encoding="utf-8") == text
        print("knots.tsv is up to date" if same else "knots.tsv differs from the KnotInfo data")
        return 0 if same else 1
    from knotlang.cli.common import write_atomic

    write_atomic(OUT, text)
    knots = sum(1 for line in text.splitlines() if line and not line.startswith("#")) - 1
    print(f"wrote {OUT.relative_to(ROOT)}: {knots} knots")
    return 0


if __name__ == "__main__":
    sys.exit(main())
