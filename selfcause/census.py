"""The census: which strategy each evolved solution uses, by fixed rules, over many runs.

    >>> from selfcause.census import census_rows, write_census
    >>> rows = census_rows(["var/sweeps/s1/runs/sigmoid-lam0.5-T10-s1"], ancestors=["ancestor.json"])
    >>> rows[0]["labels"]                                     # e.g. "needs-interference-left"

A run folder (``selfcause evolve`` or a sweep's ``runs/*``) is classified by
its best genome (``best.json``) in its own condition (ψ, λ and the evolution T
from the run's settings), with :func:`selfcause.strategies.strategy_measures`,
and labelled by these rules (README.md, "What evolution finds"):

* ``avoids-left`` / ``avoids-right``: |m| < 0.5 in at least 99 % of that
  side's samples (20 ≤ t ≤ 50, 12 clock lights, own condition);
* ``needs-interference-left`` / ``-right``: reaches at least 10 of the 12 clock
  lights intact and at most 6 with that side's interference removed (at the
  evolution T);
* ``raised-input-biases``: β₀ and β₁ each at least 1.0 above the ancestor's
  (member 0 of the population the run started from);
* ``two-orbit-types``: at least 2 lights in each of two different orbit classes
  (Type 1, Type 2, circling backwards; "no orbit" is not a class).

A run's ancestor is found by content: the run's checkpoint records the
SHA-256 of its start population, matched against the ancestor files given.
"""

from __future__ import annotations

import json
import os
import re
from collections.abc import Iterable
from pathlib import Path

from .genome import Genome, Population, load_genome, load_population, save_population
from .strategies import ORBIT_CLASSES, strategy_measures

__all__ = [
    "AVOID_SHARE",
    "BIAS_RISE",
    "CENSUS_COLUMNS",
    "CensusError",
    "NEEDS_INTACT",
    "NEEDS_LESIONED",
    "ORBIT_COLUMNS",
    "TWO_ORBIT_LIGHTS",
    "census_rows",
    "condition_name",
    "find_runs",
    "labels_for",
    "read_census",
    "write_census",
    "label_counts",
    "condition_order",
    "natural_key",
    "write_genomes",
]

AVOID_SHARE = 0.99
"""avoids-SIDE: |m| < 0.5 in at least this share of the side's samples."""
NEEDS_INTACT = 10
"""needs-interference-SIDE: at least this many of 12 lights reached intact ..."""
NEEDS_LESIONED = 6
"""... and at most this many with that side's interference removed."""
BIAS_RISE = 1.0
"""raised-input-biases: β₀ and β₁ each at least this far above the ancestor's."""
TWO_ORBIT_LIGHTS = 2
"""two-orbit-types: at least this many lights in each of two orbit classes."""

LABELS = (
    "avoids-left",
    "avoids-right",
    "needs-interference-left",
    "needs-interference-right",
    "raised-input-biases",
    "two-orbit-types",
)
"""Every label, in the order a row lists them."""

ORBIT_COLUMNS = ("orbit_none", "orbit_type1", "orbit_type2", "orbit_backwards")
"""Lights per orbit class 0, 1, 2, 3 (:data:`selfcause.analysis.ORBIT_LABELS`)."""

CENSUS_COLUMNS = (
    "condition",
    "interference",
    "lam",
    "duration",
    "generations",
    "mutation",
    "seed",
    "ancestor",
    "genome_file",
    "genome_index",
    "fitness",
    "reached",
    "reached_without_left",
    "reached_without_right",
    "below_threshold_left",
    "below_threshold_right",
    "psi_left",
    "psi_right",
    "bias_0",
    "bias_1",
    "labels",
    *ORBIT_COLUMNS,
    "run",
    "ancestor_bias_0",
    "ancestor_bias_1",
)
"""The census table's columns, in order. ``run`` is the run folder's name (``SWEEP/RUN`` in a
sweep); ``ancestor_bias_0``/``_1`` are the ancestor's β₀, β₁ (empty for a run from random), so
the raised-input-biases rule can be checked from the table alone."""


class CensusError(ValueError):
    """A run folder or ancestor file the census cannot use (one line, naming it)."""


