"""`selfcause jobs submit|list|show|cancel|continue|retry` and `selfcause worker`: the background GA queue."""

from __future__ import annotations

import argparse
import os
import sys
import time

from .common import (
    Parser,
    add_command,
    add_condition_args,
    add_optimizer_arg,
    default_population_size,
    help_later,
)


def _home_flag(p: argparse.ArgumentParser) -> None:
    p.add_argument("--home", metavar="DIR", default=None,
                   help="selfcause's data folder (default $SELFCAUSE_HOME, else var/ in a clone, else "
                        "the per-user data folder; see the README's Data folders); the queue is DIR/jobs")


def register(sub) -> None:
    """Add the jobs (submit, list, show, cancel, continue, retry) and worker subparsers to ``sub``."""
    jobs = add_command(sub, "jobs", cmd_jobs,
                       "submit, list, show, cancel, continue and retry background GA runs")
    jobs_sub = jobs.add_subparsers(dest="jobs_command", metavar="ACTION", required=True,
                                   parser_class=Parser)

    submit = jobs_sub.add_parser("submit", help="queue a GA run; prints its job id",
                                 description="Queue a GA run (checked before it is queued).")
    add_condition_args(submit, "trial duration in time units")
    submit.add_argument("--generations", required=True, type=int, metavar="G", help="generations to run")
    submit.add_argument("--seed", required=True, type=int, metavar="S", help="the run's seed")
    help_later(submit.add_argument("--population-size", type=int, default=None, metavar="P"),
               lambda: f"population size (default {default_population_size()}, or the size of --from)")
    submit.add_argument("--from", dest="start", metavar="POPULATION.json", default=None,
                        help="start from this population (copied into the job) instead of random")
    submit.add_argument("--mutation", type=float, default=None, metavar="SD",
                        help="mutation s.d. as a fraction of each gene's range (default: the GA's); "
                             "CMA-ES's sigma0 with --optimizer cmaes")
    add_optimizer_arg(submit)
    _home_flag(submit)

    listing = jobs_sub.add_parser("list", help="every job with its state and progress")
    listing.add_argument("--json", action="store_true",
                         help="one JSON array of every job record, for scripts")
    _home_flag(listing)
    show = jobs_sub.add_parser("show", help="one job in full, with its latest progress")
    show.add_argument("job_id", metavar="ID")
    show.add_argument("--json", action="store_true",
                      help="the whole job record as JSON (times as Unix seconds), for scripts")
    _home_flag(show)
    cancel = jobs_sub.add_parser("cancel", help="cancel a queued or running job")
    cancel.add_argument("job_id", metavar="ID")
    _home_flag(cancel)
    more = jobs_sub.add_parser("continue", help="continue a finished job for more generations",
                               description="Queue a finished (done) job again for N more generations: a "
                                           "worker resumes the same run, exactly as if it had been asked "
                                           "for the total at the start; its longer result is a new "
                                           "library entry.")
    more.add_argument("job_id", metavar="ID")
    more.add_argument("--generations", required=True, type=int, metavar="N", help="generations to add")
    _home_flag(more)
    retry = jobs_sub.add_parser("retry", help="queue a failed or cancelled job again",
                                description="Queue a failed or cancelled job again (once what stopped it "
                                            "is mended): a worker resumes it from its last checkpoint, to "
                                            "the same files as a run never stopped.")
    retry.add_argument("job_id", metavar="ID")
    _home_flag(retry)

    worker = add_command(sub, "worker", cmd_worker, "run queued GA jobs until stopped")
    worker.add_argument("--threads", type=int, default=None, metavar="N",
                        help="Numba threads for this worker (default: all cores; with several workers "
                             "give each cores/workers)")
    worker.add_argument("--once", action="store_true", help="run what is queued now, then exit")
    worker.add_argument("--parent-pid", type=int, default=None, help=argparse.SUPPRESS)
    _home_flag(worker)


