"""``knotc simulate FILE``: replay the compiled motions on a rope simulated with MuJoCo and judge every step.

FILE is a recipe (compiled to IR first) or an IR document. ``--backend ir``
(the default) replays the IR's gripper paths; any other backend compiles the
IR for its robot and replays its tools' Cartesian paths (forward kinematics).
After each step the simulated rope is projected onto the table and its
crossing state compared with the planned one. Exit 0 when every step matches,
1 when one does not (or the input is rejected, or the run hits its bounds),
2 on a usage error. Needs the ``sim`` extra (``pip install 'knotlang[sim]'``).
"""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

from .common import number_arg


def register(sub) -> None:
    p = sub.add_parser("simulate", help="replay compiled motions on a simulated rope (MuJoCo) and check each step",
                       description="Replay the gripper motions of a compiled recipe on a rope simulated with "
                                   "MuJoCo; after each step, project the rope and compare its crossing state "
                                   "with the planned one. Exit 0 when every step matches, 1 otherwise or on "
                                   "rejected input, 2 on a usage error.")
    p.add_argument("file", metavar="FILE", help="a .knot recipe or an IR document (YAML or JSON)")
    p.add_argument("--backend", default="ir", metavar="NAME",
                   help="ir (default: the IR's own gripper paths), or a robot backend (scara, dual-arm, "
                        "hand, ...) whose tool paths are replayed")
    p.add_argument("--recipe", metavar="NAME", help="which knot of the file (needed when it has several)")
    p.add_argument("--sim-config", metavar="FILE", help="simulation parameters (YAML; docs/simulation.md)")
    p.add_argument("--seed", type=number_arg(int, 0), metavar="N",
                   help="perturb the initial rope layout smoothly with this seed (same start state)")
    p.add_argument("--timeout", type=number_arg(float, 0.0, above=True), default=300.0, metavar="S",
                   help="wall-clock bound of the run in seconds (default 300)")
    p.add_argument("--steps", type=int, metavar="N", help="replay only the first N steps")
    p.add_argument("--frames", metavar="DIR", help="write PNG frames of the run into DIR")
    p.add_argument("--frame-period", type=number_arg(float, 0.0, above=True), default=0.1, metavar="S",
                   help="simulated seconds between frames (default 0.1)")
    p.add_argument("--video", metavar="OUT", help="also encode the frames as a video (needs ffmpeg)")
    p.add_argument("--json", action="store_true", help="print the result as one JSON object")
    p.set_defaults(func=run)


def _usage(msg: str) -> int:
    print(f"knotc simulate: error: {msg}", file=sys.stderr)
    return 2


def _error(args, code: str, msg: str, status: int = 1, hint: str | None = None) -> int:
    if args.json:
        from .common import emit_json

        emit_json({"success": False, "file": args.file, "steps": [],
                   "diagnostics": [{"code": code, "severity": "error", "message": msg, "line": 1, "column": 1,
                                    **({"hint": hint} if hint else {})}]})
    else:
        print(f"knotc simulate: error[{code}]: {msg}" + (f"\n  hint: {hint}" if hint else ""), file=sys.stderr)
    return status


def _diags(args, diags, source: str, text: str | None) -> int:
    if args.json:
        from .common import emit_json

        emit_json({"success": False, "file": source, "steps": [], "diagnostics": [d.to_json() for d in diags]})
    else:
        for d in diags:
            print(d.render(source, text), file=sys.stderr)
    return 1


def _load_document(args):
    """(document, source, text) or an exit status."""
    from .check_cmd import read_input

    data = read_input(args.file)
    if data is None:
        return 2
    path = "<stdin>" if args.file == "-" else args.file
    text = data.decode("utf-8", errors="replace")
    if not path.endswith(".knot"):
        from ..ir.serialize import ReadError, loads

        try:
            raw = loads(text)
        except ReadError:
            raw = None
        if isinstance(raw, dict) and raw.get("format") == "knotlang-ir":
            from ..ir.schema import from_data
            from ..ir.validate import validate

            diags = validate(raw)
            if diags:
                return _diags(args, diags, path, text)
            return from_data(raw), path, text
    from ..ir.lower import LoweringError, Options, lower
    from ..recipe import check_bytes
    from .common import pick_recipe

    rep = check_bytes(data, path, require_knot=True)
    if not rep.ok:
        return _diags(args, [d for d in rep.diagnostics if d.severity == "error"], path, rep.text)
    checked, problem = pick_recipe(rep.recipes, args.recipe, path)
    if problem:
        return _usage(problem)
    options = Options()
    if args.backend != "ir":  # realize the steps as that robot does them (from above, say)
        from .compile_backend import front_skills

        options = Options(front=front_skills(args.backend))
    try:
        return lower(checked, path, rep.text, options), path, rep.text
    except LoweringError as e:
        return _diags(args, e.diagnostics, path, rep.text)


