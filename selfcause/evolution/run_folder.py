"""A run folder on disk: what :func:`selfcause.evolution.evolve.evolve` writes and reads back.

A run folder holds:

* ``checkpoint.json`` (``selfcause.checkpoint/2``): the run's settings (its *record*, see
  :func:`selfcause.evolution.evolve.run_record`) and the GA state (population arrays as JSON floats, which
  read back exactly, the generator's ``bit_generator.state`` and the generation count; for a
  record with ``"optimizer": "cmaes"``, CMA-ES's state, :class:`selfcause.evolution.cmaes.CMAState`), so its
  size does not grow with the run. ``selfcause.checkpoint/1`` files (the whole history inside)
  still resume.
* ``history.csv``: one row per generation (:data:`selfcause.evolution.ga.HISTORY_FIELDS`). Each checkpoint
  first appends (and syncs) the rows since the last one, then names their count, so the cost of a
  generation does not grow with the run and the file also shows a run in progress. A resume reads
  the checkpoint's rows from it and cuts off any written after that checkpoint.
* ``population.json`` (``selfcause.population/1``) and ``best.json``, written when the run
  completes: the final population sorted best-first by the mean fitness on the 12 clock lights in
  the run's own condition and duration, and its first member. These files hold no wall-clock times.
"""

from __future__ import annotations

import csv
import errno
import hashlib
import io
import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from selfcause.core.regular_file import HISTORY_LIMIT, JSON_LIMIT, read_regular_file
from selfcause.evolution.checkpoint_check import check_checkpoint
from selfcause.evolution.ga import HISTORY_FIELDS, GAState, GenerationStats
from selfcause.genomes.files import save_genome, save_population
from selfcause.genomes.files import write_atomic as _write_atomic
from selfcause.genomes.types import Genome, Population

if TYPE_CHECKING:  # sim loads numba; it is imported where a run is scored
    from selfcause.model.sim import Condition

__all__ = [
    "BEST_FILE",
    "CHECKPOINT_FILE",
    "CHECKPOINT_FORMAT",
    "HISTORY_FILE",
    "POPULATION_FILE",
    "RUN_FILES",
    "RunFolderError",
    "check_same",
    "checkpoint_generation",
    "finish_run",
    "has_checkpoint",
    "history_csv",
    "make_run_folder",
    "population_digest",
    "prepare_run_folder",
    "read_checkpoint",
    "read_json",
    "record_condition",
    "rewrite_history",
    "run_exists",
    "write_checkpoint",
]

CHECKPOINT_FORMAT = "selfcause.checkpoint/2"
"""The checkpoint written now: settings and GA state; the history lives in history.csv."""
OLD_CHECKPOINT_FORMAT = "selfcause.checkpoint/1"
"""The checkpoint of earlier versions (the whole history inside), still read for a resume."""

CHECKPOINT_FILE = "checkpoint.json"
HISTORY_FILE = "history.csv"
POPULATION_FILE = "population.json"
BEST_FILE = "best.json"
RUN_FILES = (CHECKPOINT_FILE, HISTORY_FILE, POPULATION_FILE, BEST_FILE)


class RunFolderError(ValueError):
    """A run folder cannot be used as asked: it holds another run, or none to resume, or a bad checkpoint."""



def population_digest(tau: np.ndarray, bias: np.ndarray, weights: np.ndarray) -> str:
    """SHA-256 of a population's arrays (little-endian float64, τ then β then ω): what a run records
    of its start population, so a census can find a run's ancestor by content."""
    h = hashlib.sha256()
    for array in (tau, bias, weights):
        h.update(np.ascontiguousarray(array, dtype="<f8").tobytes())
    return h.hexdigest()



def record_condition(record: dict) -> Condition:
    """The Condition a run's record describes (a custom ψ by its expression)."""
    from selfcause.model.sim import Condition

    return Condition(record["interference"], record["lam"], record["duration"], psi=record.get("psi", ""))



# --- checkpoints ----------------------------------------------------------------------


