"""Sweeps of GA runs (interference × λ × seed) on Dask distributed.

    >>> from selfcause.sweeps.runner import Grid, sweep
    >>> grid = Grid(kinds=("sigmoid", "squared"), lams=(0.5,), duration="paper", generations=4000,
    ...             seeds=tuple(range(1, 21)), start="data/populations/ancestor.json")
    >>> result = sweep(grid, "sweeps/main")                  # a LocalCluster, one run per core
    >>> sweep(grid, "sweeps/main", scheduler="tcp://head:8786", resume=True)

Every run is ``selfcause evolve`` with the same flags into ``DIR/runs/<name>/``
(:mod:`selfcause.sweeps.run`), so a sweep is exactly a set of evolve runs. The grid and its check
are :mod:`selfcause.sweeps.grid` (its names are importable from here too). The
folder also holds ``sweep.json`` (the grid, :func:`Grid.to_json`),
``status/<name>.json`` per run and ``summary.parquet`` / ``summary.csv``.

``sweep.json`` (written when a sweep starts, read by ``--resume``)::

    {"format": "selfcause.sweep/1", "version": "<selfcause version>",
     "grid": {"kinds": ["none", "sigmoid"], "lams": [0.5], "duration": "paper" | T,
              "generations": G, "seeds": [1, 2, ...], "mutation": 0.04,
              "from": "/abs/path/start.json" | null, "from_sha256": "<sha256 of its bytes>" | null,
              "optimizer": "cmaes" (CMA-ES grids only)}}

Two grids are the same sweep when kinds, lams and seeds hold the same values (in any order),
duration, generations, mutation and optimizer are equal, and the start files have the same file name
and sha256 (the folder may differ: a moved file is the same start).

The cluster (a LocalCluster of spawned worker processes, or a running scheduler), and the TLS
that keeps every other process out of it, are :mod:`selfcause.sweeps.cluster`.
"""

from __future__ import annotations

import contextlib
import json
import math
import os
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from selfcause.core.atomic import replace_atomically, write_bytes_atomic
from selfcause.core.folder_lock import folder_lock
from selfcause.core.paths import absolute
from selfcause.core.regular_file import HISTORY_LIMIT, SMALL_JSON_LIMIT, read_regular_file
from selfcause.sweeps.cluster import dashboard_link, open_client
from selfcause.sweeps.grid import PAPER_DURATION, Grid, SweepError, check_grid, parse_list, parse_seeds
from selfcause.sweeps.run import (
    RUNS,
    STATUS,
    SweepRun,
    one_line,
    read_finished,
    read_status,
    run_dir,
    run_one,
    write_status,
)

SWEEP_FORMAT = "selfcause.sweep/1"
SWEEP_FILE = "sweep.json"
SUMMARY_COLUMNS = ("run", "interference", "lam", "duration", "seed", "generations", "generations_done",
                   "best_fitness", "median_fitness", "status", "seconds", "error")
STOP_WAIT_SECONDS = 30.0
"""After Ctrl+C, how long to wait for running tasks to checkpoint before closing the cluster."""
RESUBMIT_LIMIT = 3
"""How many more times a run is submitted whose workers all died before it started (KilledWorker)."""


# --- the folder -----------------------------------------------------------------------


def _same_grid(saved: dict, grid: dict) -> bool:
    """Equal grids: every field, except that the start file is compared by name and contents, not path."""
    def canonical(g: dict) -> dict:
        g = dict(g)
        g["kinds"] = sorted(g.get("kinds") or [])
        g["lams"] = sorted(float(x) for x in g.get("lams") or [])
        g["seeds"] = sorted(int(x) for x in g.get("seeds") or [])
        d = g.get("duration")
        g["duration"] = d if d == "paper" else float(d) if isinstance(d, (int, float)) else d
        g["from"] = None if g.get("from") is None else Path(g["from"]).name
        g["optimizer"] = g.get("optimizer", "microbial")  # GA grids omit it
        return g

    keys = ("kinds", "lams", "duration", "generations", "seeds", "mutation", "from", "from_sha256", "psi",
            "optimizer")
    a, b = canonical(saved), canonical(grid)
    return all(a.get(k) == b.get(k) for k in keys)


