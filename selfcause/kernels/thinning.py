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
from numba import njit, prange

__all__ = ["simplify", "simplify_rows", "simplify_scaled", "simplify_scaled_rows"]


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


@njit(cache=True, parallel=True, nogil=True)
def _keep_rows(x, y, tolerance):
    """_keep of each row of x and y, the rows spread over the cores (a page thins 12 to 21 lines per
    change, about 0.25 ms each)."""
    keep = np.zeros(x.shape, dtype=np.bool_)
    for row in prange(x.shape[0]):
        keep[row] = _keep(x[row], y[row], tolerance[row])
    return keep


def simplify_rows(x, y, tolerance) -> list[np.ndarray]:
    """:func:`simplify` of each row of the 2-d arrays x and y (``tolerance``: one for all, or one per
    row), in parallel; rows that are not all finite go through :func:`simplify` one by one."""
    x = np.ascontiguousarray(x, dtype=np.float64)
    y = np.ascontiguousarray(y, dtype=np.float64)
    if x.shape != y.shape or x.ndim != 2:
        raise ValueError(f"simplify_rows: x and y must be 2-d and alike, got {x.shape} and {y.shape}")
    tolerance = np.broadcast_to(np.asarray(tolerance, dtype=np.float64), (x.shape[0],)).copy()
    if not np.all(tolerance >= 0):
        raise ValueError(f"simplify_rows: tolerances must be at least 0, got {tolerance.tolist()!r}")
    finite = np.isfinite(x).all(axis=1) & np.isfinite(y).all(axis=1)
    if x.shape[1] == 0:
        return [np.zeros(0, dtype=np.int64) for _ in range(x.shape[0])]
    # the finite rows in parallel, each other one (its gaps kept) through simplify
    kept = iter(_keep_rows(x[finite], y[finite], tolerance[finite]) if finite.any() else ())
    return [np.flatnonzero(next(kept)) if finite[row] else simplify(x[row], y[row], tolerance[row])
            for row in range(x.shape[0])]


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


def _pixel(size) -> float:
    """A pixel's size in data units; one that is zero or not finite counts as 1."""
    return float(size) if size and np.isfinite(size) and size > 0 else 1.0


def simplify_scaled(x, y, x_pixel: float, y_pixel: float, tolerance: float) -> np.ndarray:
    """:func:`simplify` on a plot whose pixel is ``x_pixel`` wide and ``y_pixel`` high (in x's
    and y's units), with ``tolerance`` in pixels: for a line on axes of different units (time
    against a signal). A pixel size that is zero or not finite counts as 1."""
    return simplify(np.asarray(x, dtype=np.float64) / _pixel(x_pixel),
                    np.asarray(y, dtype=np.float64) / _pixel(y_pixel), tolerance)


def simplify_scaled_rows(x, ys, x_pixel: float, y_pixels, tolerance: float) -> list[np.ndarray]:
    """:func:`simplify_scaled` of several lines over the same ``x`` (the rows of ``ys``, each with
    its own pixel height in ``y_pixels``), in parallel (:func:`simplify_rows`)."""
    ys = np.asarray(ys, dtype=np.float64)
    heights = np.array([_pixel(v) for v in np.ravel(y_pixels)])
    if ys.ndim != 2 or heights.size != ys.shape[0]:
        raise ValueError(f"simplify_scaled_rows: one pixel height per row, got {heights.size} for "
                         f"{ys.shape}")
    x = np.broadcast_to(np.asarray(x, dtype=np.float64) / _pixel(x_pixel), ys.shape)
    return simplify_rows(x, ys / heights[:, None], tolerance)
