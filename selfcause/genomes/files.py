"""Genome and population files: parsing their text, loading and saving them.

Files (see README.md, "The model: files"; their JSON form: :mod:`selfcause.genomes.json_form`)::

    {"format": "selfcause.genome/1", "tau": [...], "bias": [...],
     "weights": [[...], ...], "name": ..., <other keys>}
    {"format": "selfcause.population/1", <metadata keys>, "genomes": [genome, ...]}

Every bad input raises :class:`selfcause.genomes.checks.GenomeFileError` with a one-line message that
names the file (when known) and the field. A file is written atomically
(:func:`selfcause.core.atomic.write_bytes_atomic`) and only after the parser that reads it accepts it.
"""

from __future__ import annotations

import json
import operator
import os
from pathlib import Path
from typing import Any

import numpy as np

from selfcause.core.atomic import write_bytes_atomic
from selfcause.core.paths import absolute
from selfcause.genomes.checks import GenomeFileError, _clip, _describe, _join
from selfcause.genomes.json_form import GENOME_FORMAT, POPULATION_FORMAT
from selfcause.genomes.types import Genome, Population

__all__ = [
    "load_genome",
    "load_population",
    "parse_genome_text",
    "parse_population_text",
    "save_genome",
    "save_population",
    "write_atomic",
]


# --- reading ----------------------------------------------------------------------


def _decode(text: Any) -> str:
    if isinstance(text, (bytes, bytearray, memoryview)):
        try:
            # utf-8-sig: a byte-order mark, which some editors write, is not an error.
            return bytes(text).decode("utf-8-sig")
        except UnicodeDecodeError as exc:
            byte = exc.object[exc.start]
            raise GenomeFileError(f"not valid UTF-8 text (byte 0x{byte:02x} at offset {exc.start})") from None
    if isinstance(text, str):
        return text.removeprefix("\ufeff")
    raise GenomeFileError(f"expected text or bytes, got {_describe(text)}")


def _parse_json(text: Any) -> Any:
    text = _decode(text)
    if not text.strip():
        raise GenomeFileError("not valid JSON (empty)")
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        hint = " (truncated?)" if exc.pos >= len(text.rstrip()) else ""
        raise GenomeFileError(
            f"not valid JSON{hint}: {exc.msg} at line {exc.lineno} column {exc.colno}"
        ) from None
    except RecursionError:
        raise GenomeFileError("not valid JSON: nested too deeply") from None
    except ValueError as exc:  # e.g. an integer literal longer than Python's digit limit
        raise GenomeFileError(f"not valid JSON: {exc}") from None


def _parse_any(text: Any) -> Genome | Population:
    """The genome or population a JSON text holds, by its ``format`` tag."""
    data = _parse_json(text)
    if not isinstance(data, dict):
        raise GenomeFileError(f"expected a JSON object, got {_describe(data)}")
    expected = f"{GENOME_FORMAT!r} or {POPULATION_FORMAT!r}"
    if "format" not in data:
        raise GenomeFileError(f"missing field 'format' (expected {expected})")
    tag = data["format"]
    if tag == GENOME_FORMAT:
        return Genome.from_json_dict(data)
    if tag == POPULATION_FORMAT:
        return Population.from_json_dict(data)
    shown = _clip(repr(tag)) if isinstance(tag, str) else _describe(tag)
    raise GenomeFileError(f"expected {expected}, got {shown}", "format")


def _pick(population: Population, index: Any) -> Genome:
    if isinstance(index, (bool, np.bool_)):
        raise GenomeFileError(f"expected an integer, got {_describe(index)}", "index")
    try:
        index = operator.index(index)
    except TypeError:
        raise GenomeFileError(f"expected an integer, got {_describe(index)}", "index") from None
    size = len(population)
    if not -size <= index < size:
        raise GenomeFileError(
            f"{index} is out of range for a population of {size} "
            f"genome{'s' if size != 1 else ''} (0..{size - 1})",
            "index",
        )
    return population[index]


def parse_genome_text(text: str | bytes, source: str = "<upload>", index: int = 0) -> Genome:
    """The genome in a JSON text (str, or bytes as UTF-8).

    A genome file gives its genome; a population file gives member ``index``.
    ``source`` names the text in error messages.
    """
    try:
        found = _parse_any(text)
        if isinstance(found, Genome):
            found = Population._make((found,), None, "")
        return _pick(found, index)
    except GenomeFileError as exc:
        exc._set_source(source)
        raise


def parse_population_text(text: str | bytes, source: str = "<upload>") -> Population:
    """The population in a JSON text (str, or bytes as UTF-8).

    A genome file gives a population of one. ``source`` names the text in
    error messages.
    """
    try:
        found = _parse_any(text)
        if isinstance(found, Genome):
            found = Population._make((found,), None, "")
        return found
    except GenomeFileError as exc:
        exc._set_source(source)
        raise


