"""`selfcause jobs submit|list|show|cancel` and `selfcause worker`: the background GA queue."""

from __future__ import annotations

import argparse
import os
import sys
import time

from .cli import add_condition_args


def _home_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--home", metavar="DIR", default=None,
                   help="selfcause's data folder (default $SELFCAUSE_HOME, else var/ in the repository); "
                        "the queue is DIR/jobs")


def add_commands(sub, commands: dict) -> None:
    jobs = sub.add_parser("jobs", help="submit, list, show and cancel background GA runs",
                          description="The background GA queue shared by the app, this command and "
                                      "every `selfcause worker`.")
    jobs_sub = jobs.add_subparsers(dest="jobs_command", metavar="ACTION", required=True,
                                   parser_class=sub._parser_class)

    submit = jobs_sub.add_parser("submit", help="queue a GA run; prints its job id",
                                 description="Queue a GA run (checked before it is queued).")
    add_condition_args(submit, "trial duration in time units")
    submit.add_argument("--generations", required=True, type=int, metavar="G", help="generations to run")
    submit.add_argument("--seed", required=True, type=int, metavar="S", help="the run's seed")
    submit.add_argument("--population-size", type=int, default=None, metavar="P",
                        help="population size (default 50, or the size of --from)")
    submit.add_argument("--from", dest="start", metavar="POPULATION.json", default=None,
                        help="start from this population (copied into the job) instead of random")
    submit.add_argument("--mutation", type=float, default=None, metavar="SD",
                        help="mutation s.d. as a fraction of each gene's range (default: the GA's)")
    _home_flag(submit)

    listing = jobs_sub.add_parser("list", help="every job with its state and progress")
    _home_flag(listing)
    show = jobs_sub.add_parser("show", help="one job in full, with its latest progress")
    show.add_argument("job_id", metavar="ID")
    _home_flag(show)
    cancel = jobs_sub.add_parser("cancel", help="cancel a queued or running job")
    cancel.add_argument("job_id", metavar="ID")
    _home_flag(cancel)

    worker = sub.add_parser("worker", help="run queued GA jobs until stopped",
                            description="Run queued GA jobs one at a time until SIGTERM or Ctrl+C. "
                                        "Several workers may share one queue; each job runs once.")
    worker.add_argument("--threads", type=int, default=None, metavar="N",
                        help="Numba threads for this worker (default: all cores; with several workers "
                             "give each cores/workers)")
    worker.add_argument("--once", action="store_true", help="run what is queued now, then exit")
    worker.add_argument("--parent-pid", type=int, default=None, help=argparse.SUPPRESS)
    _home_flag(worker)

    commands["jobs"] = cmd_jobs
    commands["worker"] = cmd_worker


def cmd_jobs(args) -> None:
    from .jobs import JobSpec, JobStore, describe, dumps

    store = JobStore(args.home)
    try:
        if args.jobs_command == "submit":
            size = args.population_size
            if size is None:
                size = 50
                if args.start:
                    from .genome import load_population

                    size = len(load_population(args.start))
            spec = JobSpec(args.interference, args.lam, args.duration, args.generations, args.seed,
                           size, args.mutation, args.start or "random", args.psi)
            print(store.submit(spec))
        elif args.jobs_command == "list":
            rows = [describe(r) for r in store.list()]
            header = ("id", "state", "interference", "lam", "duration", "generation", "seed", "best")
            print("  ".join(f"{h:>12}" for h in header))
            for row in rows:
                best = "" if row["best"] is None else f"{row['best']:.4g}"
                print("  ".join(f"{str(row[h] if h != 'best' else best):>12}" for h in header))
        elif args.jobs_command == "show":
            record = store.get(args.job_id)
            progress = store.progress(args.job_id)
            print(dumps({**record, "progress_rows": len(progress), "last_progress": progress[-1:]}))
        elif args.jobs_command == "cancel":
            record = store.cancel(args.job_id)
            print(f"{record['id']}: {'cancelling' if record['state'] == 'running' else record['state']}")
    finally:
        store.close()


def cmd_worker(args) -> None:
    from .jobs import serve

    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads: must be >= 1, got {args.threads}")
    started = time.monotonic()
    ran = serve(args.home, threads=args.threads, once=args.once, parent_pid=args.parent_pid)
    if sys.stderr.isatty():
        print(f"worker {os.getpid()}: ran {ran} job(s) in {time.monotonic() - started:.1f} s",
              file=sys.stderr)