def run(args) -> int:
    from ..sim.config import BAD_INPUT, NO_MUJOCO, OUT_OF_TIME, ConfigError, load

    # --timeout, --frame-period and --seed are checked by argparse (number_arg)
    if args.steps is not None and args.steps < 1:
        return _usage("--steps must be >= 1")
    if args.video and not args.frames:
        return _usage("--video encodes the frames: give --frames DIR too")
    if args.video and shutil.which("ffmpeg") is None:
        return _usage("--video needs ffmpeg, which is not installed here; --frames DIR writes PNG frames")
    try:
        config = load(args.sim_config)
    except ConfigError as exc:
        _diags(args, exc.diagnostics, exc.source, exc.text)
        return exc.status
    if args.frames:
        from ..sim.frames import prefer_egl

        prefer_egl()
    try:
        import mujoco  # noqa: F401
    except ImportError:
        return _error(args, NO_MUJOCO, "the simulator needs MuJoCo, which is not installed",
                      hint="pip install '.[sim]' in a checkout, or 'knotlang[sim]'")
    got = _load_document(args)
    if isinstance(got, int):
        return got
    doc, source, text = got
    if not doc.steps:
        return _error(args, BAD_INPUT, "the recipe has no step to simulate")
    if any(c.kind == "rope" for c in doc.components) is False:
        return _error(args, BAD_INPUT, "the recipe has no rope")
    writer = None
    if args.frames:
        from ..sim.frames import FrameWriter

        try:
            writer = FrameWriter(args.frames)
        except OSError as exc:
            return _usage(f"cannot write frames into {args.frames}: {exc.strerror or exc}")
    from ..sim.run import simulate, simulate_program

    if args.backend == "ir":
        result = simulate(doc, config, seed=args.seed, timeout=args.timeout, max_steps=args.steps,
                          on_frame=writer, frame_period=args.frame_period)
    else:
        from ..backends.base import BackendError, BackendRefusal, LowerOptions, get_backend
        from ..backends.compile import VerificationFailed, compile_ir
        from ..backends.robot import RobotError

        try:
            backend = get_backend(args.backend)
            compiled = compile_ir(doc, backend, None, LowerOptions())
            robot = backend.load_robot(None)
        except BackendError as exc:
            _diags(args, exc.diagnostics, "knotc simulate", None)
            return 2
        except RobotError as exc:
            return _diags(args, exc.diagnostics, exc.source, exc.text)
        except BackendRefusal as exc:
            if not args.json:
                print(f"{source}: the {args.backend} backend does not compile this recipe, so there is "
                      "no robot motion to simulate (--backend ir replays the IR's own gripper paths)",
                      file=sys.stderr)
            return _diags(args, exc.diagnostics, source, text)
        except VerificationFailed as exc:
            return _diags(args, exc.diagnostics[:10], source, None)
        steps = doc.steps if args.steps is None else doc.steps[:args.steps]
        from dataclasses import replace

        result = simulate_program(replace(doc, steps=steps), compiled.program, backend, robot, config,
                                  seed=args.seed, timeout=args.timeout, on_frame=writer,
                                  frame_period=args.frame_period)
    out = result.to_json()
    out["file"] = source
    if writer is not None:
        writer.close()
        out["frames"] = {"directory": str(args.frames), "count": writer.count, "renderer": writer.how}
        if writer.why_drawn:
            out["frames"]["why_drawn"] = writer.why_drawn
        if args.video:
            status = _encode(args.frames, args.video, args.frame_period)
            if status:
                return _error(args, BAD_INPUT, f"ffmpeg could not encode {args.video}: {status}")
            out["video"] = args.video
    if args.json:
        from .common import emit_json

        emit_json(out)
    else:
        _print(result, out)
    if result.stopped and ("limit" in result.stopped or "timeout" in result.stopped):
        print(f"knotc simulate: error[{OUT_OF_TIME}]: {result.stopped}", file=sys.stderr)
    return 0 if result.success else 1


def _print(result, out) -> None:
    seed = "-" if result.seed is None else result.seed
    print(f"{result.recipe}: {len(result.steps)} step(s) replayed, backend {result.backend}, seed {seed}")
    for s in result.steps:
        print(f"step {s.index} ({s.kind}): {s.text}")
        print(f"  planned   {s.planned}")
        print(f"  observed  {s.observed if s.observed is not None else '(none: ' + (s.error or '?') + ')'}")
        print(f"  match     {'yes' if s.match else 'NO'}")
        for n in s.notes:
            print(f"  note      {n}")
    n_ok = sum(s.match for s in result.steps)
    print(f"success: {'yes' if result.success else 'no'} ({n_ok} of {len(result.steps)} steps match; "
          f"{result.sim_time:.1f} s simulated in {result.wall_time:.1f} s)")
    if "frames" in out:
        f = out["frames"]
        print(f"frames: {f['count']} PNG files in {f['directory']} ({f['renderer']})")


def _encode(frames: str, video: str, period: float) -> str | None:
    """Encode ``frames/frame_%05d.png`` with ffmpeg; an error message or None."""
    import subprocess

    fps = max(1, round(1.0 / period))
    tmp = Path(video).with_name(Path(video).name + ".part.mp4")
    proc = subprocess.run(["ffmpeg", "-y", "-loglevel", "error", "-framerate", str(fps), "-i",
                           str(Path(frames) / "frame_%05d.png"), "-pix_fmt", "yuv420p", str(tmp)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        tmp.unlink(missing_ok=True)
        return proc.stderr.strip() or f"exit {proc.returncode}"
    tmp.replace(video)
    return None
