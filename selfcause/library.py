"""The solution library: every genome the app knows (the cache of their runs is :mod:`selfcause.run_cache`).

Two kinds of solution live here:

* **shipped**: one per population file in the data folder (``data/populations``
  in the repository, or the folder named by ``$SELFCAUSE_DATA``). Its id is the
  file's stem (``ancestor``, ``squared``, ...), its genome the file's first
  member, and its condition, fitness and provenance come from the file's
  metadata (``condition = {interference, lam, duration}``, ``seed``,
  ``generations``, ``fitness``).
* **user** solutions, **uploaded** in the app or **evolved** by a job: one genome
  file each under ``$SELFCAUSE_HOME/library`` (default ``var/library`` in the
  repository root), written atomically with :func:`save_genome`, plus an index
  ``index.json`` (written atomically too) that survives restarts. Each genome
  file also carries its own index record under ``meta["library"]``, so a lost or
  damaged index is rebuilt from the files.

    >>> lib = default_library()
    >>> [s.id for s in lib.solutions()]
    ['ancestor', 'control', ...]
    >>> new_id = add_solution(genome, source="evolved", provenance={"job": "j-17"})

Nothing here imports dash: the app's pages call these functions. The run cache's functions
(:func:`cached_simulate`, :func:`cached_trace`, :func:`clear_run_cache`, :func:`genome_digest`) are
importable from here too.
"""

from __future__ import annotations

import contextlib
import dataclasses
import datetime as _dt
import json
import math
import os
import re
import secrets
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .atomic import write_text_atomic
from .genome import (
    Genome,
    GenomeFileError,
    Population,
    load_genome,
    load_population,
    parse_population_text,
    save_genome,
)
from .paths import app_dir, home_dir, shipped_data_dir, source_checkout
from .run_cache import cached_simulate, cached_trace, clear_run_cache, genome_digest

try:  # POSIX advisory locks: the app and a job worker may add solutions at once.
    import fcntl
except ImportError:  # pragma: no cover - not POSIX
    fcntl = None

__all__ = [
    "DEFAULT_EVOLUTION_DURATION",
    "INDEX_FORMAT",
    "MAX_UPLOAD_BYTES",
    "SOURCES",
    "Library",
    "Solution",
    "add_solution",
    "cached_simulate",
    "cached_trace",
    "clear_run_cache",
    "default_library",
    "genome_digest",
    "repo_root",
]

SOURCES = ("shipped", "uploaded", "evolved")
"""Where a solution came from."""
DEFAULT_EVOLUTION_DURATION = 10.0
"""Evolution trial duration T assumed when a solution's file does not say (the paper's T = 10)."""
MAX_UPLOAD_BYTES = 5_000_000
"""Largest upload accepted (a 50-genome population file is about 150 kB)."""
INDEX_FORMAT = "selfcause.library/1"
"""The ``format`` tag of the user store's ``index.json``."""

# Shipped files listed in this order first (the paper's experiments), then the rest by name.
_PREFERRED_ORDER = ("ancestor", "control", "sigmoid", "squared", "sinusoidal")
_ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,79}$")


def repo_root() -> Path:
    """The folder holding ``selfcause/``: the repository root in a checkout
    (:func:`selfcause.paths.source_checkout`), else the installed wheel's site folder."""
    checkout = source_checkout()
    return checkout if checkout is not None else app_dir().parent.parent  # <site>/selfcause/web


def _default_data_dir() -> Path:
    return shipped_data_dir()


def _default_home() -> Path:
    return home_dir()


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def _shipped_order(solution, exhibit: bool = False) -> tuple:
    """The paper's experiments first, each followed by its census exhibits (``sigmoid-avoids-left``)
    and its replicates (``sigmoid-r1``, ...), then the rest."""
    match = re.match(r"^(.*)-r(\d+)$", solution.id)
    base, replicate = (match.group(1), int(match.group(2))) if match else (solution.id, 0)
    if exhibit:
        base, replicate = solution.id.split("-", 1)[0], 0.5
    order = _PREFERRED_ORDER.index(base) if base in _PREFERRED_ORDER else len(_PREFERRED_ORDER)
    return (order, base, replicate, solution.id)


