"""``selfcause study FILE.toml``: a declarative factorial design, run as sweeps on one Dask cluster.

    >>> from selfcause.study.runner import run_study
    >>> from selfcause.study.design import load_design
    >>> result = run_study(load_design("data/studies/why-not-avoid/study.toml"))
    >>> result.rows[0]["cell"], result.out_dir

The design (:mod:`selfcause.study.design`) lists cells, each a set of ``selfcause evolve`` runs. They
run into ``RUNS/cells/CELL/runs/RUN/`` (``RUNS`` is ``$SELFCAUSE_HOME/studies/NAME`` unless given),
every one exactly the folder ``selfcause evolve`` writes with the same settings, on a Dask
LocalCluster or a running scheduler, as a sweep's do (:func:`selfcause.sweeps.runner.open_client`); the runs
of a cell that others wait for go first. A cell runs as soon as what it needs has finished: a cell
that extends another's runs when those runs are done, a cell started from chosen runs when it can
choose them. A run that a ``reuse`` sweep holds
already, finished and with the very settings (its checkpoint's record equals the one this run would
write), is used where it is, not redone. Running the study again resumes it: finished runs are
skipped, unfinished ones continue from their checkpoints.

Every finished run is censused (:mod:`selfcause.study.tasks`), and the study writes into ``OUT`` (the
design file's folder unless given): ``study.csv`` (the census rows plus ``cell``, ``optimizer``,
``hypotheses``, ``cell_key`` and ``group``), ``genomes.json`` (row i's best genome is member i), and
the findings of :mod:`selfcause.census.findings` (``findings.csv``, ``findings.md``, the figure).

This module runs a study; :mod:`selfcause.study.cells` turns its cells into runs (reusing what
:mod:`selfcause.study.reuse` finds) and :mod:`selfcause.study.plan` says what would run.
"""

from __future__ import annotations

import contextlib
import json
import os
import time
import uuid
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from selfcause.study.cells import (
    CellRuns,
    StudyRun,
    cell_dir,
    check_design,
    dependents,
    expand,
    needs,
    run_finished,
    study_folders,
)
from selfcause.study.design import StudyDesign
from selfcause.study.toml_values import StudyError
from selfcause.sweeps.run import read_status, run_one, write_status

STUDY_FILE = "study.json"
STUDY_FORMAT = "selfcause.study/1"
ROW_KEYS = ("cell", "optimizer", "hypotheses", "cell_key", "group")
"""What study.csv adds before the census columns (group: most / fewest for a chosen ancestor's cell)."""


@dataclass(frozen=True)
class StudyResult:
    out_dir: str
    runs_dir: str
    rows: tuple[dict, ...]
    cells: tuple[CellRuns, ...]
    failed: tuple[str, ...]
    """One line per run that failed (the study's outputs are not written while any run failed)."""
    seconds: float


def write_study_file(runs_dir: str, design: StudyDesign) -> None:
    """``RUNS/study.json``: which study the folder holds (a folder of another study is refused)."""
    from selfcause.core.atomic import write_bytes_atomic
    from selfcause.core.version import __version__

    path = Path(runs_dir) / STUDY_FILE
    if path.is_file():
        try:
            saved = json.loads(path.read_bytes())
        except ValueError:
            saved = {}
        if saved.get("name") != design.name:
            raise StudyError(f"--runs: {runs_dir} holds the study {str(saved.get('name'))[:40]!r}, "
                             f"not {design.name!r}; give another --runs")
    record = {"format": STUDY_FORMAT, "version": __version__, "name": design.name,
              "design": str(design.path)}
    Path(runs_dir).mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, (json.dumps(record, indent=1) + "\n").encode("utf-8"))


def _submit(client, run: StudyRun, threads: int, stop: str, token: str, priority: int = 0):
    from selfcause.study.tasks import extend_one

    folder = str(Path(run.folder).parent.parent)
    if run.source is not None:
        return client.submit(extend_one, run.source, folder, run.name, run.spec.generations, threads, stop,
                             key=f"selfcause-extend-{run.cell}-{run.name}-{token}", pure=False,
                             priority=priority)
    return client.submit(run_one, run.spec, folder, threads, stop,
                         key=f"selfcause-run-{run.cell}-{run.name}-{token}", pure=False, priority=priority)


def _one_line_failure(run: StudyRun) -> str | None:
    status = read_status(str(Path(run.folder).parent.parent), run.name) or {}
    if status.get("status") == "failed":
        return f"{run.cell}/{run.name}: {status.get('error') or 'failed'}"
    return None


