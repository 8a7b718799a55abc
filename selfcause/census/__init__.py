"""The census: which strategy each evolved solution uses, by fixed rules, over many runs.

    >>> from selfcause.census import write_census
    >>> from selfcause.census.runs import census_rows
    >>> rows = census_rows(["var/sweeps/s1/runs/sigmoid-lam0.5-T10-s1"], ancestors=["ancestor.json"])
    >>> rows[0]["labels"]                                     # e.g. "needs-interference-left"

A run folder (``selfcause evolve`` or a sweep's ``runs/*``) is classified by
its best genome (``best.json``) in its own condition (ψ, λ and the evolution T
from the run's settings), with :func:`selfcause.analysis.strategies.strategy_measures`,
and labelled by these rules (README.md, "What evolution finds"):

* ``avoids-left`` / ``avoids-right``: |m| < 0.5 in at least 99 % of that
  side's samples (20 ≤ t ≤ 50, 12 clock lights, own condition);
* ``needs-interference-left`` / ``-right``: reaches at least 10 of the 12 clock
  lights intact and at most 6 with that side's interference removed (at the
  evolution T);
* ``needs-only-mean-left`` / ``-right``: needs-interference-SIDE holds, and with that side's
  ψ replaced by its own mean over the trial (a constant per light) the run still reaches at
  least 10 of 12 lights (at the evolution T);
* ``raised-input-biases``: β₀ and β₁ each at least 1.0 above the ancestor's
  (member 0 of the population the run started from);
* ``two-orbit-types``: at least 2 lights in each of two different orbit classes
  (Type 1, Type 2, circling backwards; "no orbit" is not a class).

A run's ancestor is found by content: the run's checkpoint records the
SHA-256 of its start population, matched against the ancestor files given.
"""

from __future__ import annotations

import os
import re
from pathlib import Path

import numpy as np

from selfcause.analysis.orbits import ORBIT_CLASSES
from selfcause.genomes.files import save_population
from selfcause.genomes.types import Genome, Population

__all__ = [
    "AVOID_SHARE",
    "BIAS_RISE",
    "CENSUS_COLUMNS",
    "MEAN_COLUMNS",
    "MEAN_ENOUGH",
    "NEEDS_INTACT",
    "NEEDS_LESIONED",
    "ORBIT_COLUMNS",
    "TWO_ORBIT_LIGHTS",
    "CensusError",
    "census_frame",
    "condition_name",
    "condition_order",
    "label_counts",
    "labels_for",
    "natural_key",
    "read_census",
    "write_census",
    "write_genomes",
]

AVOID_SHARE = 0.99
"""avoids-SIDE: |m| < 0.5 in at least this share of the side's samples."""
NEEDS_INTACT = 10
"""needs-interference-SIDE: at least this many of 12 lights reached intact ..."""
NEEDS_LESIONED = 6
"""... and at most this many with that side's interference removed."""
MEAN_ENOUGH = 10
"""needs-only-mean-SIDE: with that side's ψ replaced by its mean, at least this many of 12 lights."""
BIAS_RISE = 1.0
"""raised-input-biases: β₀ and β₁ each at least this far above the ancestor's."""
TWO_ORBIT_LIGHTS = 2
"""two-orbit-types: at least this many lights in each of two orbit classes."""

LABELS = (
    "avoids-left",
    "avoids-right",
    "needs-interference-left",
    "needs-interference-right",
    "needs-only-mean-left",
    "needs-only-mean-right",
    "raised-input-biases",
    "two-orbit-types",
)
"""Every label, in the order a row lists them."""

ORBIT_COLUMNS = ("orbit_none", "orbit_type1", "orbit_type2", "orbit_backwards")
"""Lights per orbit class 0, 1, 2, 3 (:data:`selfcause.analysis.paper.ORBIT_LABELS`)."""

MEAN_COLUMNS = (
    "reached_mean_left",
    "reached_mean_right",
    "bias_shift_0",
    "bias_shift_1",
    "expected_shift_0",
    "expected_shift_1",
    "crossings_left",
    "crossings_right",
    "ancestor_below_threshold_left",
    "ancestor_below_threshold_right",
    "ancestor_crossings_left",
    "ancestor_crossings_right",
)
"""The columns that test whether a run needs only its interference's mean, and the ancestors' orbit
profiles (after the older columns; see :data:`CENSUS_COLUMNS`)."""