def cmd_jobs(args) -> None:
    """The background GA queue shared by the app, this command and every `selfcause worker`."""
    from selfcause.queue.jobs import JobStore
    from selfcause.queue.records import JobSpec, describe, dumps

    store = JobStore(args.home)
    try:
        if args.jobs_command == "submit":
            size = args.population_size
            if size is None:
                size = default_population_size()
                if args.start:
                    from selfcause.genomes.files import load_population

                    size = len(load_population(args.start))
            spec = JobSpec(args.interference, args.lam, args.duration, args.generations, args.seed,
                           size, args.mutation, args.start or "random", args.psi, args.optimizer)
            print(store.submit(spec))
        elif args.jobs_command == "list" and args.json:
            print(dumps(store.list()))
        elif args.jobs_command == "list":
            rows = [describe(r) for r in store.list()]
            header = ("id", "state", "interference", "lam", "duration", "generation", "seed", "best")
            print("  ".join(f"{h:>12}" for h in header))
            for row in rows:
                best = "" if row["best"] is None else f"{row['best']:.4g}"
                print("  ".join(f"{row[h] if h != 'best' else best!s:>12}" for h in header))
        elif args.jobs_command == "show":
            record = store.get(args.job_id)
            progress = store.progress(args.job_id)
            if args.json:
                print(dumps({**record, "progress_rows": len(progress), "last_progress": progress[-1:]}))
            else:
                print(readable(record, progress, store.run_dir(args.job_id)))
        elif args.jobs_command == "cancel":
            record = store.cancel(args.job_id)
            print(f"{record['id']}: {'cancelling' if record['state'] == 'running' else record['state']}")
        elif args.jobs_command == "retry":
            record = store.retry(args.job_id)
            print(f"{record['id']}: queued again; a worker resumes it from its last checkpoint")
        elif args.jobs_command == "continue":
            record = store.extend(args.job_id, args.generations)
            print(f"{record['id']}: queued to continue to {record['spec']['generations']} generations")
    finally:
        store.close()


def _when(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    return time.strftime("%Y-%m-%d %H:%M:%S %Z", time.localtime(seconds))


def _span(seconds: float) -> str:
    seconds = max(0.0, seconds)
    if seconds < 60:
        return f"{seconds:.1f} s"
    minutes, secs = divmod(round(seconds), 60)
    hours, minutes = divmod(minutes, 60)
    return f"{hours} h {minutes:02d} min" if hours else f"{minutes} min {secs:02d} s"


def readable(record: dict, progress: list, run_dir) -> str:
    """`selfcause jobs show ID` for a person: the fields that matter, times as local dates and spans."""
    spec = record["spec"]
    start = spec.get("start_name") or spec.get("start") or "random"
    mutation = "" if spec.get("mutation") is None else f", mutation {spec['mutation']:g}"
    state = record["state"] + (" (cancel requested)" if record.get("cancel") and record["state"] == "running"
                               else "")
    lines = [
        ("state", state),
        ("condition", f"{spec['interference']}, λ = {spec['lam']:g}, T = {spec['duration']:g}"),
        ("generations", f"{record['generation']} of {spec['generations']} (seed {spec['seed']}, "
                        f"population {spec['population_size']}, from {start}{mutation}"
                        + (", CMA-ES" if spec.get("optimizer") == "cmaes" else "") + ")"),
        ("best", "-" if record["best"] is None else f"{record['best']:.6g} (lower is better)"),
        ("submitted", _when(record["submitted"])),
    ]
    if record["started"] is not None:
        lines.append(("started", f"{_when(record['started'])} "
                                 f"(queued {_span(record['started'] - record['submitted'])})"))
    if record["finished"] is not None:
        ran = "" if record["started"] is None else f" (ran {_span(record['finished'] - record['started'])})"
        lines.append(("finished", _when(record["finished"]) + ran))
    elif record["state"] == "running" and record.get("heartbeat") is not None:
        lines.append(("last heartbeat", _when(record["heartbeat"])))
    if record.get("worker"):
        worker = record["worker"]
        lines.append(("worker", ", ".join(f"{k} {v}" for k, v in worker.items()) if isinstance(worker, dict)
                      else str(worker)))
    if record.get("resumed"):
        lines.append(("resumed", f"{record['resumed']} time(s) from its checkpoint"))
    if record.get("error"):
        lines.append(("error", record["error"]))
    solution = (record.get("result") or {}).get("solution_id")
    if solution:
        lines.append(("solution", f"{solution} (in the library)"))
    if progress:
        last = progress[-1]
        lines.append(("progress", f"{len(progress)} generation rows, the last: " + ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}"
            for k, v in (last.items() if isinstance(last, dict) else enumerate(last)))))
    lines.append(("run folder", str(run_dir)))
    width = max(len(name) for name, _ in lines)
    return "\n".join([record["id"]] + [f"  {name:<{width}}  {value}" for name, value in lines])


def cmd_worker(args) -> None:
    """Run queued GA jobs one at a time until SIGTERM or Ctrl+C. Several workers may share one queue; each job
    runs once."""
    from selfcause.queue.worker import serve

    if args.threads is not None and args.threads < 1:
        raise ValueError(f"--threads: must be >= 1, got {args.threads}")
    started = time.monotonic()
    ran = serve(args.home, threads=args.threads, once=args.once, parent_pid=args.parent_pid)
    if sys.stderr.isatty():
        print(f"worker {os.getpid()}: ran {ran} job(s) in {time.monotonic() - started:.1f} s",
              file=sys.stderr)
