"""A library entry: :class:`Solution` and :class:`UploadOutcome`, and the checks of what an entry
records (its condition, name, file name, provenance, and the digest that makes identical content
one entry). :mod:`selfcause.library` is the store that holds them.
"""

from __future__ import annotations

import datetime as _dt
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from selfcause.genomes.types import Genome, Population

__all__ = ["DEFAULT_EVOLUTION_DURATION", "SOURCES", "Solution", "UploadOutcome", "content_digest",
           "file_name"]

SOURCES = ("shipped", "uploaded", "evolved")
"""Where a solution came from."""
DEFAULT_EVOLUTION_DURATION = 10.0
"""Evolution trial duration T assumed when a solution's file does not say (the paper's T = 10)."""

# Shipped files listed in this order first (the paper's experiments), then the rest by name.
_PREFERRED_ORDER = ("ancestor", "control", "sigmoid", "squared", "sinusoidal")


def _now() -> str:
    return _dt.datetime.now(_dt.UTC).replace(microsecond=0).isoformat().replace("+00:00", "Z")


def _shipped_order(solution, exhibit: bool = False) -> tuple:
    """The paper's experiments first, each followed by its census exhibits (``sigmoid-avoids-left``)
    and its replicates (``sigmoid-r1``, ...), then the rest."""
    match = re.match(r"^(.*)-r(\d+)$", solution.id)
    base, replicate = (match.group(1), int(match.group(2))) if match else (solution.id, 0)
    if exhibit:
        base, replicate = solution.id.split("-", 1)[0], 0.5
    order = _PREFERRED_ORDER.index(base) if base in _PREFERRED_ORDER else len(_PREFERRED_ORDER)
    return (order, base, replicate, solution.id)


def _checked_condition(value: Any) -> dict | None:
    """``{"interference", "lam", "duration"}`` (and ``"psi"`` for a custom ψ) when ``value`` describes a
    valid condition, else None."""
    if not isinstance(value, dict):
        return None
    from selfcause.model.sim import Condition  # imported here: numba loads on first use only

    try:
        cond = Condition(
            interference=value.get("interference", "none"),
            lam=value.get("lam", 0.0),
            duration=value.get("duration", DEFAULT_EVOLUTION_DURATION),
            psi=value.get("psi") or "",
        )
    except (TypeError, ValueError):
        return None
    return cond.record()  # a custom ψ keeps its expression


def content_digest(population: Population | Genome) -> str:
    """SHA-256 of a genome's or a population's numbers (τ, β, ω of every member, in order; names and
    metadata do not count): two files with this digest hold the same solution."""
    from selfcause.evolution.run_folder import population_digest

    if isinstance(population, Genome):
        population = Population([population])
    return population_digest(*population.arrays())


def _clean_name(name: Any) -> str:
    """A solution's name: one line of 1 to 80 characters, else a one-line ValueError."""
    if not isinstance(name, str) or not " ".join(name.split()):
        raise ValueError("name: give a name (1 to 80 characters)")
    text = " ".join(name.split())
    if len(text) > 80:
        raise ValueError(f"name: at most 80 characters, got {len(text)}")
    return text


def file_name(name: str, default: str = "solution") -> str:
    """A safe file name (``.json``) made from a solution's name: ``my robot [0]`` -> ``my-robot-0.json``."""
    stem = re.sub(r"[^A-Za-z0-9_.-]+", "-", str(name)).strip("-.")[:80] or default
    return stem + ".json"


@dataclass(frozen=True)
class UploadOutcome:
    """What storing an upload did: the entry's id and name, and whether it is new (False: a file with the
    same numbers was in the library already, and that entry is the one named)."""

    id: str
    name: str
    added: bool
    source: str = "uploaded"


def _provenance_text(value: Any) -> str:
    """One readable line from a provenance given as text or as a dict."""
    if value is None:
        return ""
    if isinstance(value, dict):
        return "; ".join(f"{k} {v}" for k, v in value.items())
    return " ".join(str(value).split())


@dataclass(frozen=True)
class Solution:
    """One entry of the library (its genome is read with :meth:`Library.genome`)."""

    id: str
    """Stable identifier, safe in a URL: a shipped file's stem, or ``uploaded-…``/``evolved-…``."""
    name: str
    """What the app shows."""
    source: str
    """``shipped``, ``uploaded`` or ``evolved``."""
    condition: dict | None
    """The evolution condition ``{interference, lam, duration}``, None when unknown."""
    fitness: float | None
    """The fitness recorded with the solution (lower is better), None when unknown."""
    provenance: str
    """One line: where it came from."""
    path: str
    """The file holding the genome."""
    index: int = 0
    """The genome's position in that file."""
    added: str = ""
    """When a user solution was stored (ISO 8601, UTC); empty for shipped ones."""
    members: int = 1
    """How many genomes its file holds (a population's members; 1 for a genome file)."""
    kind: str = "genome"
    """``population`` or ``genome``: what its file is, and what its download gives back."""
    digest: str = ""
    """:func:`content_digest` of its file's genomes (empty until computed, for entries stored before)."""

    @property
    def evolution_duration(self) -> float:
        """The trial duration T it was evolved with (the star in the arena), default 10."""
        if self.condition and self.condition.get("duration"):
            return float(self.condition["duration"])
        return DEFAULT_EVOLUTION_DURATION

    def condition_text(self) -> str:
        """``squared, λ = 0.5, T = 20``, or ``unknown``."""
        c = self.condition
        if not c:
            return "unknown"
        return f"{c['interference']}, λ = {c['lam']:g}, T = {c['duration']:g}"

    def to_record(self) -> dict:
        """A JSON-ready dict (the index's entry for a user solution)."""
        return {
            "id": self.id, "name": self.name, "source": self.source, "condition": self.condition,
            "fitness": self.fitness, "provenance": self.provenance,
            "file": Path(self.path).name, "added": self.added,
            "members": self.members, "kind": self.kind, "digest": self.digest,
        }
