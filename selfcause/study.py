"""``selfcause study FILE.toml``: a declarative factorial design, run as sweeps on one Dask cluster.

    >>> from selfcause.study import run_study
    >>> from selfcause.study_design import load_design
    >>> result = run_study(load_design("data/studies/why-not-avoid/study.toml"))
    >>> result.rows[0]["cell"], result.out_dir

The design (:mod:`selfcause.study_design`) lists cells, each a set of ``selfcause evolve`` runs. They
run into ``RUNS/cells/CELL/runs/RUN/`` (``RUNS`` is ``$SELFCAUSE_HOME/studies/NAME`` unless given),
every one exactly the folder ``selfcause evolve`` writes with the same settings, on a Dask
LocalCluster or a running scheduler, as a sweep's do (:func:`selfcause.sweep.open_client`); the runs
of a cell that others wait for go first. A cell runs as soon as what it needs has finished: a cell
that extends another's runs when those runs are done, a cell started from chosen runs when it can
choose them. A run that a ``reuse`` sweep holds
already, finished and with the very settings (its checkpoint's record equals the one this run would
write), is used where it is, not redone. Running the study again resumes it: finished runs are
skipped, unfinished ones continue from their checkpoints.

Every finished run is censused (:mod:`selfcause.study_run`), and the study writes into ``OUT`` (the
design file's folder unless given): ``study.csv`` (the census rows plus ``cell``, ``optimizer``,
``hypotheses``, ``cell_key`` and ``group``), ``genomes.json`` (row i's best genome is member i), and
the findings of :mod:`selfcause.study_findings` (``findings.csv``, ``findings.md``, the figure).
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

from .study_design import CellSpec, StudyDesign, StudyError
from .sweep_run import SweepRun, read_status, run_dir, run_one, write_status

STUDY_FILE = "study.json"
STUDY_FORMAT = "selfcause.study/1"
ROW_KEYS = ("cell", "optimizer", "hypotheses", "cell_key", "group")
"""What study.csv adds before the census columns (group: most / fewest for a chosen ancestor's cell)."""


@dataclass(frozen=True)
class StudyRun:
    """One run of a cell: its settings, where its folder is, and how it is made."""

    cell: str
    """The key of the cell it belongs to (a chosen ancestor's cell: CELL-RUN)."""
    spec: SweepRun
    folder: str
    reused: bool = False
    source: str | None = None
    """For a run that extends another: the finished run folder it continues."""

    @property
    def name(self) -> str:
        return self.spec.name


@dataclass(frozen=True)
class CellRuns:
    """A cell as it runs: its design, its label, its group (for chosen ancestors) and its runs."""

    spec: CellSpec
    key: str
    label: str
    group: str
    runs: tuple[StudyRun, ...]
    ancestor: str | None
    """The population file its runs started from (what their census rows name as their ancestor)."""


@dataclass(frozen=True)
class StudyResult:
    out_dir: str
    runs_dir: str
    rows: tuple[dict, ...]
    cells: tuple[CellRuns, ...]
    failed: tuple[str, ...]
    """One line per run that failed (the study's outputs are not written while any run failed)."""
    seconds: float


def default_runs_dir(design: StudyDesign) -> Path:
    from .paths import home_dir

    return home_dir() / "studies" / design.name


def cell_dir(runs_dir: str | os.PathLike, key: str) -> str:
    return str(Path(runs_dir) / "cells" / key)


def _spec(cell: CellSpec, seed: int, start: str | None) -> SweepRun:
    from .sweep_grid import file_sha256

    extra = {"optimizer": cell.optimizer} if cell.optimizer != "microbial" else {}
    return SweepRun(cell.interference, cell.lam, cell.duration_of(), cell.generations, seed,
                    mutation=cell.mutation, start=start, psi=cell.psi,
                    start_sha256=None if start is None else file_sha256(start), **extra)


def run_record(spec: SweepRun) -> dict:
    """The record a run of these settings writes into its checkpoint (what a reused run must equal)."""
    from .evolve import _prepare

    return _prepare(spec.config())[0]


def _reused(spec: SweepRun, sweeps: list[Path]) -> str | None:
    """A finished run folder with exactly these settings in one of the reuse sweeps, or None."""
    from .run_folder import read_checkpoint

    record = None
    for sweep in sweeps:
        folder = Path(run_dir(str(sweep), spec.name))
        if not (folder / "best.json").is_file():
            continue
        try:
            saved = read_checkpoint(folder)[0]
        except (OSError, ValueError):
            continue
        record = record or run_record(spec)
        if saved == record:
            return str(folder)
    return None


def _check_specs(cell: CellSpec, specs: list[SweepRun]) -> None:
    """Every run of a cell checked as ``selfcause evolve`` checks it, the start file read once."""
    from .runspec import RunSpecError

    population = None
    for spec in specs:
        try:
            population = spec.checked(population=population).population
        except RunSpecError as exc:
            raise StudyError(f"cells.{cell.key}: {exc}") from None


def check_design(design: StudyDesign) -> None:
    """Every run of every cell with fixed settings checked before anything runs (StudyError)."""
    for cell in design.cells:
        if cell.extends is None and cell.from_cell is None:
            _check_specs(cell, [_spec(cell, seed, cell.start) for seed in cell.seeds])


def expand(design: StudyDesign, cell: CellSpec, runs_dir: str, done: dict[str, CellRuns],
           sweeps: list[Path]) -> list[CellRuns]:
    """The runs of a cell whose source has finished (``done``: the finished cells of fixed runs, by key).

    A cell of fixed runs, or one extending another's, is one CellRuns; a cell started from chosen runs
    is one CellRuns per chosen run (key CELL-RUN, its label's {ancestor} that run's population's name).
    """
    own = cell_dir(runs_dir, cell.key)
    if cell.extends is not None:
        source = done[cell.extends]
        runs = tuple(StudyRun(cell.key, _extended(r.spec, cell.generations),
                              run_dir(own, r.name), source=r.folder) for r in source.runs)
        return [CellRuns(cell, cell.key, cell.label, source.group, runs, source.ancestor)]
    if cell.from_cell is not None:
        return _chosen_cells(cell, done[cell.from_cell], runs_dir)
    runs = []
    for seed in cell.seeds:
        spec = _spec(cell, seed, cell.start)
        reused = _reused(spec, sweeps)
        runs.append(StudyRun(cell.key, spec, reused or run_dir(own, spec.name), reused=reused is not None))
    return [CellRuns(cell, cell.key, cell.label, "", tuple(runs), cell.start)]


def _extended(spec: SweepRun, generations: int) -> SweepRun:
    from dataclasses import replace

    return replace(spec, generations=generations)


def choose_runs(cell: CellSpec, source: CellRuns) -> list[tuple[str, StudyRun, float]]:
    """(group, run, value) of the runs ``cell.choose`` picks among ``source``'s: the ``most`` with the
    highest value of its ``by`` field and the ``fewest`` with the lowest (ties: the lower seed first),
    each value measured on the run's best genome in the ancestral condition (none, λ 0)."""
    from .genome_files import load_genome
    from .strategies import motor_profile

    rule = cell.choose
    values = [(getattr(motor_profile(load_genome(Path(r.folder) / "best.json")), rule.by), r.spec.seed, r)
              for r in source.runs]
    highest = sorted(values, key=lambda v: (-v[0], v[1]))[:rule.most]
    taken = {id(v[2]) for v in highest}
    lowest = [v for v in sorted(values, key=lambda v: (v[0], v[1])) if id(v[2]) not in taken][:rule.fewest]
    return [("most", r, value) for value, _, r in highest] + [("fewest", r, value) for value, _, r in lowest]


def _chosen_cells(cell: CellSpec, source: CellRuns, runs_dir: str) -> list[CellRuns]:
    from .genome_files import load_population

    out = []
    for group, ancestor_run, _ in choose_runs(cell, source):
        start = str(Path(ancestor_run.folder) / "population.json")
        name = str(load_population(start).meta.get("name") or ancestor_run.name)
        key = f"{cell.key}-{ancestor_run.name}"
        specs = [_spec(cell, seed, start) for seed in cell.seeds]
        _check_specs(cell, specs)
        own = cell_dir(runs_dir, key)
        runs = tuple(StudyRun(key, s, run_dir(own, s.name)) for s in specs)
        out.append(CellRuns(cell, key, cell.label.replace("{ancestor}", name), group, runs, start))
    return out


def run_finished(run: StudyRun) -> bool:
    from .study_run import generations_done

    return generations_done(run.folder) >= run.spec.generations


def _needs(cell: CellSpec) -> str | None:
    return cell.extends or cell.from_cell


def write_study_file(runs_dir: str, design: StudyDesign) -> None:
    """``RUNS/study.json``: which study the folder holds (a folder of another study is refused)."""
    from . import __version__
    from .atomic import write_bytes_atomic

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


def dependents(design: StudyDesign, key: str) -> int:
    """How many cells wait, directly or through others, for cell ``key``: its runs go first."""
    direct = [c.key for c in design.cells if _needs(c) == key]
    return len(direct) + sum(dependents(design, d) for d in direct)


def _submit(client, run: StudyRun, threads: int, stop: str, token: str, priority: int = 0):
    from .study_run import extend_one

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

    from .paths import absolute, home_dir
    from .sweep import open_client

    started = time.perf_counter()
    say = on_event or (lambda line: None)
    check_design(design)
    out_dir = str(absolute(os.fsdecode(out_dir))) if out_dir is not None else str(design.path.parent)
    runs_dir = str(absolute(os.fsdecode(runs_dir))) if runs_dir is not None else str(default_runs_dir(design))
    sweeps_root = Path(reuse_dir) if reuse_dir is not None else home_dir() / "sweeps"
    sweeps = [sweeps_root / name for name in design.reuse]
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
                         and (_needs(c) is None or _needs(c) in sources)]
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
                    from .sweep_run import one_line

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
    from .study_files import write_study_outputs

    write_study_outputs(design, cells, rows, out_dir, runs_dir)
    return StudyResult(out_dir, runs_dir, tuple(rows), cells, (), time.perf_counter() - started)


