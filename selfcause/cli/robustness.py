"""The `selfcause robustness` command (the Beyond page's robustness curves, on the command line).

    selfcause robustness --genome FILE [--genome FILE ...] --interference KIND|own
                         [--duration T] [--out FILE.csv|FILE.json]

Fitness and lights reached of each genome (the first member of a population file) on the 12
clock lights for λ = 0, 0.05, ..., 1, in one batch of the scoring kernel.
"""

from __future__ import annotations

from pathlib import Path

from selfcause.core.params import INTERFERENCE_KINDS

from .common import UsageError, add_command, atomic_write, said

DEFAULT_DURATION = 20.0
"""T when neither --duration nor the genome file's condition gives one."""


def register(sub) -> None:
    """Add the robustness subparser to ``sub``."""
    rb = add_command(sub, "robustness", cmd_robustness,
                     "fitness and lights reached of genomes for lambda = 0, 0.05, ..., 1")
    rb.add_argument("--genome", required=True, action="append", metavar="FILE",
                    help="a genome or population file (its first member); repeatable, one curve each")
    rb.add_argument("--interference", required=True, metavar="KIND",
                    help="own (the condition recorded in each file) or one of "
                         + ", ".join(INTERFERENCE_KINDS))
    rb.add_argument("--psi", default="", metavar="EXPR",
                    help="with --interference custom: psi as an expression of m "
                         "(see selfcause simulate --help)")
    rb.add_argument("--duration", type=float, metavar="T",
                    help=f"trial duration (default: each file's own, else {DEFAULT_DURATION:g})")
    rb.add_argument("--out", required=True, metavar="FILE.csv|FILE.json", help="output table; the extension "
                    "picks the format")


def _own_condition(path: str) -> dict:
    from selfcause.genomes.files import load_population

    return dict(load_population(path).meta.get("condition") or {})


def cmd_robustness(args) -> None:
    """Run each genome on the 12 clock lights for lambda = 0, 0.05, ..., 1 in an interference function and
    write one row per genome and lambda: solution, lam, fitness (mean over the lights, lower is better),
    reached (distance at T below 0.5), lights."""
    import json

    from selfcause.analysis.paper import robustness
    from selfcause.genomes.files import load_genome
    from selfcause.model.sim import Condition

    ext = Path(args.out).suffix.lower()
    if ext not in (".csv", ".json"):
        raise UsageError(f"--out: expected a .csv or .json file, got {args.out!r}")
    if args.interference != "own" and args.interference not in (*INTERFERENCE_KINDS, "custom"):
        raise UsageError(f"--interference: expected own, custom or one of {', '.join(INTERFERENCE_KINDS)}, "
                         f"got {args.interference!r}")
    rows = []
    for path in args.genome:
        own = _own_condition(path)
        kind = own.get("interference", "none") if args.interference == "own" else args.interference
        psi = own.get("psi", "") if args.interference == "own" else (args.psi if kind == "custom" else "")
        duration = args.duration if args.duration is not None else float(own.get("duration",
                                                                                 DEFAULT_DURATION))
        condition = Condition(kind, 0.0, duration, psi=psi)
        result = robustness(load_genome(path), condition)
        for row in result.rows([Path(path).stem]):
            rows.append({**row, "interference": kind, "duration": duration, **({"psi": psi} if psi else {})})

    def write(tmp):
        if ext == ".json":
            with Path(tmp).open("w") as fh:
                json.dump({"rows": rows}, fh, indent=1)
        else:
            import pandas as pd

            # floats as their shortest repr that reads back exactly: lam 0.8, not 0.80000000000000004
            pd.DataFrame(rows).to_csv(tmp, index=False)

    atomic_write(args.out, write)
    durations = sorted({row["duration"] for row in rows})
    at = (f"T = {durations[0]:g}" if len(durations) == 1
          else f"T = {', '.join(f'{d:g}' for d in durations)} (each file's own)")
    said(f"selfcause robustness: wrote {args.out} ({len(rows)} rows: {len(args.genome)} genome"
         f"{'s' if len(args.genome) != 1 else ''} x {len(rows) // len(args.genome)} lam values, "
         f"12 clock lights, {at})")
