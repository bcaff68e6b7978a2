"""``knotc verify TRAJ``: re-check a compiled trajectory file against its limits and its robot."""

from __future__ import annotations

import sys

#: diagnostic codes (docs/diagnostics.md)
BAD_FILE = "B020"
FAILED = "B030"


def register(sub) -> None:
    p = sub.add_parser(
        "verify", help="check a compiled trajectory: limits, continuity, table, grasp points",
        description="Sample a trajectory file written by 'knotc compile' (JSON, or CSV with its "
                    "OUT.csv.json sidecar) and check every joint's position, velocity, "
                    "acceleration and jerk against the limits it carries, continuity, table "
                    "clearance of every point forward kinematics gives, and that the tool is "
                    "within 1 mm of each IR grasp point. Exit 0 if everything holds, 1 if "
                    "anything fails, 2 if the file cannot be read.")
    p.add_argument("traj", metavar="TRAJ", help="trajectory file (.json or .csv), '-' for stdin (JSON)")
    p.add_argument("--robot", metavar="FILE",
                   help="check against this robot model's limits and kinematics instead of the "
                        "ones the file carries")
    p.add_argument("--json", action="store_true", help="the report as one JSON object")
    p.set_defaults(func=cmd_verify)


def _fail(path: str, code: str, message: str, as_json: bool, status: int = 1) -> int:
    from .common import emit_json

    if as_json:
        emit_json({"file": path, "ok": False, "errors": [{"code": code, "message": message}]})
    else:
        print(f"{path}: error[{code}]: {message}", file=sys.stderr)
    return status


def cmd_verify(args) -> int:
    from ..backends.base import BackendError, get_backend
    from ..backends.robot import RobotError
    from ..trajectory.verify import verify
    from ..trajectory.writers import ProgramFileError, read_program
    from .common import emit_json

    path = args.traj
    try:
        text = sys.stdin.read() if path == "-" else open(path, encoding="utf-8").read()
    except OSError as exc:
        return _fail(path, BAD_FILE, f"cannot read: {exc.strerror}", args.json, 2)
    except UnicodeDecodeError:
        return _fail(path, BAD_FILE, "not UTF-8 text", args.json, 2)
    try:
        program = read_program("-.json" if path == "-" else path, text)
        backend = get_backend(program.backend)
        robot = backend.load_robot(args.robot) if args.robot else None
        if robot is not None:
            # a placement the compiler resolved (the SCARA's base, the dual-arm's placement:
            # auto) stays the file's
            from dataclasses import replace

            kin, placed = dict(robot.kinematics), program.robot.get("kinematics", {})
            for key, default in (("base", "auto"), ("placement", None)):
                if key in placed and kin.get(key, default) == "auto":
                    kin[key] = placed[key]
            robot = replace(robot, kinematics=kin)
        report = verify(program, backend, robot)
    except ProgramFileError as exc:
        return _fail(path, BAD_FILE, str(exc), args.json)
    except (BackendError, RobotError) as exc:
        where = getattr(exc, "source", None) or path
        if args.json:
            emit_json({"file": path, "ok": False, "errors": [x.to_json() for x in exc.diagnostics]})
        else:
            text_of = getattr(exc, "text", None)
            for x in exc.diagnostics:
                print(x.render(where, text_of), file=sys.stderr)
        return exc.status
    if args.json:
        emit_json({"file": path, **report.to_json()})
        return 0 if report.ok else 1
    for v in report.violations:
        at = f"{v.trajectory}, t = {v.time:.4f} s" if v.trajectory else f"t = {v.time:.4f} s"
        print(f"{path}: error[{FAILED}]: {v.check}: {v.message} ({at})", file=sys.stderr)
    for check, n in sorted(report.counts.items()):
        shown = sum(1 for v in report.violations if v.check == check)
        if n > shown:
            print(f"{path}: note: {n - shown} more {check} violation(s)", file=sys.stderr)
    points = sum(report.checked.values())
    worst = {}
    for key, usage in report.peaks.items():
        for what, u in usage.items():
            if u > worst.get(what, (0.0, ""))[0]:
                worst[what] = (u, key)
    summary = ", ".join(f"{what} {u:.0%} ({key})" for what, (u, key) in sorted(worst.items()))
    grasp = (f"; {len(report.grasp_errors)} grasp points within "
             f"{max(report.grasp_errors) * 1000:.3f} mm" if report.grasp_errors else "")
    status = "ok" if report.ok else "FAILED"
    print(f"{path}: {status}: {len(program.trajectories)} trajector{'y' if len(program.trajectories) == 1 else 'ies'}, {points} points, "
          f"{program.duration:.3f} s{grasp}")
    if summary:
        print(f"  peak use of limits: {summary}")
    return 0 if report.ok else 1
