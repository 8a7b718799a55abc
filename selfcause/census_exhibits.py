"""Census tables the app can show, and their exhibits as library solutions.

* :func:`census_tables`: the shipped census (``data/census/census.csv``) and every sweep's
  (``$SELFCAUSE_HOME/sweeps/NAME/census.csv``), by key;
* :func:`census_solution`: row ROW of census KEY as a library Solution, id ``census.KEY.ROW``
  (any census run can be opened on Explore in its own condition);
* :func:`exhibits` / :func:`write_exhibits`: per condition and label, the fittest run earning it,
  written as a named single-member population file the library lists beside the paper's solutions.
"""

from __future__ import annotations

import hashlib
import os
import re
from pathlib import Path

import numpy as np

from .census import LABELS, by_condition, natural_key, read_census, row_condition
from .genome import Genome, Population, load_genome, save_population

# --- exhibits --------------------------------------------------------------------------------


def exhibits(frame) -> list[dict]:
    """For every (condition, label) that any row earned, the fittest such row (lowest fitness).

    Returns dicts with ``condition``, ``label``, ``count`` (rows of that
    condition earning it), ``total`` (rows of that condition) and ``row`` (the row).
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
                    }
                )
    return out




def exhibit_name(row: dict, label: str) -> str:
    """'sigmoid avoids-left (seed 7)', with the mutation or ancestor where they are not the defaults."""
    from .ga import MUTATION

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


def write_exhibits(frame, census_dir: str | os.PathLike, out_dir: str | os.PathLike) -> list[Path]:
    """Write one single-member population file per exhibit into ``out_dir`` (its old files replaced).

    ``census_dir`` is the folder the table's genome_file paths are relative to.
    Each file's metadata names the exhibit and records its condition, so the
    library lists it as a shipped solution.
    """
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for ex in exhibits(frame):
        row = ex["row"]
        genome = load_genome(Path(census_dir) / row["genome_file"], int(row["genome_index"]))
        name = exhibit_name(row, ex["label"])
        stem = f"{_file_safe(row)}-{ex['label']}"
        meta = {
            "name": name,
            "experiment": f"census exhibit: {ex['label']}, earned by {ex['count']} of "
            f"{ex['total']} {row['condition']} runs",
            "condition": row_condition(row),
            "seed": int(row["seed"]),
            "generations": int(row["generations"]),
            "mutation": float(row["mutation"]),
            "from": row["ancestor"],
            "run": row["run"],
            "label": ex["label"],
            "fitness_lights": "clock",
            "fitness": [float(row["fitness"])],
        }
        member = Genome.from_arrays(genome.tau, genome.bias, genome.weights, name=name)
        path = out_dir / f"{stem}.json"
        save_population(path, Population([member], meta))
        written.append(path)
    for old in out_dir.glob("*.json"):
        if old not in written:
            old.unlink()
    return written


# --- census tables the app can show ------------------------------------------------------------

SHIPPED_KEY = "shipped"
"""The key of the shipped census (``data/census/census.csv``)."""
_KEY_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_-]{0,79}$")


def census_tables(home: str | os.PathLike | None = None) -> dict[str, Path]:
    """{key: table path} of every census the app can show: the shipped one, then each sweep's.

    A sweep's census is ``$SELFCAUSE_HOME/sweeps/NAME/census.csv`` (or ``.parquet``), key NAME,
    as ``selfcause census DIR --out DIR/census.csv`` writes it.
    """
    from .paths import home_dir, shipped_census_dir

    tables = {}
    shipped = shipped_census_dir() / "census.csv"
    if shipped.is_file():
        tables[SHIPPED_KEY] = shipped
    sweeps = Path(home) / "sweeps" if home is not None else home_dir() / "sweeps"
    if sweeps.is_dir():
        for folder in sorted(sweeps.iterdir(), key=lambda p: natural_key(p.name)):
            for name in ("census.csv", "census.parquet"):
                if (
                    (folder / name).is_file()
                    and _KEY_PATTERN.match(folder.name)
                    and folder.name != SHIPPED_KEY
                ):
                    tables[folder.name] = folder / name
                    break
    return tables




def census_solution(solution_id: str, library):
    """The library Solution for ``census.KEY.ROW``: row ROW (0-based) of census KEY's table."""
    from .solutions import Solution, _checked_condition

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
    path = tables[key].parent / str(r["genome_file"])
    labels = str(r["labels"]).replace(";", ", ") or "no label"
    return Solution(
        id=solution_id,
        name=f"{r['run']} ({key} census)",
        source="census",
        condition=_checked_condition(row_condition(r)),
        fitness=float(r["fitness"]),
        path=str(path),
        index=int(r["genome_index"]),
        provenance=f"census {key}, row {row}: {r['condition']}, seed {int(r['seed'])}, mutation "
        f"{float(r['mutation']):g}, from {r['ancestor']}; {labels}",
    )
