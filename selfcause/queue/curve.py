"""A job's progress curve thinned to a bounded number of rows: what the Evolve page draws."""

from __future__ import annotations

CURVE_POINTS = 2000
"""The most progress rows the thinned curve (what the Evolve page draws) keeps, whatever the run's length."""


class Curve:
    """A progress curve thinned to at most :data:`CURVE_POINTS` rows, in O(1) per row on average.

    It keeps every row whose generation is 1 modulo the stride; when that exceeds the limit the
    stride doubles and every other kept row goes. The latest row is always shown too.
    """

    def __init__(self, rows=(), limit: int = CURVE_POINTS):
        self.limit, self.stride, self.kept, self.last = limit, 1, [], None
        for row in rows:
            self.add(row)

    def add(self, row: dict) -> None:
        self.last = row
        if (row["generation"] - 1) % self.stride == 0:
            self.kept.append(row)
            if len(self.kept) > self.limit:
                self.stride *= 2
                self.kept = [r for r in self.kept if (r["generation"] - 1) % self.stride == 0]

    def rows(self) -> list[dict]:
        if self.last is not None and (not self.kept or self.kept[-1] is not self.last):
            return [*self.kept, self.last]
        return list(self.kept)
