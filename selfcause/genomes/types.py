"""Genomes and populations: the types, checked on construction.

A genome is a CTRNN's time constants τ (N values), biases β (N values) and
weight matrix ω (N×N), where ``weights[i][j]`` is the weight of the connection
from neuron j to neuron i. The input neurons' rows are always zero. A
population is one or more genomes plus metadata (condition, seed, generation,
one fitness per genome, ...).

Every bad value raises :class:`selfcause.genomes.checks.GenomeFileError` with a one-line message
that names the field. Their JSON form is :mod:`selfcause.genomes.json_form`; reading and writing their
files (parse, load, save) is :mod:`selfcause.genomes.files`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from selfcause.core.params import N_NEURONS
from selfcause.genomes.checks import (
    GenomeFileError,
    _as_float_array,
    _check_fitness,
    _check_genome_values,
    _check_meta,
    _describe,
    _join,
    _shape_text,
)
from selfcause.genomes.json_form import (
    _GENOME_KEYS,
    _POPULATION_KEYS,
    GENOME_FORMAT,
    POPULATION_FORMAT,
    genome_fields,
    population_members,
    population_meta,
)

__all__ = ["Genome", "Population"]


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
        from selfcause.core.reprs import genome_line

        return genome_line(self)

    def _repr_html_(self) -> str:
        from selfcause.core.reprs import genome_html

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
    def from_arrays(cls, tau: Any, bias: Any, weights: Any, name: str | None = None, meta: dict | None = None,
                    validate: bool = True) -> Genome:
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
        tau, bias, weights, name, meta = genome_fields(d, where)
        return cls._make(tau, bias, weights, name, meta, True, where)


def _unpickle_genome(tau, bias, weights, name, meta) -> Genome:
    return Genome._make(tau, bias, weights, name, meta, False, "")


# --- population -------------------------------------------------------------------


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
        from selfcause.core.reprs import population_line

        return population_line(self)

    def _repr_html_(self) -> str:
        from selfcause.core.reprs import population_html

        return population_html(self)

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """New, writeable, C-contiguous float64 arrays: tau (P, N), bias (P, N), weights (P, N, N)."""
        return (
            np.stack([g.tau for g in self.genomes]),
            np.stack([g.bias for g in self.genomes]),
            np.stack([g.weights for g in self.genomes]),
        )

    @classmethod
    def from_arrays(cls, tau: Any, bias: Any, weights: Any, meta: dict | None = None, names: Any = None,
                    validate: bool = True) -> Population:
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
        members = population_members(d, where)
        name = _join(where, "genomes")
        genomes = [Genome.from_json_dict(g, f"{name}[{i}]") for i, g in enumerate(members)]
        return cls._make(genomes, population_meta(d, where), where)

