"""``knotc identify``: the knot a crossing state ties (over- and under-closure), and the
shipped recipe whose final state it is."""

from __future__ import annotations

from .common import WordRun, add_words_argument, emit_json


def register(sub) -> None:
    p = sub.add_parser(
        "identify", help="name the knot a state ties: Jones polynomial, knot table, recipe library",
        description="Close each state (an arc above everything, and one below), simplify, "
                    "compute the Jones polynomial and name the knot from the table of prime "
                    "knots up to 10 crossings and their connected sums, checked by the Alexander "
                    "polynomial; also name the shipped "
                    "recipe whose final state it is exactly (a sheet bend, a clove hitch). "
                    "Exit 0 when every word is a valid state, 1 otherwise.")
    add_words_argument(p)
    p.set_defaults(func=cmd_identify)


def cmd_identify(args) -> int:
    from ..identify import identify  # the tables are read on first use
    from ..identify.library import lookup

    run = WordRun(args.words, args.json,
                  {"over": None, "under": None, "ends_same_face": None, "library": None})
    for state in run:
        result = identify(state)
        recipes = lookup(state)
        if args.json:
            emit_json({**result.to_json(), "library": [e.to_json() for e in recipes]})
            continue
        print(state.text)
        _print_closure("over-closure ", result.over)
        if result.ends_same_face:
            print("  under-closure: the same (the ends lie in one face)")
        else:
            _print_closure("under-closure", result.under)
        for entry in recipes:
            print(f"  recipe       : {entry.describe()}")
    return run.status


def _print_closure(label: str, kt) -> None:
    from ..identify import format_jones

    print(f"  {label}: {kt.describe()}; {kt.crossings} crossings; Jones {format_jones(kt.jones)}")
