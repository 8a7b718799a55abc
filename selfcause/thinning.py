"""Lines thinned for drawing: the fewest samples whose polyline stays within a tolerance of all.

A browser's time to draw a figure grows with its points, and a screen shows far fewer than a run
records (5 001 samples per light at T = 50). Evenly spaced thinning either keeps too many points
on straight stretches or cuts corners off tight turns and fast oscillations (the sinusoidal ψ has a
period down to about 0.4 time units). :func:`simplify` keeps, by the Ramer-Douglas-Peucker rule,
the samples a line needs for no recorded sample to lie farther than ``tolerance`` from the drawn
polyline (distances to each chord as a segment): a sub-pixel tolerance draws the same picture
from a few hundred points (about 100 per light for the shipped ancestor's clock runs). Downloads
keep every sample.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["simplify", "simplify_scaled"]


@njit(cache=True)
def _keep(x, y, tolerance):
    """The mask of the samples to keep (Ramer-Douglas-Peucker, an explicit stack of spans)."""
    n = x.size
    keep = np.zeros(n, dtype=np.bool_)
    if n == 0:
        return keep
    keep[0] = True
    keep[n - 1] = True
    stack = np.empty((max(n, 2), 2), dtype=np.int64)  # spans waiting: never more than the kept points
    stack[0, 0], stack[0, 1] = 0, n - 1
    top = 1
    limit = tolerance * tolerance
    while top > 0:
        top -= 1
        a, b = stack[top, 0], stack[top, 1]
        if b - a < 2:
            continue
        ax, ay = x[a], y[a]
        dx, dy = x[b] - ax, y[b] - ay
        length2 = dx * dx + dy * dy
        # Distances to the chord as a segment, not as a line: a path that runs out past an end of
        # its chord and back (the robot reversing) is not near the chord. Each is compared times
        # length2 (one chord for the whole span), which needs no division per sample.
        scale = length2 if length2 > 0.0 else 1.0
        worst, at = -1.0, -1
        for i in range(a + 1, b):
            px, py = x[i] - ax, y[i] - ay
            along = px * dx + py * dy
            if along <= 0.0:  # nearest the chord's start (or the chord is a point)
                d = (px * px + py * py) * scale
            elif along >= length2:  # nearest its end
                ex, ey = px - dx, py - dy
                d = (ex * ex + ey * ey) * scale
            else:  # nearest a point inside it: |cross|² / length2, times length2
                cross = px * dy - py * dx
                d = cross * cross
            if d > worst:
                worst, at = d, i
        if worst > limit * scale:
            keep[at] = True
            stack[top, 0], stack[top, 1] = a, at
            stack[top + 1, 0], stack[top + 1, 1] = at, b
            top += 2
    return keep


def simplify(x, y, tolerance: float) -> np.ndarray:
    """Indices (ascending, first and last included) of the samples of the line (x, y) to draw so
    that every sample lies within ``tolerance`` of the drawn polyline (in x and y's own units).
    NaN samples are kept, with their neighbours, so a gap stays a gap."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 1:
        raise ValueError(f"simplify: x and y must be 1-d and alike, got {x.shape} and {y.shape}")
    if not tolerance >= 0:
        raise ValueError(f"simplify: tolerance must be at least 0, got {tolerance!r}")
    bad = ~(np.isfinite(x) & np.isfinite(y))
    if not bad.any():
        return np.flatnonzero(_keep(x, y, float(tolerance)))
    keep = bad.copy()  # each finite run on its own, its ends kept
    edges = np.flatnonzero(np.diff(np.concatenate([[True], bad, [True]]).astype(np.int8)))
    for start, stop in zip(edges[0::2], edges[1::2], strict=True):
        keep[start:stop] |= _keep(x[start:stop], y[start:stop], float(tolerance))
    return np.flatnonzero(keep)


def simplify_scaled(x, y, x_pixel: float, y_pixel: float, tolerance: float) -> np.ndarray:
    """:func:`simplify` on a plot whose pixel is ``x_pixel`` wide and ``y_pixel`` high (in x's
    and y's units), with ``tolerance`` in pixels: for a line on axes of different units (time
    against a signal). A pixel size that is zero or not finite counts as 1."""
    def unit(v):
        return float(v) if v and np.isfinite(v) and v > 0 else 1.0

    return simplify(np.asarray(x, dtype=np.float64) / unit(x_pixel),
                    np.asarray(y, dtype=np.float64) / unit(y_pixel), tolerance)
