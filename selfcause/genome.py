"""Genomes and populations: the types, checked on construction (their files: selfcause.genome_files).

A genome is a CTRNN's time constants τ (N values), biases β (N values) and
weight matrix ω (N×N), where ``weights[i][j]`` is the weight of the connection
from neuron j to neuron i. The input neurons' rows are always zero. A
population is one or more genomes plus metadata (condition, seed, generation,
one fitness per genome, ...).

Files (see README.md, "The model: files")::

    {"format": "selfcause.genome/1", "tau": [...], "bias": [...],
     "weights": [[...], ...], "name": ..., <other keys>}
    {"format": "selfcause.population/1", <metadata keys>, "genomes": [genome, ...]}

Every bad input raises :class:`GenomeFileError` with a one-line message that
names the file (when known) and the field. Reading and writing the files (parse, validate, load,
save) is :mod:`selfcause.genome_files`; its public functions are named here too.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .params import BIAS_BOUNDS, INPUT_NEURONS, N_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS

__all__ = [
    "GENOME_FORMAT",
    "POPULATION_FORMAT",
    "Genome",
    "GenomeFileError",
    "Population",
    "load_genome",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
    "load_population",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
    "parse_genome_text",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
    "parse_population_text",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
    "save_genome",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
    "save_population",  # noqa: F822 - from selfcause.genome_files, on first use (see __getattr__)
]

GENOME_FORMAT = "selfcause.genome/1"
"""The ``format`` tag of a genome file."""
POPULATION_FORMAT = "selfcause.population/1"
"""The ``format`` tag of a population file."""

_GENOME_KEYS = frozenset({"format", "tau", "bias", "weights", "name"})
_POPULATION_KEYS = frozenset({"format", "genomes"})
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



# --- genome -----------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class Genome:
    """One CTRNN: time constants, biases and weights, plus a name and metadata.

    ``tau`` and ``bias`` have shape (N,), ``weights`` shape (N, N) with
    ``weights[i][j]`` the weight from neuron j to neuron i. The arrays are
    float64 copies made read-only on construction; direct construction
    validates like :meth:`from_arrays`. ``meta`` holds the file's extra keys
    (provenance, fitness, condition, ...). Two genomes are equal when their
    arrays, name and meta are.
    """

    tau: np.ndarray
    bias: np.ndarray
    weights: np.ndarray
    name: str | None = None
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._normalise(validate=True, where="")

    def __repr__(self) -> str:  # one line: the arrays are genome.tau, .bias, .weights
        from .reprs import genome_line

        return genome_line(self)

    def _repr_html_(self) -> str:
        from .reprs import genome_html

        return genome_html(self)

    def _normalise(self, validate: bool, where: str) -> None:
        set_ = object.__setattr__
        set_(self, "tau", _as_float_array(self.tau, _join(where, "tau"), (N_NEURONS,)))
        set_(self, "bias", _as_float_array(self.bias, _join(where, "bias"), (N_NEURONS,)))
        set_(
            self,
            "weights",
            _as_float_array(self.weights, _join(where, "weights"), (N_NEURONS, N_NEURONS)),
        )
        if self.name is not None and not isinstance(self.name, str):
            raise GenomeFileError(
                f"expected a string or null, got {_describe(self.name)}",
                _join(where, "name"),
            )
        set_(self, "meta", _check_meta(self.meta, _GENOME_KEYS, where))
        if validate:
            _check_genome_values(self.tau, self.bias, self.weights, where)

    @classmethod
    def _make(cls, tau, bias, weights, name, meta, validate: bool, where: str) -> Genome:
        genome = cls.__new__(cls)
        for key, value in (
            ("tau", tau),
            ("bias", bias),
            ("weights", weights),
            ("name", name),
            ("meta", meta),
        ):
            object.__setattr__(genome, key, value)
        genome._normalise(validate, where)
        return genome

    def __reduce__(self):
        # Rebuild through _make so that an unpickled genome's arrays are
        # read-only again (plain pickling restores them writeable).
        return (
            _unpickle_genome,
            (self.tau, self.bias, self.weights, self.name, self.meta),
        )

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Genome):
            return NotImplemented
        return (
            self.name == other.name
            and np.array_equal(self.tau, other.tau)
            and np.array_equal(self.bias, other.bias)
            and np.array_equal(self.weights, other.weights)
            and self.meta == other.meta
        )

    @classmethod
    def from_arrays(
        cls,
        tau: Any,
        bias: Any,
        weights: Any,
        name: str | None = None,
        meta: dict | None = None,
        validate: bool = True,
    ) -> Genome:
        """A genome from array-likes (copied).

        Shapes and number types are always checked; ``validate=False`` skips
        the checks of finiteness, bounds and zero input rows.
        """
        return cls._make(tau, bias, weights, name, meta, validate, "")

    def to_json_dict(self) -> dict:
        """The genome as a JSON-ready dict, ``meta`` keys flattened in."""
        d: dict[str, Any] = {"format": GENOME_FORMAT}
        if self.name is not None:
            d["name"] = self.name
        d["tau"] = self.tau.tolist()
        d["bias"] = self.bias.tolist()
        d["weights"] = self.weights.tolist()
        d.update(self.meta)
        return d
    @classmethod
    def from_json_dict(cls, d: Any, where: str = "") -> Genome:
        """A validated genome from a parsed JSON object.

        ``format`` may be absent (as in a population's members) but must be
        ``selfcause.genome/1`` when present. ``where`` prefixes the field names
        in error messages (e.g. ``genomes[3]``).
        """
        from .genome_files import genome_fields

        tau, bias, weights, name, meta = genome_fields(d, where)
        return cls._make(tau, bias, weights, name, meta, True, where)


def _unpickle_genome(tau, bias, weights, name, meta) -> Genome:
    return Genome._make(tau, bias, weights, name, meta, False, "")


# --- population -------------------------------------------------------------------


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


@dataclass(frozen=True)
class Population:
    """One or more genomes and the metadata of the run that made them.

    ``meta`` holds the file's extra keys: condition, seed, generation, and
    ``fitness`` (when present, one finite number per genome, kept as a list of
    floats). Indexing and iteration go over the genomes.
    """

    genomes: tuple[Genome, ...]
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._normalise(where="")

    def _normalise(self, where: str) -> None:
        name = _join(where, "genomes")
        if isinstance(self.genomes, (Genome, str, bytes, dict)):
            raise GenomeFileError(f"expected a sequence of genomes, got {_describe(self.genomes)}", name)
        try:
            genomes = tuple(self.genomes)
        except TypeError:
            raise GenomeFileError(
                f"expected a sequence of genomes, got {_describe(self.genomes)}", name
            ) from None
        if not genomes:
            raise GenomeFileError("a population needs at least one genome, got none", name)
        for i, genome in enumerate(genomes):
            if not isinstance(genome, Genome):
                raise GenomeFileError(f"expected a Genome, got {_describe(genome)}", f"{name}[{i}]")
        meta = _check_meta(self.meta, _POPULATION_KEYS, where)
        _check_fitness(meta, len(genomes), where)
        object.__setattr__(self, "genomes", genomes)
        object.__setattr__(self, "meta", meta)

    @classmethod
    def _make(cls, genomes, meta, where: str) -> Population:
        population = cls.__new__(cls)
        object.__setattr__(population, "genomes", genomes)
        object.__setattr__(population, "meta", meta)
        population._normalise(where)
        return population

    def __len__(self) -> int:
        return len(self.genomes)

    def __getitem__(self, index):
        """The genome at ``index`` (a tuple of genomes for a slice)."""
        return self.genomes[index]

    def __iter__(self) -> Iterator[Genome]:
        return iter(self.genomes)

    def __repr__(self) -> str:
        from .reprs import population_line

        return population_line(self)

    def _repr_html_(self) -> str:
        from .reprs import population_html

        return population_html(self)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """New, writeable, C-contiguous float64 arrays: tau (P, N), bias (P, N), weights (P, N, N)."""
        return (
            np.stack([g.tau for g in self.genomes]),
            np.stack([g.bias for g in self.genomes]),
            np.stack([g.weights for g in self.genomes]),
        )

    @classmethod
    def from_arrays(
        cls,
        tau: Any,
        bias: Any,
        weights: Any,
        meta: dict | None = None,
        names: Any = None,
        validate: bool = True,
    ) -> Population:
        """A population from stacked arrays tau (P, N), bias (P, N), weights (P, N, N).

        ``names``, when given, has one name (or None) per genome.
        ``validate=False`` is passed on to :meth:`Genome.from_arrays`.
        """
        arrays = {}
        for key, value, inner in (
            ("tau", tau, (N_NEURONS,)),
            ("bias", bias, (N_NEURONS,)),
            ("weights", weights, (N_NEURONS, N_NEURONS)),
        ):
            try:
                array = np.asarray(value)
            except (TypeError, ValueError):
                raise GenomeFileError("got ragged or non-numeric data", key) from None
            if array.ndim != len(inner) + 1 or array.shape[1:] != inner:
                raise GenomeFileError(
                    f"expected shape Px{_shape_text(inner)}, got {_shape_text(array.shape)}",
                    key,
                )
            arrays[key] = array
        size = len(arrays["tau"])
        for key in ("bias", "weights"):
            if len(arrays[key]) != size:
                raise GenomeFileError(f"has {len(arrays[key])} genomes but tau has {size}", key)
        if names is None:
            names = [None] * size
        else:
            try:
                names = None if isinstance(names, str) else list(names)
            except TypeError:
                names = None
            if names is None or len(names) != size:
                raise GenomeFileError(f"expected a list of {size} names, one per genome", "names")
        genomes = [
            Genome._make(
                arrays["tau"][i],
                arrays["bias"][i],
                arrays["weights"][i],
                names[i],
                None,
                validate,
                f"genomes[{i}]",
            )
            for i in range(size)
        ]
        return cls._make(genomes, meta, "")

    def to_json_dict(self) -> dict:
        """The population as a JSON-ready dict: format, metadata keys, then genomes."""
        d: dict[str, Any] = {"format": POPULATION_FORMAT}
        d.update(self.meta)
        d["genomes"] = [g.to_json_dict() for g in self.genomes]
        return d
    @classmethod
    def from_json_dict(cls, d: Any, where: str = "") -> Population:
        """A validated population from a parsed JSON object.

        ``format`` may be absent but must be ``selfcause.population/1`` when
        present; members are read with :meth:`Genome.from_json_dict`.
        """
        from .genome_files import population_fields

        genomes, meta = population_fields(d, where)
        return cls._make(genomes, meta, where)


# --- the files (selfcause.genome_files), named here too ----------------------------------

_FILE_FUNCTIONS = frozenset({"load_genome", "load_population", "parse_genome_text", "parse_population_text",
                             "save_genome", "save_population"})
"""Read from selfcause.genome_files on first use (it imports this module)."""


def __getattr__(name: str) -> Any:
    if name in _FILE_FUNCTIONS:
        from . import genome_files

        return getattr(genome_files, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