def _in(out_dir: str | os.PathLike, name: str) -> str:
    """The file ``name`` in ``out_dir``, spelled as messages and errors show it: ``out_dir`` as the user
    gave it (``./run/``), which ``Path`` would normalise (``run``)."""
    return os.path.join(out_dir, name)  # noqa: PTH118 - the text shown, see above


def run_exists(out_dir: str | os.PathLike) -> bool:
    """True if ``out_dir`` holds (part of) a run: a checkpoint, history or population file."""
    return any((Path(out_dir) / name).exists() for name in RUN_FILES)


def has_checkpoint(out_dir: str | os.PathLike) -> bool:
    """True if ``out_dir`` holds a checkpoint that :func:`selfcause.evolution.evolve.evolve` with resume=True
    can continue."""
    return (Path(os.fsdecode(out_dir)) / CHECKPOINT_FILE).is_file()


def checkpoint_generation(out_dir: str | os.PathLike) -> int:
    """The generation ``out_dir``'s checkpoint holds (what a resume starts from)."""
    return read_checkpoint(out_dir)[1].generation


def make_run_folder(out_dir: str, record: dict, state: GAState) -> None:
    """Start a new run in ``out_dir`` (created if needed; it must not hold a run): the history's
    header and the first checkpoint."""
    prepare_run_folder(out_dir)
    _write_atomic(_in(out_dir, HISTORY_FILE), _history_header())
    write_checkpoint(out_dir, record, state, [], 0)


def prepare_run_folder(out_dir: str) -> None:
    """``out_dir`` made ready for a new run: created if needed; RunFolderError if it holds a run or
    cannot be one. (:func:`selfcause.evolution.evolve.evolve` calls it before it locks the folder, and again,
    through :func:`make_run_folder`, once it holds the lock.)"""
    if run_exists(out_dir):
        raise RunFolderError(f"{out_dir}: holds a run already; continue it with --resume "
                             f"or choose another --out")
    if Path(out_dir).exists() and not Path(out_dir).is_dir():
        raise RunFolderError(f"{out_dir}: exists and is not a folder")
    if not os.fsdecode(out_dir):  # os.makedirs("") failed; Path("") is the current folder
        raise RunFolderError(f"{out_dir}: cannot create the folder ({os.strerror(errno.ENOENT)})")
    try:
        Path(out_dir).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise RunFolderError(f"{out_dir}: cannot create the folder ({exc.strerror or exc})") from None


def rewrite_history(out_dir: str, history: list[GenerationStats]) -> None:
    """history.csv as exactly these rows (a resume: an old-format run's history moves out of its
    checkpoint, and rows a crash left after the last checkpoint go)."""
    _write_atomic(_in(out_dir, HISTORY_FILE), history_csv(history))


def read_json(path: str | os.PathLike, missing: Callable[[], Exception],
              unreadable: Callable[[Exception], Exception], limit: int = JSON_LIMIT) -> Any:
    """The JSON value in the file ``path``; raises ``missing()`` if there is none, and
    ``unreadable(exc)`` if it cannot be read or parsed, or is not a regular file of at most
    ``limit`` bytes (:func:`selfcause.core.regular_file.read_regular_file`: a FIFO is never opened)."""
    try:
        return json.loads(read_regular_file(path, limit))
    except FileNotFoundError:
        raise missing() from None
    except OSError as exc:
        if exc.filename is not None:  # as given: Path.open reports it normalised (no "./")
            exc.filename = os.fsdecode(path)
        raise unreadable(exc) from None
    except (ValueError, RecursionError) as exc:
        raise unreadable(exc) from None


def _dumps(value: Any) -> bytes:
    return (json.dumps(value, allow_nan=False, separators=(",", ":")) + "\n").encode("utf-8")


