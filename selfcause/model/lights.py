"""Light positions: the 12 clock lights for evaluation, four square lights for evolution."""

from __future__ import annotations

import math

import numpy as np

from selfcause.core.params import LIGHT_DISTANCE

CLOCK_HOURS = tuple(range(1, 13))


def clock_lights(distance: float = LIGHT_DISTANCE) -> np.ndarray:
    """(12, 2) positions of the clock lights 1..12: light h at angle π/2 − h·π/6.

    12 is at (0, 3), 3 at (3, 0), 6 at (0, −3), 9 at (−3, 0).
    """
    angles = [math.pi / 2 - h * math.pi / 6 for h in CLOCK_HOURS]
    return np.array([[distance * math.cos(a), distance * math.sin(a)] for a in angles])


def square_lights(phi: float, distance: float = LIGHT_DISTANCE) -> np.ndarray:
    """(4, 2) positions at angles φ, φ + π/2, φ + π, φ + 3π/2: one generation's lights."""
    angles = [phi + q * math.pi / 2 for q in range(4)]
    return np.array([[distance * math.cos(a), distance * math.sin(a)] for a in angles])
