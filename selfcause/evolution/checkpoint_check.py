"""The checks of a checkpoint's contents, as strict as those of a genome file.

A checkpoint is a file anyone with the folder can edit, and a resume trusts it to continue the run
exactly; a τ of NaN, a β of inf, a mutation of 1e308 or a population of −5 would resume silently
into other results. So :func:`check_checkpoint` checks

* the run's settings (the checkpoint's ``config``) as ``selfcause evolve`` checks its flags
  (:meth:`selfcause.evolution.runspec.RunSpec.checked`), with their JSON types (a number is no string or
  boolean), and the names and digests beside them;
* the GA state as :mod:`selfcause.genomes.checks` checks a genome: every τ, β and ω finite and within
  its bounds, the input neurons' rows of ω all zero, as many members as the settings say, and no
  more generations done than the run has.

A failure raises :class:`CheckpointError` (a ValueError) naming the field at fault as the file
spells it: ``config.mutation``, ``state.tau[3][2]``, ``state.weights[0][1]``.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

from selfcause.core.params import BIAS_BOUNDS, INPUT_NEURONS, TAU_BOUNDS, WEIGHT_BOUNDS
from selfcause.evolution.runspec import RunSpec, RunSpecError
from selfcause.genomes.checks import _check_array_values

if TYPE_CHECKING:
    from selfcause.evolution.ga import GAState

__all__ = ["CheckpointError", "check_checkpoint"]

_SETTINGS = ("interference", "lam", "duration", "generations", "seed", "population_size", "mutation",
             "from", "from_sha256", "name")
_NUMBERS = ("lam", "duration", "mutation")
_COUNTS = ("generations", "seed", "population_size")
_DIGEST = re.compile(r"[0-9a-f]{64}")


class CheckpointError(ValueError):
    """A checkpoint's value that a run cannot resume from: ``"<field>: <detail>"``."""


def _kind(value: Any) -> str:
    return "a boolean" if isinstance(value, bool) else f"a {type(value).__name__}"


def check_record(record: Any) -> None:
    """The run's settings as :meth:`RunSpec.checked` takes them, and the JSON types they were written in."""
    if not isinstance(record, dict):
        raise CheckpointError(f"config: expected an object, got {_kind(record)}")
    for key in _SETTINGS:
        if key not in record:
            raise CheckpointError(f"config: missing field {key!r}")
    for key in _NUMBERS:
        value = record[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise CheckpointError(f"config.{key}: expected a number, got {_kind(value)}")
    for key in _COUNTS:
        if isinstance(record[key], bool) or not isinstance(record[key], int):
            raise CheckpointError(f"config.{key}: expected an integer, got {_kind(record[key])}")
    for key in ("interference", "from", "name", *(("psi",) if "psi" in record else ())):
        if not isinstance(record[key], str) or (key != "psi" and not record[key].strip()):
            raise CheckpointError(f"config.{key}: expected a non-empty string, got {_kind(record[key])}")
    digest = record["from_sha256"]
    if digest is not None and not (isinstance(digest, str) and _DIGEST.fullmatch(digest)):
        raise CheckpointError("config.from_sha256: expected null or 64 hexadecimal digits")
    spec = RunSpec(interference=record["interference"], lam=record["lam"], duration=record["duration"],
                   generations=record["generations"], seed=record["seed"],
                   population_size=record["population_size"], mutation=record["mutation"],
                   start=None, psi=record.get("psi", ""), optimizer=record.get("optimizer", "microbial"))
    try:
        spec.checked()
    except RunSpecError as exc:
        where = "config" if exc.field == "condition" else f"config.{exc.field}"
        raise CheckpointError(f"{where}: {exc.detail}") from None


def check_state(state: GAState, record: dict) -> None:
    """The GA state's values checked as a genome file's, its size and generation against ``record``."""
    from selfcause.genomes.checks import GenomeFileError

    if state.size != record["population_size"]:
        raise CheckpointError(f"state.tau: {state.size} members for config.population_size "
                              f"{record['population_size']}")
    if state.generation > record["generations"]:
        raise CheckpointError(f"state.generation: {state.generation} is past config.generations "
                              f"{record['generations']}")
    try:
        _check_array_values(state.tau, "state.tau", TAU_BOUNDS)
        _check_array_values(state.bias, "state.bias", BIAS_BOUNDS)
        _check_array_values(state.weights, "state.weights", WEIGHT_BOUNDS)
    except GenomeFileError as exc:
        raise CheckpointError(str(exc)) from None
    inputs = state.weights[:, list(INPUT_NEURONS), :]
    if np.any(inputs != 0.0):
        member, row, column = (int(i) for i in np.argwhere(inputs != 0.0)[0])
        row = INPUT_NEURONS[row]
        raise CheckpointError(f"state.weights[{member}][{row}]: row {row} is an input neuron's incoming "
                              f"weights and must be all zero (column {column} is "
                              f"{float(state.weights[member, row, column])!r})")


def check_checkpoint(record: Any, state: GAState) -> None:
    """Both checks: the settings first (the state's are judged by them)."""
    check_record(record)
    check_state(state, record)
