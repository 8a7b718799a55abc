"""The Evolve form checked into a JobSpec: each bad number gets a line naming it and its range.

Pure Python (the page's callbacks turn the lines into one message each); the start is any library
population a GA run can start from.
"""

from __future__ import annotations

from selfcause.evolution.runspec import MAX_GENERATIONS, MAX_POPULATION
from selfcause.library import default_library
from selfcause.model.conditions import MAX_DURATION
from selfcause.queue.records import JobSpec

from ._protocol import number, whole

__all__ = ["MAX_DURATION", "MAX_GENERATIONS", "MAX_POPULATION", "FormProblems", "form_numbers",
           "spec_and_start", "start_options"]


class FormProblems(ValueError):
    """Every bad number of the form, one line each (``lines``), naming the field and its range."""

    def __init__(self, lines: list[str]):
        super().__init__("; ".join(lines))
        self.lines = lines


def form_numbers(lam, duration, generations, seed, size, random_start: bool = True) -> dict:
    """The form's numbers checked, each on its own (a FormProblems with a line per bad field)."""
    def population_size():
        value = whole("population size", size, 2, MAX_POPULATION)
        if value % 2:
            raise ValueError(f"population size: must be even (members are paired), got {value}")
        return value

    checks = {"lam": lambda: number("lam", lam, 0.0, 1.0),
              "duration": lambda: number("duration", duration, 0.0, MAX_DURATION, lo_open=True),
              "generations": lambda: whole("generations", generations, 1, MAX_GENERATIONS),
              "seed": lambda: whole("seed", seed, 0),
              "size": population_size if random_start else lambda: None}
    values, problems = {}, []
    for key, check in checks.items():
        try:
            values[key] = check()
        except ValueError as exc:
            problems.append(str(exc))
    if problems:
        raise FormProblems(problems)
    return values


def startable(solution) -> bool:
    """A GA run can start from it: a population of an even number (≥ 2) of genomes."""
    return solution.members >= 2 and solution.members % 2 == 0


def start_options():
    """Random, then every library population a run can start from: shipped, uploaded, evolved."""
    options = [{"label": "random (centre-crossing)", "value": "random"}]
    for s in default_library().solutions():
        if startable(s):
            options.append({"label": f"{s.name} ({s.source}, {s.members} genomes)", "value": s.id})
    return options


def spec_and_start(interference, lam, duration, generations, seed, start, size, psi="",
                   optimizer="microbial") -> tuple:
    """(JobSpec, the start population's library name or None)."""
    numbers = form_numbers(lam, duration, generations, seed, size, random_start=start == "random")
    path, population_size, name = "random", numbers["size"], None
    if start != "random":
        solution = default_library().get(start)
        if not startable(solution):
            raise ValueError(f"start from: {solution.name} holds {solution.members} genome(s); a run needs a "
                             "population of an even number of genomes")
        name = solution.name if solution.name == solution.id else f"{solution.name} ({solution.id})"
        path, population_size = solution.path, solution.members
    spec = JobSpec(interference, numbers["lam"], numbers["duration"], numbers["generations"], numbers["seed"],
                   population_size, None, path, (psi or "").strip() if interference == "custom" else "",
                   optimizer or "microbial")
    return spec, name

