"""What the analyses read of a run: time windows (the paper's 20 ≤ t ≤ 50) and the reach threshold."""

from __future__ import annotations

import numpy as np

RAINCLOUD_WINDOW = (20.0, 50.0)
"""The paper's window for motor distributions: 20 ≤ t ≤ 50 (steps 2000-5000)."""

REACH_THRESHOLD = 0.5
"""A light counts as reached when the robot ends closer to it than this."""


def window_mask(t: np.ndarray, window: tuple[float, float]) -> np.ndarray:
    """Samples with window[0] ≤ t ≤ window[1] (a half-step tolerance against rounding)."""
    lo, hi = window
    if not lo < hi:
        raise ValueError(f"window: start {lo:g} must be before end {hi:g}")
    eps = 1e-9
    return (t >= lo - eps) & (t <= hi + eps)


def samples_within(run, window) -> np.ndarray:
    """window_mask of a run's times, refusing a window that holds none of its samples."""
    mask = window_mask(run.t, window)
    if not mask.any():
        raise ValueError(f"window: no samples between {window[0]:g} and {window[1]:g} "
                         f"(the run lasts {run.t[-1]:g})")
    return mask