def run_study(design: StudyDesign, out_dir: str | os.PathLike | None = None,
              runs_dir: str | os.PathLike | None = None, *, scheduler: str | None = None,
              workers: int | None = None, threads_per_worker: int = 1, reuse_dir: str | None = None,
              on_event: Callable[[str], None] | None = None) -> StudyResult:
    """Run (or resume) every cell of ``design``, census every run and write the study's files.

    ``reuse_dir`` is where the design's ``reuse`` sweeps are (default ``$SELFCAUSE_HOME/sweeps``).
    ``on_event(line)`` hears what happens (a cell starting, a run ending). Bad input raises
    :class:`StudyError` before anything runs. KeyboardInterrupt asks every running task to stop at its
    next check (they checkpoint) and is raised again.
    """
    from distributed import Event, as_completed

    from selfcause.core.paths import absolute
    from selfcause.sweeps.runner import open_client

    started = time.perf_counter()
    say = on_event or (lambda line: None)
    check_design(design)
    out_dir = str(absolute(os.fsdecode(out_dir))) if out_dir is not None else str(design.path.parent)
    runs_dir, sweeps = study_folders(design, runs_dir, reuse_dir)
    if not Path(out_dir).is_dir():
        raise StudyError(f"--out: {out_dir} is not a folder")
    write_study_file(runs_dir, design)
    sources: dict[str, CellRuns] = {}  # finished cells of fixed runs: what others extend or choose from
    expanded: dict[str, list[CellRuns]] = {}
    failed: list[str] = []
    with open_client(scheduler, workers, threads_per_worker) as client:
        token = uuid.uuid4().hex[:8]
        stop = Event(f"selfcause-study-stop-{token}", client=client)
        futures: dict = {}

        def finished(key: str) -> bool:
            return key in expanded and all(run_finished(r) for part in expanded[key] for r in part.runs)

        def launch() -> list:
            """Expand every cell whose source has finished, until none is left; submit their unfinished
            runs."""
            new = []
            while True:
                ready = [c for c in design.cells if c.key not in expanded
                         and (needs(c) is None or needs(c) in sources)]
                if not ready:
                    return new
                for cell in ready:
                    expanded[cell.key] = expand(design, cell, runs_dir, sources, sweeps)
                    for part in expanded[cell.key]:
                        todo = [r for r in part.runs if not run_finished(r)]
                        reused = sum(r.reused for r in part.runs)
                        say(f"cell {part.key} ({part.label}): {len(part.runs)} runs, {reused} reused, "
                            f"{len(part.runs) - len(todo) - reused} done before, {len(todo)} to run")
                        for run in todo:
                            future = _submit(client, run, threads_per_worker, stop.name, token,
                                             dependents(design, cell.key))
                            futures[future] = run
                            new.append(future)
                    if finished(cell.key) and cell.from_cell is None:
                        sources[cell.key] = expanded[cell.key][0]

        pending = as_completed(launch(), loop=client.loop)
        try:
            for future in pending:
                run = futures.pop(future)
                try:
                    future.result()
                except Exception as exc:  # the task never returned: a lost worker or scheduler
                    from selfcause.sweeps.run import one_line

                    where = str(Path(run.folder).parent.parent)
                    spent = (read_status(where, run.name) or {}).get("seconds")
                    write_status(where, run.name, "failed", spent, one_line(exc))
                problem = _one_line_failure(run)
                say(f"failed {problem}" if problem else f"done {run.cell}/{run.name}")
                if problem:
                    failed.append(problem)
                cell = next(c for c in design.cells if run.cell == c.key or run.cell.startswith(f"{c.key}-"))
                if cell.from_cell is None and finished(cell.key):
                    sources[cell.key] = expanded[cell.key][0]
                    for new in launch():
                        pending.add(new)
        except KeyboardInterrupt:
            stop.set()
            for future in list(futures):
                with contextlib.suppress(Exception):
                    future.result(timeout=30)
            raise
        cells = tuple(part for parts in expanded.values() for part in parts)
        if failed:
            return StudyResult(out_dir, runs_dir, (), cells, tuple(failed), time.perf_counter() - started)
        waiting = [c.key for c in design.cells if c.key not in expanded]
        if waiting:
            raise StudyError(f"cells {', '.join(waiting)} could not start: what they need did not finish")
        rows = census_cells(client, cells, runs_dir, threads_per_worker, say)
    from selfcause.study.files import write_study_outputs

    write_study_outputs(design, cells, rows, out_dir, runs_dir)
    return StudyResult(out_dir, runs_dir, tuple(rows), cells, (), time.perf_counter() - started)


def census_cells(client, cells: tuple[CellRuns, ...], runs_dir: str, threads: int, say) -> list[dict]:
    """The census row of every run (from its cache, or measured on a worker), in cell and seed order."""
    from selfcause.study.tasks import cached_row, census_one

    rows, futures = [], {}
    for part in cells:
        for run in part.runs:
            where = cell_dir(runs_dir, run.cell)
            row = cached_row(where, run.name, run.folder)
            if row is None:
                futures[(part.key, run.name)] = client.submit(
                    census_one, run.folder, part.ancestor, where, run.name, threads,
                    key=f"selfcause-census-{part.key}-{run.name}-{uuid.uuid4().hex[:8]}", pure=False)
            rows.append((part, run, row))
    if futures:
        say(f"census of {len(futures)} runs")
    out = []
    for part, run, row in rows:
        row = row if row is not None else futures[(part.key, run.name)].result()
        out.append({"cell": part.label, "optimizer": part.spec.optimizer,
                    "hypotheses": ";".join(part.spec.hypotheses), "cell_key": part.key, "group": part.group,
                    **row})
    return out


__all__ = ["ROW_KEYS", "StudyResult", "run_study"]