def check_folder(out_dir: str, grid: Grid, resume: bool) -> None:
    """A new sweep needs a folder without one; --resume needs this grid's sweep.json there."""
    path = Path(out_dir) / SWEEP_FILE
    if Path(out_dir).exists() and not Path(out_dir).is_dir():
        raise SweepError(f"--out: {out_dir} exists and is not a folder")
    if not resume:
        if path.exists() or (Path(out_dir) / RUNS).exists():
            raise SweepError(f"--out: {out_dir} holds a sweep already; continue it with --resume "
                             f"or choose another --out")
        return
    from selfcause.evolution.run_folder import read_json

    saved = read_json(path, lambda: SweepError(f"--resume: {out_dir} has no {SWEEP_FILE} to resume"),
                      lambda exc: SweepError(f"--resume: {path}: cannot read it ({exc})"), SMALL_JSON_LIMIT)
    if not isinstance(saved, dict) or saved.get("format") != SWEEP_FORMAT \
            or not isinstance(saved.get("grid"), dict):
        raise SweepError(f"--resume: {path}: not a {SWEEP_FORMAT} file")
    try:
        same = _same_grid(saved["grid"], grid.to_json())
    except (TypeError, ValueError):
        same = False
    if not same:
        raise SweepError(f"--out: {out_dir} holds another sweep's grid ({_describe(saved['grid'])}); "
                         f"give the same flags, or another --out")


def _describe(g: dict) -> str:
    return (f"kinds {g.get('kinds')}, lams {g.get('lams')}, duration {g.get('duration')}, "
            f"generations {g.get('generations')}, seeds {g.get('seeds')}, mutation {g.get('mutation')}, "
            f"from {g.get('from')}" + (f", optimizer {g['optimizer']}" if "optimizer" in g else ""))


def write_sweep_file(out_dir: str, grid: Grid) -> None:
    from selfcause.core.version import __version__

    record = {"format": SWEEP_FORMAT, "version": __version__, "grid": grid.to_json()}
    write_bytes_atomic(Path(out_dir) / SWEEP_FILE,
                       (json.dumps(record, indent=1) + "\n").encode("utf-8"))


# --- the summary ------------------------------------------------------------------------


def summary_row(out_dir: str, spec: SweepRun) -> dict:
    """The summary's row for one run, read from its folder and status file."""
    from selfcause.evolution.run_folder import BEST_FILE, HISTORY_FILE, POPULATION_FILE
    from selfcause.genomes.checks import GenomeFileError

    folder = Path(run_dir(out_dir, spec.name))
    row = {"run": spec.name, "interference": spec.interference, "lam": spec.lam,
           "duration": spec.duration, "seed": spec.seed, "generations": spec.generations,
           "generations_done": 0, "best_fitness": math.nan, "median_fitness": math.nan,
           "status": "pending", "seconds": math.nan, "error": ""}
    status = read_status(out_dir, spec.name) or {}
    if status.get("seconds") is not None:
        row["seconds"] = status["seconds"]
    if (folder / BEST_FILE).exists() or (folder / POPULATION_FILE).exists():
        try:
            meta, _ = read_finished(folder)
            fitness = sorted(float(f) for f in meta["fitness"])
            row.update(status="done", generations_done=int(meta["generations"]), best_fitness=fitness[0],
                       median_fitness=_median(fitness))
            return row
        except FileNotFoundError:
            pass  # one of the two is missing: --resume writes both from the checkpoint
        except (OSError, GenomeFileError, KeyError, TypeError, ValueError, IndexError) as exc:
            row.update(status="failed", error=f"{' '.join(str(exc).split())}; --resume writes it again "
                                               f"from the run's checkpoint")
            return row
    with contextlib.suppress(OSError):  # no history (yet), or not a file selfcause wrote
        lines = read_regular_file(folder / HISTORY_FILE, HISTORY_LIMIT).count(b"\n")
        row["generations_done"] = max(0, lines - 1)
    if status.get("status") == "failed":
        row.update(status="failed", error=status.get("error") or "")
    elif status.get("status") == "stopped":
        row["status"] = "stopped"
    return row


