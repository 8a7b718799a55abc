"""Checked numbers: the one parser of a number a user typed, for the model's modules and the pages,
and the one reader of a number in a file's metadata (real_or_none).

    >>> finite("lam", "0.5", 0, 1)
    0.5
    >>> finite("lam", "nan")
    Traceback (most recent call last):
    ValueError: lam: expected a finite number, got 'nan'
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np


def finite(name: str, value, lo: float | None = None, hi: float | None = None, *, lo_open: bool = False,
           clip: int | None = None) -> float:
    """value as a finite float, else a one-line ValueError that names it.

    lo, hi: optional bounds, [lo, hi] (or (lo, hi] with lo_open), refused as
    "NAME: must be >= LO and <= HI, got X". clip: show at most this many
    characters of a value that is not a number (its text, quoted); by default its repr.
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a number, got {_shown(value, clip)}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name}: expected a finite number, got {_shown(value, clip)}")
    too_low = lo is not None and (number <= lo if lo_open else number < lo)
    if too_low or (hi is not None and number > hi):
        bounds = [f"> {lo:g}" if lo_open else f">= {lo:g}"] if lo is not None else []
        bounds += [f"<= {hi:g}"] if hi is not None else []
        raise ValueError(f"{name}: must be {' and '.join(bounds)}, got {number:g}")
    return number


def _shown(value, clip: int | None) -> str:
    return repr(value) if clip is None else repr(str(value)[:clip])


def real_or_none(value: Any) -> float | None:
    """value as a float if it is a real number (int, float or their numpy kinds, not a bool), else None.

    For metadata read from a file, where a string or a bool is not a number.
    """
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        return None
    return float(value)


def finite_or_none(value: Any) -> float | None:
    """value as a finite float if float() takes it (a number or its text), else None: a table's or an
    entry's fitness, where a missing or non-finite value means 'not measured'."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None
