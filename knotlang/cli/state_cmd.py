"""``knotc state``: check crossing states and list their moves."""

from __future__ import annotations

import sys

from ..topology import State
from .common import WordRun, add_words_argument, emit_json


def register(sub) -> None:
    p = sub.add_parser("state", help="check crossing states and list their basic operations")
    ssub = p.add_subparsers(dest="state_command", metavar="SUBCOMMAND")
    ssub.required = True

    c = ssub.add_parser("check", help="validate words: well formed and realizable by a rope",
                        description="Validate crossing states (exit 0 all valid, 1 any invalid).")
    add_words_argument(c)
    c.set_defaults(func=cmd_check)

    m = ssub.add_parser("moves", help="list the applicable basic operations of each word",
                        description="List applicable moves: uncrossing moves by default.")
    add_words_argument(m)
    m.add_argument("--arrange", action="store_true", help="include AO_III")
    m.add_argument("--crossing", action="store_true", help="include CO_I, CO_II and CO_IV")
    m.add_argument("--no-uncrossing", action="store_true", help="leave out the uncrossing moves")
    m.set_defaults(func=cmd_moves)

    for name in _EXTRA:
        name(ssub)


from .draw_cmd import register as _register_draw  # noqa: E402  (numpy loads only when drawing)

_EXTRA: list = [_register_draw]  # later layers (drawing) add subcommands here


def cmd_check(args) -> int:
    run = WordRun(args.words, args.json, lambda text: {
        "valid": False, "canonical": None, "crossings": written_crossings(text), "faces": None,
        "ends_same_face": None})
    for state in run:
        if args.json:
            emit_json({"valid": True, "canonical": state.text, "crossings": state.n_crossings,
                       "faces": state.diagram.total_faces(), "ends_same_face": _ends_same_face(state),
                       "errors": []})
        else:
            same = "ends in the same face" if _ends_same_face(state) else "ends in different faces"
            print(f"ok: {state} ({state.n_crossings} crossings, {state.diagram.total_faces()} faces, {same})")
    return run.status


def written_crossings(text: str) -> int:
    """How many crossings a word that is not a state names (distinct numbers of the visits the
    state parser reads in it): the count a reader sees, kept in the JSON when it is rejected."""
    from ..topology.parse import tokenize

    return len({v.number for comp in tokenize(text)[0] for v in comp.visits})


def _ends_same_face(state: State) -> bool:
    """True when every rope has its two ends in one face."""
    dg = state.diagram
    return all(dg.ends_same_face(i) for i, c in enumerate(state.components) if c.movable)


def cmd_moves(args) -> int:
    run = WordRun(args.words, args.json, {"state": None, "moves": []})
    for state in run:
        moves = state.moves(uncrossing=not args.no_uncrossing, arrange=args.arrange,
                            crossing=args.crossing)
        if args.json:
            emit_json({"state": state.text, "moves": [m.to_json() for m in moves]})
        else:
            print(f"{state}: {len(moves)} moves")
            for m in moves:
                print(f"  {m.describe()}")
    sys.stdout.flush()
    return run.status
