"""Analyses over simulation results: the paper's rainclouds, lesions and probes, and their tables.

Pure functions of arrays and `Trajectories`; the pages and the command line
call them, and tests check them on constructed data. The other analyses have
modules of their own and are named here too, where callers import them from:
orbit types (orbits.py), strategy measures (strategies.py), replays, neuron
lesions and λ robustness (beyond.py), time windows (windows.py).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from selfcause.analysis.beyond import (
    REPLAY_DELAYS,
    ROBUSTNESS_LAMS,
    YOKED_OFFSET,
    Robustness,
    mean_reading,
    neuron_lesion_table,
    replay_conditions,
    replay_table,
    robustness,
    run_summary,
)
from selfcause.analysis.orbits import (
    ORBIT_LABELS,
    ORBIT_MEANINGS,
    ORBIT_NEAR,
    ORBIT_TYPE1_MIN,
    ORBIT_TYPE2_FORWARD,
    ORBIT_WINDOW_FRACTION,
    classify_orbit,
    describe_lights,
    orbit_rule,
    orbit_summary,
    orbit_types,
)
from selfcause.analysis.strategies import (
    ORBIT_CLASSES,
    STRATEGY_WINDOW,
    THRESHOLD,
    StrategyMeasures,
    below_threshold_share,
    lights_reached,
    mean_psi,
    orbit_counts,
    strategy_measures,
)
from selfcause.analysis.windows import RAINCLOUD_WINDOW, REACH_THRESHOLD, samples_within, window_mask
from selfcause.model.sim import Condition, Trajectories, simulate

__all__ = [
    "ORBIT_CLASSES",
    "ORBIT_LABELS",
    "ORBIT_MEANINGS",
    "ORBIT_NEAR",
    "ORBIT_TYPE1_MIN",
    "ORBIT_TYPE2_FORWARD",
    # orbits.py
    "ORBIT_WINDOW_FRACTION",
    # windows.py
    "RAINCLOUD_WINDOW",
    "REACH_THRESHOLD",
    # beyond.py
    "REPLAY_DELAYS",
    "ROBUSTNESS_LAMS",
    # strategies.py
    "STRATEGY_WINDOW",
    "THRESHOLD",
    "YOKED_OFFSET",
    # this module
    "BoxStats",
    "LesionComparison",
    "Robustness",
    "StrategyMeasures",
    "below_threshold_share",
    "box_stats",
    "classify_orbit",
    "compare_lesion",
    "density",
    "describe_lights",
    "lights_reached",
    "mean_psi",
    "mean_reading",
    "motor_frame",
    "motor_samples",
    "neuron_lesion_table",
    "one_light",
    "orbit_counts",
    "orbit_rule",
    "orbit_summary",
    "orbit_types",
    "probe_response",
    "psi_samples",
    "raincloud_rows",
    "replay_conditions",
    "replay_table",
    "robustness",
    "run_summary",
    "runs_frame",
    "strategy_measures",
    "threshold_shares",
    "window_mask",
]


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


def motor_samples(run: Trajectories, window=RAINCLOUD_WINDOW, squared: bool = False) -> dict:
    """{'motor_left': values, 'motor_right': values} pooled over lights within the window.

    squared=True gives ψ = m² of the same motor activity (the paper's Figure 8).
    """
    mask = samples_within(run, window)
    out = {}
    for name in ("motor_left", "motor_right"):
        values = run.column(name)[:, mask].ravel()
        out[name] = values * values if squared else values
    return out


def psi_samples(run: Trajectories, window=RAINCLOUD_WINDOW) -> dict:
    """{'motor_left': ψ_L values, 'motor_right': ψ_R values} pooled over lights within the window.

    The interference ψ each motor made under the run's own function (as recorded: a sinusoid's phase
    and a custom ψ included; 0 everywhere under ``none``), keyed by motor like :func:`motor_samples`.
    """
    mask = samples_within(run, window)
    return {f"motor_{side}": run.column(f"psi_{side}")[:, mask].ravel() for side in ("left", "right")}


def one_light(run: Trajectories, index: int) -> Trajectories:
    """The run restricted to its light ``index`` (0 for the first), for measures that pool over lights."""
    if not 0 <= index < run.labels.size:
        raise ValueError(f"light: expected an index 0..{run.labels.size - 1}, got {index}")
    part = slice(index, index + 1)
    return replace(run, lights=run.lights[part], labels=run.labels[part], data=run.data[part],
                   fitness=run.fitness[part], final=run.final[part])


def threshold_shares(run: Trajectories, window, threshold: float | None = None) -> dict:
    """{'left': share, 'right': share} of the samples within ``window`` (pooled over the run's lights)
    where |m| < threshold on that side: the census's measure (:func:`below_threshold_share`).

    threshold defaults to the run's sigmoid threshold p (``run.condition.params.sigmoid_p``).
    """
    p = run.condition.params.sigmoid_p if threshold is None else threshold
    return {side: below_threshold_share(run, side, window, p) for side in ("left", "right")}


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

    def orbit_types(self) -> tuple[np.ndarray, np.ndarray]:
        """(intact, lesioned) orbit classes per light (see :func:`classify_orbit`)."""
        return orbit_types(self.intact), orbit_types(self.lesioned)


def compare_lesion(genome, condition: Condition, lesions, lights="clock", threshold: float = REACH_THRESHOLD,
                   record_every: int = 1) -> LesionComparison:
    """Run a genome intact and with the lesions added to the condition's own."""
    if not np.isfinite(threshold) or threshold <= 0:
        raise ValueError(f"threshold: must be a positive number, got {threshold}")
    lesioned = condition.with_(lesions=frozenset(condition.lesions) | frozenset(lesions))
    return LesionComparison(simulate(genome, lights, condition, record_every=record_every),
                            simulate(genome, lights, lesioned, record_every=record_every), float(threshold))


# --- probes ------------------------------------------------------------------------------------

def probe_response(run: Trajectories, onset: float, span: float = 5.0, light: int = 0) -> dict:
    """How one light's motors respond to a probe over onset ≤ t ≤ onset + span (clipped to the run).

    Returns max m_L, max m_R, max m_L + m_R, the time spent driving forwards
    (m_L + m_R > 0) and the mean interference ψ on each side (when recorded).
    """
    end = min(onset + span, float(run.t[-1]))
    mask = window_mask(run.t, (onset, end)) if onset < end else np.zeros(run.t.size, dtype=bool)
    if not mask.any():
        raise ValueError(f"probe onset: {onset:g} is after the end of the run ({run.t[-1]:g})")
    m_l, m_r = run.column("motor_left")[light, mask], run.column("motor_right")[light, mask]
    net = m_l + m_r
    step = float(run.t[1] - run.t[0]) if run.t.size > 1 else 0.0
    out = {"max_left": float(m_l.max()), "max_right": float(m_r.max()), "max_net": float(net.max()),
           "forward_time": float(np.count_nonzero(net > 0) * step)}
    for side in ("left", "right"):
        if f"psi_{side}" in run.columns:
            out[f"mean_psi_{side}"] = float(run.column(f"psi_{side}")[light, mask].mean())
    return out


# --- tables for the pages' downloads ----------------------------------------------------------

def raincloud_rows(samples: dict) -> list[dict]:
    """One row per solution and motor: n, min, q1, median, mean, q3, max (what the table shows).

    samples: {solution: {"motor_left": values, "motor_right": values}}, as :func:`motor_samples` gives.
    """
    rows = []
    for name, motors in samples.items():
        for motor in ("motor_left", "motor_right"):
            rows.append({"solution": name, "motor": motor, **box_stats(motors[motor]).as_row()})
    return rows


def motor_frame(runs: dict, window=RAINCLOUD_WINDOW, squared: bool = False, recorded_psi: bool = False):
    """A pandas DataFrame of the samples behind a raincloud: solution, light, t, m_L, m_R (and ψ = m²,
    or with recorded_psi the ψ each run made under its own function).

    runs: {solution: Trajectories}. Only the samples within the window are kept.
    """
    import pandas as pd

    frames = []
    for name, run in runs.items():
        mask = window_mask(run.t, window)
        n_lights, n = run.labels.size, int(mask.sum())
        part = {"solution": np.repeat(name, n_lights * n), "light": np.repeat(run.labels, n),
                "t": np.tile(run.t[mask], n_lights)}
        for motor in ("motor_left", "motor_right"):
            part[motor] = run.column(motor)[:, mask].ravel()
        if recorded_psi:
            for side in ("left", "right"):
                part[f"psi_{side}"] = run.column(f"psi_{side}")[:, mask].ravel()
        elif squared:
            part["psi_left"] = part["motor_left"] ** 2
            part["psi_right"] = part["motor_right"] ** 2
        frames.append(pd.DataFrame(part))
    return pd.concat(frames, ignore_index=True)


def runs_frame(runs: dict):
    """Several runs in one pandas DataFrame, a first column ``run`` naming each (e.g. intact, lesioned)."""
    import pandas as pd

    frames = []
    for name, run in runs.items():
        frame = run.to_frame()
        frame.insert(0, "run", name)
        frames.append(frame)
    return pd.concat(frames, ignore_index=True)
