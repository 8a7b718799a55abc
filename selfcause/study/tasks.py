"""A study's Dask tasks, as its workers run them: continue a copied run, and census one finished run.

A study's base runs are sweep runs (:func:`selfcause.sweeps.run.run_one`, the same folder ``selfcause
evolve`` writes). The cells that extend another cell's runs copy each finished run folder into their
own and continue it (:func:`extend_one`: exactly ``selfcause evolve DIR --resume --generations G`` on the
copy). Every finished run is censused by :func:`census_one` on a worker too, its row kept in
``CELL/census/RUN.json`` with the digest of the best genome it was made from, so a study that is run
again measures nothing twice.

Like :mod:`selfcause.sweeps.run`, this module imports numba only inside its tasks.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path

from selfcause.core.atomic import write_bytes_atomic
from selfcause.sweeps.run import (
    StopWhenSet,
    remove_stale_temporaries,
    run_dir,
    timed_attempt,
    use_numba_threads,
)

CENSUS = "census"


def generations_done(folder: str | os.PathLike) -> int:
    """Generations of a finished run (its population.json), 0 if it has not finished."""
    try:
        meta = json.loads((Path(folder) / "population.json").read_bytes())
        return int(meta.get("generations", 0)) if (Path(folder) / "best.json").is_file() else 0
    except (OSError, ValueError, TypeError, AttributeError):
        return 0


def extend_one(source: str, cell_dir: str, name: str, generations: int, threads: int = 1,
               stop_event: str | None = None) -> dict:
    """Copy the finished run ``source`` to ``cell_dir/runs/name`` (once) and continue it to ``generations``.

    The copy is made beside its place and renamed into it, so a killed task leaves either no copy or a
    whole one. Never raises for the run's own error: it is written to the status file and returned.
    """
    use_numba_threads(threads)
    from selfcause.evolution.evolve import continue_run

    folder = Path(run_dir(cell_dir, name))
    if generations_done(folder) >= generations:
        return {"name": name, "status": "done", "skipped": True}

    def attempt():
        if not folder.is_dir():
            if generations_done(source) == 0:
                raise ValueError(f"{source}: the run to extend has not finished")
            folder.parent.mkdir(parents=True, exist_ok=True)
            partial = folder.with_name(f".{name}.copy")
            shutil.rmtree(partial, ignore_errors=True)
            shutil.copytree(source, partial, ignore=shutil.ignore_patterns(".*"))
            partial.rename(folder)
        hook = StopWhenSet(stop_event) if stop_event else None
        if hook is not None and hook.stopped():
            return None
        remove_stale_temporaries(folder)
        return continue_run(folder, generations, hook=hook)

    return timed_attempt(cell_dir, name, attempt)


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def census_path(cell_dir: str, name: str) -> Path:
    return Path(cell_dir) / CENSUS / f"{name}.json"


def cached_row(cell_dir: str, name: str, folder: str) -> dict | None:
    """The census row kept for this run, if it was made from the run's present best genome."""
    try:
        kept = json.loads(census_path(cell_dir, name).read_bytes())
        if kept.get("best_sha256") == _digest(Path(folder) / "best.json"):
            return kept["row"]
    except (OSError, ValueError, KeyError, TypeError, AttributeError):
        pass
    return None


def census_one(folder: str, ancestor: str | None, cell_dir: str, name: str, threads: int = 1) -> dict:
    """The census row of the finished run in ``folder`` (its ancestor: the population file it started
    from, or None for a random start), kept in ``cell_dir/census/name.json``."""
    use_numba_threads(threads)
    from selfcause.census import CensusError
    from selfcause.census.runs import census_rows

    row = cached_row(cell_dir, name, folder)
    if row is not None:
        return row
    best = Path(folder) / "best.json"
    digest = _digest(best)
    try:
        rows, _ = census_rows([folder], [ancestor] if ancestor else [])
    except CensusError as exc:
        raise ValueError(str(exc)) from None
    record = {"best_sha256": digest, "row": rows[0]}
    path = census_path(cell_dir, name)
    path.parent.mkdir(parents=True, exist_ok=True)
    write_bytes_atomic(path, (json.dumps(record, allow_nan=True) + "\n").encode("utf-8"))
    return rows[0]
