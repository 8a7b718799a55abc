"""Analyses over simulation results: rainclouds, lesions, probes and orbit types.

Pure functions of arrays and `Trajectories`; the pages and the command line
call them, and tests check them on constructed data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .sim import Condition, Trajectories, simulate

RAINCLOUD_WINDOW = (20.0, 50.0)
"""The paper's window for motor distributions: 20 ≤ t ≤ 50 (steps 2000-5000)."""

REACH_THRESHOLD = 0.5
"""A light counts as reached when the robot ends closer to it than this."""

ORBIT_WINDOW_FRACTION = 0.5
"""Orbit types are read from the last half of a run (the transient approach excluded)."""
ORBIT_NEAR = 1.5
"""An orbit stays near its light: mean distance in the orbit window below this."""
ORBIT_TYPE2_FORWARD = 0.95
"""Type 2 drives forwards (m_L + m_R > 0) at least this fraction of the orbit window."""
ORBIT_TYPE1_MIN = 0.05
"""Type 1 spends at least this fraction driving forwards and at least this fraction backwards."""

ORBIT_LABELS = {1: "Type 1", 2: "Type 2", 0: "no orbit"}


# --- rainclouds ---------------------------------------------------------------------------------

@dataclass(frozen=True)
class BoxStats:
    """What a raincloud's box shows. Whiskers reach the furthest data within 1.5 IQR of the box."""

    n: int
    min: float
    q1: float
    median: float
    mean: float
    q3: float
    max: float
    whisker_low: float
    whisker_high: float

    def as_row(self) -> dict:
        return {"n": self.n, "min": self.min, "q1": self.q1, "median": self.median, "mean": self.mean,
                "q3": self.q3, "max": self.max}


def box_stats(values) -> BoxStats:
    """Quartiles (numpy's linear interpolation), mean, extremes and 1.5-IQR whiskers."""
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0 or not np.all(np.isfinite(v)):
        raise ValueError("values: need at least one value, all finite")
    q1, median, q3 = np.percentile(v, [25, 50, 75])
    iqr = q3 - q1
    inside = v[(v >= q1 - 1.5 * iqr) & (v <= q3 + 1.5 * iqr)]
    return BoxStats(int(v.size), float(v.min()), float(q1), float(median), float(v.mean()), float(q3),
                    float(v.max()), float(inside.min()), float(inside.max()))


def density(values, n_points: int = 200) -> tuple[np.ndarray, np.ndarray]:
    """Gaussian kernel density (Scott's bandwidth) on a grid spanning the data: (grid, density)."""
    v = np.asarray(values, dtype=float).ravel()
    spread = v.std(ddof=1) if v.size > 1 else 0.0
    bandwidth = max(spread * v.size ** (-1 / 5), 1e-3)
    grid = np.linspace(v.min() - 2 * bandwidth, v.max() + 2 * bandwidth, n_points)
    # Bin first so the cost does not grow with the number of samples (30 000 per light here).
    counts, edges = np.histogram(v, bins=512, range=(grid[0], grid[-1]))
    centres = (edges[:-1] + edges[1:]) / 2
    z = (grid[:, None] - centres[None, :]) / bandwidth
    dens = (np.exp(-0.5 * z * z) * counts).sum(axis=1) / (v.size * bandwidth * np.sqrt(2 * np.pi))
    return grid, dens


def window_mask(t: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """Samples with window[0] ≤ t ≤ window[1] (a half-step tolerance against rounding)."""
    lo, hi = window
    if not lo < hi:
        raise ValueError(f"window: start {lo:g} must be before end {hi:g}")
    eps = 1e-9
    return (t >= lo - eps) & (t <= hi + eps)


def motor_samples(run: Trajectories, window=RAINCLOUD_WINDOW, squared: bool = False) -> dict:
    """{'motor_left': values, 'motor_right': values} pooled over lights within the window.

    squared=True gives ψ = m² of the same motor activity (the paper's Figure 8).
    """
    mask = window_mask(run.t, window)
    if not mask.any():
        raise ValueError(f"window: no samples between {window[0]:g} and {window[1]:g} "
                         f"(the run lasts {run.t[-1]:g})")
    out = {}
    for name in ("motor_left", "motor_right"):
        values = run.column(name)[:, mask].ravel()
        out[name] = values * values if squared else values
    return out


# --- lesions -----------------------------------------------------------------------------------

@dataclass(frozen=True)
class LesionComparison:
    intact: Trajectories
    lesioned: Trajectories
    threshold: float

    @property
    def reached_intact(self) -> np.ndarray:
        return self.intact.final_distance < self.threshold

    @property
    def reached_lesioned(self) -> np.ndarray:
        return self.lesioned.final_distance < self.threshold


def compare_lesion(genome, condition: Condition, lesions, lights="clock", threshold: float = REACH_THRESHOLD,
                   record_every: int = 1) -> LesionComparison:
    """Run a genome intact and with the lesions added to the condition's own."""
    if not np.isfinite(threshold) or threshold <= 0:
        raise ValueError(f"threshold: must be a positive number, got {threshold}")
    lesioned = condition.with_(lesions=frozenset(condition.lesions) | frozenset(lesions))
    return LesionComparison(simulate(genome, lights, condition, record_every=record_every),
                            simulate(genome, lights, lesioned, record_every=record_every), float(threshold))


# --- orbit types -------------------------------------------------------------------------------

def classify_orbit(speed: np.ndarray, distance: np.ndarray) -> int:
    """Orbit type of one trajectory from its net motor activity and distance to the light.

    Read over the last ORBIT_WINDOW_FRACTION of the samples given:
    0 (no orbit) if the mean distance there is ORBIT_NEAR or more; 2 (circling
    while driving forwards) if m_L + m_R > 0 in at least ORBIT_TYPE2_FORWARD of
    the samples; 1 (forward and backward passes) if it drives forwards and
    backwards each at least ORBIT_TYPE1_MIN of the time; otherwise 0.
    """
    speed = np.asarray(speed, dtype=float)
    distance = np.asarray(distance, dtype=float)
    if speed.shape != distance.shape or speed.ndim != 1 or speed.size < 2:
        raise ValueError("speed and distance: two 1-D arrays of the same length (at least 2)")
    start = int(speed.size * (1 - ORBIT_WINDOW_FRACTION))
    speed, distance = speed[start:], distance[start:]
    if distance.mean() >= ORBIT_NEAR:
        return 0
    forward = float(np.mean(speed > 0))
    backward = float(np.mean(speed < 0))
    if forward >= ORBIT_TYPE2_FORWARD:
        return 2
    if forward >= ORBIT_TYPE1_MIN and backward >= ORBIT_TYPE1_MIN:
        return 1
    return 0


def orbit_types(run: Trajectories) -> np.ndarray:
    """(n_lights,) orbit type (0, 1, 2) of every trajectory of a run."""
    speed = run.column("motor_left") + run.column("motor_right")
    distance = run.distance()
    return np.array([classify_orbit(speed[i], distance[i]) for i in range(speed.shape[0])])
