"""The checks a genome or a population passes, and the one-line GenomeFileError they raise.

:class:`GenomeFileError` names the file (when known) and the field (``genomes[3].tau[2]``); the
helpers here write the field paths and the short descriptions of bad values its messages show.
"""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from selfcause.core.params import BIAS_BOUNDS, INPUT_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS

__all__ = ["GenomeFileError"]

_MAX_SHOWN = 40


class GenomeFileError(ValueError):
    """A genome or population (file, upload or in-memory value) is not valid.

    ``str(error)`` is one line: ``"<source>: <field>: <detail>"``, where the
    source (the file name, or ``<upload>``) and the field (``genomes[3].tau[2]``)
    are left out when not known. The parts are also kept as attributes.
    """

    def __init__(self, detail: str, field: str = "", source: str | None = None):
        self.detail = detail
        self.field = field
        self.source = source
        super().__init__(self._message())

    def _message(self) -> str:
        parts = [p for p in (self.source, self.field, self.detail) if p]
        return " ".join(": ".join(parts).splitlines())

    def _set_source(self, source: str) -> None:
        # Set in place (rather than raising a new error) to keep the traceback
        # that points at the check that failed.
        self.source = source
        self.args = (self._message(),)

    def __reduce__(self):
        return (type(self), (self.detail, self.field, self.source))


# --- small helpers ----------------------------------------------------------------


def _join(where: str, name: str) -> str:
    """The field path of ``name`` inside ``where`` (``genomes[3]`` + ``tau``)."""
    if not where:
        return name
    return where + name if name.startswith("[") else f"{where}.{name}"


def _clip(text: str) -> str:
    return text if len(text) <= _MAX_SHOWN else text[: _MAX_SHOWN - 3] + "..."


def _describe(value: Any) -> str:
    """A short JSON-flavoured description of a value, for messages."""
    if value is None:
        return "null"
    if isinstance(value, (bool, np.bool_)):
        return "true" if value else "false"
    if isinstance(value, str):
        return "string " + _clip(repr(value))
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, (list, tuple)):
        return "an array"
    if isinstance(value, numbers.Real):
        return "number " + _clip(repr(_plain(value)))
    return _clip(type(value).__name__)


def _plain(value: Any) -> Any:
    """Python scalars for numpy scalars, so messages read ``nan``, not ``np.float64(nan)``."""
    return value.item() if isinstance(value, np.generic) else value


def _is_number(value: Any) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


def _shape_text(shape: tuple[int, ...]) -> str:
    return "x".join(map(str, shape)) if shape else "a scalar"


def _index_text(index: tuple[int, ...]) -> str:
    return "".join(f"[{int(i)}]" for i in index)


def _bounds_text(bounds: tuple[float, float]) -> str:
    return f"[{bounds[0]!r}, {bounds[1]!r}]"




def _check_meta(meta: Any, reserved: frozenset[str], where: str) -> dict:
    """A copy of ``meta`` after checking it is a dict of extra, non-reserved keys."""
    if meta is None:
        return {}
    if not isinstance(meta, dict):
        raise GenomeFileError(f"expected a dict, got {_describe(meta)}", _join(where, "meta"))
    for key in meta:
        if not isinstance(key, str):
            raise GenomeFileError(f"keys must be strings, got {_describe(key)}", _join(where, "meta"))
        if key in reserved:
            raise GenomeFileError(f"key {key!r} is reserved for the file format", _join(where, "meta"))
    return dict(meta)


# --- arrays -----------------------------------------------------------------------


def _as_float_array(value: Any, where: str, shape: tuple[int, ...]) -> np.ndarray:
    """A read-only, C-contiguous float64 copy of ``value``, checked for ``shape``."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError):
        raise GenomeFileError(
            f"expected an array of numbers with shape {_shape_text(shape)}, got ragged or non-numeric data",
            where,
        ) from None
    if raw.dtype.kind not in "iuf":
        raise GenomeFileError(f"expected an array of numbers, got an array of dtype {raw.dtype}", where)
    if raw.shape != shape:
        raise GenomeFileError(f"expected shape {_shape_text(shape)}, got {_shape_text(raw.shape)}", where)
    array = np.array(raw, dtype=np.float64, order="C", copy=True)
    array.flags.writeable = False
    return array


def _check_array_values(array: np.ndarray, where: str, bounds: tuple[float, float]) -> None:
    lo, hi = bounds
    bad = ~np.isfinite(array)
    if bad.any():
        index = tuple(np.argwhere(bad)[0])
        raise GenomeFileError(f"not a finite number ({float(array[index])!r})", where + _index_text(index))
    bad = (array < lo) | (array > hi)
    if bad.any():
        index = tuple(np.argwhere(bad)[0])
        raise GenomeFileError(
            f"{float(array[index])!r} is outside {_bounds_text(bounds)}",
            where + _index_text(index),
        )


def _check_genome_values(tau: np.ndarray, bias: np.ndarray, weights: np.ndarray, where: str) -> None:
    """Finite values within the bounds, and all-zero input rows."""
    _check_array_values(tau, _join(where, "tau"), TAU_BOUNDS)
    _check_array_values(bias, _join(where, "bias"), BIAS_BOUNDS)
    name = _join(where, "weights")
    bad = ~np.isfinite(weights)
    if bad.any():
        _check_array_values(weights, name, WEIGHT_BOUNDS)
    for row in INPUT_NEURONS:
        nonzero = np.flatnonzero(weights[row])
        if nonzero.size:
            col = int(nonzero[0])
            raise GenomeFileError(
                f"row {row} is an input neuron's incoming weights and must be all zero "
                f"(column {col} is {float(weights[row, col])!r})",
                f"{name}[{row}]",
            )
    _check_array_values(weights, name, WEIGHT_BOUNDS)


# --- a population's fitness -------------------------------------------------------


def _check_fitness(meta: dict, size: int, where: str) -> None:
    """``meta["fitness"]``, when present, becomes a list of ``size`` finite floats."""
    if "fitness" not in meta:
        return
    name = _join(where, "fitness")
    fitness = meta["fitness"]
    if isinstance(fitness, np.ndarray):
        fitness = fitness.tolist() if fitness.ndim == 1 else fitness
    if not isinstance(fitness, (list, tuple)):
        raise GenomeFileError(
            f"expected a list of {size} numbers (one per genome), got {_describe(fitness)}",
            name,
        )
    if len(fitness) != size:
        raise GenomeFileError(
            f"expected a list of {size} numbers (one per genome), got {len(fitness)} values",
            name,
        )
    values = []
    for i, item in enumerate(fitness):
        if not _is_number(item):
            raise GenomeFileError(f"expected a number, got {_describe(item)}", f"{name}[{i}]")
        try:
            value = float(item)
        except OverflowError:
            value = math.inf
        if not math.isfinite(value):
            raise GenomeFileError(f"not a finite number ({_plain(item)!r})", f"{name}[{i}]")
        values.append(value)
    meta["fitness"] = values