def _finite_or_none(value: Any) -> float | None:
    try:
        number = float(value)
    except (TypeError, ValueError):
        return None
    return number if math.isfinite(number) else None


def _checked_condition(value: Any) -> dict | None:
    """``{"interference", "lam", "duration"}`` (and ``"psi"`` for a custom ψ) when ``value`` describes a
    valid condition, else None."""
    if not isinstance(value, dict):
        return None
    from .sim import Condition  # imported here: numba loads on first use only

    try:
        cond = Condition(
            interference=value.get("interference", "none"),
            lam=value.get("lam", 0.0),
            duration=value.get("duration", DEFAULT_EVOLUTION_DURATION),
            psi=value.get("psi") or "",
        )
    except (TypeError, ValueError):
        return None
    return cond.record()  # a custom ψ keeps its expression


def _provenance_text(value: Any) -> str:
    """One readable line from a provenance given as text or as a dict."""
    if value is None:
        return ""
    if isinstance(value, dict):
        return "; ".join(f"{k} {v}" for k, v in value.items())
    return " ".join(str(value).split())


@dataclass(frozen=True)
class Solution:
    """One entry of the library (its genome is read with :meth:`Library.genome`)."""

    id: str
    """Stable identifier, safe in a URL: a shipped file's stem, or ``uploaded-…``/``evolved-…``."""
    name: str
    """What the app shows."""
    source: str
    """``shipped``, ``uploaded`` or ``evolved``."""
    condition: dict | None
    """The evolution condition ``{interference, lam, duration}``, None when unknown."""
    fitness: float | None
    """The fitness recorded with the solution (lower is better), None when unknown."""
    provenance: str
    """One line: where it came from."""
    path: str
    """The file holding the genome."""
    index: int = 0
    """The genome's position in that file."""
    added: str = ""
    """When a user solution was stored (ISO 8601, UTC); empty for shipped ones."""

    @property
    def evolution_duration(self) -> float:
        """The trial duration T it was evolved with (the star in the arena), default 10."""
        if self.condition and self.condition.get("duration"):
            return float(self.condition["duration"])
        return DEFAULT_EVOLUTION_DURATION

    def condition_text(self) -> str:
        """``squared, λ = 0.5, T = 20``, or ``unknown``."""
        c = self.condition
        if not c:
            return "unknown"
        return f"{c['interference']}, λ = {c['lam']:g}, T = {c['duration']:g}"

    def to_record(self) -> dict:
        """A JSON-ready dict (the index's entry for a user solution)."""
        return {
            "id": self.id, "name": self.name, "source": self.source, "condition": self.condition,
            "fitness": self.fitness, "provenance": self.provenance,
            "file": os.path.basename(self.path), "added": self.added,
        }


