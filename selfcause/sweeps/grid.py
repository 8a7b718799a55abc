"""A sweep's grid: interference kinds × λ values × seeds, checked, and the runs it holds.

    >>> from selfcause.sweeps.grid import Grid, check_grid
    >>> grid = check_grid(Grid(kinds=("sigmoid", "squared"), lams=(0.5,), duration="paper",
    ...                        generations=4000, seeds=tuple(range(1, 21))))
    >>> [run.name for run in grid.runs()][:2]

:func:`check_grid` checks the lists (kinds, λ values, seeds) and then every run of the grid as
``selfcause evolve`` checks it (:meth:`selfcause.evolution.runspec.RunSpec.checked`); a bad value raises
:class:`SweepError` naming the flag that sets it. The names are importable from
:mod:`selfcause.sweeps.runner` too.
"""

from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path

from selfcause.core.params import INTERFERENCE_KINDS
from selfcause.core.paths import absolute
from selfcause.evolution.runspec import MUTATION, RunSpecError, check_mutation
from selfcause.sweeps.run import SweepRun

__all__ = ["CUSTOM_KIND", "PAPER_DURATION", "Grid", "SweepError", "check_grid", "file_sha256",
           "parse_list", "parse_seeds"]

CUSTOM_KIND = "custom"
"""A user's ψ(m), given by --psi (not a built-in kind, so it has no paper duration)."""
PAPER_DURATION = {"none": 10.0, "sigmoid": 10.0, "squared": 20.0, "sinusoidal": 20.0}
"""``--duration paper``: the paper's trial duration for each interference kind."""


class SweepError(ValueError):
    """A sweep that cannot start as asked (bad grid, folder or scheduler); nothing was written."""


# --- the grid ---------------------------------------------------------------------------


@dataclass(frozen=True)
class Grid:
    """interference kinds × λ values × seeds, with one duration rule, generation count and start."""

    kinds: tuple[str, ...]
    lams: tuple[float, ...]
    duration: float | str
    """A trial duration T for every run, or "paper" (:data:`PAPER_DURATION`)."""
    generations: int
    seeds: tuple[int, ...]
    mutation: float | None = None
    """None: the GA's default (:data:`selfcause.evolution.ga.MUTATION`)."""
    start: str | os.PathLike | None = None
    """A start population file, or None for random starts."""
    psi: str = ""
    """The expression of ψ(m) for the kind ``custom`` (selfcause.model.psi); empty without it."""
    optimizer: str = "microbial"
    """Every run's optimizer: 'microbial' or 'cmaes' (whose run names end in ``-cmaes``)."""

    def duration_of(self, kind: str) -> float:
        return PAPER_DURATION[kind] if self.duration == "paper" else float(self.duration)

    def to_json(self) -> dict:
        """The ``grid`` of sweep.json (call on a :func:`check_grid` result)."""
        start = None if self.start is None else os.fsdecode(self.start)
        grid = {"kinds": list(self.kinds), "lams": list(self.lams), "duration": self.duration,
                "generations": self.generations, "seeds": list(self.seeds), "mutation": self.mutation,
                "from": start, "from_sha256": None if start is None else file_sha256(start)}
        if self.psi:  # only with a custom ψ, so the sweep.json of built-in grids is unchanged
            grid["psi"] = self.psi
        if self.optimizer != "microbial":  # only for CMA-ES, so the sweep.json of GA grids is unchanged
            grid["optimizer"] = self.optimizer
        return grid

    def runs(self) -> list[SweepRun]:
        """One SweepRun per grid point, seed-major (every condition's first seed comes first)."""
        start = None if self.start is None else os.fsdecode(self.start)
        digest = None if start is None else file_sha256(start)
        return [SweepRun(kind, lam, self.duration_of(kind), self.generations, seed, mutation=self.mutation,
                         start=start, psi=self.psi if kind == CUSTOM_KIND else "", start_sha256=digest,
                         optimizer=self.optimizer)
                for seed in self.seeds for kind in self.kinds for lam in self.lams]


def file_sha256(path: str | os.PathLike) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def parse_seeds(text: str) -> tuple[int, ...]:
    """``A..B`` (inclusive) or ``A,B,C`` as a tuple of non-negative seeds."""
    text = text.strip()
    try:
        if ".." in text:
            first, last = (int(part) for part in text.split(".."))
            seeds = tuple(range(first, last + 1))
        else:
            seeds = tuple(int(part) for part in text.split(",") if part.strip())
    except ValueError:
        raise SweepError(f"--seeds: expected A..B or A,B,C (integers), got {text!r}") from None
    return seeds


