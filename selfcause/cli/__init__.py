"""The `selfcause` command.

Every error a user can cause (a bad flag, a bad file, a bad value) ends with
exit status 2 and one line on stderr: `selfcause <command>: error: ...`.
Heavy imports (numba, pandas) happen inside the commands, so `--help` is quick.

Each subcommand is a module of this package with ``register(subparsers)``: it adds its parser(s)
and names its handler with ``set_defaults(handler=...)`` (a handler given the raw arguments, as
`serve` is, also sets ``raw_argv=True``). :data:`COMMAND_MODULES` lists them in help order; a new
command is a new module added there. Their shared flags, value parsers and messages are in
:mod:`.common`, the progress bars in :mod:`.progress`.
"""

from __future__ import annotations

import argparse
import sys

from selfcause.core.version import __version__

from . import census, evaluate, evolve, jobs, lesson, robustness, serve, simulate, study, sweep
from .common import Parser, UsageError, add_condition_args, check_spelling, join_negative_values, one_line

__all__ = ["COMMAND_MODULES", "UsageError", "add_condition_args", "build_parser", "main"]

COMMAND_MODULES = (simulate, evaluate, serve, evolve, jobs, sweep, study, census, robustness, lesson)
"""The subcommands' modules, in the order `selfcause --help` lists their commands."""


def build_parser() -> argparse.ArgumentParser:
    parser = Parser(
        prog="selfcause",
        description="Simulate and evolve the light-seeking robot of Garner & Egbert (2022), "
                    "whose own motors leak into its light sensors.",
        epilog="Run 'selfcause COMMAND --help' for the flags of a command.")
    parser.add_argument("--version", action="version", version=f"selfcause {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=Parser)
    for module in COMMAND_MODULES:
        module.register(sub)
    parser.subcommands = sub.choices
    return parser


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    command = "selfcause"
    chosen = parser.subcommands.get(argv[0]) if argv else None
    try:
        if chosen is not None and chosen.get_default("raw_argv"):
            command = f"selfcause {argv[0]}"
            chosen.get_default("handler")(argv[1:])
            return 0
        argv = join_negative_values(argv)
        check_spelling(parser, argv)
        args = parser.parse_args(argv)
        if args.command is None:
            parser.print_help()
            return 2
        command = f"selfcause {args.command}"
        args.handler(args)
    except UsageError as exc:
        if command == "selfcause" and chosen is not None:
            command = f"selfcause {argv[0]}"
        print(f"{command}: error: {exc}", file=sys.stderr)
        return 2
    except (ValueError, OSError) as exc:  # GenomeFileError is a ValueError
        print(f"{command}: error: {one_line(exc)}", file=sys.stderr)
        return 2
    except MemoryError:
        print(f"{command}: error: out of memory; ask for less (a shorter --duration, fewer lights "
              f"or a smaller population)", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{command}: interrupted", file=sys.stderr)
        return 130
    return 0
