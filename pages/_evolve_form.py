"""The Evolve form's numbers, each checked on its own: a bad field gets a line naming it and its range.

Pure Python (the page's callbacks turn the lines into one message each).
"""

from __future__ import annotations

from selfcause.conditions import MAX_DURATION
from selfcause.runspec import MAX_GENERATIONS, MAX_POPULATION

from ._protocol import number, whole

__all__ = ["MAX_DURATION", "MAX_GENERATIONS", "MAX_POPULATION", "FormProblems", "form_numbers"]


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