CENSUS_COLUMNS = (
    "condition",
    "interference",
    "lam",
    "duration",
    "psi",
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
    *MEAN_COLUMNS,
)
"""The census table's columns, in order. ``run`` is the run folder's name (``SWEEP/RUN`` in a
sweep); ``ancestor_bias_0``/``_1`` are the ancestor's β₀, β₁ (empty for a run from random), so
the raised-input-biases rule can be checked from the table alone. ``psi`` is the expression of a
custom ψ(m) (empty for a built-in interference function).

Then what tests whether a run needs only the mean of its interference: ``reached_mean_SIDE``
(lights reached at the evolution T with that side's ψ replaced by its mean, the other side
intact); ``bias_shift_i`` = β_i − the ancestor's β_i; ``expected_shift_i`` = −λ·ω_I·⟨ψ⟩ of that
side (i = 0 left, 1 right; ⟨ψ⟩ over every sample of the evolution trial on the 12 clock lights,
intact): the shift of the input bias that would cancel the mean interference the input neuron
receives. ``crossings_SIDE``: crossings of |m| = 0.5 per time unit over 20 ≤ t ≤ 50 (mean over the
lights), in the run's own condition; ``ancestor_*``: the ancestor's orbit profile, its member 0's
share of samples with |m| < 0.5 and crossings per time unit on each side over 20 ≤ t ≤ 50 in the
ancestral condition (none, λ 0). The ``ancestor_*`` and ``bias_shift_*`` columns are empty for a run
from random. Tables written before these columns read with them empty (:func:`read_census`)."""


class CensusError(ValueError):
    """A run folder or ancestor file the census cannot use (one line, naming it)."""


def condition_name(interference: str, lam: float, psi: str = "") -> str:
    """The experiment a condition belongs to: ancestor (none, λ 0), control (none, λ > 0), ψ's kind,
    or ``custom: EXPR`` for a custom ψ (so runs of different expressions are counted apart)."""
    if interference == "none":
        return "ancestor" if float(lam) == 0.0 else "control"
    if psi:
        return f"custom: {psi}"
    return interference


def labels_for(measures, ancestor_bias: tuple[float, float] | None) -> list[str]:
    """The labels a genome with these :class:`~selfcause.analysis.paper.StrategyMeasures` earns (rules above).

    ancestor_bias None (a run from random) means raised-input-biases does not apply.
    """
    m = measures
    out = []
    for side in ("left", "right"):
        if getattr(m, f"below_threshold_{side}") >= AVOID_SHARE:
            out.append(f"avoids-{side}")
    needs = {side: m.reached >= NEEDS_INTACT and getattr(m, f"reached_without_{side}") <= NEEDS_LESIONED
             for side in ("left", "right")}
    out.extend(f"needs-interference-{side}" for side in ("left", "right") if needs[side])
    out.extend(f"needs-only-mean-{side}" for side in ("left", "right")
               if needs[side] and getattr(m, f"reached_mean_{side}") >= MEAN_ENOUGH)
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


# --- the table on disk ----------------------------------------------------------------------


def census_frame(rows: list[dict]):
    """The rows as the census table's DataFrame (columns in census order, labels '' where none):
    what :func:`write_census` writes and :func:`read_census` reads back."""
    import pandas as pd

    frame = pd.DataFrame(rows, columns=list(CENSUS_COLUMNS))
    frame["labels"] = frame["labels"].fillna("")
    return frame


def write_census(rows: list[dict], out: str | os.PathLike) -> None:
    """Write the rows as CSV (``.csv``) or Parquet (``.parquet``), atomically, columns in census order."""
    from selfcause.core.atomic import write_bytes_atomic

    out = os.fsdecode(out)
    frame = census_frame(rows)
    if out.endswith(".csv"):
        write_bytes_atomic(out, frame.to_csv(index=False, float_format=None).encode("utf-8"))
    elif out.endswith(".parquet"):
        import io

        buffer = io.BytesIO()
        frame.to_parquet(buffer, index=False)
        write_bytes_atomic(out, buffer.getvalue())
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
                na_values={"fitness": [""], "ancestor_bias_0": [""], "ancestor_bias_1": [""],
                           **{column: [""] for column in MEAN_COLUMNS}},
            )
        )
    except (OSError, ValueError) as exc:
        raise CensusError(f"{path}: cannot read the census table ({exc})") from None
    if "psi" not in frame.columns and "duration" in frame.columns:  # a table written before custom ψ
        frame.insert(list(frame.columns).index("duration") + 1, "psi", "")
    frame["psi"] = frame["psi"].fillna("").astype(str) if "psi" in frame.columns else ""
    for column in MEAN_COLUMNS:  # a table written before the mean-replay columns
        if column not in frame.columns:
            frame[column] = np.nan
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
                    "total": len(part),
                }
            )
    return out

def row_condition(row) -> dict:
    """{interference, lam, duration} (and psi for a custom ψ) of a census row (or a run's settings): how
    files record a condition."""
    out = {"interference": row["interference"], "lam": float(row["lam"]), "duration": float(row["duration"])}
    psi = row.get("psi") if hasattr(row, "get") else None
    if isinstance(psi, str) and psi:
        out["psi"] = psi
    return out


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
