"""Census tables the app can show, and their exhibits as library solutions.

* :func:`census_tables`: the shipped census (``data/census/census.csv``) and every sweep's
  (``$SELFCAUSE_HOME/sweeps/NAME/census.csv``), by key;
* :func:`census_solution`: row ROW of census KEY as a library Solution, id ``census.KEY.ROW``
  (any census run can be opened on Explore in its own condition);
* :func:`exhibits` / :func:`write_exhibits`: per condition and label, the fittest run earning it,
  written as a named single-member population file the library lists beside the paper's solutions
  (replacing only earlier exhibits, never another file: :func:`is_census_exhibit`).

A row's genome is opened only from beside its table (:mod:`selfcause.census.checks`).
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
from pathlib import Path

import numpy as np

from selfcause.census import LABELS, CensusError, by_condition, natural_key, read_census, row_condition
from selfcause.census.checks import checked_row, genome_beside
from selfcause.genomes.files import load_genome, load_population, save_population
from selfcause.genomes.types import Genome, Population

# --- exhibits --------------------------------------------------------------------------------


def exhibits(frame) -> list[dict]:
    """For every (condition, label) that any row earned, the fittest such row (lowest fitness).

    Returns dicts with ``condition``, ``label``, ``count`` (rows of that
    condition earning it), ``total`` (rows of that condition), ``row`` (the row) and ``index`` (its
    label in the frame).
    """
    out = []
    for condition, part in by_condition(frame):
        for label in LABELS:
            has = part[part["labels"].map(lambda text, lab=label: lab in text.split(";"))]
            if len(has):
                best = has.sort_values(["fitness", "seed"], kind="stable").iloc[0]
                out.append(
                    {
                        "condition": condition,
                        "label": label,
                        "count": len(has),
                        "total": len(part),
                        "row": best.to_dict(),
                        "index": best.name,
                    }
                )
    return out




def exhibit_name(row: dict, label: str) -> str:
    """'sigmoid avoids-left (seed 7)', with the mutation or ancestor where they are not the defaults."""
    from selfcause.evolution.ga import MUTATION

    bits = [f"seed {int(row['seed'])}"]
    if not np.isclose(float(row["mutation"]), MUTATION):
        bits.append(f"mutation {float(row['mutation']):g}")
    if row["ancestor"] not in ("ancestor", "random"):
        bits.append(f"from {row['ancestor']}")
    return f"{row['condition']} {label} ({', '.join(bits)})"


def _file_safe(row) -> str:
    """The condition as a file name: a custom ψ's expression (any characters, even ``/``) by its digest."""
    psi = row.get("psi") if hasattr(row, "get") else None
    if isinstance(psi, str) and psi:
        return "custom-" + hashlib.sha256(psi.encode("utf-8")).hexdigest()[:10]
    return str(row["condition"])


EXHIBIT_MARK = "census exhibit: "
"""How an exhibit file's ``experiment`` begins: what marks a file as a census exhibit, the only kind
:func:`write_exhibits` replaces or removes."""
_LARGEST_EXHIBIT = 1_000_000
"""An exhibit file is about 5 kB; a larger file is never read to find out whether it is one."""


def is_census_exhibit(path: str | os.PathLike) -> bool:
    """Whether ``path`` is a census exhibit (as :func:`write_exhibits` writes them): a regular file (not
    a symlink) of one genome whose metadata names its label and run, its ``experiment`` beginning
    ``census exhibit: ``. Anything else (a run's best.json, a checkpoint, notes) is not."""
    from selfcause.genomes.checks import GenomeFileError
    from selfcause.genomes.files import load_population

    path = Path(path)
    try:
        st = path.lstat()
    except OSError:
        return False
    if not stat.S_ISREG(st.st_mode) or st.st_size > _LARGEST_EXHIBIT:
        return False
    try:
        population = load_population(path)
    except GenomeFileError:
        return False
    meta = population.meta
    return (len(population) == 1 and str(meta.get("experiment", "")).startswith(EXHIBIT_MARK)
            and meta.get("label") in LABELS and isinstance(meta.get("run"), str))


def write_exhibits(frame, census_dir: str | os.PathLike, out_dir: str | os.PathLike,
                   genomes: dict | None = None) -> list[Path]:
    """Write one single-member population file per exhibit into ``out_dir``; returns their paths.

    Only census exhibits (:func:`is_census_exhibit`) are replaced, and those of an earlier census
    that this one does not earn are removed; every other file in ``out_dir`` is left as it is. An
    exhibit's name held by another kind of file is a :class:`CensusError`, raised before anything is
    written. Each row's genome is read from ``genome_file`` inside ``census_dir`` (the table's
    folder; :func:`~selfcause.census.checks.genome_beside`), or taken from ``genomes`` ({frame
    index: Genome}) when given. Each file's metadata names the exhibit and records its condition, so
    the library lists it as a shipped solution.
    """
    return write_planned(plan_exhibits(frame, census_dir, out_dir, genomes), out_dir)


def plan_exhibits(frame, census_dir: str | os.PathLike, out_dir: str | os.PathLike,
                  genomes: dict | None = None) -> list[tuple[Path, Population]]:
    """(path, population) of every exhibit :func:`write_exhibits` writes, every check done (a row's
    values and genome, a name held by another file) and nothing written yet."""
    out_dir = Path(out_dir)
    planned = [(out_dir / f"{_file_safe(ex['row'])}-{ex['label']}.json", _exhibit(ex, census_dir, genomes))
               for ex in exhibits(frame)]
    for path, _ in planned:
        if (path.exists() or path.is_symlink()) and not is_census_exhibit(path):
            raise CensusError(f"{path}: exists and is not a census exhibit, so it is not replaced (move it, "
                              f"or write the exhibits into another folder)")
    return planned


