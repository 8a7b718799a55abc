"""The JSON form of genomes and populations: the format tags, and the checks of a parsed object.

    {"format": "selfcause.genome/1", "tau": [...], "bias": [...],
     "weights": [[...], ...], "name": ..., <other keys>}
    {"format": "selfcause.population/1", <metadata keys>, "genomes": [genome, ...]}

What :meth:`selfcause.genomes.types.Genome.from_json_dict` and ``Population.from_json_dict`` build from;
reading and writing the files is :mod:`selfcause.genomes.files`.
"""

from __future__ import annotations

import math
from typing import Any

from selfcause.core.params import BIAS_BOUNDS, N_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS
from selfcause.genomes.checks import GenomeFileError, _bounds_text, _clip, _describe, _is_number, _join

__all__ = ["GENOME_FORMAT", "POPULATION_FORMAT", "genome_fields", "population_members", "population_meta"]

GENOME_FORMAT = "selfcause.genome/1"
"""The ``format`` tag of a genome file."""
POPULATION_FORMAT = "selfcause.population/1"
"""The ``format`` tag of a population file."""

_GENOME_KEYS = frozenset({"format", "tau", "bias", "weights", "name"})
_POPULATION_KEYS = frozenset({"format", "genomes"})


def _check_finite_json(value: Any, where: str) -> None:
    """Reject NaN and ±Infinity anywhere inside a parsed JSON value.

    Python's json module accepts these non-standard literals; other readers do
    not, so a file holding them is not one this project writes or accepts.
    Iterative, because the nesting depth is the uploader's choice.
    """
    stack = [(value, where)]
    while stack:
        item, path = stack.pop()
        if isinstance(item, float) and not math.isfinite(item):
            raise GenomeFileError(f"not a finite number ({item!r})", path)
        if isinstance(item, dict):
            stack.extend((v, _join(path, str(k))) for k, v in reversed(item.items()))
        elif isinstance(item, list):
            stack.extend((v, _join(path, f"[{i}]")) for i, v in reversed(list(enumerate(item))))



def _json_numbers(value: Any, where: str, bounds: tuple[float, float]) -> list[float]:
    """Floats from a JSON list of N numbers, naming the element that is not one."""
    if not isinstance(value, (list, tuple)):
        raise GenomeFileError(f"expected a list of {N_NEURONS} numbers, got {_describe(value)}", where)
    if len(value) != N_NEURONS:
        raise GenomeFileError(f"expected a list of {N_NEURONS} numbers, got {len(value)} values", where)
    out = []
    for i, item in enumerate(value):
        if not _is_number(item):
            raise GenomeFileError(f"expected a number, got {_describe(item)}", f"{where}[{i}]")
        try:
            out.append(float(item))
        except OverflowError:
            # An integer too large for a float is certainly out of bounds.
            raise GenomeFileError(
                f"{_clip(repr(item))} is outside {_bounds_text(bounds)}",
                f"{where}[{i}]",
            ) from None
    return out


def _json_matrix(value: Any, where: str) -> list[list[float]]:
    """Floats from a JSON N×N list of lists, naming what is wrong with its shape."""
    expected = f"{N_NEURONS}x{N_NEURONS}"
    if not isinstance(value, (list, tuple)):
        raise GenomeFileError(f"expected a {expected} list of lists, got {_describe(value)}", where)
    if not value:
        raise GenomeFileError(f"expected shape {expected}, got an empty list", where)
    for i, row in enumerate(value):
        if not isinstance(row, (list, tuple)):
            raise GenomeFileError(
                f"expected a list of {N_NEURONS} numbers, got {_describe(row)}",
                f"{where}[{i}]",
            )
    lengths = [len(row) for row in value]
    if len(set(lengths)) > 1:
        odd = next(i for i, n in enumerate(lengths) if n != lengths[0])
        raise GenomeFileError(
            f"expected shape {expected}, got ragged rows "
            f"(row 0 has {lengths[0]} values, row {odd} has {lengths[odd]})",
            where,
        )
    if len(value) != N_NEURONS or lengths[0] != N_NEURONS:
        raise GenomeFileError(f"expected shape {expected}, got {len(value)}x{lengths[0]}", where)
    return [_json_numbers(row, f"{where}[{i}]", WEIGHT_BOUNDS) for i, row in enumerate(value)]


def _require(d: dict, key: str, where: str) -> Any:
    if key not in d:
        raise GenomeFileError(f"missing field {key!r}", where)
    return d[key]


def _check_format_tag(d: dict, expected: str, where: str) -> None:
    """An optional ``format`` key, which must be ``expected`` when present."""
    if "format" in d and d["format"] != expected:
        shown = _clip(repr(d["format"])) if isinstance(d["format"], str) else _describe(d["format"])
        raise GenomeFileError(f"expected {expected!r}, got {shown}", _join(where, "format"))


def genome_fields(d: Any, where: str = "") -> tuple[list[float], list[float], list[list[float]], Any, dict]:
    """(tau, bias, weights, name, meta) of a genome's parsed JSON object, checked (what
    :meth:`selfcause.genomes.types.Genome.from_json_dict` builds a genome from)."""
    if not isinstance(d, dict):
        raise GenomeFileError(f"expected a JSON object, got {_describe(d)}", where)
    _check_format_tag(d, GENOME_FORMAT, where)
    tau = _json_numbers(_require(d, "tau", where), _join(where, "tau"), TAU_BOUNDS)
    bias = _json_numbers(_require(d, "bias", where), _join(where, "bias"), BIAS_BOUNDS)
    weights = _json_matrix(_require(d, "weights", where), _join(where, "weights"))
    meta = {k: v for k, v in d.items() if k not in _GENOME_KEYS}
    _check_finite_json(meta, where)
    return tau, bias, weights, d.get("name"), meta


def population_members(d: Any, where: str = "") -> list:
    """The members (genomes' JSON objects, not yet checked) of a population's parsed JSON object,
    its other fields checked: what :meth:`selfcause.genomes.types.Population.from_json_dict` reads the
    genomes from, before :func:`population_meta`."""
    if not isinstance(d, dict):
        raise GenomeFileError(f"expected a JSON object, got {_describe(d)}", where)
    _check_format_tag(d, POPULATION_FORMAT, where)
    members = _require(d, "genomes", where)
    name = _join(where, "genomes")
    if not isinstance(members, list):
        raise GenomeFileError(f"expected a list of genomes, got {_describe(members)}", name)
    if not members:
        raise GenomeFileError("a population needs at least one genome, got an empty list", name)
    return members


def population_meta(d: dict, where: str = "") -> dict:
    """The metadata (every key but the format and the genomes) of a population's parsed JSON object,
    checked to hold only finite numbers."""
    meta = {k: v for k, v in d.items() if k not in _POPULATION_KEYS}
    _check_finite_json(meta, where)
    return meta
