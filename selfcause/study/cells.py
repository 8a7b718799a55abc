"""A study's cells as runs: each cell's run settings, checked, reused, extended or chosen, and its folders.

A cell of fixed runs is one :class:`CellRuns` as soon as the study starts; a cell that extends
another's runs, or starts from runs chosen among another's, is expanded once the runs it needs have
finished (:func:`expand`).
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from selfcause.study.design import CellSpec, StudyDesign
from selfcause.study.reuse import reused_folder
from selfcause.study.toml_values import StudyError
from selfcause.sweeps.run import SweepRun, run_dir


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


def default_runs_dir(design: StudyDesign) -> Path:
    from selfcause.core.paths import home_dir

    return home_dir() / "studies" / design.name


def study_folders(design: StudyDesign, runs_dir=None, reuse_dir=None) -> tuple[str, list[Path]]:
    """Where the study's runs go (default ``$SELFCAUSE_HOME/studies/NAME``) and the folders of its
    ``reuse`` sweeps (under ``reuse_dir``, default ``$SELFCAUSE_HOME/sweeps``)."""
    from selfcause.core.paths import absolute, home_dir

    runs_dir = str(absolute(os.fsdecode(runs_dir))) if runs_dir is not None else str(default_runs_dir(design))
    sweeps_root = Path(reuse_dir) if reuse_dir is not None else home_dir() / "sweeps"
    return runs_dir, [sweeps_root / name for name in design.reuse]


def cell_dir(runs_dir: str | os.PathLike, key: str) -> str:
    return str(Path(runs_dir) / "cells" / key)


def _spec(cell: CellSpec, seed: int, start: str | None) -> SweepRun:
    from selfcause.sweeps.grid import file_sha256

    extra = {"optimizer": cell.optimizer} if cell.optimizer != "microbial" else {}
    return SweepRun(cell.interference, cell.lam, cell.duration_of(), cell.generations, seed,
                    mutation=cell.mutation, start=start, psi=cell.psi,
                    start_sha256=None if start is None else file_sha256(start), **extra)


def _check_specs(cell: CellSpec, specs: list[SweepRun]) -> None:
    """Every run of a cell checked as ``selfcause evolve`` checks it, the start file read once."""
    from selfcause.evolution.runspec import RunSpecError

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
        reused = reused_folder(spec, sweeps)
        runs.append(StudyRun(cell.key, spec, reused or run_dir(own, spec.name), reused=reused is not None))
    return [CellRuns(cell, cell.key, cell.label, "", tuple(runs), cell.start)]


def _extended(spec: SweepRun, generations: int) -> SweepRun:
    from dataclasses import replace

    return replace(spec, generations=generations)


def choose_runs(cell: CellSpec, source: CellRuns) -> list[tuple[str, StudyRun, float]]:
    """(group, run, value) of the runs ``cell.choose`` picks among ``source``'s: the ``most`` with the
    highest value of its ``by`` field and the ``fewest`` with the lowest (ties: the lower seed first),
    each value measured on the run's best genome in the ancestral condition (none, λ 0)."""
    from selfcause.analysis.strategies import motor_profile
    from selfcause.genomes.files import load_genome

    rule = cell.choose
    values = [(getattr(motor_profile(load_genome(Path(r.folder) / "best.json")), rule.by), r.spec.seed, r)
              for r in source.runs]
    highest = sorted(values, key=lambda v: (-v[0], v[1]))[:rule.most]
    taken = {id(v[2]) for v in highest}
    lowest = [v for v in sorted(values, key=lambda v: (v[0], v[1])) if id(v[2]) not in taken][:rule.fewest]
    return [("most", r, value) for value, _, r in highest] + [("fewest", r, value) for value, _, r in lowest]


def _chosen_cells(cell: CellSpec, source: CellRuns, runs_dir: str) -> list[CellRuns]:
    from selfcause.genomes.files import load_population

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
    from selfcause.study.tasks import generations_done

    return generations_done(run.folder) >= run.spec.generations


def needs(cell: CellSpec) -> str | None:
    """The key of the cell whose runs this one extends or chooses among (None: it needs none)."""
    return cell.extends or cell.from_cell


def dependents(design: StudyDesign, key: str) -> int:
    """How many cells wait, directly or through others, for cell ``key``: its runs go first."""
    direct = [c.key for c in design.cells if needs(c) == key]
    return len(direct) + sum(dependents(design, d) for d in direct)
