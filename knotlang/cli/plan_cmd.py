"""``knotc plan``: minimal plans between two crossing states (Wakamatsu §4)."""

from __future__ import annotations

import sys

from .common import emit_json, errors_json, positive_float, positive_int, print_diagnostics

UNKNOT = "E_l - E_r"


def register(sub) -> None:
    p = sub.add_parser(
        "plan", help="minimal tying, untying or transforming plans between two states",
        description="Plans with the fewest transitions (N_t) from FROM to TO. FROM defaults to "
                    "E_l - E_r: a tying plan, the reversed untying plan of TO (Theorem 1). TO = "
                    "E_l - E_r: an untying plan. Otherwise crossing moves are used too. Among "
                    "equally short plans the one with the fewest regrasps (N_r) for --robot "
                    "is chosen.")
    p.add_argument("states", nargs="+", metavar="STATE", help="[FROM] TO")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--arrange", action="store_true", help="allow AO_III (Reidemeister III)")
    p.add_argument("--method", choices=("astar", "iterative"), default="astar",
                   help="untying/tying search: A* with an admissible bound (default, all minimal "
                        "plans) or the seed's iterative algorithm (most UO_II first)")
    p.add_argument("--robot", default="scara", metavar="PRESET|FILE",
                   help="capability used to choose among equally short plans: a preset "
                        "(scara, dual-arm, hand) or a YAML file (default scara)")
    p.add_argument("--no-select", action="store_true",
                   help="do not choose by regrasps: the first minimal plan in move order")
    p.add_argument("--plans", type=positive_int, default=64, metavar="K",
                   help="consider at most K minimal plans (default 64)")
    p.add_argument("--all", action="store_true", help="print every minimal plan considered")
    p.add_argument("--max-states", type=positive_int, metavar="N",
                   help="stop after N states (default: 2,000,000 for untying/tying searches, "
                        "200,000 for the minimality proof of plans with crossing moves)")
    p.add_argument("--timeout", type=positive_float, metavar="S", help="stop after S seconds")
    p.set_defaults(func=cmd_plan, parser=p)


def _parse(text: str, what: str):
    from ..topology import State

    state, diags = State.check(text)
    if state is None:
        print_diagnostics(diags, f"<{what}>", text, 1)
    return state, diags


def _capability(spec: str):
    """A preset name or a YAML file; ``(capability, error message, exit status)``: a name
    that is neither (or a file that cannot be read) is a usage error (2), a file whose
    content is wrong a rejected input (1)."""
    from pathlib import Path

    from ..plan.capability import PRESET_NAMES, Capability, CapabilityError

    try:
        if spec in PRESET_NAMES:
            return Capability.preset(spec), None, 0
        path = Path(spec)
        if not path.is_file():
            return None, (f"--robot: {spec!r} is neither a preset ({', '.join(PRESET_NAMES)}) "
                          "nor a file"), 2
        return Capability.from_yaml(path.read_text(encoding="utf-8")), None, 0
    except CapabilityError as exc:
        return None, f"--robot {spec}: {exc}", 1
    except OSError as exc:
        return None, f"--robot: cannot read {spec}: {exc.strerror or exc}", 2


