"""The shipped solutions: the data folder's population files and the exhibits beside them.

One solution per file of ``data/populations`` (its id the file's stem, its genome the first member,
its condition, fitness and provenance from the file's metadata), then the census exhibits
(``data/census/exhibits``) and the shipped studies' (``data/studies/NAME/exhibits``), a study's
avoider that reaches 10 or more lights first, for teaching.
"""

from __future__ import annotations

import dataclasses
import os
from pathlib import Path

from selfcause.core.checked import finite_or_none
from selfcause.genomes.checks import GenomeFileError
from selfcause.genomes.files import load_population
from selfcause.genomes.types import Population
from selfcause.library.solutions import Solution, _checked_condition, _shipped_order

__all__ = ["ShippedSolutions"]


class ShippedSolutions:
    """The shipped part of :class:`selfcause.library.Library`, mixed into it: the listing of its
    ``data_dir`` and ``exhibits_dir`` (and the studies' exhibits), rebuilt only when their files
    change. Uses the library's ``_lock``, ``_cached`` (files read once per version), ``problems``
    and ``_shipped_cache``."""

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
        fitness = finite_or_none(fitness[0]) if isinstance(fitness, list) and fitness else None
        if fitness is None:
            fitness = finite_or_none(population[0].meta.get("fitness"))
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
