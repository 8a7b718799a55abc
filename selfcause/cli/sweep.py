"""The `selfcause sweep` command.

    selfcause sweep --interference KIND[,KIND...] --lam L[,L...] --duration T|paper
                    --generations G --seeds A..B|A,B,C [--from POPULATION.json] --out DIR
                    [--mutation SD] [--optimizer microbial|cmaes]
                    [--scheduler ADDRESS [--tls-ca-file F --tls-cert F --tls-key F]]
                    [--workers N] [--threads-per-worker K] [--resume]
"""

from __future__ import annotations

import sys
from pathlib import Path

from selfcause.evolution.ga import MUTATION

from .common import UsageError, add_command, add_optimizer_arg, fraction, int_at_least
from .progress import RunsBar


def register(sub) -> None:
    """Add the sweep subparser to ``sub``."""
    sw = add_command(sub, "sweep", cmd_sweep,
                     "many GA runs (interference x lambda x seed) on Dask, locally or on a cluster")
    sw.add_argument("--interference", required=True, metavar="KIND[,KIND...]",
                    help="interference functions: none, sigmoid, squared, sinusoidal, or custom with --psi")
    sw.add_argument("--psi", default="", metavar="EXPR",
                    help="with the kind custom: psi as an expression of the motor value m, e.g. "
                         "'0.5*(1 + tanh(20*(abs(m) - 0.3)))' (as selfcause evolve --psi)")
    sw.add_argument("--lam", required=True, metavar="L[,L...]", help="lambda values in [0, 1]")
    sw.add_argument("--duration", required=True, metavar="T|paper",
                    help="trial duration of every run, or 'paper': 10 for none and sigmoid, "
                         "20 for squared and sinusoidal")
    sw.add_argument("--generations", required=True, type=int_at_least(1), metavar="G",
                    help="generations of every run")
    sw.add_argument("--seeds", required=True, metavar="A..B|A,B,C",
                    help="seeds: an inclusive range A..B or a list A,B,C")
    sw.add_argument("--from", dest="start", metavar="POPULATION.json",
                    help="start every run from this population (default: a random start)")
    sw.add_argument("--mutation", type=fraction, default=MUTATION, metavar="SD",
                    help=f"mutation noise as a fraction of each gene's range (default {MUTATION:g}); "
                         "CMA-ES's sigma0 with --optimizer cmaes")
    add_optimizer_arg(sw)
    sw.add_argument("--out", required=True, metavar="DIR",
                    help="the sweep's folder (on a filesystem every worker shares)")
    sw.add_argument("--scheduler", metavar="ADDRESS",
                    help="a running Dask scheduler, e.g. tls://HOST:8786 (default: start a LocalCluster, "
                         "secured by TLS with a certificate made for it)")
    for flag, what in (("--tls-ca-file", "the certificate authority"), ("--tls-cert", "this client's "
                       "certificate"), ("--tls-key", "this client's private key")):
        sw.add_argument(flag, metavar="FILE",
                        help=f"with --scheduler tls://...: {what} (PEM), as `dask scheduler` and `dask "
                             f"worker` take it (default: Dask's distributed.comm.tls configuration)")
    sw.add_argument("--workers", type=int_at_least(1), metavar="N",
                    help="LocalCluster worker processes (default: cores / threads per worker)")
    sw.add_argument("--threads-per-worker", type=int_at_least(1), default=1, metavar="K",
                    help="Numba threads of each run (each worker runs one run at a time; default 1)")
    sw.add_argument("--resume", action="store_true",
                    help="continue the sweep in DIR: unfinished runs from their checkpoints")


def _duration(text: str):
    if text.strip().lower() == "paper":
        return "paper"
    try:
        value = float(text)
    except ValueError:
        return text  # check_grid names it
    return value


def _lams(text: str) -> tuple:
    from selfcause.sweeps.runner import SweepError, parse_list

    try:
        return tuple(float(part) for part in parse_list(text))
    except ValueError:
        raise SweepError(f"--lam: expected numbers separated by commas, got {text!r}") from None


def _security(args):
    """The TLS files of --tls-*, for --scheduler only (a LocalCluster makes its own certificate)."""
    from selfcause.sweeps.cluster import TLS_FLAGS, tls_security

    files = (args.tls_ca_file, args.tls_cert, args.tls_key)
    given = [flag for flag, value in zip(TLS_FLAGS, files, strict=True) if value is not None]
    if not given:
        return None
    if args.scheduler is None:
        raise UsageError(f"{given[0]}: give it with --scheduler (a LocalCluster makes its own certificate)")
    return tls_security(*files)


def cmd_sweep(args) -> None:
    """Run every combination of --interference, --lam and --seeds as one `selfcause evolve` run into
    DIR/runs/<kind>-lam<L>-T<T>-s<seed>/ (-cmaes appended with --optimizer cmaes; the same files), on a
    Dask LocalCluster or a running Dask scheduler. DIR/summary.csv and DIR/summary.parquet hold one row per
    run; Ctrl+C stops with every checkpoint kept, and --resume continues. Exit status 1 if a run failed."""
    from selfcause.sweeps.runner import Grid, SweepError, SweepInterrupted, parse_list, parse_seeds, sweep

    bar = RunsBar()

    def started(info):
        where = info["scheduler"]
        dashboard = f", dashboard {info['dashboard']}" if info["dashboard"] else ""
        print(f"sweep of {info['total']} runs ({info['todo']} to run) into {args.out} on {where}{dashboard}",
              flush=True)
        bar.start(info)

    try:
        security = _security(args)
        grid = Grid(kinds=parse_list(args.interference), lams=_lams(args.lam),
                    duration=_duration(args.duration), generations=args.generations,
                    seeds=parse_seeds(args.seeds), mutation=args.mutation, start=args.start,
                    psi=args.psi, optimizer=args.optimizer)
        result = sweep(grid, args.out, scheduler=args.scheduler, workers=args.workers,
                       threads_per_worker=args.threads_per_worker, resume=args.resume, security=security,
                       on_start=started, on_run=bar.run_ended)
    except SweepError as exc:
        raise UsageError(str(exc)) from None
    except SweepInterrupted as stop:
        bar.close()
        r = stop.result
        print(f"selfcause sweep: interrupted: {r.count('done')} of {len(r.rows)} runs done, checkpoints "
              f"kept; continue with --resume", file=sys.stderr)
        raise SystemExit(130) from None
    finally:
        bar.close()
    failed = result.count("failed")
    print(f"wrote {Path(args.out) / 'summary.csv'} and summary.parquet: {result.count('done')} of "
          f"{len(result.rows)} runs done, {failed} failed ({result.seconds:.1f} s)")
    if failed:
        summary = Path(args.out) / "summary.csv"
        print(f"selfcause sweep: {failed} runs failed; their errors are in {summary}", file=sys.stderr)
        raise SystemExit(1)
