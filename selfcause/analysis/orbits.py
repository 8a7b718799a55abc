"""Orbit types: how a trajectory circles its light (the paper's Type 1 and Type 2, and one more),
and the words the pages and docs use for them."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from selfcause.model.sim import Trajectories

ORBIT_WINDOW_FRACTION = 0.5
"""Orbit types are read from the last half of a run (the transient approach excluded)."""
ORBIT_NEAR = 1.5
"""An orbit stays near its light: mean distance in the orbit window below this."""
ORBIT_TYPE2_FORWARD = 0.95
"""Type 2 drives forwards (m_L + m_R > 0) at least this fraction of the orbit window."""
ORBIT_TYPE1_MIN = 0.05
"""Type 1 spends at least this fraction driving forwards and at least this fraction backwards."""

ORBIT_LABELS = {1: "Type 1", 2: "Type 2", 3: "circling backwards", 0: "no orbit"}
"""Short names of the orbit classes that :func:`classify_orbit` returns."""
ORBIT_MEANINGS = {
    1: "alternates forward and backward passes near the light (the paper's Type 1)",
    2: "circles the light while driving forwards (the paper's Type 2)",
    3: "circles the light while driving backwards (not one of the paper's two types)",
    0: "not near the light, standing still, or none of the above",
}
"""One line per orbit class, for keys and captions."""
ORBIT_CLASSES = (1, 2, 3)
"""The orbit classes that count as orbits (0, "no orbit", does not)."""


def classify_orbit(speed: np.ndarray, distance: np.ndarray) -> int:
    """Orbit type of one trajectory from its net motor activity and distance to the light.

    Read over the last ORBIT_WINDOW_FRACTION of the samples given:
    0 (no orbit) if the mean distance there is ORBIT_NEAR or more; 2 (circling
    while driving forwards) if m_L + m_R > 0 in at least ORBIT_TYPE2_FORWARD of
    the samples; 3 (circling while driving backwards) if m_L + m_R < 0 that
    often; 1 (forward and backward passes) if it drives forwards and
    backwards each at least ORBIT_TYPE1_MIN of the time; otherwise 0.

    Class 3 is not in the paper: the shipped ancestor's long-run orbit is a
    small circle driven backwards all the time, which the paper's two types
    do not cover.
    """
    speed = np.asarray(speed, dtype=float)
    distance = np.asarray(distance, dtype=float)
    if speed.shape != distance.shape or speed.ndim != 1 or speed.size < 2:
        raise ValueError("speed and distance: two 1-D arrays of the same length (at least 2)")
    start = _window_start(speed.size)
    return int(_classify_windows(speed[None, start:], distance[None, start:])[0])


def _window_start(n_samples: int) -> int:
    """The first sample of the orbit window of a run of ``n_samples``."""
    return int(n_samples * (1 - ORBIT_WINDOW_FRACTION))


def _classify_windows(speed: np.ndarray, distance: np.ndarray) -> np.ndarray:
    """classify_orbit's rule on each row of (n, samples) arrays that hold the orbit window alone."""
    forward = np.mean(speed > 0, axis=1)
    backward = np.mean(speed < 0, axis=1)
    # the rule's tests in reverse order of precedence, so that the first that holds is the last set
    types = np.where((forward >= ORBIT_TYPE1_MIN) & (backward >= ORBIT_TYPE1_MIN), 1, 0)
    types[backward >= ORBIT_TYPE2_FORWARD] = 3
    types[forward >= ORBIT_TYPE2_FORWARD] = 2
    types[distance.mean(axis=1) >= ORBIT_NEAR] = 0
    return types


def orbit_types(run: Trajectories) -> np.ndarray:
    """(n_lights,) orbit type (0, 1, 2, 3) of every trajectory of a run."""
    n_samples = run.t.size
    if n_samples < 2:
        raise ValueError("speed and distance: two 1-D arrays of the same length (at least 2)")
    # the window alone: the page redraws the orbit types of every new run (3 ms for the whole of
    # one, 12 lights at T = 50)
    window = slice(_window_start(n_samples), None)
    speed = run.column("motor_left")[:, window] + run.column("motor_right")[:, window]
    return _classify_windows(speed, run.distance(window))


def orbit_rule() -> list[str]:
    """The orbit rule in words, with the thresholds the code uses (one source for pages and docs)."""
    tail = round(100 * ORBIT_WINDOW_FRACTION)
    one_way = round(100 * ORBIT_TYPE2_FORWARD)
    both = round(100 * ORBIT_TYPE1_MIN)
    return [
        f"Read from the last {tail}% of the run (the orbit phase; the approach is left out), from the net "
        "motor activity m_L + m_R (its sign says forwards or backwards) and the distance to the light.",
        f"No orbit: the mean distance there is {ORBIT_NEAR:g} or more.",
        f"Type 2: drives forwards (m_L + m_R > 0) in at least {one_way}% of the samples: it circles the "
        "light.",
        f"Circling backwards: m_L + m_R < 0 in at least {one_way}% of the samples (not one of the paper's "
        "two types).",
        f"Type 1: drives forwards at least {both}% and backwards at least {both}% of the time: forward and "
        "backward passes near the light.",
    ]


def describe_lights(labels) -> str:
    """Light labels as short ranges: [1, 2, 3, 5, 7, 8] -> '1-3, 5, 7-8'."""
    values = sorted(int(v) for v in labels)
    if not values:
        return "none"
    parts, start, prev = [], values[0], values[0]
    for v in [*values[1:], None]:
        if v is not None and v == prev + 1:
            prev = v
            continue
        parts.append(f"{start}" if start == prev else f"{start}-{prev}")
        if v is not None:
            start = prev = v
    return ", ".join(parts)


def orbit_summary(labels, types) -> str:
    """'Type 1 on lights 1-6, 8; no orbit on 7, 9-12' for a run's lights and their orbit classes."""
    labels, types = np.asarray(labels), np.asarray(types)
    parts = []
    for code in (1, 2, 3, 0):
        chosen = labels[types == code]
        if chosen.size:
            parts.append(f"{ORBIT_LABELS[code]} on {'light' if chosen.size == 1 else 'lights'} "
                         f"{describe_lights(chosen)}")
    return "; ".join(parts)
