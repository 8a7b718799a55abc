"""Strategy measures: what one evolved genome does in its own condition (the census's columns).

strategy_measures(genome, condition) runs the genome intact, without each side's
interference and to t = 50, and returns a StrategyMeasures; the functions it
is made of read one measure from one run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .orbits import ORBIT_CLASSES as ORBIT_CLASSES
from .orbits import orbit_types
from .params import DEFAULT_PARAMS
from .sim import Condition, Trajectories, simulate
from .windows import RAINCLOUD_WINDOW, REACH_THRESHOLD, samples_within

STRATEGY_WINDOW = RAINCLOUD_WINDOW
"""Window of the motor and ψ measures: 20 ≤ t ≤ 50, as the paper's rainclouds."""
THRESHOLD = DEFAULT_PARAMS.sigmoid_p
"""|m| = 0.5: the sigmoid interference's threshold p, below which ψ is close to 0."""


@dataclass(frozen=True)
class StrategyMeasures:
    """What one genome does in one condition (see :func:`strategy_measures`).

    ``reached*`` count the 12 clock lights ended within :data:`REACH_THRESHOLD`
    at the condition's own T (the evolution T); the per-side shares and mean ψ
    are pooled over the 12 clock lights over :data:`STRATEGY_WINDOW` of a run in
    the same condition; ``orbits`` counts lights per orbit class (0-3) of that
    run (:func:`orbit_types`); ``bias_0``, ``bias_1`` are the input neurons' β.
    """

    fitness: float
    reached: int
    reached_without_left: int
    reached_without_right: int
    below_threshold_left: float
    below_threshold_right: float
    psi_left: float
    psi_right: float
    orbits: tuple[int, int, int, int]
    bias_0: float
    bias_1: float


def lights_reached(run: Trajectories, threshold: float = REACH_THRESHOLD) -> int:
    """How many of a run's lights it ends closer to than ``threshold`` (at its last sample)."""
    return int(np.count_nonzero(run.final_distance < threshold))


def below_threshold_share(run: Trajectories, side: str, window=STRATEGY_WINDOW,
                          threshold: float = THRESHOLD) -> float:
    """Share of the samples within ``window``, pooled over lights, where |m| < threshold on ``side``."""
    mask = samples_within(run, window)
    motor = run.column(f"motor_{side}")[:, mask]
    return float(np.mean(np.abs(motor) < threshold))


def mean_psi(run: Trajectories, side: str, window=STRATEGY_WINDOW) -> float:
    """Mean interference ψ on ``side`` within ``window``, pooled over lights (after lesions)."""
    mask = samples_within(run, window)
    return float(run.column(f"psi_{side}")[:, mask].mean())


def orbit_counts(run: Trajectories) -> tuple[int, int, int, int]:
    """Lights of a run in each orbit class, in the order (no orbit, Type 1, Type 2, circling backwards)."""
    types = orbit_types(run)
    return tuple(int(np.count_nonzero(types == code)) for code in (0, 1, 2, 3))


def strategy_measures(genome, condition: Condition) -> StrategyMeasures:
    """Every census measure of ``genome`` in ``condition`` (its own: the one it evolved in).

    Three runs on the 12 clock lights at the condition's T (intact, without the
    left interference, without the right) give the lights reached; one intact run
    to t = 50 gives the motor shares, mean ψ and orbit classes.
    """
    base = condition.with_(lesions=frozenset(), probes=())
    intact = simulate(genome, "clock", base)
    no_left = simulate(genome, "clock", base.with_(lesions=frozenset({"interference-left"})))
    no_right = simulate(genome, "clock", base.with_(lesions=frozenset({"interference-right"})))
    long = simulate(genome, "clock", base.with_(duration=STRATEGY_WINDOW[1]))
    bias = np.asarray(genome.bias, dtype=float)
    return StrategyMeasures(
        fitness=intact.mean_fitness, reached=lights_reached(intact),
        reached_without_left=lights_reached(no_left), reached_without_right=lights_reached(no_right),
        below_threshold_left=below_threshold_share(long, "left"),
        below_threshold_right=below_threshold_share(long, "right"),
        psi_left=mean_psi(long, "left"), psi_right=mean_psi(long, "right"),
        orbits=orbit_counts(long), bias_0=float(bias[0]), bias_1=float(bias[1]))
