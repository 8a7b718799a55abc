"""The user store: adding, renaming, re-conditioning and removing the user's solutions.

One genome or population file each under ``$SELFCAUSE_HOME/library``, written atomically, each
carrying its own index record under ``meta["library"]``, beside an index ``index.json``
(:mod:`selfcause.library.index`) written after the file, so a writer killed between the two leaves
an index that disagrees with the files and is rebuilt from them.
"""

from __future__ import annotations

import contextlib
import os
import re
import secrets
from pathlib import Path
from typing import Any

from selfcause.core.checked import finite_or_none
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import (
    _parse_any,
    load_population,
    parse_population_text,
    save_genome,
    save_population,
)
from selfcause.genomes.types import Genome, Population
from selfcause.library.index import write_index
from selfcause.library.solutions import (
    SOURCES,
    Solution,
    UploadOutcome,
    _checked_condition,
    _clean_name,
    _now,
    _provenance_text,
    content_digest,
)

__all__ = ["MAX_UPLOAD_BYTES", "UserStore"]

MAX_UPLOAD_BYTES = 5_000_000
"""Largest upload accepted (a 50-genome population file is about 150 kB)."""

_ID_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,79}$")


class UserStore:
    """The user store of :class:`selfcause.library.Library`, mixed into it. Uses the library's
    ``store_dir``, ``_index`` (:class:`~selfcause.library.index.StoreIndex`), ``get`` and
    ``find_content``."""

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
                condition=_checked_condition(r.get("condition")), fitness=finite_or_none(r.get("fitness")),
                provenance=str(r.get("provenance", "")), path=str(path), index=0,
                added=str(r.get("added", "")), members=members, kind=kind,
                digest=str(r.get("digest") or "")))
        return out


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
        fitness = finite_or_none(fitness if fitness is not None else first_genome.meta.get("fitness"))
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
        from selfcause.model.sim import Condition  # imported here: numba loads on first use only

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


def _parse_upload(content: bytes | str, source: str) -> Genome | Population:
    """The genome or the population an upload holds (a GenomeFileError naming ``source`` if neither)."""
    parse_population_text(content, source)  # the checks, and their messages naming the file
    return _parse_any(content)
