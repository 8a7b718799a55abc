"""What a census row may say before anything opens it: its genome lies beside its table, and its
numbers are numbers.

A census table is a file anyone can write or hand over (``$SELFCAUSE_HOME/sweeps/NAME/census.csv``
shows on the Strategies page and its rows open on every page), so its ``genome_file`` is never
trusted to name a file elsewhere on disk: :func:`genome_beside` accepts only a relative path to a
regular file inside the table's folder (no absolute path, no ``..``, no symlink leading out).
:func:`checked_row` turns a row's seed, index, mutation and condition into checked values, or a
one-line :class:`~selfcause.census.CensusError` naming the row.
"""

from __future__ import annotations

import math
import os
from pathlib import Path, PurePosixPath, PureWindowsPath
from typing import Any

from selfcause.census import CensusError
from selfcause.core.checked import finite_or_none

__all__ = ["checked_row", "genome_beside", "shown_rows"]

_SHOWN = 60
"""At most this many characters of a bad value go into a message."""


def _shown(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= _SHOWN else text[: _SHOWN - 3] + "..."


def genome_beside(census_dir: str | os.PathLike, genome_file: Any, where: str) -> Path:
    """The file a row's ``genome_file`` names inside ``census_dir`` (resolved), else a CensusError.

    ``where`` names the row in the message (``census x, row 3``). Accepted: a relative path whose
    every part is a name (``genomes.json``, ``runs/s1/best.json``), to a regular file that is inside
    the folder once every symlink is followed.
    """
    if not isinstance(genome_file, str) or not genome_file.strip():
        raise CensusError(f"{where}: genome_file is empty ({_shown(genome_file)}); it names the row's "
                          f"genome file beside the table")
    refused = f"{where}: genome_file {_shown(genome_file)}"
    beside = "a census opens genomes only beside its table (a path relative to its folder)"
    if PurePosixPath(genome_file).is_absolute() or PureWindowsPath(genome_file).anchor:
        raise CensusError(f"{refused} is an absolute path; {beside}")
    if ".." in PurePosixPath(genome_file).parts or ".." in PureWindowsPath(genome_file).parts:
        raise CensusError(f"{refused} leads out of the table's folder (..); {beside}")
    try:
        folder = Path(census_dir).resolve(strict=True)
        target = (folder / genome_file).resolve(strict=True)
    except (OSError, RuntimeError, ValueError):  # missing, a symlink loop, a NUL byte
        raise CensusError(f"{refused}: no such file beside the table") from None
    if not target.is_relative_to(folder):
        raise CensusError(f"{refused} is a link leading out of the table's folder; {beside}")
    if not target.is_file():
        raise CensusError(f"{refused} is not a regular file")
    return target


def _whole(value: Any, column: str, where: str, minimum: int | None = None) -> int:
    """A whole number from a table cell (an int, an integral float, or its text)."""
    number = value
    if isinstance(value, str):
        try:
            number = float(value.strip()) if value.strip() else math.nan
        except ValueError:
            number = math.nan
    try:
        whole = int(number)
        exact = not isinstance(number, bool) and whole == number
    except (TypeError, ValueError, OverflowError):
        exact = False
    if not exact:
        raise CensusError(f"{where}: {column} {_shown(value)} is not a whole number")
    if minimum is not None and whole < minimum:
        raise CensusError(f"{where}: {column} {whole} is below {minimum}")
    return whole


def _finite(value: Any, column: str, where: str) -> float:
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError):
        number = math.nan
    if isinstance(value, bool) or not math.isfinite(number):
        raise CensusError(f"{where}: {column} {_shown(value)} is not a finite number")
    return number


def checked_row(row, where: str) -> dict:
    """A census row's values that name and open its solution, checked: ``seed``, ``genome_index``,
    ``generations`` (whole numbers), ``mutation`` (finite), ``condition`` (a valid condition's
    record: interference, lam, duration and a custom ψ's expression), ``fitness`` (finite or None).
    A bad one is a one-line CensusError naming ``where`` and the column.
    """
    from selfcause.model.conditions import Condition  # numba loads on first use only

    psi = row.get("psi") if hasattr(row, "get") else None
    try:
        condition = Condition(str(row["interference"]), _finite(row["lam"], "lam", where),
                              _finite(row["duration"], "duration", where),
                              psi=psi if isinstance(psi, str) else "")
    except ValueError as exc:
        raise CensusError(f"{where}: {exc}" if not str(exc).startswith(where) else str(exc)) from None
    return {
        "seed": _whole(row["seed"], "seed", where),
        "genome_index": _whole(row["genome_index"], "genome_index", where, minimum=0),
        "generations": _whole(row["generations"], "generations", where, minimum=0),
        "mutation": _finite(row["mutation"], "mutation", where),
        "condition": condition.record(),
        "fitness": finite_or_none(row["fitness"]),
    }


_WHOLE_COLUMNS = ("generations", "seed", "genome_index", "reached", "reached_without_left",
                  "reached_without_right", "orbit_none", "orbit_type1", "orbit_type2", "orbit_backwards")
_FINITE_COLUMNS = ("lam", "duration", "mutation", "fitness", "below_threshold_left", "below_threshold_right",
                   "psi_left", "psi_right", "bias_0", "bias_1")


def shown_rows(frame) -> tuple:
    """(the rows of a census table that can be shown, one line per row that cannot).

    A row can be shown when its counts are whole numbers and its measures finite; the rows kept
    keep their row numbers (the frame's index), their numeric columns as int and float.
    """
    import numpy as np
    import pandas as pd

    numbers = {c: pd.to_numeric(frame[c], errors="coerce").astype(float)
               for c in _WHOLE_COLUMNS + _FINITE_COLUMNS}
    good = np.ones(len(frame), dtype=bool)
    for column, values in numbers.items():
        ok = np.isfinite(values.to_numpy())
        if column in _WHOLE_COLUMNS:
            ok &= np.equal(np.floor(values.to_numpy(), where=ok, out=np.zeros(len(frame))), values.to_numpy())
        good &= ok
    problems = []
    for index, row in frame[~good].iterrows():  # the few bad rows: say what is wrong with each
        where = f"census row {index} ({row.get('run')})"
        try:
            for column in _WHOLE_COLUMNS:
                _whole(row[column], column, where)
            for column in _FINITE_COLUMNS:
                _finite(row[column], column, where)
        except CensusError as exc:
            problems.append(f"{exc}; left out")
    kept = frame[good].assign(**{c: v[good] for c, v in numbers.items()})
    return kept.astype(dict.fromkeys(_WHOLE_COLUMNS, "int64")), problems
