"""``vbi-ros``: the command line. Each subcommand lives in its own module of this package,
exposing ``add_parser(subparsers)`` (which sets ``func=run`` on its parser) and ``run(args) -> int``.

Errors a user can fix (the project's :class:`~vbi_ros.errors.VbiError`, and ``OSError`` on
the user's files and disk) print one line ``vbi-ros: error: ...`` and exit 2; anything else,
a ``ValueError`` from inside included, is an internal failure: one line
``vbi-ros: internal error: ...`` and exit 1 (``--debug`` shows the traceback).
"""
from __future__ import annotations

import argparse
import importlib
import sys

from vbi_ros import _gc, _malloc
from vbi_ros.errors import ConfigError, VbiError

__all__ = ["COMMANDS", "build_parser", "LIMITED", "main"]

#: subcommand -> module under vbi_ros.cli (imported lazily, so a missing optional
#: dependency of one command never breaks the others)
COMMANDS = {
    "demo": "demo",
    "modes": "modes",
    "scenario": "scenario",
    "simulate": "simulate",
    "reproduce": "reproduce",
    "bag": "bag",
    "play": "play",
    "sweep": "sweep",
    "plot": "plot",
    "monitor": "monitor",
    "score": "score",
}


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="vbi-ros",
        description="Cracked bridge under moving vehicles: modes, simulation, ROS 2 bags.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    _add_limits(parser)
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, module in COMMANDS.items():
        try:
            mod = importlib.import_module(f"vbi_ros.cli.{module}")
        except ModuleNotFoundError as exc:
            if exc.name and exc.name.startswith("vbi_ros.cli."):
                continue  # command not built yet
            raise
        mod.add_parser(sub)
        if name in LIMITED and name in sub.choices:
            _add_limits(sub.choices[name], suppress=True)
    return parser


#: commands that run simulations take the resource limits after their name too
LIMITED = ("simulate", "demo", "sweep", "reproduce", "modes")


def _add_limits(p: argparse.ArgumentParser, suppress: bool = False) -> None:
    """``--max-steps/--max-memory/--max-output`` (vbi_ros.sim.budget): a run estimated
    above one is refused before anything is allocated."""
    from vbi_ros.sim.budget import Limits
    d = Limits()
    default = argparse.SUPPRESS if suppress else None
    g = p.add_argument_group("resource limits (a run estimated above one is refused)")
    g.add_argument("--max-steps", type=int, default=default, metavar="N",
                   help=f"most solver steps per run (default {d.max_steps:,})")
    g.add_argument("--max-memory", default=default, metavar="SIZE",
                   help=f"most memory per run, e.g. 16GiB (default {d.max_memory // 2**30} GiB)")
    g.add_argument("--max-output", default=default, metavar="SIZE",
                   help=f"largest bag/.npz per run (default {d.max_output // 2**30} GiB)")


def _apply_limits(args) -> None:
    from vbi_ros.sim import budget
    steps = getattr(args, "max_steps", None)
    if steps is not None and steps < 1:
        raise ConfigError(f"--max-steps {steps}: must be >= 1")
    mem, out = getattr(args, "max_memory", None), getattr(args, "max_output", None)
    budget.set_limits(**vars(budget.Limits()))   # this invocation's flags over the defaults
    budget.set_limits(max_steps=steps,
                      max_memory=None if mem is None else budget.parse_size(mem),
                      max_output=None if out is None else budget.parse_size(out))
    budget.set_notifier(budget.stderr_notifier)


def main(argv: list[str] | None = None) -> int:
    _malloc.tune()   # keep freed chunks' memory for the next ones (see vbi_ros/_malloc.py)
    _gc.quick_exit()   # no final collections over what lives to the end (vbi_ros/_gc.py)
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        _apply_limits(args)
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        print("vbi-ros: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:  # output piped into e.g. `head`, which closed early: not an error
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except VbiError as exc:
        if args.debug:
            raise
        print(f"vbi-ros: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # the user's files and disk: permissions, space, names, paths
        if args.debug:
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"vbi-ros: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return 2
    except Exception as exc:  # noqa: BLE001 - one line, never a traceback, unless --debug
        if args.debug:
            raise
        print(f"vbi-ros: internal error: {type(exc).__name__}: {exc} (rerun with --debug)",
              file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
