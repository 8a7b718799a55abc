"""Run folders into census rows: find the finished runs, read each one's settings and ancestor, and
measure its best genome in its own condition (the labels' rules and the table are census.py's)."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Iterable
from pathlib import Path

from selfcause.analysis.strategies import motor_profile, strategy_measures
from selfcause.census import (
    ORBIT_COLUMNS,
    CensusError,
    condition_name,
    labels_for,
    natural_key,
    row_condition,
)
from selfcause.core.params import DEFAULT_PARAMS
from selfcause.genomes.files import load_genome, load_population
from selfcause.genomes.types import Genome
from selfcause.model.sim import Condition


def find_runs(paths: Iterable[str | os.PathLike]) -> tuple[list[Path], list[Path]]:
    """(finished run folders, unfinished ones) named by ``paths``.

    A path is a run folder (it holds a checkpoint or best.json) or a sweep
    folder (``runs/`` or ``sweep.json``; its ``runs/*`` are taken, sorted by name). A path that is neither
    is a :class:`CensusError`; so is a run folder named directly that has no
    best.json yet.
    """
    finished, unfinished = [], []
    for raw in paths:
        path = Path(raw)
        if _is_run(path):
            if not (path / "best.json").is_file():
                raise CensusError(f"{path}: the run has not finished (no best.json)")
            finished.append(path)
        elif (path / "runs").is_dir() or (path / "sweep.json").is_file():  # a sweep (maybe not started)
            folders = (p for p in (path / "runs").iterdir() if p.is_dir()) if (path / "runs").is_dir() else ()
            for run in sorted(folders, key=lambda p: natural_key(p.name)):
                (finished if (run / "best.json").is_file() else unfinished).append(run)
        elif path.exists():
            raise CensusError(
                f"{path}: neither a run folder (best.json, checkpoint.json) nor a sweep folder (runs/)"
            )
        else:
            raise CensusError(f"{path}: no such folder")
    return finished, unfinished


def run_label(run: Path) -> str:
    """A run's name in the table: ``SWEEP/RUN`` for a sweep's ``runs/RUN``, else the folder's name."""
    if run.parent.name == "runs" and run.parent.parent.name:
        return f"{run.parent.parent.name}/{run.name}"
    return run.name


def _is_run(path: Path) -> bool:
    return (path / "best.json").is_file() or (path / "checkpoint.json").is_file()


def _run_settings(run: Path, best: Genome) -> dict:
    """The run's settings: the checkpoint's record (with the start's digest), else best.json's provenance."""
    try:
        record = json.loads((run / "checkpoint.json").read_bytes())["config"]
        return dict(record)
    except (OSError, ValueError, KeyError, TypeError):
        pass
    prov = best.meta.get("provenance") or {}
    cond = prov.get("condition") or {}
    try:
        return {
            "interference": cond["interference"],
            "lam": cond["lam"],
            "duration": cond["duration"],
            "psi": cond.get("psi", ""),
            "generations": prov["generations"],
            "seed": prov["seed"],
            "mutation": prov["mutation"],
            "from": prov.get("from"),
            "from_sha256": None,
        }
    except KeyError as exc:
        raise CensusError(
            f"{run}: best.json does not record the run's {exc.args[0]}, and there is "
            f"no readable checkpoint.json"
        ) from None


class _Ancestors:
    """Ancestor populations, looked up by the digest of their arrays (what a run's checkpoint records).

    Each entry is (name, member 0's input biases β₀ β₁, member 0's orbit profile): what the rows of
    the ancestor's descendants record of it.
    """

    def __init__(self, paths: Iterable[str | os.PathLike]):
        from selfcause.evolution.evolve import population_digest

        self.by_digest: dict[str, tuple] = {}
        self.by_file: dict[str, tuple] = {}
        self.by_name: dict[str, tuple] = {}
        for path in paths:
            try:
                population = load_population(path)
            except (OSError, ValueError) as exc:
                raise CensusError(f"--ancestor: {exc}") from None
            name = str(population.meta.get("name") or Path(path).stem)
            first = population[0]
            entry = (name, (float(first.bias[0]), float(first.bias[1])), motor_profile(first))
            self.by_digest[population_digest(*population.arrays())] = entry
            self.by_file.setdefault(Path(os.fsdecode(path)).name, entry)
            self.by_name.setdefault(name, entry)

    def lookup(self, run: Path, settings: dict) -> tuple:
        if settings.get("from") in (None, "random"):
            return "random", None, None
        digest = settings.get("from_sha256")
        if digest in self.by_digest:
            return self.by_digest[digest]
        if digest is None and settings.get("from") in self.by_file:
            return self.by_file[settings["from"]]
        raise CensusError(
            f"{run}: started from {settings.get('from')}, which matches no --ancestor "
            f"file (give the population it started from)"
        )


def mean_columns(m, condition: Condition, ancestor_bias, profile) -> dict:
    """The census's :data:`~selfcause.census.MEAN_COLUMNS` of a row, from its measures, condition and
    ancestor (None for a run from random)."""
    gain = condition.lam * DEFAULT_PARAMS.input_weight
    out = {"reached_mean_left": m.reached_mean_left, "reached_mean_right": m.reached_mean_right,
           "bias_shift_0": None if ancestor_bias is None else m.bias_0 - ancestor_bias[0],
           "bias_shift_1": None if ancestor_bias is None else m.bias_1 - ancestor_bias[1],
           "expected_shift_0": -gain * m.trial_psi_left, "expected_shift_1": -gain * m.trial_psi_right,
           "crossings_left": m.crossings_left, "crossings_right": m.crossings_right}
    for name in ("below_threshold_left", "below_threshold_right", "crossings_left", "crossings_right"):
        out[f"ancestor_{name}"] = None if profile is None else getattr(profile, name)
    return out


def census_rows(
    runs: Iterable[str | os.PathLike], ancestors: Iterable[str | os.PathLike], *, genome_file=None,
    damaged: list[str] | None = None,
) -> tuple[list[dict], list[Genome]]:
    """(one census row per run folder, the runs' best genomes in the same order).

    ``genome_file(i, run)`` gives row i's (genome_file, genome_index); by default the run's
    best.json, member 0. A damaged run (its best.json unreadable, its settings missing or out of
    range, its measures failing) is a :class:`CensusError` naming it; with a ``damaged`` list, its
    one-line message is appended there instead and the run left out. A run whose ancestor is not
    among ``ancestors`` is always a CensusError (the command, not the run, is wrong).
    """
    lookup = _Ancestors(ancestors)
    found = []  # every run's genome, condition, settings and ancestor, checked before any simulation
    for run in map(Path, runs):
        try:
            best, settings, condition = _read_run(run)
        except CensusError as exc:
            if damaged is None:
                raise
            damaged.append(str(exc))
            continue
        found.append((run, best, settings, condition, *lookup.lookup(run, settings)))
    rows, genomes = [], []
    for run, best, s, condition, ancestor, ancestor_bias, profile in found:
        where = genome_file(len(rows), run) if genome_file else (str(run / "best.json"), 0)
        try:
            row = measured_row(best, s, run_label(run), (ancestor, ancestor_bias, profile), where, condition)
        except (ValueError, ArithmeticError) as exc:
            if damaged is None:
                raise CensusError(f"{run}: cannot be measured ({exc})") from None
            damaged.append(f"{run}: cannot be measured ({exc})")
            continue
        rows.append(row)
        genomes.append(best)
    return rows, genomes


def measured_row(best: Genome, s: dict, run: str, ancestor: tuple, where: tuple[str, int],
                 condition: Condition | None = None) -> dict:
    """One census row: ``best`` measured in the condition of the run's settings ``s`` (interference, lam,
    duration, psi, generations, mutation, seed), named ``run``; ``ancestor`` is (name, β₀ β₁ of its
    member 0 or None, its orbit profile or None), ``where`` the row's (genome_file, genome_index);
    ``condition`` the settings' condition when the caller has checked it already."""
    name, ancestor_bias, profile = ancestor
    if condition is None:
        condition = Condition(s["interference"], float(s["lam"]), float(s["duration"]),
                              psi=s.get("psi") or "")
    m = strategy_measures(best, condition)
    return {
        "condition": condition_name(s["interference"], s["lam"], condition.psi),
        **row_condition(s),
        "psi": condition.psi,
        "generations": int(s["generations"]),
        "mutation": float(s["mutation"]),
        "seed": int(s["seed"]),
        "ancestor": name,
        "genome_file": where[0],
        "genome_index": int(where[1]),
        "fitness": m.fitness,
        "reached": m.reached,
        "reached_without_left": m.reached_without_left,
        "reached_without_right": m.reached_without_right,
        "below_threshold_left": m.below_threshold_left,
        "below_threshold_right": m.below_threshold_right,
        "psi_left": m.psi_left,
        "psi_right": m.psi_right,
        "bias_0": m.bias_0,
        "bias_1": m.bias_1,
        "labels": ";".join(labels_for(m, ancestor_bias)),
        **dict(zip(ORBIT_COLUMNS, m.orbits, strict=True)),
        "run": run,
        "ancestor_bias_0": None if ancestor_bias is None else ancestor_bias[0],
        "ancestor_bias_1": None if ancestor_bias is None else ancestor_bias[1],
        **mean_columns(m, condition, ancestor_bias, profile),
    }


def _read_run(run: Path) -> tuple[Genome, dict, Condition]:
    """A run folder's best genome, its settings (numbers checked) and its condition, or a CensusError
    naming what is damaged."""
    try:
        best = load_genome(run / "best.json")
    except (OSError, ValueError) as exc:
        raise CensusError(f"{run}: {exc}") from None
    s = _run_settings(run, best)
    try:
        checked = {
            **s,
            "interference": str(s["interference"]),
            "lam": _finite(s["lam"], "lam"),
            "duration": _finite(s["duration"], "duration"),
            "psi": s.get("psi") or "",
            "generations": _whole(s["generations"], "generations"),
            "seed": _whole(s["seed"], "seed"),
            "mutation": _finite(s["mutation"], "mutation"),
        }
        condition = Condition(checked["interference"], checked["lam"], checked["duration"],
                              psi=checked["psi"])
    except KeyError as exc:
        raise CensusError(f"{run}: its settings do not record the run's {exc.args[0]}") from None
    except (TypeError, ValueError) as exc:
        raise CensusError(f"{run}: its settings are damaged: {exc}") from None
    return best, checked, condition


def _finite(value, name: str) -> float:
    number = float(value) if isinstance(value, (int, float)) and not isinstance(value, bool) else math.nan
    if not math.isfinite(number):
        raise ValueError(f"{name} is {value!r}, not a finite number")
    return number


def _whole(value, name: str) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not float(value).is_integer():
        raise ValueError(f"{name} is {value!r}, not a whole number")
    return int(value)
