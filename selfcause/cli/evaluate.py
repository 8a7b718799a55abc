"""The `selfcause evaluate` command: the mean fitness of every genome of a population, as JSON.

    selfcause evaluate --population FILE (--light X,Y ... | --clock) --interference KIND --lam L
                       --duration T --out FILE.json
"""

from __future__ import annotations

from pathlib import Path

from selfcause.core.paths import absolute

from .common import UsageError, add_command, add_lights_and_condition_args, atomic_write, lights, said


def register(sub) -> None:
    ev = add_command(sub, "evaluate", cmd_evaluate, "mean fitness of every genome in a population")
    ev.add_argument("--population", required=True, metavar="FILE",
                    help="a population file (or a genome file, as a population of one)")
    add_lights_and_condition_args(ev)
    ev.add_argument("--out", required=True, metavar="FILE.json", help="output JSON file")


def cmd_evaluate(args) -> None:
    """Score every genome of a population (lower is better: the time-weighted mean squared distance to the
    light) and write {"fitness": [one mean per genome, in file order], ...} as JSON."""
    import json
    import math

    from selfcause.genomes.files import load_population
    from selfcause.model.sim import Condition, evaluate

    condition = Condition(interference=args.interference, lam=args.lam, duration=args.duration, psi=args.psi)
    where = lights(args)
    population = load_population(args.population)
    fitness = evaluate(population, where, condition)
    if not all(math.isfinite(float(f)) for f in fitness):
        raise UsageError("the fitness is not finite for these lights (too far away); nothing written")
    report = {"fitness": [float(f) for f in fitness], **condition.record(),
              "lights": "clock" if args.clock else [list(xy) for xy in where],
              "population": str(absolute(args.population))}

    def write(tmp):
        with Path(tmp).open("w") as fh:
            json.dump(report, fh, indent=1, allow_nan=False)

    atomic_write(args.out, write)
    n_lights = 12 if args.clock else len(where)
    said(f"selfcause evaluate: wrote {args.out} ({len(fitness)} genome{'s' if len(fitness) != 1 else ''} "
         f"x {n_lights} light{'s' if n_lights != 1 else ''}, T = {condition.duration:g}, "
         f"{condition.interference} lam = {condition.lam:g}; best {min(fitness):.4g})")