def write_checkpoint(out_dir: str, record: dict, state: GAState, history: list[GenerationStats],
                      written: int) -> int:
    """Append history[written:] to history.csv (synced), then atomically write the checkpoint that
    counts those rows; returns the rows now in the file. A crash in between leaves rows the
    checkpoint does not count, which a resume cuts off."""
    rows = history[written:]
    if rows:
        with Path(_in(out_dir, HISTORY_FILE)).open("ab") as fh:
            fh.write(_history_lines(rows))
            fh.flush()
            os.fsync(fh.fileno())
    checkpoint = {"format": CHECKPOINT_FORMAT, "config": record, "state": state.to_json_dict(),
                  "history_rows": len(history)}
    _write_atomic(_in(out_dir, CHECKPOINT_FILE), _dumps(checkpoint))
    return len(history)


def _read_history(out_dir: str, rows: int) -> list[GenerationStats]:
    """The first ``rows`` rows of history.csv (what a checkpoint counts); rows after them are ignored."""
    path = _in(out_dir, HISTORY_FILE)
    try:
        lines = read_regular_file(path, HISTORY_LIMIT).split(b"\n")
    except OSError as exc:
        raise RunFolderError(f"{path}: cannot read the run's history ({exc.strerror or exc})") from None
    header = ",".join(HISTORY_FIELDS).encode()
    if lines[0] != header:
        raise RunFolderError(f"{path}: not a selfcause history (its first line is not {header.decode()})")
    complete = len(lines) - 2  # the header, and what follows the last newline
    if complete < rows:
        raise RunFolderError(f"{path}: damaged history ({max(complete, 0)} generations for a checkpoint "
                             f"at generation {rows})")
    history = []
    try:
        for number, line in enumerate(lines[1:rows + 1], start=1):
            cells = line.decode("ascii").split(",")
            stats = GenerationStats(int(cells[0]), *map(float, cells[1:]))
            if stats.generation != number or len(cells) != len(HISTORY_FIELDS):
                raise ValueError(f"row {number} is {line.decode('ascii', 'replace')!r}")
            history.append(stats)
    except (ValueError, TypeError) as exc:
        raise RunFolderError(f"{path}: damaged history ({exc})") from None
    return history



def read_checkpoint(out_dir: str | os.PathLike) -> tuple[dict, GAState, list[GenerationStats]]:
    """(the run's record of settings, its GA state, its history so far) from ``out_dir``'s checkpoint
    (and, for a ``selfcause.checkpoint/2`` file, the history.csv rows it counts)."""
    out_dir = os.fsdecode(out_dir)
    path = _in(out_dir, CHECKPOINT_FILE)
    data = read_json(path, lambda: RunFolderError(f"{out_dir}: no {CHECKPOINT_FILE} to resume from"),
                     lambda exc: RunFolderError(f"{path}: cannot read the checkpoint ({exc})"))
    if not isinstance(data, dict) or data.get("format") not in (CHECKPOINT_FORMAT, OLD_CHECKPOINT_FORMAT):
        raise RunFolderError(f"{path}: not a {CHECKPOINT_FORMAT} file")
    try:
        record = dict(data["config"])
        state = _state_from_json(record, data["state"])
        if data["format"] == OLD_CHECKPOINT_FORMAT:
            history = [GenerationStats(int(r[0]), *map(float, r[1:])) for r in data["history"]]
        else:
            rows = data["history_rows"]
            if isinstance(rows, bool) or not isinstance(rows, int) or rows != state.generation:
                raise ValueError(f"history_rows {rows!r} for generation {state.generation}")
        check_checkpoint(record, state)  # as strictly as a genome file: names the field at fault
    except (KeyError, TypeError, ValueError, OverflowError) as exc:
        raise RunFolderError(f"{path}: damaged checkpoint ({exc})") from None
    if data["format"] == CHECKPOINT_FORMAT:
        history = _read_history(out_dir, rows)
    if len(history) != state.generation:
        raise RunFolderError(f"{path}: damaged checkpoint (history of {len(history)} generations "
                             f"for generation {state.generation})")
    return record, state, history


