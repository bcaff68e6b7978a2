"""``knotc``: the command-line driver. Each command lives in its own module with a
``register(subparsers)`` function; :data:`COMMANDS` lists them in help order."""

from __future__ import annotations

import argparse
import sys
from importlib import import_module

COMMANDS = ["state", "check", "fmt", "compile", "ir", "identify", "tighten", "verify", "graph", "plan", "learn", "report", "simulate"]


def build_parser(only: str | None = None) -> argparse.ArgumentParser:
    """The whole command line; with ``only``, that command's parser alone (what a run of
    one command needs: building all of them is a tenth of a small compile's time)."""
    from .. import __version__

    parser = argparse.ArgumentParser(
        prog="knotc", description="Compile, check and plan robot knot-tying recipes.")
    parser.add_argument("--version", action="version", version=f"knotc {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS if only is None else [only]:
        import_module(f".{name}_cmd", __name__).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    words = sys.argv[1:] if argv is None else list(argv)
    # `knotc NAME ...`: only NAME's parser (help, version and mistakes get the full one)
    parser = build_parser(words[0] if words and words[0] in COMMANDS else None)
    args = parser.parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("knotc: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # a bug: say so plainly, never dump a traceback on a user
        print(f"knotc: internal error: {type(exc).__name__}: {exc}\n"
              "  this is a bug in knotc; please report it with the command line", file=sys.stderr)
        return 70


#: allocations between two young-generation collections of the cyclic garbage collector in a
#: ``knotc`` process (Python's default: 700). A command allocates millions of short-lived objects
#: (crossing states, IR records, numpy views) that reference counting frees; at 700 a small compile
#: ran 124 collections (about 25 ms, a twentieth of it) that found almost nothing. Cycles are still
#: collected, only in larger batches.
GC_YOUNG_THRESHOLD = 100_000


def run() -> None:
    """The ``knotc`` console script: the whole process is one command.

    When the command is done, the objects still alive are frozen (``gc.freeze``): the
    collection Python runs while it shuts down then skips them instead of tracing every
    one (40 ms of a small compile's exit, for nothing: the process is ending). Exit
    handlers, flushing and module cleanup are unchanged.
    """
    import gc

    gc.set_threshold(GC_YOUNG_THRESHOLD)  # the older generations keep their thresholds
    status = main()
    gc.freeze()
    sys.exit(status)