def condition_name(interference: str, lam: float) -> str:
    """The experiment a condition belongs to: ancestor (none, λ 0), control (none, λ > 0), or ψ's kind."""
    if interference == "none":
        return "ancestor" if float(lam) == 0.0 else "control"
    return interference


def labels_for(measures, ancestor_bias: tuple[float, float] | None) -> list[str]:
    """The labels a genome with these :class:`~selfcause.analysis.StrategyMeasures` earns (rules above).

    ancestor_bias None (a run from random) means raised-input-biases does not apply.
    """
    m = measures
    out = []
    for side in ("left", "right"):
        if getattr(m, f"below_threshold_{side}") >= AVOID_SHARE:
            out.append(f"avoids-{side}")
    for side in ("left", "right"):
        if m.reached >= NEEDS_INTACT and getattr(m, f"reached_without_{side}") <= NEEDS_LESIONED:
            out.append(f"needs-interference-{side}")
    if (
        ancestor_bias is not None
        and m.bias_0 >= ancestor_bias[0] + BIAS_RISE
        and m.bias_1 >= ancestor_bias[1] + BIAS_RISE
    ):
        out.append("raised-input-biases")
    classes = [m.orbits[code] for code in ORBIT_CLASSES]
    if sum(count >= TWO_ORBIT_LIGHTS for count in classes) >= 2:
        out.append("two-orbit-types")
    return out


# --- run folders ------------------------------------------------------------------------------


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
        with open(run / "checkpoint.json", "rb") as fh:
            record = json.loads(fh.read())["config"]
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
    """Ancestor populations, looked up by the digest of their arrays (what a run's checkpoint records)."""

    def __init__(self, paths: Iterable[str | os.PathLike]):
        from .evolve import population_digest

        self.by_digest: dict[str, tuple[str, tuple[float, float]]] = {}
        self.by_file: dict[str, tuple[str, tuple[float, float]]] = {}
        for path in paths:
            try:
                population = load_population(path)
            except (OSError, ValueError) as exc:
                raise CensusError(f"--ancestor: {exc}") from None
            name = str(population.meta.get("name") or Path(path).stem)
            entry = (name, (float(population[0].bias[0]), float(population[0].bias[1])))
            self.by_digest[population_digest(*population.arrays())] = entry
            self.by_file.setdefault(os.path.basename(os.fsdecode(path)), entry)

    def lookup(self, run: Path, settings: dict) -> tuple[str, tuple[float, float] | None]:
        if settings.get("from") in (None, "random"):
            return "random", None
        digest = settings.get("from_sha256")
        if digest in self.by_digest:
            return self.by_digest[digest]
        if digest is None and settings.get("from") in self.by_file:
            return self.by_file[settings["from"]]
        raise CensusError(
            f"{run}: started from {settings.get('from')}, which matches no --ancestor "
            f"file (give the population it started from)"
        )


def census_rows(
    runs: Iterable[str | os.PathLike], ancestors: Iterable[str | os.PathLike], *, genome_file=None
) -> tuple[list[dict], list[Genome]]:
    """(one census row per run folder, the runs' best genomes in the same order).

    ``genome_file(i, run)`` gives each row's (genome_file, genome_index);
    by default the run's best.json, member 0.
    """
    from .sim import Condition

    lookup = _Ancestors(ancestors)
    found = []  # every run's genome, settings and ancestor, checked before any simulation
    for run in map(Path, runs):
        try:
            best = load_genome(run / "best.json")
        except (OSError, ValueError) as exc:
            raise CensusError(f"{run}: {exc}") from None
        s = _run_settings(run, best)
        found.append((run, best, s, *lookup.lookup(run, s)))
    rows, genomes = [], []
    for i, (run, best, s, ancestor, ancestor_bias) in enumerate(found):
        condition = Condition(s["interference"], float(s["lam"]), float(s["duration"]))
        m = strategy_measures(best, condition)
        where = genome_file(i, run) if genome_file else (str(run / "best.json"), 0)
        row = {
            "condition": condition_name(s["interference"], s["lam"]),
            **row_condition(s),
            "generations": int(s["generations"]),
            "mutation": float(s["mutation"]),
            "seed": int(s["seed"]),
            "ancestor": ancestor,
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
            "run": run_label(run),
            "ancestor_bias_0": None if ancestor_bias is None else ancestor_bias[0],
            "ancestor_bias_1": None if ancestor_bias is None else ancestor_bias[1],
        }
        rows.append(row)
        genomes.append(best)
    return rows, genomes


