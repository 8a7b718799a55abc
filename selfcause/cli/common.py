"""What every subcommand of `selfcause` shares: the parser class, the condition flags, the small
value parsers, the one-line messages and the atomic --out write.

The subcommand modules import from here (and from :mod:`.progress`), never from each other or from
the package, so the package can import them all without a circle (tests/test_layering.py checks).
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable

from selfcause.core.atomic import replace_atomically
from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.core.paths import absolute

# Flags whose values may start with '-' (negative coordinates, as users type them).
VALUE_FLAGS = ("--light", "--probe", "--lam")
MAX_LIGHT_DISTANCE = 1e6
"""Lights farther from the origin than this are refused: the distances squared in the fitness would
overflow to inf for lights around 1e154, and nothing in the model is meaningful that far away."""


class UsageError(Exception):
    """A user's mistake: reported as one line, exit status 2."""


class Parser(argparse.ArgumentParser):
    """argparse with one-line errors, and help texts that may be computed when the help is shown."""

    def error(self, message):  # one line, not argparse's usage block
        raise UsageError(message)

    def format_help(self) -> str:
        for action in self._actions:
            text = getattr(action, "help_later", None)
            if text is not None:
                action.help = text()
        return super().format_help()


def add_command(sub, name: str, handler: Callable, help: str, **kwargs) -> argparse.ArgumentParser:
    """The parser of the command ``selfcause NAME``, which runs ``handler(args)``: `selfcause --help`
    lists it with ``help``, and its own --help describes it with the handler's docstring."""
    parser = sub.add_parser(name, help=help, description=handler.__doc__, **kwargs)
    parser.set_defaults(handler=handler)
    return parser


def help_later(action: argparse.Action, text: Callable[[], str]) -> argparse.Action:
    """Give ``action`` the help ``text()``, computed when the help is shown: for a help that names a
    value from a module too heavy to import while the parser is built (numba; `selfcause --help` and
    every command build the whole parser, tests/test_layering.py keeps that light)."""
    action.help_later = text
    return action


def join_negative_values(argv: list[str]) -> list[str]:
    """['--light', '-1.5,2'] -> ['--light=-1.5,2'], which argparse would reject as an option."""
    out, i = [], 0
    while i < len(argv):
        token = argv[i]
        if token in VALUE_FLAGS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and not argv[i + 1].startswith("--"):
            out.append(f"{token}={argv[i + 1]}")
            i += 2
        else:
            out.append(token)
            i += 1
    return out


# --- misspelled commands and flags ----------------------------------------------------------


def _subcommands(parser: argparse.ArgumentParser) -> dict:
    """{name: parser} of the parser's subcommands ({} if it has none)."""
    for action in parser._actions:  # argparse keeps them there; it has no public accessor
        if isinstance(action, argparse._SubParsersAction):
            return action.choices
    return {}


def _closest(word: str, choices) -> str | None:
    import difflib

    found = difflib.get_close_matches(word, sorted(choices), n=1, cutoff=0.6)
    return found[0] if found else None


def check_spelling(parser: argparse.ArgumentParser, argv: list[str], prog: str = "selfcause") -> None:
    """A UsageError naming the first unknown command or flag of ``argv``, with the closest known one
    (difflib): ``unknown flag --lamda; did you mean --lam?``. argparse would report a misspelled flag
    only after the required ones it then misses, and a command as a list of every choice.

    A flag may be abbreviated as argparse allows (a prefix of exactly one flag); values that start
    with a dash (``--light -1.5,2``) are not flags.
    """
    tokens = iter(argv)
    for token in tokens:
        if token == "--":  # everything after it is a value
            return
        if not token.startswith("-"):
            commands = _subcommands(parser)
            if not commands:
                continue
            if token not in commands:
                best = _closest(token, commands)
                hint = f"did you mean {best}?" if best else f"see {prog} --help"
                raise UsageError(f"unknown command {token}; {hint}")
            parser, prog = commands[token], f"{prog} {token}"
            continue
        if not token.startswith("--"):
            continue
        name = token.split("=", 1)[0]
        flags = [f for action in parser._actions for f in action.option_strings if f.startswith("--")]
        if name in flags or len([f for f in flags if f.startswith(name)]) == 1:
            continue
        best = _closest(name, flags)
        hint = f"did you mean {best}?" if best else f"see {prog} --help"
        raise UsageError(f"unknown flag {name}; {hint}")


