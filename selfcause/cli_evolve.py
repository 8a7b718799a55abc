"""The `selfcause evolve` and `selfcause reproduce` commands (registered by cli.build_parser).

    selfcause evolve --interference KIND --lam L --duration T --generations G --seed S
                     [--population-size P] [--from POPULATION.json] [--mutation SD]
                     [--checkpoint-every N] --out DIR [--resume]
    selfcause reproduce [--quick] [--out DIR]
"""

from __future__ import annotations

import argparse
import os
import sys

from .cli import add_condition_args
from .ga import MUTATION


def _int_at_least(minimum: int):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected an integer, got {text!r}") from None
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be >= {minimum}, got {value}")
        return value
    return parse


def _population_size(text: str) -> int:
    from .jobs import MAX_POPULATION

    value = _int_at_least(2)(text)
    if value > MAX_POPULATION:
        raise argparse.ArgumentTypeError(f"must be at most {MAX_POPULATION}, got {value}")
    if value % 2:
        raise argparse.ArgumentTypeError(f"must be even (members are paired in tournaments), got {value}")
    return value


def _fraction(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 < value <= 1.0:
        raise argparse.ArgumentTypeError(f"must be > 0 and <= 1, got {text}")
    return value


def add_commands(sub, commands: dict) -> None:
    """Add the evolve and reproduce subparsers to ``sub`` and their handlers to ``commands``."""
    ev = sub.add_parser(
        "evolve", help="evolve a population with the microbial GA",
        description="Evolve a population with the paper's microbial GA (four square lights a "
                    "generation, tournaments of two, the loser replaced by a mutated copy of the "
                    "winner). One seed fixes the run. Writes DIR/population.json (best first by mean "
                    "fitness on the 12 clock lights in the run's condition), DIR/best.json and "
                    "DIR/history.csv, and a checkpoint that --resume continues exactly.")
    add_condition_args(ev, "trial duration in time units (the paper uses 10, or 20 for squared and "
                           "sinusoidal)")
    ev.add_argument("--generations", required=True, type=_int_at_least(1), metavar="G",
                    help="generations to run (every member is in one tournament a generation)")
    ev.add_argument("--seed", required=True, type=_int_at_least(0), metavar="S",
                    help="random seed (a non-negative integer); the same seed gives the same files")
    ev.add_argument("--population-size", type=_population_size, metavar="P",
                    help="members, an even number (default 50, or the size of the --from population)")
    ev.add_argument("--from", dest="start", metavar="POPULATION.json",
                    help="start from this population file instead of a random population")
    ev.add_argument("--mutation", type=_fraction, default=MUTATION, metavar="SD",
                    help="mutation noise: standard deviation as a fraction of each gene's range "
                         f"(default {MUTATION:g})")
    ev.add_argument("--checkpoint-every", type=_int_at_least(1), default=50, metavar="N",
                    help="write DIR/checkpoint.json every N generations (default 50)")
    ev.add_argument("--out", required=True, metavar="DIR",
                    help="output folder (created if needed; must not hold another run)")
    ev.add_argument("--resume", action="store_true",
                    help="continue the run checkpointed in DIR; the other flags must match it, except a "
                         "larger --generations, which extends a finished run (exactly as if it had been "
                         "asked for at the start)")

    rep = sub.add_parser(
        "reproduce", help="regenerate the shipped populations of the paper's experiments",
        description="Regenerate, from fixed seeds, the populations shipped in data/populations: "
                    "the ancestor (no interference, from random) and 5 replicates evolved from it "
                    "for each of control, sigmoid, squared and sinusoidal, with each condition's "
                    "fittest member as its solution. Takes several minutes; --quick runs a short "
                    "version in a minute or so.")
    rep.add_argument("--quick", action="store_true",
                     help="far fewer generations, to see the pipeline work (needs --out)")
    rep.add_argument("--out", metavar="DIR",
                     help="output folder (default: the project's data/populations; required with --quick)")

    commands["evolve"] = cmd_evolve
    commands["reproduce"] = cmd_reproduce


def cmd_evolve(args) -> None:
    from .cli import UsageError
    from .evolve import EvolveConfig, ProgressBar, evolve

    if args.start is not None and not os.path.isfile(args.start):
        raise UsageError(f"--from: {args.start}: no such file")
    config = EvolveConfig(interference=args.interference, lam=args.lam, duration=args.duration,
                          generations=args.generations, seed=args.seed,
                          population_size=args.population_size, mutation=args.mutation, start=args.start,
                          psi=args.psi)
    bar = ProgressBar(args.generations)
    try:
        result = evolve(config, args.out, resume=args.resume, hook=bar,
                        checkpoint_every=args.checkpoint_every)
    finally:
        bar.close()
    best = result.population.meta["fitness"][0]
    done = len(result.history)
    print(f"wrote {os.path.join(args.out, 'population.json')}, best.json and history.csv: "
          f"{done} generations, best clock fitness {best:.4f} ({result.seconds:.1f} s)")


def cmd_reproduce(args) -> None:
    from .cli import UsageError
    from .evolve import default_reproduce_dir, reproduce

    out = args.out
    if out is None:
        if args.quick:
            raise UsageError("--quick: give --out DIR (a quick run does not replace the shipped populations)")
        out = default_reproduce_dir()
        if out is None:
            raise UsageError("--out: no data/populations folder beside the package; give --out DIR")
    if os.path.exists(out) and not os.path.isdir(out):
        raise UsageError(f"--out: {out} is not a folder")
    kind = "quick" if args.quick else "full"
    print(f"reproduce ({kind}) into {out}", flush=True)
    result = reproduce(out, quick=args.quick, log=lambda line: print(line, flush=True),
                       progress=sys.stderr.isatty())
    print(f"wrote {len(result.files)} population files and their histories; "
          f"total wall time {result.seconds['total']:.1f} s")
