"""Command-line interface: ``python3 -m arap_gs COMMAND ...``.

Each command lives in ``arap_gs/commands/<name>.py`` and provides
``add_parser(subparsers)`` and ``run(args) -> int``. Every engine error is
reported as one line on stderr: bad input (ValueError) with exit status 2, a
failed output (OSError) or allocation (MemoryError) with 1, a solve that cannot
proceed (arap_gs.SolverError) with 3, a compiled module that cannot be loaded
(ImportError) with 4, an interruption (Ctrl-C, arap_gs.Cancelled) with 130.
"""

import argparse
import importlib
import sys

# Commands in the order `--help` lists them.
COMMANDS = ["info", "convert", "deform", "animate", "render", "refine", "cameras", "metrics"]


def build_parser():
    parser = argparse.ArgumentParser(
        prog="python3 -m arap_gs",
        description="Drag-based As-Rigid-As-Possible editing of 3D Gaussian Splatting scenes.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name in COMMANDS:
        module = importlib.import_module(f".commands.{name}", __package__)
        command_parser = module.add_parser(sub)
        command_parser.set_defaults(_run=module.run)
    return parser


def main(argv=None):
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args._run(args) or 0)
    except (Exception, KeyboardInterrupt) as exc:
        for kind, status, say in _errors():
            if isinstance(exc, kind):
                print(f"arap_gs {args.command}: {say(exc)}", file=sys.stderr)
                return status
        raise


def _errors():
    """(exception type, exit status, message) in the order they are matched (SolverError and
    Cancelled are RuntimeErrors; anything unlisted is a bug and keeps its traceback)."""
    from .native import Cancelled, SolverError

    return [(SolverError, 3, lambda e: f"the solve failed: {e}"),
            (Cancelled, 130, lambda e: "cancelled"),
            (KeyboardInterrupt, 130, lambda e: "interrupted"),
            (ImportError, 4, lambda e: f"error: {e}"),
            (ValueError, 2, lambda e: f"error: {e}"),
            (MemoryError, 1, lambda e: f"error: not enough memory ({e or 'an allocation failed'})"),
            (OSError, 1, lambda e: f"error: {e}")]
