"""A census recomputed from its own table: every row's genome measured again in its own condition.

    >>> from selfcause.census.recompute import recompute_rows
    >>> rows, genomes, same = recompute_rows("data/census/census.csv", ["data/populations/ancestor.json"])

The runs a census was made from need not be on disk: each row names its genome (``genome_file``,
``genome_index``, beside the table) and its condition, seed and ancestor, which is all a row's
measures depend on. So when the census gains a column or a label, the shipped table is recomputed
from itself, and the columns it had already are checked to come out the same.
"""

from __future__ import annotations

import math
import os
from pathlib import Path

from selfcause.census import CENSUS_COLUMNS, MEAN_COLUMNS, CensusError, read_census
from selfcause.census.runs import _Ancestors, measured_row
from selfcause.genomes.files import load_genome
from selfcause.genomes.types import Genome

KEPT = ("condition", "interference", "lam", "duration", "psi", "generations", "mutation", "seed", "ancestor",
        "genome_file", "genome_index", "run")
"""What a recomputed row takes from the table rather than measuring it again."""


NEW_LABELS = ("needs-only-mean-left", "needs-only-mean-right")
"""Labels added with the mean-replay columns: a table from before them cannot have them."""


def _empty(value) -> bool:
    return value is None or value == "" or (isinstance(value, float) and math.isnan(value))


def _same(a, b) -> bool:
    if _empty(a) or _empty(b):
        return _empty(a) and _empty(b)
    if isinstance(a, float) or isinstance(b, float):
        try:
            return (math.isnan(float(a)) and math.isnan(float(b))) or float(a) == float(b)
        except (TypeError, ValueError):
            return False
    return str(a) == str(b)


def _genome(table_dir: Path, row, number: int) -> Genome:
    """The row's genome, from a file inside the table's folder only."""
    name = str(row["genome_file"])
    path = (table_dir / name).resolve()
    if Path(name).is_absolute() or not path.is_relative_to(table_dir.resolve()):
        raise CensusError(f"row {number}: genome_file {name[:80]!r} is not inside {table_dir}")
    try:
        return load_genome(path, int(row["genome_index"]))
    except (OSError, ValueError, IndexError) as exc:
        raise CensusError(f"row {number}: {exc}") from None


def _ancestors_in_table(table_dir: Path, records: list[dict]) -> dict[str, tuple]:
    """{name: (name, β₀ β₁, orbit profile)} of the ancestors evolved in this census: a population is named
    after its run (``none-lam0-T10-seed3``, :attr:`selfcause.evolution.evolve.EvolveConfig.run_name`) and its
    member 0 is that run's best genome, the row's own."""
    from selfcause.analysis.strategies import motor_profile

    out = {}
    for i, row in enumerate(records):
        if row["condition"] != "ancestor":
            continue
        name = (f"{row['interference']}-lam{float(row['lam']):g}-T{float(row['duration']):g}"
                f"-seed{int(row['seed'])}")
        genome = _genome(table_dir, row, i)
        out[name] = (name, (float(genome.bias[0]), float(genome.bias[1])), motor_profile(genome))
    return out


def recompute_rows(table: str | os.PathLike, ancestors) -> tuple[list[dict], list[Genome], int]:
    """(the rows measured again, their genomes, how many rows kept every column they had).

    ``ancestors`` are the population files the table's ``ancestor`` names refer to (by the
    population's name, or its file's stem); "random" needs none, and an ancestor evolved in the
    same census is found by its own row (:func:`_ancestors_in_table`). A name found nowhere is a
    :class:`CensusError` naming the row, raised before any simulation.
    """
    table = Path(os.fsdecode(table))
    frame = read_census(table)
    lookup = _Ancestors(ancestors)
    records = frame.to_dict("records")
    own = _ancestors_in_table(table.parent, records)
    found = []
    for i, row in enumerate(records):
        name = str(row["ancestor"])
        if name == "random":
            ancestor = ("random", None, None)
        elif name in lookup.by_name:
            ancestor = lookup.by_name[name]
        elif name in own:
            ancestor = own[name]
        else:
            raise CensusError(f"row {i} ({row['run']}): its ancestor {name!r} is none of the --ancestor "
                              f"files ({', '.join(sorted(lookup.by_name)) or 'none given'})")
        found.append((row, _genome(table.parent, row, i), ancestor))
    rows, genomes, same = [], [], 0
    old_columns = [c for c in CENSUS_COLUMNS if c not in MEAN_COLUMNS and c not in KEPT]
    for row, genome, ancestor in found:
        settings = {k: row[k] for k in ("interference", "lam", "duration", "psi", "generations", "mutation",
                                        "seed")}
        new = measured_row(genome, settings, str(row["run"]), ancestor,
                           (str(row["genome_file"]), int(row["genome_index"])))
        had = set(str(row["labels"]).split(";")) - {""}
        kept = set(new["labels"].split(";")) - {""} - (set(NEW_LABELS) - had)
        same += kept == had and all(_same(row[c], new[c]) for c in old_columns if c != "labels")
        rows.append(new)
        genomes.append(genome)
    return rows, genomes, same
