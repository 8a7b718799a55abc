"""The `selfcause study` command.

    selfcause study FILE.toml [--out DIR] [--runs DIR] [--reuse DIR] [--plan]
                    [--scheduler ADDRESS] [--workers N] [--threads-per-worker K]
"""

from __future__ import annotations

import sys

from .common import UsageError, add_command, int_at_least


def register(sub) -> None:
    """Add the study subparser to ``sub``."""
    p = add_command(sub, "study", cmd_study,
                    "run a study: a TOML design of cells of evolve runs, censused, with its findings")
    p.add_argument("design", metavar="FILE.toml", help="the study's design")
    p.add_argument("--out", metavar="DIR", help="where the study's files go (default: the design's folder)")
    p.add_argument("--runs", metavar="DIR",
                   help="where the run folders go (default: $SELFCAUSE_HOME/studies/NAME)")
    p.add_argument("--reuse", metavar="DIR",
                   help="where the design's reuse sweeps are (default: $SELFCAUSE_HOME/sweeps)")
    p.add_argument("--plan", action="store_true",
                   help="say what would run, what is reused and what is done; run nothing")
    p.add_argument("--scheduler", metavar="ADDRESS",
                   help="a running Dask scheduler (default: start a LocalCluster)")
    p.add_argument("--workers", type=int_at_least(1), metavar="N",
                   help="LocalCluster worker processes (default: cores / threads per worker)")
    p.add_argument("--threads-per-worker", type=int_at_least(1), default=1, metavar="K",
                   help="Numba threads of each run (default 1)")


def cmd_study(args) -> None:
    """Run every cell of a study design (selfcause.study.design) as sweeps on one Dask cluster, reuse the
    finished runs of the design's reuse sweeps, census every run and write study.csv, genomes.json,
    findings.csv, findings.md and findings.png/.svg. Running it again resumes: finished runs are skipped.
    Exit status 1 if a run failed."""
    from selfcause.study.design import load_design
    from selfcause.study.plan import study_plan
    from selfcause.study.runner import run_study
    from selfcause.study.toml_values import StudyError
    from selfcause.sweeps.grid import SweepError

    try:
        design = load_design(args.design)
        if args.plan:
            for line in study_plan(design, args.runs, args.reuse):
                print(line)
            return
        result = run_study(design, args.out, args.runs, scheduler=args.scheduler, workers=args.workers,
                           threads_per_worker=args.threads_per_worker, reuse_dir=args.reuse,
                           on_event=lambda line: print(line, flush=True))
    except (StudyError, SweepError) as exc:
        raise UsageError(str(exc)) from None
    except KeyboardInterrupt:
        print("selfcause study: interrupted; every run's checkpoint is kept: run it again to continue",
              file=sys.stderr)
        raise SystemExit(130) from None
    if result.failed:
        for line in result.failed:
            print(f"selfcause study: {line}", file=sys.stderr)
        print(f"selfcause study: {len(result.failed)} runs failed; nothing written (fix and run again)",
              file=sys.stderr)
        raise SystemExit(1)
    print(f"wrote study.csv ({len(result.rows)} runs), genomes.json, findings.csv, findings.md and "
          f"findings.png/.svg into {result.out_dir} ({result.seconds:.1f} s)")