def cmd_plan(args) -> int:
    import time

    from ..plan.graph import Limits
    from ..plan.plans import plan as make_plans
    from ..plan.plans import step_json

    if len(args.states) > 2:
        args.parser.error("give TO, or FROM and TO")
    texts = args.states if len(args.states) == 2 else [UNKNOT, args.states[0]]
    parsed = [_parse(t, w) for t, w in zip(texts, ("FROM", "TO"))]
    if any(s is None for s, _ in parsed):
        if args.json:
            emit_json({"error": "invalid state", "errors": {
                w: errors_json(d) for (s, d), w in zip(parsed, ("from", "to")) if s is None}})
        return 1
    source, target = (s for s, _ in parsed)
    if len(args.states) == 1 and len(target.components) > 1:
        from ..topology import State

        source = State.unknot(list(target.components))
    if [c.kind for c in source.components] != [c.kind for c in target.components]:
        print("knotc plan: FROM and TO must have the same components (number and kind)",
              file=sys.stderr)
        return 1
    cap = None
    if not args.no_select:
        cap, err, status = _capability(args.robot)
        if err:
            print(f"knotc plan: {err}", file=sys.stderr)
            return status
    if args.method == "iterative" and args.arrange:
        args.parser.error("--method iterative uses uncrossing moves only; drop --arrange")
    from ..report.progress import Progress

    progress = Progress()  # on a terminal only
    limits = Limits(args.max_states, args.timeout, progress if progress.enabled else None)
    t0 = time.perf_counter()
    res = make_plans(source, target, arrange=args.arrange, method=args.method,
                     limits=limits, max_plans=args.plans)
    chosen, selection = _choose(res.plans, cap)
    if (cap is not None and selection is not None and not selection["realized"] and source.n_crossings == 0
            and args.method == "astar" and res.plans):
        # every minimal plan moves a clamped end: the shortest plans that keep those ends still
        still = cap.still_ends(target.components)
        if still:
            kept = make_plans(source, target, arrange=args.arrange, method=args.method,
                              limits=limits, max_plans=args.plans, still=still)
            kept_chosen, kept_selection = _choose(kept.plans, cap)
            if kept_selection is not None and kept_selection["realized"]:
                kept_selection["still"] = sorted(f"{target.components[i].name}.{e}" for i, e in still)
                kept_selection["minimal_moves"] = len(res.plans[0].moves)
                res, chosen, selection = kept, kept_chosen, kept_selection
    seconds = time.perf_counter() - t0
    progress.done()
    if res.search.stopped:
        if res.search.stopped == "max-states" and args.max_states is None:
            from ..plan.plans import SEARCH_STATES

            bound = f"the search's {SEARCH_STATES:,}-state limit (raise it with --max-states)"
        else:
            bound = f"--{res.search.stopped}"
        print(f"knotc plan: stopped by {bound}"
              f"{'' if res.plans else ': no plan found'} ({res.search.states} states searched)",
              file=sys.stderr)
    if args.json:
        out = {"from": source.text, "to": target.text,
               "kind": res.plans[0].kind if res.plans else None,
               "transitions": res.n_t, "minimal": res.minimal, "exhaustive": res.exhaustive,
               "plans": len(res.plans), "note": res.note,
               "search": {k: v for k, v in res.search.figures().items() if k != "seconds"},
               "selection": selection, "plan": None}
        if chosen is not None:
            out["plan"] = _steps_json(chosen, step_json)
        if args.all:
            out["all"] = [[step_json(m) for m in p.moves] for p in res.plans]
        out["seconds"] = round(seconds, 6)
        emit_json(out)
    else:
        _print_text(res, chosen, selection, seconds, args.all)
    return 0 if res.plans or source == target else 1


def _choose(plans, cap):
    """The plan to show and a summary of the selection (None when not selecting)."""
    if not plans:
        return None, None
    if cap is None:
        return (plans[0], None), None
    from ..plan.select import select

    sel = select([p.moves for p in plans], cap)
    summary = {"robot": cap.name, "considered": len(plans), "realized": len(sel.ranked),
               "rejected": len(sel.rejected), "n_r": sel.best.n_r if sel.best else None}
    if sel.best is None:
        summary["reason"] = sel.rejected[0].reason if sel.rejected else None
        return (plans[0], None), summary
    index = next(i for i, p in enumerate(plans) if p.moves == sel.best.moves)
    return (plans[index], sel.best), summary


def _steps_json(chosen, step_json) -> list[dict]:
    plan, real = chosen
    steps = [step_json(m) for m in plan.moves]
    if real is not None:
        for d, st in zip(steps, real.steps):
            d["action"] = st.action.to_json()
            d["sides"] = list(st.sides)
            d["regrasp"] = st.regrasp
    return steps


def _print_text(res, chosen, selection, seconds: float, show_all: bool) -> None:
    if chosen is None:
        print(res.note if res.note.startswith("no plan") else f"no plan found ({res.note})")
        return
    plan, real = chosen
    if plan.kind == "none":
        print(f"no moves needed: {plan.source} is already the goal")
        return
    how = "minimal" if res.minimal else "not proved minimal"
    if selection is not None and selection.get("still"):
        how = (f"shortest keeping {', '.join(selection['still'])} still; the minimal plans "
               f"({selection['minimal_moves']} moves) all move it")
    extra = ""
    if selection is not None:
        if real is not None:
            extra = (f"; {selection['realized']} of {selection['considered']} realizable by "
                     f"{selection['robot']}, this one with N_r = {real.n_r}")
        else:
            extra = f"; none realizable by {selection['robot']}: {selection['reason']}"
    print(f"{plan.kind} plan: {plan.n_t} transitions ({how}, {len(res.plans)} "
          f"{'plan' if len(res.plans) == 1 else 'plans'} of that length{extra}) in {seconds:.3f} s")
    print(f"  from {plan.source}")
    for i, m in enumerate(plan.moves, 1):
        act = ""
        if real is not None:
            act = f"  [{real.steps[i - 1].action.describe()}]"
        print(f"  {i:3d}. {m.describe()}{act}")
    if res.note:
        print(f"  note: {res.note}")
    if show_all:
        for k, p in enumerate(res.plans, 1):
            print(f"  plan {k}: " + "; ".join(f"{m.op} {','.join(m.crossings)}" for m in p.moves))
