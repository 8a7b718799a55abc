"""The solution library: the store of every genome the app knows (its entries: :mod:`selfcause.solutions`;
the cache of their runs: :mod:`selfcause.run_cache`).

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
  files are removed (:mod:`selfcause.library_index`).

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
import json
import os
import re
import secrets
import threading
from pathlib import Path
from typing import Any

from .genome import Genome, Population
from .genome_checks import GenomeFileError
from .genome_files import load_population, parse_population_text, save_genome, save_population
from .library_index import INDEX_FORMAT, StoreIndex, write_index
from .paths import app_dir, home_dir, shipped_data_dir, source_checkout
from .run_cache import cached_simulate, cached_trace, clear_run_cache, genome_digest
from .solutions import (  # the entries this store holds, named here too
    DEFAULT_EVOLUTION_DURATION,
    SOURCES,
    Solution,
    UploadOutcome,
    _checked_condition,
    _clean_name,
    _finite_or_none,
    _now,
    _provenance_text,
    _shipped_order,
    content_digest,
    file_name,
)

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

MAX_UPLOAD_BYTES = 5_000_000
"""Largest upload accepted (a 50-genome population file is about 150 kB)."""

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

    # --- shipped ------------------------------------------------------------------

    @staticmethod
    def _listing(folder: Path) -> tuple:
        """The shipped files of ``folder``: (name, mtime_ns, size) of each ``*.json``, by name."""
        try:
            with os.scandir(folder) as entries:
                files = [(e.name, st.st_mtime_ns, st.st_size) for e in entries
                         if e.name.endswith(".json") and not e.name.startswith(".") and e.is_file()
                         for st in (e.stat(),)]
        except OSError:
            return ()
        return tuple(sorted(files))

    def _shipped(self) -> list[Solution]:
        # Explore asks for a solution two or three times per change; building the list (about 35
        # files' Solutions) took 2-3 ms each time. It is rebuilt when a folder's files change.
        folders = ((self.data_dir, False), (self.exhibits_dir, True), *self._study_exhibits())
        listings = tuple(self._listing(folder) for folder, _ in folders)
        key = (folders, listings)
        with self._lock:
            if self._shipped_cache is not None and self._shipped_cache[0] == key:
                self.problems = list(self._shipped_cache[2])
                return list(self._shipped_cache[1])
        problems, found = [], []
        for (folder, exhibit), listing in zip(folders, listings, strict=True):
            for name, _mtime, _size in listing:
                path = folder / name
                try:
                    population = self._cached(path, load_population)
                except GenomeFileError as exc:
                    problems.append(str(exc))
                    continue
                solution = (self._exhibit(path, population) if exhibit
                            else self._shipped_solution(path, population))
                teaching = exhibit and population.meta.get("study_exhibit") is True
                found.append(((-1, solution.id) if teaching else _shipped_order(solution, exhibit), solution))
        found.sort(key=lambda pair: pair[0])
        solutions = [solution for _, solution in found]
        with self._lock:
            self.problems = problems
            self._shipped_cache = (key, solutions, list(problems))
        return list(solutions)

    def _study_exhibits(self) -> tuple:
        """The shipped studies' exhibits folders (``data/studies/NAME/exhibits``): an avoider that reaches
        10 or more of 12 lights, if a study evolved one, listed first for teaching."""
        studies = self.data_dir.parent / "studies"
        try:
            return tuple((p / "exhibits", True) for p in sorted(studies.iterdir())
                         if (p / "exhibits").is_dir())
        except OSError:
            return ()

    def _exhibit(self, path: Path, population: Population) -> Solution:
        """A census exhibit (data/census/exhibits), named for its label: "sigmoid avoids-left (seed 7)"."""
        meta = population.meta
        solution = self._shipped_solution(path, population)
        bits = [str(meta.get("experiment") or "census exhibit"),
                f"{path.parent.parent.name}/exhibits/{path.name}"]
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
            provenance=", ".join(bits), path=str(path), index=0, members=len(population),
            kind="population")

    # --- user store -----------------------------------------------------------------

    def _store_lock(self):
        """Exclusive access to the user store across threads and processes."""
        return self._index.locked()

    def rebuild_index(self) -> list[dict]:
        """Rebuild ``index.json`` from the genome files of the store (their ``meta["library"]``)."""
        return self._index.rebuild()

    def _user(self) -> list[Solution]:
        records = self._index.records()
        out = []
        for r in records:
            sid = str(r.get("id", ""))
            path = self.store_dir / f"{sid}.json"
            if not _ID_PATTERN.match(sid) or not path.is_file():
                continue
            members = r.get("members")
            if not isinstance(members, int) or isinstance(members, bool) or members < 1:
                members = 1
            kind = r.get("kind") if r.get("kind") in ("genome", "population") else "genome"  # index of before
            out.append(Solution(
                id=sid, name=str(r.get("name") or sid), source=str(r.get("source", "uploaded")),
                condition=_checked_condition(r.get("condition")), fitness=_finite_or_none(r.get("fitness")),
                provenance=str(r.get("provenance", "")), path=str(path), index=0,
                added=str(r.get("added", "")), members=members, kind=kind,
                digest=str(r.get("digest") or "")))
        return out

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
            from .census_exhibits import census_solution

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

    def add_solution(self, genome: Genome, source: str = "evolved", provenance: Any = None, *,
                     name: str | None = None, condition: dict | None = None,
                     fitness: float | None = None, solution_id: str | None = None) -> str:
        """Store a genome in the user store (as a genome file); returns its new id.

        With ``solution_id`` the entry gets that id, and if the store holds it already nothing is
        added (so a publish that is repeated after a crash adds one entry, not two).

        ``provenance`` is a line of text or a dict (``{"job": ..., "seed": ...}``);
        ``condition`` the evolution condition ``{interference, lam, duration}``.
        The genome file is written (atomically) before the index names it.
        """
        if not isinstance(genome, Genome):
            raise GenomeFileError(f"expected a Genome, got {type(genome).__name__}")
        return self._store(genome, source, provenance, name=name, condition=condition, fitness=fitness,
                           solution_id=solution_id)

    def add_population(self, population: Population, source: str = "evolved", provenance: Any = None, *,
                       name: str | None = None, condition: dict | None = None,
                       fitness: float | None = None, solution_id: str | None = None) -> str:
        """Store a whole population (every member, its names and metadata) in the user store, as a
        population file; returns its id. Its genome is member 0; its condition defaults to the
        file's ``condition``, its fitness to the file's ``fitness[0]``. Otherwise as
        :meth:`add_solution`."""
        if not isinstance(population, Population):
            raise GenomeFileError(f"expected a Population, got {type(population).__name__}")
        if fitness is None:
            recorded = population.meta.get("fitness")
            fitness = recorded[0] if isinstance(recorded, list) and recorded else None
        return self._store(population, source, provenance, name=name, condition=condition, fitness=fitness,
                           solution_id=solution_id)

    def _store(self, content: Genome | Population, source: str, provenance: Any, *, name, condition,
               fitness, solution_id) -> str:
        if source not in SOURCES or source == "shipped":
            raise ValueError(f"source: expected uploaded or evolved, got {source!r}")
        is_population = isinstance(content, Population)
        first_genome = content[0] if is_population else content
        own_meta = content.meta
        added = _now()
        fitness = _finite_or_none(fitness if fitness is not None else first_genome.meta.get("fitness"))
        if condition is None:
            condition = own_meta.get("condition") or first_genome.meta.get("condition")
        condition = _checked_condition(condition)
        if solution_id is not None and not _ID_PATTERN.match(solution_id):
            raise ValueError(f"solution id: {solution_id!r} is not a valid id")
        digest = content_digest(content)
        with self._store_lock():
            records = self._index.agreeing_locked()  # a publish repeated after a crash finds its file indexed
            if solution_id is not None and (self.store_dir / f"{solution_id}.json").is_file():
                return solution_id
            sid = solution_id or f"{source}-{secrets.token_hex(4)}"
            while (self.store_dir / f"{sid}.json").exists():  # pragma: no cover - 2^-32
                sid = f"{source}-{secrets.token_hex(4)}"
            fallback = own_meta.get("name") if is_population else first_genome.name
            label = " ".join(str(name or fallback or sid).split())[:80] or sid
            record = {"id": sid, "name": label, "source": source, "condition": condition,
                      "fitness": fitness, "provenance": _provenance_text(provenance), "added": added,
                      "members": len(content) if is_population else 1,
                      "kind": "population" if is_population else "genome", "digest": digest,
                      "stored_name": label}
            path = self.store_dir / f"{sid}.json"
            meta = dict(own_meta)
            meta["library"] = record
            if isinstance(provenance, dict) and "provenance" not in meta:
                meta["provenance"] = provenance
            if is_population:
                stored = Population(list(content), meta=meta)
                save_population(path, stored)
            else:
                stored = Genome.from_arrays(content.tau, content.bias, content.weights, name=label, meta=meta)
                save_genome(path, stored)
            records = [r for r in records if r.get("id") != sid] + [dict(record, file=path.name)]
            write_index(self.store_dir, records)
        return sid

    def store_upload(self, content: bytes | str, filename: str = "<upload>") -> UploadOutcome:
        """Validate an uploaded genome or population file and store it whole (every member, names and
        metadata); a file whose genomes are in the library already (same :func:`content_digest`,
        shipped or not) is not stored again, and the outcome names that entry (``added`` False).

        The entry's name is the file's own (a population's ``name``, a genome's ``name``), else the
        file name without ``.json``. A bad file raises :class:`GenomeFileError` naming the problem,
        and nothing is stored.
        """
        # An upload's name is text from the client, not a path here: basename("a/") is "" (so "<upload>"),
        # Path("a/").name is "a"; splitext("pop.") drops the dot, Path("pop.").stem keeps it (3.11).
        source = os.path.basename(str(filename or "<upload>"))[:100] or "<upload>"  # noqa: PTH119
        size = len(content)
        if size > MAX_UPLOAD_BYTES:
            raise GenomeFileError(f"file too large ({size:,} bytes; the limit is {MAX_UPLOAD_BYTES:,})",
                                  source=source)
        found = _parse_upload(content, source)
        is_genome = isinstance(found, Genome)
        if is_genome:
            meta = {k: v for k, v in found.meta.items() if k != "library"}
            population = Population([Genome.from_arrays(found.tau, found.bias, found.weights,
                                                        name=found.name, meta=meta)])
        else:
            meta = {k: v for k, v in found.meta.items() if k != "library"}
            population = Population(list(found), meta=meta)
        existing = self.find_content(content_digest(population))
        if existing is not None:
            return UploadOutcome(existing.id, existing.name, False, existing.source)
        stem = os.path.splitext(source)[0] if source != "<upload>" else "upload"  # noqa: PTH122 (see source)
        provenance = f"uploaded as {source} on {_now()[:10]}"
        if is_genome:
            genome = population[0]
            sid = self.add_solution(genome, "uploaded", provenance, name=genome.name or stem)
        else:
            sid = self.add_population(population, "uploaded", provenance, name=meta.get("name") or stem)
        return UploadOutcome(sid, self.get(sid).name, True)

    def add_upload(self, content: bytes | str, filename: str = "<upload>") -> str:
        """:meth:`store_upload`, returning the entry's id (the existing one for a file stored before)."""
        return self.store_upload(content, filename).id

    def _user_solution(self, solution_id: str, doing: str) -> Solution:
        solution = self.get(solution_id)
        if solution.source == "shipped":
            raise ValueError(f"{solution.name} is shipped with the project and cannot be {doing}")
        if solution.source not in SOURCES or not solution.path.startswith(str(self.store_dir)):
            raise ValueError(f"{solution.name} is not in your library and cannot be {doing}")
        return solution

    def rename(self, solution_id: str, name: str) -> Solution:
        """Give a user solution a new name (in the index and in its file); shipped ones keep theirs.
        Returns the renamed solution; a bad name is a one-line ValueError."""
        label = _clean_name(name)
        return self._rewrite(self._user_solution(solution_id, "renamed"), name=label)

    def set_condition(self, solution_id: str, interference: str, lam: float, duration: float,
                      psi: str = "") -> Solution:
        """Record the condition a user solution was evolved under (in the index and in its file), for
        a genome that came without one: its pages then open it in that condition, and T is the
        evolution trial's. Returns the solution; a bad value is a one-line ValueError."""
        from .sim import Condition  # imported here: numba loads on first use only

        solution = self._user_solution(solution_id, "given a condition")
        condition = Condition(interference=interference, lam=lam, duration=duration, psi=psi or "").record()
        return self._rewrite(solution, condition=condition)

    def _rewrite(self, solution: Solution, **changes) -> Solution:
        """A user solution's index record and its file's copy of it, with these fields changed."""
        record = {**solution.to_record(), **changes}
        record.pop("file", None)
        with self._store_lock():
            records = self._index.agreeing_locked()
            path = Path(solution.path)
            content = load_population(path)
            if solution.kind == "population":
                meta = dict(content.meta)
                meta["library"] = {**(meta.get("library") or {}), **record}
                save_population(path, Population(list(content), meta=meta))
            else:
                genome = content[0]
                meta = dict(genome.meta)
                meta["library"] = {**(meta.get("library") or {}), **record}
                save_genome(path, Genome.from_arrays(genome.tau, genome.bias, genome.weights,
                                                     name=changes.get("name", genome.name), meta=meta))
            # the index holds what the file now carries, as a rebuild from the files would
            stored = dict(meta["library"], file=path.name)
            write_index(self.store_dir, [stored if r.get("id") == solution.id else r for r in records])
        return self.get(solution.id)

    def remove(self, solution_id: str) -> None:
        """Delete a user solution (shipped ones cannot be removed)."""
        solution = self._user_solution(solution_id, "removed")
        with self._store_lock():
            records = self._index.agreeing_locked()
            # the file first: killed before the index is written, the index disagrees with the files
            # and is rebuilt without it (the other way round, the rebuild would bring it back)
            with contextlib.suppress(FileNotFoundError):
                Path(solution.path).unlink()
            write_index(self.store_dir, [r for r in records if r.get("id") != solution_id])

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


def _parse_upload(content: bytes | str, source: str) -> Genome | Population:
    """The genome or the population an upload holds (a GenomeFileError naming ``source`` if neither)."""
    from .genome_files import _parse_any

    parse_population_text(content, source)  # the checks, and their messages naming the file
    return _parse_any(content)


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