# --- flags -------------------------------------------------------------------------------


def add_condition_args(p: argparse.ArgumentParser, duration_help: str) -> None:
    """--interference, --lam and --duration, as every command that runs the model spells them."""
    p.add_argument("--interference", required=True, choices=(*INTERFERENCE_KINDS, "custom"), metavar="KIND",
                   help="interference function psi(m): " + ", ".join(INTERFERENCE_KINDS)
                        + ", or custom with --psi")
    p.add_argument("--psi", default="", metavar="EXPR",
                   help="with --interference custom: psi as an expression of the motor value m, e.g. "
                        "'0.5*(1 + tanh(20*(abs(m) - 0.3)))' (numbers, m, + - * / **, abs exp log sqrt "
                        "tanh sin cos min max clip; values within [0, 1] for m in [-1, 1])")
    p.add_argument("--lam", required=True, type=float, metavar="L",
                   help="lambda in [0, 1]: weight of interference in the sensor input")
    p.add_argument("--duration", required=True, type=float, metavar="T", help=duration_help)


def add_optimizer_arg(p: argparse.ArgumentParser, default: str | None = "microbial") -> None:
    """--optimizer microbial|cmaes, as evolve, sweep and jobs submit spell it."""
    from selfcause.evolution.runspec import OPTIMIZERS

    p.add_argument("--optimizer", choices=OPTIMIZERS, default=default, metavar="microbial|cmaes",
                   help="microbial: the paper's GA (default); cmaes: CMA-ES (the cma package) on the same "
                        "scoring, P candidates a generation from the start genome (member 0 of --from), "
                        "step size --mutation; see the README")


def add_lights_and_condition_args(p: argparse.ArgumentParser) -> None:
    """--light X,Y (repeatable) or --clock, then the condition flags: a run on chosen lights."""
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--light", action="append", metavar="X,Y",
                       help="a light position, e.g. --light 3,0 or --light -1.5,2 (repeatable)")
    where.add_argument("--clock", action="store_true",
                       help="the 12 clock lights at radius 3 (light h at angle pi/2 - h*pi/6)")
    add_condition_args(p, "trial duration in time units (dt = 0.01, so T = 10 is 1000 steps)")


def lights(args):
    """The lights of --light/--clock: "clock" or a list of (x, y), each within MAX_LIGHT_DISTANCE."""
    from selfcause.model.sim import parse_lights

    found = "clock" if args.clock else parse_lights(args.light)
    if found != "clock":
        for x, y in found:
            if max(abs(x), abs(y)) > MAX_LIGHT_DISTANCE:
                raise UsageError(f"--light: {x:g},{y:g} is too far away; coordinates must be within "
                                 f"±{MAX_LIGHT_DISTANCE:g}")
    return found


# --- value parsers (argparse types: their message follows the flag's name) ----------------


def int_at_least(minimum: int) -> Callable[[str], int]:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value
    return parse


def population_size(text: str) -> int:
    from selfcause.evolution.runspec import MAX_POPULATION

    value = int_at_least(2)(text)
    if value > MAX_POPULATION:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_POPULATION}, got {value}")
    if value % 2:
        raise argparse.ArgumentTypeError(f"must be even (members are paired in tournaments), got {value}")
    return value


def fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be > 0 and <= 1, got {text}")
    return value


def default_population_size() -> int:
    """The GA's default population size (selfcause.evolution.evolve imports numba: call it late)."""
    from selfcause.evolution.evolve import DEFAULT_POPULATION_SIZE

    return DEFAULT_POPULATION_SIZE


# --- output ------------------------------------------------------------------------------


def atomic_write(path: str, write: Callable[[str], None]) -> None:
    """Write --out through :func:`selfcause.core.atomic.replace_atomically` (a failure leaves nothing
    behind and names ``path``); a missing folder is the user's mistake."""
    folder = absolute(path).parent
    if not folder.is_dir():
        raise UsageError(f"--out: folder {folder} does not exist")
    replace_atomically(path, write)


def said(line: str) -> None:
    """What a command wrote, on stderr (stdout stays free for data)."""
    print(line, file=sys.stderr)


def one_line(exc: BaseException) -> str:
    """An exception as the one line after `selfcause COMMAND: error: `."""
    text = str(exc) or type(exc).__name__
    if isinstance(exc, OSError) and exc.filename and exc.strerror:
        text = f"{exc.filename}: {exc.strerror}"
    return " ".join(text.split())