def _read(path: str | os.PathLike) -> bytes:
    source = os.fsdecode(path)
    try:
        return Path(path).read_bytes()
    except FileNotFoundError:
        raise GenomeFileError("file not found", source=source) from None
    except IsADirectoryError:
        raise GenomeFileError("is a directory, not a file", source=source) from None
    except PermissionError:
        raise GenomeFileError("permission denied", source=source) from None
    except OSError as exc:
        raise GenomeFileError(f"cannot read: {exc.strerror or exc}", source=source) from None


def load_genome(path: str | os.PathLike, index: int = 0) -> Genome:
    """The genome in a genome file, or member ``index`` of a population file."""
    return parse_genome_text(_read(path), os.fsdecode(path), index)


def load_population(path: str | os.PathLike) -> Population:
    """The population in a population file, or a population of one from a genome file."""
    return parse_population_text(_read(path), os.fsdecode(path))



# --- writing ----------------------------------------------------------------------


def _json_default(value: Any) -> Any:
    # numpy scalars and arrays in metadata (a seed, a fitness) are common and
    # have an obvious JSON form.
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"{type(value).__name__} is not JSON-serialisable")


def _dumps_strict(value: Any) -> str:
    return json.dumps(value, allow_nan=False, default=_json_default)


def _first_unserialisable(value: Any, where: str, depth: int = 0) -> str:
    """The field path of the innermost part of ``value`` that does not serialise."""
    # The depth cap stops a self-referencing structure from recursing forever.
    if depth < 32:
        items = ()
        if isinstance(value, dict):
            items = ((_join(where, str(k)), v) for k, v in value.items())
        elif isinstance(value, (list, tuple)):
            items = ((_join(where, f"[{i}]"), v) for i, v in enumerate(value))
        for path, item in items:
            try:
                _dumps_strict(item)
            except (TypeError, ValueError, RecursionError):
                return _first_unserialisable(item, path, depth + 1)
    return where


def _pretty(value: Any, level: int = 0) -> str:
    """JSON with one line per key, and flat lists (e.g. a weight row) on one line."""
    if isinstance(value, dict) and value:
        pad = " " * (level + 1)
        items = [f"{pad}{json.dumps(k)}: {_pretty(v, level + 1)}" for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * level + "}"
    if isinstance(value, list) and any(isinstance(v, (dict, list)) for v in value):
        pad = " " * (level + 1)
        items = [pad + _pretty(v, level + 1) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + " " * level + "]"
    return json.dumps(value)


def _serialise(d: dict, source: str) -> bytes:
    try:
        plain = json.loads(_dumps_strict(d))
    except (TypeError, ValueError, RecursionError) as exc:
        where = _first_unserialisable(d, "")
        raise GenomeFileError(f"cannot be written as JSON: {exc}", where, source) from None
    try:
        text = _pretty(plain)
    except RecursionError:
        text = json.dumps(plain)
    return (text + "\n").encode("utf-8")



def write_atomic(path: str | os.PathLike, data: bytes) -> None:
    """Replace ``path`` by ``data`` all at once (:func:`selfcause.core.atomic.write_bytes_atomic`): the file
    is the old one or the new one, never a part. An OSError becomes a one-line GenomeFileError."""
    source = os.fsdecode(path)
    try:
        write_bytes_atomic(path, data)
    except OSError as exc:
        directory = absolute(source).parent
        if isinstance(exc, FileNotFoundError) and not directory.is_dir():
            raise GenomeFileError(f"cannot write: directory {str(directory)!r} does not exist",
                                  source=source) from None
        raise GenomeFileError(f"cannot write: {exc.strerror or exc}", source=source) from exc


def _save(path: str | os.PathLike, value: Genome | Population, kind: type, parse) -> None:
    """Write ``value`` (a ``kind``) to ``path``, atomically, once ``parse`` accepts its text."""
    source = os.fsdecode(path)
    if not isinstance(value, kind):
        raise GenomeFileError(f"expected a {kind.__name__}, got {_describe(value)}", source=source)
    data = _serialise(value.to_json_dict(), source)
    parse(data, source)
    write_atomic(path, data)


def save_genome(path: str | os.PathLike, genome: Genome) -> None:
    """Write ``genome`` to ``path`` as a genome file, atomically.

    The text is checked by the same parser that loads it, so a file this
    writes is one :func:`load_genome` accepts.
    """
    _save(path, genome, Genome, parse_genome_text)


def save_population(path: str | os.PathLike, population: Population) -> None:
    """Write ``population`` to ``path`` as a population file, atomically.

    The text is checked by the same parser that loads it, so a file this
    writes is one :func:`load_population` accepts.
    """
    _save(path, population, Population, parse_population_text)
