"""A job's record in the queue: its spec (JobSpec, checked), its fields and states, its printable summary."""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict, dataclass
from typing import Any

from selfcause.evolution.runspec import (
    DEFAULT_POPULATION_SIZE,
    MAX_GENERATIONS,
    MAX_POPULATION,
    RunSpec,
    RunSpecError,
)
from selfcause.queue.errors import JobError

STATES = ("queued", "running", "done", "failed", "cancelled")
FINISHED = ("done", "failed", "cancelled")

_REQUIRED = ("interference", "lam", "duration", "generations", "seed")
_JOB_LABELS = {"start": "start population", "condition": ""}
"""How a job's message names a RunSpecError's field (the field's own name when not listed)."""


@dataclass(frozen=True)
class JobSpec(RunSpec):
    """One GA run as the queue keeps it (what `selfcause evolve` takes), checked before it is queued.

    A :class:`selfcause.evolution.runspec.RunSpec` whose population size is given (default
    :data:`DEFAULT_POPULATION_SIZE`; a start population must hold that many), whose mutation None
    means the GA's default, and whose start is 'random' or the path of a population file (copied
    into the job at submission). Its record in the store is :meth:`as_record`.
    """

    population_size: int = DEFAULT_POPULATION_SIZE
    mutation: float | None = None
    start: str = "random"
    """'random', or the path of a population file (copied into the job at submission)."""

    def start_file(self) -> str | None:
        return None if self.start == "random" else self.start

    def check(self) -> JobSpec:
        """This spec, if :meth:`RunSpec.checked` passes it within the queue's limits; else a
        JobError whose message starts with the field's name (as the job's record names it)."""
        try:
            self.checked(max_generations=MAX_GENERATIONS, max_population=MAX_POPULATION)
        except RunSpecError as exc:
            label = _JOB_LABELS.get(exc.field, exc.field)
            raise JobError(f"{label}: {exc.detail}" if label else exc.detail) from None
        return self

    def as_record(self) -> dict:
        """``dataclasses.asdict`` of it, without the fields a job of a built-in condition and of the
        GA never had (so their records stay as earlier versions wrote them)."""
        stored = asdict(self)
        if not self.psi:
            del stored["psi"]
        if self.optimizer == "microbial":
            del stored["optimizer"]
        return stored

    @classmethod
    def from_dict(cls, d: dict) -> JobSpec:
        missing = [name for name in _REQUIRED if name not in d]
        if missing:
            raise JobError(f"job: missing field {missing[0]!r}")
        known = {k: d[k] for k in cls.__dataclass_fields__ if k in d}
        try:
            return cls(**known)
        except TypeError as exc:
            raise JobError(f"job: {exc}") from None


def new_record(job_id: str, number: int, spec: dict) -> dict:
    """The record of a job just queued, its spec as :meth:`JobSpec.as_record` (and the start's copy)."""
    return {"id": job_id, "number": number, "state": "queued", "spec": spec,
            "submitted": time.time(), "started": None, "finished": None, "error": None,
            "worker": None, "heartbeat": None, "cancel": False, "generation": 0,
            "best": None, "result": None, "resumed": 0, "claims": 0, "chunks": 0,
            "uid": os.urandom(6).hex()}


def describe(record: dict) -> dict[str, Any]:
    """A flat, printable summary of a job record."""
    spec = record["spec"]
    return {"id": record["id"], "state": record["state"], "interference": spec["interference"],
            "lam": spec["lam"], "duration": spec["duration"],
            "generation": f"{record['generation']}/{spec['generations']}", "seed": spec["seed"],
            "best": record["best"], "error": record["error"],
            "solution": (record["result"] or {}).get("solution_id")}


def dumps(record: dict) -> str:
    return json.dumps(record, indent=1, default=str)