def _median(values: list[float]) -> float:
    n = len(values)
    return values[n // 2] if n % 2 else 0.5 * (values[n // 2 - 1] + values[n // 2])


def write_summary(out_dir: str, rows: list[dict]) -> None:
    """summary.parquet and summary.csv, each replaced at once."""
    import pandas as pd

    frame = pd.DataFrame(rows, columns=list(SUMMARY_COLUMNS))
    replace_atomically(Path(out_dir) / "summary.parquet",
                       lambda tmp: frame.to_parquet(tmp, index=False))
    replace_atomically(Path(out_dir) / "summary.csv",
                       lambda tmp: frame.to_csv(tmp, index=False))  # floats: the shortest exact repr


# --- the sweep -----------------------------------------------------------------------------


@dataclass(frozen=True)
class SweepResult:
    out_dir: str
    rows: tuple[dict, ...]
    """The summary's rows, in grid order."""
    seconds: float

    def count(self, status: str) -> int:
        return sum(1 for row in self.rows if row["status"] == status)


class SweepInterrupted(KeyboardInterrupt):
    """Ctrl+C stopped the sweep; every run's checkpoint is kept and --resume continues."""

    def __init__(self, result: SweepResult):
        super().__init__("sweep interrupted")
        self.result = result


def _is_count(value) -> bool:
    return not isinstance(value, bool) and isinstance(value, int) and value >= 1


def sweep(grid: Grid, out_dir: str | os.PathLike, *, scheduler: str | None = None, workers: int | None = None,
          threads_per_worker: int = 1, resume: bool = False, security=None,
          on_start: Callable[[dict], None] | None = None,
          on_run: Callable[[dict, list[dict]], None] | None = None) -> SweepResult:
    """Run every run of ``grid`` into ``out_dir`` on Dask; see the module docstring.

    Bad input raises :class:`SweepError` before anything is written, and a folder another process
    is sweeping :class:`selfcause.core.folder_lock.FolderInUse` (this process holds the folder's lock
    while it sweeps). A run that raises is recorded as failed (summary and status file) and the
    others go on; a run charged with its workers' deaths (KilledWorker) before it ever started is
    submitted again instead (:data:`RESUBMIT_LIMIT` times). KeyboardInterrupt asks every running
    task to stop at its next check (they checkpoint), rewrites the summary and raises
    :class:`SweepInterrupted`. ``security`` secures the cluster
    (:func:`selfcause.sweeps.cluster.open_client`).
    ``on_start(info)`` gets {"total", "todo", "dashboard", "scheduler"}; ``on_run(row, rows)``
    is called as each run ends.
    """
    started = time.perf_counter()
    out_dir = str(absolute(os.fsdecode(out_dir)))
    if not _is_count(threads_per_worker):
        raise SweepError(f"--threads-per-worker: expected an integer >= 1, got {threads_per_worker!r}")
    if workers is not None and not _is_count(workers):
        raise SweepError(f"--workers: expected an integer >= 1, got {workers!r}")
    grid = check_grid(grid)
    check_folder(out_dir, grid, resume)
    with contextlib.ExitStack() as held:
        try:  # one sweep per folder, until this one ends (a folder this made and left empty goes)
            held.enter_context(folder_lock(out_dir, create=True))
        except OSError as exc:
            raise SweepError(f"--out: cannot create {out_dir} ({exc.strerror or exc})") from None
        check_folder(out_dir, grid, resume)  # again, now that no other sweep can start here
        client = held.enter_context(open_client(scheduler, workers, threads_per_worker, security))
        try:
            (Path(out_dir) / RUNS).mkdir(parents=True, exist_ok=True)
            (Path(out_dir) / STATUS).mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise SweepError(f"--out: cannot create {out_dir} ({exc.strerror or exc})") from None
        if not resume:
            write_sweep_file(out_dir, grid)
        rows = _run_all(client, grid.runs(), out_dir, threads_per_worker, started,
                        {"scheduler": scheduler, "on_start": on_start, "on_run": on_run})
    return SweepResult(out_dir, tuple(rows.values()), time.perf_counter() - started)


def _run_all(client, specs: list[SweepRun], out_dir: str, threads: int, started: float,
             hooks: dict) -> dict[str, dict]:
    """Submit every unfinished run, record each as it ends; the summary's rows by run name."""
    from distributed import Event, KilledWorker, as_completed

    rows = {spec.name: summary_row(out_dir, spec) for spec in specs}
    write_summary(out_dir, list(rows.values()))
    todo = [spec for spec in specs if rows[spec.name]["status"] != "done"]
    if hooks["on_start"] is not None:
        hooks["on_start"]({"total": len(specs), "todo": len(todo), "scheduler": client.scheduler.address,
                           "dashboard": dashboard_link(client, local=hooks["scheduler"] is None)})
    token = uuid.uuid4().hex[:8]
    stop = Event(f"selfcause-sweep-stop-{token}", client=client)
    futures: dict = {}  # future -> (spec, its attempt's number)

    def submit(spec: SweepRun, attempt: int = 1):
        key = f"selfcause-run-{spec.name}-{token}-{attempt}"
        future = client.submit(run_one, spec, out_dir, threads, stop.name, f"{key}-started", key=key,
                               pure=False)
        futures[future] = (spec, attempt)
        return future

    def finished(future):
        spec, attempt = futures[future]
        try:
            outcome = future.result()
        except KilledWorker as exc:
            began = Event(f"{future.key}-started", client=client)
            ran = began.is_set()
            began.clear()  # the scheduler forgets it
            if not ran and attempt <= RESUBMIT_LIMIT:
                pending.add(submit(spec, attempt + 1))  # another run's worker died: run it still
                return
            spent = (read_status(out_dir, spec.name) or {}).get("seconds")
            reason = one_line(exc) if ran else (
                f"KilledWorker: its workers died {attempt} times before it could start; --resume runs it")
            write_status(out_dir, spec.name, "failed", spent, reason)
            outcome = None
        except Exception as exc:  # the task never returned: a lost scheduler...
            spent = (read_status(out_dir, spec.name) or {}).get("seconds")
            write_status(out_dir, spec.name, "failed", spent, one_line(exc))
            outcome = None
        rows[spec.name] = summary_row(out_dir, spec)
        if outcome and outcome.get("busy") and rows[spec.name]["status"] != "done":
            rows[spec.name].update(status="failed", error=outcome["error"])  # its folder is another's
        write_summary(out_dir, list(rows.values()))
        if hooks["on_run"] is not None:
            hooks["on_run"](rows[spec.name], list(rows.values()))

    pending = as_completed([submit(spec) for spec in todo], loop=client.loop)
    try:
        for future in pending:
            finished(future)
    except KeyboardInterrupt:
        stop.set()  # every task checkpoints and returns at its next check; queued ones do nothing
        deadline = time.monotonic() + STOP_WAIT_SECONDS
        for future in futures:
            with contextlib.suppress(Exception):
                future.result(timeout=max(0.1, deadline - time.monotonic()))
        client.cancel(list(futures))
        rows = {spec.name: summary_row(out_dir, spec) for spec in specs}
        write_summary(out_dir, list(rows.values()))
        raise SweepInterrupted(SweepResult(out_dir, tuple(rows.values()),
                                           time.perf_counter() - started)) from None
    return rows


__all__ = [
    "PAPER_DURATION",
    "SUMMARY_COLUMNS",
    "SWEEP_FORMAT",
    "Grid",
    "SweepError",
    "SweepInterrupted",
    "SweepResult",
    "check_grid",
    "open_client",
    "parse_list",
    "parse_seeds",
    "sweep",
    "write_sweep_file",
]