def study_plan(design: StudyDesign, runs_dir=None, reuse_dir=None) -> list[str]:
    """One line per cell: its runs, how many are reused, done and to run, or what it waits for."""
    from .paths import absolute, home_dir

    check_design(design)
    runs_dir = str(absolute(os.fsdecode(runs_dir))) if runs_dir is not None else str(default_runs_dir(design))
    sweeps_root = Path(reuse_dir) if reuse_dir is not None else home_dir() / "sweeps"
    sweeps = [sweeps_root / name for name in design.reuse]
    sources: dict[str, CellRuns] = {}
    lines, total = [], [0, 0, 0]
    for cell in _in_dependency_order(design):
        need = _needs(cell)
        if need is not None and need not in sources:
            lines.append(f"cell {cell.key} ({cell.label}): waits for {need}")
            continue
        parts = expand(design, cell, runs_dir, sources, sweeps)
        for part in parts:
            runs = len(part.runs)
            reused = sum(r.reused for r in part.runs)
            done = sum(run_finished(r) for r in part.runs) - reused
            lines.append(f"cell {part.key} ({part.label}): {runs} runs, {reused} reused, {done} done, "
                         f"{runs - reused - done} to run")
            total = [total[0] + reused, total[1] + done, total[2] + runs - reused - done]
        if cell.from_cell is None and all(run_finished(r) for p in parts for r in p.runs):
            sources[cell.key] = parts[0]
    lines.append(f"in all: {total[0]} reused, {total[1]} done, {total[2]} to run (more wait for other cells)")
    return lines


def _in_dependency_order(design: StudyDesign) -> list[CellSpec]:
    order, seen = [], set()

    def visit(cell):
        if cell.key in seen:
            return
        if _needs(cell):
            visit(design.cell(_needs(cell)))
        seen.add(cell.key)
        order.append(cell)

    for cell in design.cells:
        visit(cell)
    return order


def census_cells(client, cells: tuple[CellRuns, ...], runs_dir: str, threads: int, say) -> list[dict]:
    """The census row of every run (from its cache, or measured on a worker), in cell and seed order."""
    from .study_run import cached_row, census_one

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


__all__ = ["ROW_KEYS", "CellRuns", "StudyResult", "StudyRun", "check_design", "choose_runs", "expand",
           "run_study", "study_plan"]
