"""The solution library: the store of every genome the app knows, reading it and its cache of runs.

Its entries are :mod:`selfcause.library.solutions`, the cache of their runs
:mod:`selfcause.library.run_cache`; its shipped part is :mod:`selfcause.library.shipped`, the writes to
its user store :mod:`selfcause.library.store`.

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
  file also carries its own index record under ``meta["library"]``, so an index
  that disagrees with the files (lost, damaged, emptied, or left behind by a
  writer killed halfway) is rebuilt from them, and a killed writer's temporary
  files are removed (:mod:`selfcause.library.index`).

    >>> lib = default_library()
    >>> [s.id for s in lib.solutions()]
    ['ancestor', 'control', ...]
    >>> new_id = add_solution(genome, source="evolved", provenance={"job": "j-17"})

Nothing here imports dash: the app's pages call these functions. The run cache's functions
(:func:`cached_simulate`, :func:`cached_trace`, :func:`clear_run_cache`, :func:`genome_digest`) are
importable from here too.
"""

from __future__ import annotations

import json
import os
import threading
from pathlib import Path
from typing import Any

from selfcause.core.paths import app_dir, home_dir, shipped_data_dir, source_checkout
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import load_population
from selfcause.genomes.types import Genome, Population
from selfcause.library.index import INDEX_FORMAT, StoreIndex
from selfcause.library.run_cache import cached_simulate, cached_trace, clear_run_cache, genome_digest
from selfcause.library.shipped import ShippedSolutions
from selfcause.library.solutions import (
    DEFAULT_EVOLUTION_DURATION,
    SOURCES,
    Solution,
    UploadOutcome,
    content_digest,
    file_name,
)
from selfcause.library.store import MAX_UPLOAD_BYTES, UserStore

__all__ = [
    "DEFAULT_EVOLUTION_DURATION",
    "INDEX_FORMAT",
    "MAX_UPLOAD_BYTES",
    "SOURCES",
    "Library",
    "Solution",
    "UploadOutcome",
    "add_solution",
    "cached_simulate",
    "cached_trace",
    "clear_run_cache",
    "content_digest",
    "default_library",
    "genome_digest",
    "repo_root",
]

def repo_root() -> Path:
    """The folder holding ``selfcause/``: the repository root in a checkout
    (:func:`selfcause.core.paths.source_checkout`), else the installed wheel's site folder."""
    checkout = source_checkout()
    return checkout if checkout is not None else app_dir().parent.parent  # <site>/selfcause/web


def _default_data_dir() -> Path:
    return shipped_data_dir()


def _default_home() -> Path:
    return home_dir()


class Library(ShippedSolutions, UserStore):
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
        self._shipped_cache: tuple | None = None  # (the folders' listings, their Solutions, problems)
        self._index = StoreIndex(self.store_dir, self._lock)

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

    # --- content (identical files are one entry) -----------------------------------

    def digest(self, solution: str | Solution) -> str:
        """:func:`content_digest` of a solution's file (computed once per file version)."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        if solution.digest:
            return solution.digest
        population = self._cached(Path(solution.path), load_population)
        key = ("digest", solution.path)
        with self._lock:
            hit = self._files.get(key)
            if hit and hit[1][0] is population:
                return hit[1][1]
        value = content_digest(population)
        with self._lock:
            self._files[key] = ((), (population, value))
        return value

    def find_content(self, digest: str) -> Solution | None:
        """The solution whose file holds exactly these genomes (by :func:`content_digest`), or None."""
        for solution in self.solutions():
            try:
                if self.digest(solution) == digest:
                    return solution
            except GenomeFileError:
                continue
        return None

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
            from selfcause.library.exhibits import census_solution

            return census_solution(solution_id, self)
        for solution in self.solutions():
            if solution.id == solution_id:
                return solution
        raise LookupError(f"solution: no solution called {str(solution_id)[:60]!r} in the library")

    def population(self, solution: str | Solution) -> Population:
        """Every genome of a solution's file (a genome file: a population of one)."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        return self._cached(Path(solution.path), load_population)

    def genome(self, solution: str | Solution, member: int | None = None) -> Genome:
        """The genome of a solution (given by id or as a :class:`Solution`): its member ``member``
        (default: the solution's own, the first). Its condition is the solution's (``condition``);
        :meth:`genome_json` writes it into the genome's file."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        found = self._cached(Path(solution.path), load_population)
        return found[solution.index if member is None else member]

    def export(self, solution: str | Solution) -> tuple[str, str]:
        """(file name, JSON text) of what a download of the solution gives: a population's whole file
        (every member, its names and metadata, as uploaded; a renamed one under its new name) or a
        genome file. The file name is made from the solution's name (:func:`file_name`)."""
        if not isinstance(solution, Solution):
            solution = self.get(solution)
        if solution.kind != "population":
            return file_name(solution.name, solution.id), self.genome_json(solution)
        population = self._cached(Path(solution.path), load_population)
        d = population.to_json_dict()
        stored = d.pop("library", None)
        if solution.source != "shipped" and isinstance(stored, dict) and (
                "name" in d or solution.name != stored.get("stored_name")):
            d["name"] = solution.name  # renamed, or the file named itself
        return (file_name(solution.name, solution.id),
                json.dumps(d, indent=1, allow_nan=False, default=float) + "\n")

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