# --- the table on disk ----------------------------------------------------------------------


def write_census(rows: list[dict], out: str | os.PathLike) -> None:
    """Write the rows as CSV (``.csv``) or Parquet (``.parquet``), atomically, columns in census order."""
    import pandas as pd

    from .genome import _write_atomic

    out = os.fsdecode(out)
    frame = pd.DataFrame(rows, columns=list(CENSUS_COLUMNS))
    frame["labels"] = frame["labels"].fillna("")
    if out.endswith(".csv"):
        _write_atomic(out, frame.to_csv(index=False, float_format=None).encode("utf-8"))
    elif out.endswith(".parquet"):
        import io

        buffer = io.BytesIO()
        frame.to_parquet(buffer, index=False)
        _write_atomic(out, buffer.getvalue())
    else:
        raise CensusError(f"{out}: the output must end in .csv or .parquet")


def read_census(path: str | os.PathLike):
    """A census table (CSV or Parquet) as a pandas DataFrame, labels as strings ('' where none)."""
    import pandas as pd

    path = os.fsdecode(path)
    try:
        frame = (
            pd.read_parquet(path)
            if path.endswith(".parquet")
            else pd.read_csv(
                path,
                dtype={"labels": str},
                keep_default_na=False,
                na_values={"fitness": [""], "ancestor_bias_0": [""], "ancestor_bias_1": [""]},
            )
        )
    except (OSError, ValueError) as exc:
        raise CensusError(f"{path}: cannot read the census table ({exc})") from None
    missing = [c for c in CENSUS_COLUMNS if c not in frame.columns]
    if missing:
        raise CensusError(f"{path}: not a census table (no column {missing[0]!r})")
    frame["labels"] = frame["labels"].fillna("").astype(str)
    return frame


def write_genomes(genomes: list[Genome], rows: list[dict], path: str | os.PathLike) -> None:
    """The rows' best genomes as one population file (member i = row i), named by their runs."""
    named = [
        Genome.from_arrays(
            g.tau,
            g.bias,
            g.weights,
            name=row["run"],
            meta={
                "provenance": {
                    "run": row["run"],
                    "condition": row_condition(row),
                    "seed": row["seed"],
                    "mutation": row["mutation"],
                    "ancestor": row["ancestor"],
                },
                "fitness_lights": "clock",
                "fitness": row["fitness"],
            },
        )
        for g, row in zip(genomes, rows, strict=True)
    ]
    save_population(
        path,
        Population(
            named, {"name": Path(path).stem, "note": "best genome of each census run, in table order"}
        ),
    )


def label_counts(frame) -> list[dict]:
    """One dict per (condition, label): ``count`` of the condition's ``total`` rows that earned it.

    Every label appears for every condition present (count 0 where none earned it), conditions in
    the paper's order.
    """
    out = []
    for condition, part in by_condition(frame):
        earned = part["labels"].map(lambda text: set(filter(None, str(text).split(";"))))
        for label in LABELS:
            out.append(
                {
                    "condition": condition,
                    "label": label,
                    "count": int(sum(label in e for e in earned)),
                    "total": int(len(part)),
                }
            )
    return out

def row_condition(row) -> dict:
    """{interference, lam, duration} of a census row (or a run's settings): how files record a condition."""
    return {"interference": row["interference"], "lam": float(row["lam"]), "duration": float(row["duration"])}


def by_condition(frame):
    """(condition, its rows) for every condition in the table, in the paper's order."""
    for condition in sorted(set(frame["condition"]), key=condition_order):
        yield condition, frame[frame["condition"] == condition]


def condition_order(name: str) -> tuple:
    """Sort key: the paper's order (ancestor, control, sigmoid, squared, sinusoidal), then by name."""
    order = ("ancestor", "control", "sigmoid", "squared", "sinusoidal")
    return (order.index(name), name) if name in order else (len(order), name)


def natural_key(text: str) -> tuple:
    """'s2' before 's10': digit runs compare as numbers."""
    return tuple((0, int(part)) if part.isdigit() else (1, part) for part in re.split(r"(\d+)", text) if part)