def write_planned(planned: list[tuple[Path, Population]], out_dir: str | os.PathLike) -> list[Path]:
    """Write :func:`plan_exhibits`' files into ``out_dir`` (each atomically), then remove the census
    exhibits there that are not among them; returns the paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    for path, population in planned:
        save_population(path, population)
    written = [path for path, _ in planned]
    for old in sorted(out_dir.glob("*.json")):
        if old not in written and is_census_exhibit(old):
            old.unlink()
    return written


def _exhibit(ex: dict, census_dir, genomes: dict | None) -> Population:
    """The population file of one exhibit: its run's genome, named for its label, with its record."""
    row = ex["row"]
    where = f"census row {ex['index']} ({row.get('run')})"
    checked = checked_row(row, where)
    if genomes is not None:
        genome = genomes[ex["index"]]
    else:
        path = genome_beside(census_dir, row["genome_file"], where)
        try:
            genome = load_genome(path, checked["genome_index"])
        except ValueError as exc:
            raise CensusError(f"{where}: {exc}") from None
    name = exhibit_name(row, ex["label"])
    meta = {
        "name": name,
        "experiment": f"{EXHIBIT_MARK}{ex['label']}, earned by {ex['count']} of "
        f"{ex['total']} {row['condition']} runs",
        "condition": row_condition(row),
        "seed": checked["seed"],
        "generations": checked["generations"],
        "mutation": checked["mutation"],
        "from": row["ancestor"],
        "run": row["run"],
        "label": ex["label"],
        "fitness_lights": "clock",
        "fitness": [float(row["fitness"])],
    }
    member = Genome.from_arrays(genome.tau, genome.bias, genome.weights, name=name)
    return Population([member], meta)


# --- census tables the app can show ------------------------------------------------------------

SHIPPED_KEY = "shipped"
"""The key of the shipped census (``data/census/census.csv``)."""
_KEY_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,79}$")


def census_tables(home: str | os.PathLike | None = None) -> dict[str, Path]:
    """{key: table path} of every census the app can show: the shipped one, the shipped studies', then
    each sweep's.

    A shipped study's table is ``data/studies/NAME/study.csv`` (the census rows of its runs, with their
    cells), key NAME. A sweep's census is ``$SELFCAUSE_HOME/sweeps/NAME/census.csv`` (or
    ``.parquet``), key NAME, as ``selfcause census DIR --out DIR/census.csv`` writes it.
    """
    from selfcause.core.paths import home_dir, shipped_census_dir, shipped_studies_dir

    tables = {}
    shipped = shipped_census_dir() / "census.csv"
    if shipped.is_file():
        tables[SHIPPED_KEY] = shipped
    studies = shipped_studies_dir()
    if studies.is_dir():
        for folder in sorted(studies.iterdir(), key=lambda p: natural_key(p.name)):
            if (folder / "study.csv").is_file() and _KEY_PATTERN.match(folder.name) \
                    and folder.name != SHIPPED_KEY:
                tables[folder.name] = folder / "study.csv"
    sweeps = Path(home) / "sweeps" if home is not None else home_dir() / "sweeps"
    if sweeps.is_dir():
        for folder in sorted(sweeps.iterdir(), key=lambda p: natural_key(p.name)):
            for name in ("census.csv", "census.parquet"):
                if (
                    (folder / name).is_file()
                    and _KEY_PATTERN.match(folder.name)
                    and folder.name not in tables
                    and folder.name != SHIPPED_KEY
                ):
                    tables[folder.name] = folder / name
                    break
    return tables




def census_solution(solution_id: str, library):
    """The library Solution for ``census.KEY.ROW``: row ROW (0-based) of census KEY's table."""
    from selfcause.library.solutions import Solution, _checked_condition

    parts = solution_id.split(".")
    if len(parts) != 3 or not parts[2].isdigit():
        raise LookupError(f"solution: {solution_id[:60]!r} is not a census run (census.KEY.ROW)")
    key, row = parts[1], int(parts[2])
    tables = census_tables(library.home)
    if key not in tables:
        raise LookupError(f"solution: no census called {key[:40]!r}")
    frame = read_census(tables[key])
    if not 0 <= row < len(frame):
        raise LookupError(f"solution: census {key} has no row {row} (it has {len(frame)})")
    r = frame.iloc[row]
    where = f"census {key}, row {row}"
    try:
        checked = checked_row(r, where)
        path = genome_beside(tables[key].parent, r["genome_file"], where)
        members = len(library._cached(path, load_population))
    except ValueError as exc:  # a CensusError, or the genome file's own GenomeFileError
        raise LookupError(f"solution: {exc}" if str(exc).startswith(where) else f"solution: {where}: {exc}") \
            from None
    if checked["genome_index"] >= members:
        raise LookupError(f"solution: {where}: genome_index {checked['genome_index']} is out of range for "
                          f"{r['genome_file']} ({members} genomes)")
    labels = str(r["labels"]).replace(";", ", ") or "no label"
    return Solution(
        id=solution_id,
        name=f"{r['run']} ({key} census)",
        source="census",
        condition=_checked_condition(checked["condition"]),
        fitness=checked["fitness"],
        path=str(path),
        index=checked["genome_index"],
        provenance=f"census {key}, row {row}: {r['condition']}, seed {checked['seed']}, mutation "
        f"{checked['mutation']:g}, from {r['ancestor']}; {labels}",
    )