def _state_from_json(record: dict, d: dict):
    """The optimizer's state a checkpoint holds: the GA's, or CMA-ES's for a record naming it."""
    optimizer = record.get("optimizer", "microbial")
    if optimizer == "cmaes":
        from selfcause.evolution.cmaes import CMAState

        return CMAState.from_json_dict(d)
    if optimizer != "microbial":
        raise ValueError(f"unknown optimizer {optimizer!r}")
    return GAState.from_json_dict(d)


_FLAG_OF = {"interference": "--interference", "lam": "--lam", "duration": "--duration",
            "generations": "--generations", "seed": "--seed", "population_size": "--population-size",
            "mutation": "--mutation", "from": "--from", "from_sha256": "--from (contents)", "name": "name",
            "psi": "--psi", "optimizer": "--optimizer"}


def check_same(out_dir: str, saved: dict, record: dict) -> None:
    """Refuse to resume with other settings; more generations than before extend the run.

    Extending is exact: a generation does not depend on how many follow it, so a run of 200
    continued to 300 writes the very files of a run of 300 (the checkpoint records the new total).
    """
    for key in record:
        if key == "generations" and isinstance(saved.get(key), int) and record[key] >= saved[key]:
            continue
        if key == "generations" and isinstance(saved.get(key), int):
            raise RunFolderError(
                f"{out_dir}: the checkpoint's run has --generations {saved[key]}, not {record[key]}; "
                f"resume with --generations {saved[key]}, or more to extend it")
        old = saved.get(key, "microbial") if key == "optimizer" else saved.get(key)  # GA records omit it
        if old != record[key]:
            raise RunFolderError(
                f"{out_dir}: the checkpoint's run has {_FLAG_OF.get(key, key)} {_show(old)}, "
                f"not {_show(record[key])}; resume with the settings of the original run")


def _show(value: Any) -> str:
    if isinstance(value, str) and len(value) == 64:  # a digest
        return value[:12] + "..."
    return repr(value) if isinstance(value, str) else f"{value}"



# --- output files -------------------------------------------------------------------


def history_csv(history: list[GenerationStats]) -> bytes:
    return _history_header() + _history_lines(history)


def _history_header() -> bytes:
    buffer = io.StringIO()
    csv.writer(buffer, lineterminator="\n").writerow(HISTORY_FIELDS)
    return buffer.getvalue().encode("utf-8")


def _history_lines(history: list[GenerationStats]) -> bytes:
    """history.csv's rows for these generations (exactly the bytes the whole-file writer gave)."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    for s in history:
        writer.writerow([s.generation] + [repr(float(v)) for v in s[1:]])
    return buffer.getvalue().encode("utf-8")


def _provenance(record: dict) -> dict:
    return {
        "condition": record_condition(record).record(),
        "seed": record["seed"],
        "generations": record["generations"],
        "mutation": record["mutation"],
        "population_size": record["population_size"],
        "from": record["from"],
        **({"optimizer": record["optimizer"]} if "optimizer" in record else {}),
    }


def finish_run(out_dir: str, record: dict, state: GAState) -> tuple[Population, Genome]:
    """Sort the final population by clock fitness and write population.json and best.json."""
    from selfcause.model.sim import evaluate

    condition = record_condition(record)
    fitness = evaluate(state.arrays(), "clock", condition)
    order = np.argsort(fitness, kind="stable")
    name = record["name"]
    meta = {"name": name, **_provenance(record), "fitness_lights": "clock",
            "fitness": [float(f) for f in fitness[order]]}
    population = Population.from_arrays(state.tau[order], state.bias[order], state.weights[order],
                                        meta=meta, names=[f"{name}-{i}" for i in range(len(order))])
    best = Genome.from_arrays(population[0].tau, population[0].bias, population[0].weights,
                              name=f"{name}-0",
                              meta={"provenance": {**_provenance(record), "rank": 0},
                                    "fitness_lights": "clock", "fitness": float(fitness[order[0]])})
    save_population(_in(out_dir, POPULATION_FILE), population)
    save_genome(_in(out_dir, BEST_FILE), best)
    return population, best

