"""The `selfcause evolve` and `selfcause reproduce` commands.

    selfcause evolve --interference KIND --lam L --duration T --generations G --seed S
                     [--population-size P] [--from POPULATION.json] [--mutation SD]
                     [--optimizer microbial|cmaes] [--checkpoint-every N] --out DIR [--resume]
    selfcause evolve DIR --resume [--generations N]      (the run's own settings; a larger N extends it)
    selfcause reproduce [--quick] [--out DIR]
"""

from __future__ import annotations

import sys
from pathlib import Path

from selfcause.core.paths import absolute
from selfcause.evolution.ga import MUTATION

from .common import (
    UsageError,
    add_command,
    add_condition_args,
    add_optimizer_arg,
    default_population_size,
    fraction,
    help_later,
    int_at_least,
    population_size,
)
from .progress import ProgressBar


def register(sub) -> None:
    """Add the evolve and reproduce subparsers to ``sub``."""
    ev = add_command(sub, "evolve", cmd_evolve, "evolve a population with the microbial GA (or CMA-ES)")
    add_condition_args(ev, "trial duration in time units (the paper uses 10, or 20 for squared and "
                           "sinusoidal)")
    for action in ev._actions:  # with --resume the checkpoint has them: cmd_evolve asks for them otherwise
        if action.dest in _SETTINGS:
            action.required = False
    ev.add_argument("dir", nargs="?", metavar="DIR",
                    help="the run folder (the same as --out), e.g. `selfcause evolve runs/a --resume "
                         "--generations 400`")
    ev.add_argument("--generations", type=int_at_least(1), metavar="G",
                    help="generations to run (every member is in one tournament a generation); with "
                         "--resume, more than the run's own total extends it")
    ev.add_argument("--seed", type=int_at_least(0), metavar="S",
                    help="random seed (a non-negative integer); the same seed gives the same files")
    help_later(ev.add_argument("--population-size", type=population_size, metavar="P"),
               lambda: f"members, an even number (default {default_population_size()}, or the size of the "
                       "--from population)")
    ev.add_argument("--from", dest="start", metavar="POPULATION.json",
                    help="start from this population file instead of a random population")
    ev.add_argument("--mutation", type=fraction, default=None, metavar="SD",
                    help="mutation noise: standard deviation as a fraction of each gene's range "
                         f"(default {MUTATION:g}); with --optimizer cmaes, CMA-ES's initial step size "
                         "sigma0 in the same units")
    add_optimizer_arg(ev, default=None)
    ev.add_argument("--checkpoint-every", type=int_at_least(1), default=50, metavar="N",
                    help="write DIR/checkpoint.json every N generations (default 50)")
    ev.add_argument("--out", metavar="DIR",
                    help="output folder (created if needed; must not hold another run)")
    ev.add_argument("--resume", action="store_true",
                    help="continue the run checkpointed in DIR with its own settings (flags given must "
                         "match them), to --generations in all if given: a larger number extends a "
                         "finished run, exactly as if it had been asked for at the start")

    rep = add_command(sub, "reproduce", cmd_reproduce,
                      "regenerate the shipped populations of the paper's experiments")
    rep.add_argument("--quick", action="store_true",
                     help="far fewer generations, to see the pipeline work (needs --out)")
    rep.add_argument("--out", metavar="DIR",
                     help="output folder (default: the project's data/populations; required with --quick)")


_SETTINGS = ("interference", "lam", "duration")
"""Flags add_condition_args makes required, which a resume takes from the checkpoint instead."""


def _expected(args) -> dict:
    """The settings named on the command line, as the run's record spells them (for a resume to check)."""
    expect = {}
    if args.interference is not None:
        expect["interference"] = args.interference
    for key, kind in (("lam", float), ("duration", float), ("seed", int), ("population_size", int),
                      ("mutation", float), ("optimizer", str)):
        if getattr(args, key) is not None:
            expect[key] = kind(getattr(args, key))
    if args.psi:
        from selfcause.model.sim import Condition

        expect["psi"] = Condition(args.interference or "custom", expect.get("lam", 0.0),
                                  expect.get("duration", 10.0), psi=args.psi).psi
    if args.start is not None:
        from selfcause.evolution.run_folder import population_digest
        from selfcause.genomes.files import load_population

        expect["from"] = Path(args.start).name
        expect["from_sha256"] = population_digest(*load_population(args.start).arrays())
    return expect


