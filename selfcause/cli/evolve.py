"""The `selfcause evolve` and `selfcause reproduce` commands.

    selfcause evolve --interference KIND --lam L --duration T --generations G --seed S
                     [--population-size P] [--from POPULATION.json] [--mutation SD]
                     [--checkpoint-every N] --out DIR [--resume]
    selfcause reproduce [--quick] [--out DIR]
"""

from __future__ import annotations

import os
import sys

from ..ga import MUTATION
from .common import (
    UsageError,
    add_condition_args,
    default_population_size,
    fraction,
    help_later,
    int_at_least,
    population_size,
)
from .progress import ProgressBar


def register(sub) -> None:
    """Add the evolve and reproduce subparsers to ``sub``."""
    ev = sub.add_parser(
        "evolve", help="evolve a population with the microbial GA",
        description="Evolve a population with the paper's microbial GA (four square lights a "
                    "generation, tournaments of two, the loser replaced by a mutated copy of the "
                    "winner). One seed fixes the run. Writes DIR/population.json (best first by mean "
                    "fitness on the 12 clock lights in the run's condition), DIR/best.json and "
                    "DIR/history.csv, and a checkpoint that --resume continues exactly.")
    add_condition_args(ev, "trial duration in time units (the paper uses 10, or 20 for squared and "
                           "sinusoidal)")
    ev.add_argument("--generations", required=True, type=int_at_least(1), metavar="G",
                    help="generations to run (every member is in one tournament a generation)")
    ev.add_argument("--seed", required=True, type=int_at_least(0), metavar="S",
                    help="random seed (a non-negative integer); the same seed gives the same files")
    help_later(ev.add_argument("--population-size", type=population_size, metavar="P"),
               lambda: f"members, an even number (default {default_population_size()}, or the size of the "
                       "--from population)")
    ev.add_argument("--from", dest="start", metavar="POPULATION.json",
                    help="start from this population file instead of a random population")
    ev.add_argument("--mutation", type=fraction, default=MUTATION, metavar="SD",
                    help="mutation noise: standard deviation as a fraction of each gene's range "
                         f"(default {MUTATION:g})")
    ev.add_argument("--checkpoint-every", type=int_at_least(1), default=50, metavar="N",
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

    ev.set_defaults(handler=cmd_evolve)
    rep.set_defaults(handler=cmd_reproduce)


def cmd_evolve(args) -> None:
    from ..evolve import EvolveConfig, evolve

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
    from ..evolve import default_reproduce_dir, reproduce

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
    bars = (lambda total, label: ProgressBar(total, label=label)) if sys.stderr.isatty() else None
    result = reproduce(out, quick=args.quick, log=lambda line: print(line, flush=True), progress=bars)
    print(f"wrote {len(result.files)} population files and their histories; "
          f"total wall time {result.seconds['total']:.1f} s")