def parse_list(text: str) -> tuple[str, ...]:
    return tuple(part.strip() for part in text.split(",") if part.strip())


_FLAG_OF = {"interference": "--interference", "condition": "--duration", "generations": "--generations",
            "seed": "--seeds", "mutation": "--mutation", "start": "--from", "population_size": "--from",
            "optimizer": "--optimizer"}
"""The flag that sets a RunSpecError's field (kinds and λ are checked as lists first, so a
Condition's own message can only be about the duration)."""


def _flag_error(exc: RunSpecError) -> SweepError:
    return SweepError(f"{_FLAG_OF.get(exc.field, exc.field)}: {' '.join(exc.detail.split())}")


def check_grid(grid: Grid) -> Grid:
    """The grid with its values checked and put in a canonical order; SweepError names a bad one.

    The lists (kinds, λ values, seeds) are checked here; every run of the grid is then checked as
    ``selfcause evolve`` checks it (:meth:`selfcause.evolution.runspec.RunSpec.checked`), the start file
    read once.
    """
    kinds = tuple(dict.fromkeys(grid.kinds))
    if not kinds:
        raise SweepError("--interference: give at least one kind")
    for kind in kinds:
        if kind not in (*INTERFERENCE_KINDS, CUSTOM_KIND):
            raise SweepError(f"--interference: unknown kind {kind!r}; "
                             f"choose from {', '.join(INTERFERENCE_KINDS)} or custom (with --psi)")
    kinds = tuple(k for k in (*INTERFERENCE_KINDS, CUSTOM_KIND) if k in kinds)
    psi = _check_psi(grid, kinds)
    lams = []
    for lam in grid.lams:
        value = float(lam)
        if not math.isfinite(value) or not 0.0 <= value <= 1.0:
            raise SweepError(f"--lam: lambda must be in [0, 1], got {lam}")
        lams.append(value)
    if not lams:
        raise SweepError("--lam: give at least one value")
    seeds = sorted(set(grid.seeds))
    if not seeds:
        raise SweepError("--seeds: the seed list is empty")
    if any(isinstance(s, bool) or int(s) != s or s < 0 for s in seeds):
        raise SweepError(f"--seeds: seeds must be non-negative integers, got {seeds}")
    if grid.duration != "paper":
        try:
            float(grid.duration)
        except (TypeError, ValueError):
            raise SweepError(f"--duration: expected a number or 'paper', got {grid.duration!r}") from None
    try:
        mutation = check_mutation(MUTATION if grid.mutation is None else grid.mutation)
    except RunSpecError as exc:
        raise _flag_error(exc) from None
    start = None if grid.start is None else str(absolute(os.fsdecode(grid.start)))
    if start is not None and not Path(start).is_file():
        raise SweepError(f"--from: {start}: no such file")
    checked = Grid(kinds, tuple(sorted(set(lams))), grid.duration if grid.duration == "paper"
                   else float(grid.duration), grid.generations, tuple(int(s) for s in seeds), mutation,
                   start, psi, grid.optimizer)
    runs = checked.runs()
    population = None  # the start file's, read by the first run's check
    for run in runs:
        try:
            population = run.checked(population=population).population
        except RunSpecError as exc:
            raise _flag_error(exc) from None
    names = [run.name for run in runs]
    if len(set(names)) != len(names):
        raise SweepError("--lam: two values give the same run name (they agree to 6 significant digits)")
    return checked


def _check_psi(grid: Grid, kinds: tuple[str, ...]) -> str:
    """--psi goes with the kind custom and only with it; the expression is checked as evolve checks it."""
    from selfcause.model.psi import PsiError, check

    text = (grid.psi or "").strip()
    if CUSTOM_KIND not in kinds:
        if text:
            raise SweepError("--psi: give it with --interference custom")
        return ""
    if not text:
        raise SweepError("--interference custom: give the function with --psi EXPR")
    if grid.duration == "paper":
        raise SweepError("--duration paper: the paper has no duration for a custom psi; give a number")
    try:
        return check(text)
    except PsiError as exc:
        raise SweepError(str(exc)) from None