def cmd_evolve(args) -> None:
    """Evolve a population with the paper's microbial GA (four square lights a generation, tournaments of two,
    the loser replaced by a mutated copy of the winner), or with --optimizer cmaes with CMA-ES on the same
    scoring. One seed fixes the run. Writes DIR/population.json (best first by mean fitness on the 12 clock
    lights in the run's condition), DIR/best.json and DIR/history.csv, and a checkpoint that --resume
    continues exactly."""
    from selfcause.evolution.evolve import (
        EvolveConfig,
        checkpoint_generation,
        continue_run,
        evolve,
        read_checkpoint,
    )

    both = args.dir is not None and args.out is not None
    if both and absolute(args.dir) != absolute(args.out):
        raise UsageError(f"DIR {args.dir} and --out {args.out}: name the run folder once")
    out = args.out if args.out is not None else args.dir
    if out is None:
        raise UsageError("--out: give the run folder (--out DIR, or DIR)")
    if args.start is not None and not Path(args.start).is_file():
        raise UsageError(f"--from: {args.start}: no such file")
    if args.resume:
        total = args.generations if args.generations is not None else read_checkpoint(out)[0]["generations"]
        bar = ProgressBar(total, start=checkpoint_generation(out))
        try:
            result = continue_run(out, args.generations, expect=_expected(args), hook=bar,
                                  checkpoint_every=args.checkpoint_every)
        finally:
            bar.close()
    else:
        for flag in ("interference", "lam", "duration", "generations", "seed"):
            if getattr(args, flag) is None:
                raise UsageError(f"--{flag}: required for a new run (--resume takes it from the checkpoint)")
        config = EvolveConfig(interference=args.interference, lam=args.lam, duration=args.duration,
                              generations=args.generations, seed=args.seed,
                              population_size=args.population_size,
                              mutation=MUTATION if args.mutation is None else args.mutation, start=args.start,
                              psi=args.psi, optimizer=args.optimizer or "microbial")
        bar = ProgressBar(args.generations)
        try:
            result = evolve(config, out, resume=False, hook=bar, checkpoint_every=args.checkpoint_every)
        finally:
            bar.close()
    best = result.population.meta["fitness"][0]
    done = len(result.history)
    print(f"wrote {Path(out) / 'population.json'}, best.json and history.csv: "
          f"{done} generations, best clock fitness {best:.4f} ({result.seconds:.1f} s)")


def cmd_reproduce(args) -> None:
    """Regenerate, from fixed seeds, the populations shipped in data/populations: the ancestor (no
    interference, from random) and 5 replicates evolved from it for each of control, sigmoid, squared and
    sinusoidal, with each condition's fittest member as its solution. Takes several minutes; --quick runs a
    short version in a minute or so."""
    from selfcause.evolution.experiment import default_reproduce_dir, reproduce

    out = args.out
    if out is None:
        if args.quick:
            raise UsageError("--quick: give --out DIR (a quick run does not replace the shipped populations)")
        out = default_reproduce_dir()
        if out is None:
            raise UsageError("--out: no data/populations folder beside the package; give --out DIR")
    if Path(out).exists() and not Path(out).is_dir():
        raise UsageError(f"--out: {out} is not a folder")
    kind = "quick" if args.quick else "full"
    print(f"reproduce ({kind}) into {out}", flush=True)
    bars = (lambda total, label: ProgressBar(total, label=label)) if sys.stderr.isatty() else None
    result = reproduce(out, quick=args.quick, log=lambda line: print(line, flush=True), progress=bars)
    print(f"wrote {len(result.files)} population files and their histories; "
          f"total wall time {result.seconds['total']:.1f} s")
