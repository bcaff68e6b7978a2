"""``knotc graph``: the crossing-state graph of a state (Wakamatsu §4)."""

from __future__ import annotations

import sys

from .common import WordRun, add_words_argument, emit_json, positive_float, positive_int

FORMATS = (".graphml", ".dot", ".json")


def register(sub) -> None:
    p = sub.add_parser(
        "graph", help="build the state graph of uncrossing moves down to E_l - E_r",
        description="Every state reachable by uncrossing moves (UO_I, UO_II, UO_IV; AO_III with "
                    "--arrange), counted as distinct transitions (semantics §4). Prints "
                    "{states, transitions, seconds}; with a bound also 'complete'.")
    add_words_argument(p)
    p.add_argument("--arrange", action="store_true", help="include AO_III (Reidemeister III)")
    p.add_argument("-o", "--output", metavar="FILE",
                   help="write the graph to FILE.graphml, FILE.dot or FILE.json (one word only)")
    p.add_argument("--max-states", type=positive_int, metavar="N",
                   help="stop after N states (partial figures, 'complete': false)")
    p.add_argument("--timeout", type=positive_float, metavar="S",
                   help="stop after S seconds (partial figures, 'complete': false)")
    p.add_argument("--jobs", type=positive_int, metavar="N",
                   help="worker processes for large graphs (default: the cores available)")
    p.set_defaults(func=cmd_graph, parser=p)


def cmd_graph(args) -> int:
    from ..plan.graph import Limits, build_graph

    if args.output:
        if not args.output.lower().endswith(FORMATS):
            args.parser.error(f"-o: the file name must end in {', '.join(FORMATS)}: {args.output!r}")
        if len(args.words) != 1 or args.words == ["-"]:
            args.parser.error("-o writes one graph: give exactly one WORD")
    limits = Limits(args.max_states, args.timeout)
    run = WordRun(args.words, args.json,
                  {"state": None, "states": None, "transitions": None, "seconds": None})
    for state in run:
        g = build_graph(state, arrange=args.arrange, limits=limits, jobs=args.jobs)
        out = {"state": state.text, **g.figures()}
        if limits.bounded:
            out["complete"] = g.complete
        if not g.complete:
            bound = (f"--max-states {limits.max_states}" if g.stopped == "max-states"
                     else f"--timeout {limits.timeout:g}")
            print(f"knotc graph: stopped by {bound}: partial graph of {g.n_states} states "
                  f"({g.n_expanded} expanded), {g.n_transitions} transitions", file=sys.stderr)
        if args.output:
            try:
                _write(g, args.output)
            except OSError as exc:
                print(f"knotc graph: error: cannot write {args.output}: {exc.strerror or exc}",
                      file=sys.stderr)
                return 2
        if args.json:
            emit_json(out)
        else:
            done = "" if g.complete else " (partial)"
            print(f"{state}: {g.n_states} states, {g.n_transitions} transitions{done} "
                  f"in {g.seconds:.3f} s")
    sys.stdout.flush()
    return run.status


def _write(g, path: str) -> None:
    from .common import write_atomic

    low = path.lower()
    if low.endswith(".graphml"):
        data = g.to_graphml()
    elif low.endswith(".dot"):
        data = g.to_dot()
    else:
        data = g.to_json()
    write_atomic(path, data)
