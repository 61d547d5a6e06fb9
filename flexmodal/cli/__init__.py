"""Command-line interface: ``flexmodal <command> ...``.

Each command lives in its own module ``flexmodal.cli.<name>`` that defines

* ``HELP``: a one-line description,
* ``add_arguments(parser)``: registers the command's options,
* ``run(args) -> int``: does the work and returns the exit code.

Usage errors (bad parameter values, unreadable files, violated conditions under
``--strict``) are raised as :class:`ValueError` (or :class:`UsageError`) and turned
into a one-line message on stderr with exit code 2. ``--debug`` shows the traceback.
"""

from __future__ import annotations

import argparse
import importlib
import sys
import traceback
from collections.abc import Sequence

__all__ = ["main", "UsageError", "COMMANDS"]

#: Command names, in the order shown by ``flexmodal --help``; each maps to a module here.
COMMANDS: tuple[str, ...] = (
    "modes",
    "simulate",
    "verify",
    "derive",
    "converge",
    "bench",
    "scenario",
    "figures",
    "export",
    "sweep",
    "controllers",
    "robustness",
    "compare",
)


class UsageError(ValueError):
    """A user-facing error: printed as one line, exit code 2."""


class _DefaultsFormatter(argparse.HelpFormatter):
    """Help that shows each option's default, unless the text already says it or there is none."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ""
        d = action.default
        if ("default" in text or d in (None, False, argparse.SUPPRESS) or not action.option_strings
                or isinstance(action, argparse._HelpAction | argparse._VersionAction)):
            return text
        return f"{text} (default: %(default)s)"


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own usage errors: exit 2, one line
        self.exit(2, f"{self.prog}: error: {message}\n")


def _build_parser() -> tuple[argparse.ArgumentParser, dict[str, object]]:
    from flexmodal import __version__

    parser = _Parser(prog="flexmodal", description=__doc__.splitlines()[0])
    parser.add_argument("--version", action="version", version=f"flexmodal {__version__}")
    parser.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    modules: dict[str, object] = {}
    for name in COMMANDS:
        try:
            mod = importlib.import_module(f"flexmodal.cli.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"flexmodal.cli.{name}":
                continue  # command not built yet
            raise
        p = sub.add_parser(name, help=mod.HELP, description=mod.HELP, formatter_class=_DefaultsFormatter)
        p.add_argument("--debug", action="store_true", default=argparse.SUPPRESS,
                       help="show tracebacks on errors")
        mod.add_arguments(p)
        modules[name] = mod
    return parser, modules


def main(argv: Sequence[str] | None = None) -> int:
    """Run the CLI; returns the process exit code.

    The command line is one of flexmodal's own processes: it keeps freed memory for the next run
    (:func:`flexmodal.heap.keep_freed_memory`).
    """
    from flexmodal.heap import keep_freed_memory

    keep_freed_memory()
    parser, modules = _build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    try:
        return int(modules[args.command].run(args) or 0)
    except BrokenPipeError:  # output piped into e.g. `head`: stop quietly
        sys.stdout = None
        return 0
    except (ValueError, OSError) as exc:  # usage errors: one line, exit 2
        if getattr(args, "debug", False):
            traceback.print_exc()
        print(f"flexmodal {args.command}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