class Library:
    """The shipped solutions in ``data_dir`` plus the user store under ``home``.

    ``data_dir`` defaults to ``$SELFCAUSE_DATA`` or ``data/populations``; ``home``
    to ``$SELFCAUSE_HOME`` or ``var/`` (user solutions go to ``home/library``).
    Safe to use from several threads, and from several processes sharing ``home``.
    """

    def __init__(self, data_dir: str | os.PathLike | None = None, home: str | os.PathLike | None = None):
        self.data_dir = Path(data_dir) if data_dir is not None else _default_data_dir()
        self.home = Path(home) if home is not None else _default_home()
        self.store_dir = self.home / "library"
        self.exhibits_dir = self.data_dir.parent / "census" / "exhibits"
        """Census exhibits, listed as shipped solutions beside the paper's (``data/census/exhibits``)."""
        self._lock = threading.RLock()
        self._files: dict[str, tuple[tuple, Any]] = {}  # path -> (stat key, Population | Genome)
        self.problems: list[str] = []
        """One line per shipped file that could not be read at the last listing."""

    def __repr__(self) -> str:
        return f"Library(data_dir={str(self.data_dir)!r}, home={str(self.home)!r})"

    # --- reading files (cached by modification time) --------------------------------

    def _cached(self, path: Path, loader):
        try:
            st = path.stat()
        except OSError:
            raise GenomeFileError("file not found", source=str(path)) from None
        key = (st.st_mtime_ns, st.st_size)
        with self._lock:
            hit = self._files.get(str(path))
            if hit and hit[0] == key:
                return hit[1]
        value = loader(path)
        with self._lock:
            self._files[str(path)] = (key, value)
        return value

    # --- shipped ------------------------------------------------------------------

    def _shipped(self) -> list[Solution]:
        problems, found = [], []
        for folder, exhibit in ((self.data_dir, False), (self.exhibits_dir, True)):
            try:
                paths = sorted(folder.glob("*.json"))
            except OSError:
                paths = []
            for path in paths:
                if path.name.startswith("."):
                    continue
                try:
                    population = self._cached(path, load_population)
                except GenomeFileError as exc:
                    problems.append(str(exc))
                    continue
                solution = (self._exhibit(path, population) if exhibit
                            else self._shipped_solution(path, population))
                found.append((_shipped_order(solution, exhibit), solution))
        found.sort(key=lambda pair: pair[0])
        self.problems = problems
        return [solution for _, solution in found]

    def _exhibit(self, path: Path, population: Population) -> Solution:
        """A census exhibit (data/census/exhibits), named for its label: "sigmoid avoids-left (seed 7)"."""
        meta = population.meta
        solution = self._shipped_solution(path, population)
        bits = [str(meta.get("experiment") or "census exhibit"), f"census/exhibits/{path.name}"]
        for key in ("run", "seed", "generations", "mutation"):
            if key in meta:
                bits.append(f"{key} {meta[key]}")
        if meta.get("from"):
            bits.append(f"from {meta['from']}")
        return dataclasses.replace(solution, name=str(meta.get("name") or path.stem),
                                   provenance=", ".join(bits))

    def _shipped_solution(self, path: Path, population: Population) -> Solution:
        meta = population.meta
        fitness = meta.get("fitness")
        fitness = _finite_or_none(fitness[0]) if isinstance(fitness, list) and fitness else None
        if fitness is None:
            fitness = _finite_or_none(population[0].meta.get("fitness"))
        bits = [str(meta["experiment"])] if meta.get("experiment") else []
        bits.append(f"{self.data_dir.name}/{path.name}, member 0 of {len(population)}")
        for key in ("seed", "generations", "generation"):
            if key in meta:
                bits.append(f"{key} {meta[key]}")
        origin = meta.get("from") or meta.get("parent") or meta.get("start")
        if origin:
            bits.append(f"from {origin}")
        # The file's stem names a shipped solution: control.json is "control" even though it is
        # a copy of the replicate control-r1.json and its metadata and genomes say so.
        if meta.get("name") and meta["name"] != path.stem:
            bits.append(f"a copy of {meta['name']}")
        return Solution(
            id=path.stem, name=path.stem, source="shipped",
            condition=_checked_condition(meta.get("condition")), fitness=fitness,
            provenance=", ".join(bits), path=str(path), index=0)

    # --- user store -----------------------------------------------------------------

    @contextlib.contextmanager
    def _store_lock(self):
        """Exclusive access to the user store across threads and processes."""
        self.store_dir.mkdir(parents=True, exist_ok=True)
        with self._lock:
            if fcntl is None:  # pragma: no cover
                yield
                return
            with open(self.store_dir / "index.lock", "a+") as handle:
                fcntl.flock(handle, fcntl.LOCK_EX)
                try:
                    yield
                finally:
                    fcntl.flock(handle, fcntl.LOCK_UN)

    def _read_index(self) -> list[dict] | None:
        try:
            data = json.loads((self.store_dir / "index.json").read_text(encoding="utf-8"))
        except (OSError, ValueError):
            return None
        if not isinstance(data, dict) or data.get("format") != INDEX_FORMAT:
            return None
        records = data.get("solutions")
        if not isinstance(records, list) or not all(isinstance(r, dict) for r in records):
            return None
        return records

    def _write_index(self, records: list[dict]) -> None:
        text = json.dumps({"format": INDEX_FORMAT, "solutions": records}, indent=1, allow_nan=False)
        write_text_atomic(self.store_dir / "index.json", text + "\n")

    def rebuild_index(self) -> list[dict]:
        """Rebuild ``index.json`` from the genome files of the store (their ``meta["library"]``)."""
        with self._store_lock():
            return self._rebuild_locked()

    def _rebuild_locked(self) -> list[dict]:
        records = []
        for path in sorted(self.store_dir.glob("*.json")):
            if path.name == "index.json" or path.name.startswith("."):
                continue
            try:
                genome = load_genome(path)
            except GenomeFileError:
                continue
            record = genome.meta.get("library")
            if isinstance(record, dict) and record.get("id") == path.stem:
                records.append(dict(record, file=path.name))
        records.sort(key=lambda r: (str(r.get("added", "")), r["id"]))
        self._write_index(records)
        return records

    def _user(self) -> list[Solution]:
        records = self._read_index()
        if records is None:
            if not self.store_dir.is_dir():
                return []
            records = self.rebuild_index()
        out = []
        for r in records:
            sid = str(r.get("id", ""))
            path = self.store_dir / f"{sid}.json"
            if not _ID_PATTERN.match(sid) or not path.is_file():
                continue
            out.append(Solution(
                id=sid, name=str(r.get("name") or sid), source=str(r.get("source", "uploaded")),
                condition=_checked_condition(r.get("condition")), fitness=_finite_or_none(r.get("fitness")),
                provenance=str(r.get("provenance", "")), path=str(path), index=0,
                added=str(r.get("added", ""))))
        return out

    # --- public ---------------------------------------------------------------------

    def solutions(self) -> list[Solution]:
        """Every solution: the shipped ones (the paper's experiments first), then user ones by age."""
        return self._shipped() + self._user()

    def get(self, solution_id: str) -> Solution:
        """The solution with this id; ``LookupError`` with a one-line message if there is none.

        Ids ``census.KEY.ROW`` name row ROW of a census table (:func:`selfcause.census.census_solution`):
        every census run can be opened, though only the exhibits are listed.
        """
        if isinstance(solution_id, str) and solution_id.startswith("census."):
            from .census_exhibits import census_solution

            return census_solution(solution_id, self)
        for solution in self.solutions():
            if solution.id == solution_id:
                return solution
        raise LookupError(f"solution: no solution called {str(solution_id)[:60]!r} in the library")

    def genome(self, solution: str | Solution) -> Genome:
        """The genome of a solution (given by id or as a :class:`Solution`)."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        found = self._cached(Path(solution.path), load_population)
        return found[solution.index]

    def add_solution(self, genome: Genome, source: str = "evolved", provenance: Any = None, *,
                     name: str | None = None, condition: dict | None = None,
                     fitness: float | None = None, solution_id: str | None = None) -> str:
        """Store a genome in the user store; returns its new id.

        With ``solution_id`` the entry gets that id, and if the store holds it already nothing is
        added (so a publish that is repeated after a crash adds one entry, not two).

        ``provenance`` is a line of text or a dict (``{"job": ..., "seed": ...}``);
        ``condition`` the evolution condition ``{interference, lam, duration}``.
        The genome file is written (atomically) before the index names it.
        """
        if not isinstance(genome, Genome):
            raise GenomeFileError(f"expected a Genome, got {type(genome).__name__}")
        if source not in SOURCES or source == "shipped":
            raise ValueError(f"source: expected uploaded or evolved, got {source!r}")
        added = _now()
        fitness = _finite_or_none(fitness if fitness is not None else genome.meta.get("fitness"))
        condition = _checked_condition(condition if condition is not None else genome.meta.get("condition"))
        if solution_id is not None and not _ID_PATTERN.match(solution_id):
            raise ValueError(f"solution id: {solution_id!r} is not a valid id")
        with self._store_lock():
            if solution_id is not None and (self.store_dir / f"{solution_id}.json").is_file():
                records = self._read_index()  # published before; a crash may have left it out of the index
                if records is None or solution_id not in {r.get("id") for r in records}:
                    self._rebuild_locked()
                return solution_id
            sid = solution_id or f"{source}-{secrets.token_hex(4)}"
            while (self.store_dir / f"{sid}.json").exists():  # pragma: no cover - 2^-32
                sid = f"{source}-{secrets.token_hex(4)}"
            label = " ".join(str(name or genome.name or sid).split())[:80] or sid
            record = {"id": sid, "name": label, "source": source, "condition": condition,
                      "fitness": fitness, "provenance": _provenance_text(provenance), "added": added}
            meta = dict(genome.meta)
            meta["library"] = record
            if isinstance(provenance, dict):
                meta["provenance"] = provenance
            stored = Genome.from_arrays(genome.tau, genome.bias, genome.weights, name=label, meta=meta)
            path = self.store_dir / f"{sid}.json"
            save_genome(path, stored)
            records = self._read_index()
            if records is None:
                records = self._rebuild_locked()  # now includes the new file
            else:
                records = [r for r in records if r.get("id") != sid] + [dict(record, file=path.name)]
            self._write_index(records)
        return sid

    def add_upload(self, content: bytes | str, filename: str = "<upload>") -> str:
        """Validate an uploaded genome or population file and store it; returns the new id.

        A population contributes its first member, with the file's condition and
        fitness. A bad file raises :class:`GenomeFileError` naming the problem,
        and nothing is stored.
        """
        source = os.path.basename(str(filename or "<upload>"))[:100] or "<upload>"
        size = len(content)
        if size > MAX_UPLOAD_BYTES:
            raise GenomeFileError(f"file too large ({size:,} bytes; the limit is {MAX_UPLOAD_BYTES:,})",
                                  source=source)
        population = parse_population_text(content, source)
        genome = population[0]
        meta = population.meta
        fitness = meta.get("fitness")
        fitness = fitness[0] if isinstance(fitness, list) and fitness else genome.meta.get("fitness")
        condition = meta.get("condition", genome.meta.get("condition"))
        stem = os.path.splitext(source)[0] if source != "<upload>" else "upload"
        name = genome.name or (stem if len(population) == 1 else f"{stem} [0]")
        return self.add_solution(genome, "uploaded", f"uploaded as {source} on {_now()[:10]}",
                                 name=name, condition=condition, fitness=fitness)

    def remove(self, solution_id: str) -> None:
        """Delete a user solution (shipped ones cannot be removed)."""
        solution = self.get(solution_id)
        if solution.source == "shipped":
            raise ValueError(f"solution: {solution_id!r} is shipped with the project and cannot be removed")
        with self._store_lock():
            records = self._read_index() or []
            self._write_index([r for r in records if r.get("id") != solution_id])
            with contextlib.suppress(FileNotFoundError):
                os.unlink(solution.path)

    def genome_json(self, solution: str | Solution) -> str:
        """The solution's genome as genome-file JSON text (what the download gives)."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        genome = self.genome(solution)
        d = genome.to_json_dict()
        d.pop("library", None)
        d["name"] = solution.name
        d.setdefault("provenance", solution.provenance)
        if solution.condition:
            d.setdefault("condition", solution.condition)
        if solution.fitness is not None:
            d.setdefault("fitness", solution.fitness)
        return json.dumps(d, indent=1, allow_nan=False, default=float) + "\n"


# --- the default library ----------------------------------------------------------

_DEFAULTS: dict[tuple[str, str], Library] = {}
_DEFAULTS_LOCK = threading.Lock()


def default_library() -> Library:
    """The library at ``$SELFCAUSE_DATA`` / ``$SELFCAUSE_HOME`` (read at each call), or the defaults."""
    key = (str(_default_data_dir()), str(_default_home()))
    with _DEFAULTS_LOCK:
        if key not in _DEFAULTS:
            _DEFAULTS[key] = Library(*key)
        return _DEFAULTS[key]


def add_solution(genome: Genome, source: str = "evolved", provenance: Any = None, **kwargs) -> str:
    """Store a genome in the default library's user store (see :meth:`Library.add_solution`)."""
    return default_library().add_solution(genome, source, provenance, **kwargs)
