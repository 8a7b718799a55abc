"""Strategy measures: what one evolved genome does in its own condition (the census's columns).

strategy_measures(genome, condition) runs the genome intact, without each side's
interference, with each side's ψ replaced by its mean, and to t = 50, and returns a
StrategyMeasures; motor_profile(genome) is an ancestor's orbit profile (how often its motors
sit below the sigmoid's threshold, and how often they cross it); the functions they are made
of read one measure from one run.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from selfcause.analysis.orbits import ORBIT_CLASSES as ORBIT_CLASSES
from selfcause.analysis.orbits import orbit_types
from selfcause.analysis.windows import RAINCLOUD_WINDOW, REACH_THRESHOLD, samples_within
from selfcause.core.params import DEFAULT_PARAMS
from selfcause.model.sim import Condition, Replay, Trajectories, simulate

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
    reached_mean_left: int = 0
    """Lights reached (at the condition's T) with the left ψ replaced by its mean over the trial."""
    reached_mean_right: int = 0
    trial_psi_left: float = 0.0
    """Mean ψ on the left over the whole evolution trial (every sample, 12 clock lights, intact)."""
    trial_psi_right: float = 0.0
    crossings_left: float = 0.0
    """Crossings of |m| = 0.5 by the left motor per time unit over :data:`STRATEGY_WINDOW` (mean over
    the lights)."""
    crossings_right: float = 0.0


@dataclass(frozen=True)
class MotorProfile:
    """An ancestor's orbit profile: per side, the share of 20 ≤ t ≤ 50 samples with |m| < 0.5
    (pooled over the 12 clock lights) and the crossings of |m| = 0.5 per time unit (mean over lights),
    in the condition it evolved in (none, λ 0 for the paper's ancestor)."""

    below_threshold_left: float
    below_threshold_right: float
    crossings_left: float
    crossings_right: float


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


def threshold_crossings(run: Trajectories, side: str, window=STRATEGY_WINDOW,
                        threshold: float = THRESHOLD) -> float:
    """Crossings of |m| = threshold by ``side``'s motor per time unit within ``window``, mean over lights.

    A crossing is a change of the sign of |m| − threshold between two consecutive samples (a sample
    exactly at the threshold counts as above it).
    """
    mask = samples_within(run, window)
    above = np.abs(run.column(f"motor_{side}")[:, mask]) >= threshold
    changes = np.count_nonzero(above[:, 1:] != above[:, :-1], axis=1)
    span = float(run.t[mask][-1] - run.t[mask][0])
    return float(changes.mean() / span) if span > 0 else 0.0


def motor_profile(genome, condition: Condition | None = None) -> MotorProfile:
    """The orbit profile of ``genome`` on the 12 clock lights to t = 50 in ``condition`` (default: the
    paper's ancestral condition, none with λ 0); see :class:`MotorProfile`."""
    base = (condition or Condition("none", 0.0)).with_(lesions=frozenset(), probes=(), replays=(),
                                                       duration=STRATEGY_WINDOW[1])
    run = simulate(genome, "clock", base)
    return MotorProfile(below_threshold_share(run, "left"), below_threshold_share(run, "right"),
                        threshold_crossings(run, "left"), threshold_crossings(run, "right"))


def orbit_counts(run: Trajectories) -> tuple[int, int, int, int]:
    """Lights of a run in each orbit class, in the order (no orbit, Type 1, Type 2, circling backwards)."""
    types = orbit_types(run)
    return tuple(int(np.count_nonzero(types == code)) for code in (0, 1, 2, 3))


def strategy_measures(genome, condition: Condition) -> StrategyMeasures:
    """Every census measure of ``genome`` in ``condition`` (its own: the one it evolved in).

    Five runs on the 12 clock lights at the condition's T (intact, without the
    left interference, without the right, and with each side's ψ replaced by its
    mean) give the lights reached and the mean ψ over the trial; one intact run
    to t = 50 gives the motor shares and crossings, mean ψ and orbit classes.
    """
    base = condition.with_(lesions=frozenset(), probes=(), replays=())
    intact = simulate(genome, "clock", base)
    no_left = simulate(genome, "clock", base.with_(lesions=frozenset({"interference-left"})))
    no_right = simulate(genome, "clock", base.with_(lesions=frozenset({"interference-right"})))
    mean_left = simulate(genome, "clock", base.with_(replays=(Replay("left", "mean"),)))
    mean_right = simulate(genome, "clock", base.with_(replays=(Replay("right", "mean"),)))
    long = simulate(genome, "clock", base.with_(duration=STRATEGY_WINDOW[1]))
    bias = np.asarray(genome.bias, dtype=float)
    return StrategyMeasures(
        fitness=intact.mean_fitness, reached=lights_reached(intact),
        reached_without_left=lights_reached(no_left), reached_without_right=lights_reached(no_right),
        below_threshold_left=below_threshold_share(long, "left"),
        below_threshold_right=below_threshold_share(long, "right"),
        psi_left=mean_psi(long, "left"), psi_right=mean_psi(long, "right"),
        orbits=orbit_counts(long), bias_0=float(bias[0]), bias_1=float(bias[1]),
        reached_mean_left=lights_reached(mean_left), reached_mean_right=lights_reached(mean_right),
        trial_psi_left=float(intact.column("psi_left").mean()),
        trial_psi_right=float(intact.column("psi_right").mean()),
        crossings_left=threshold_crossings(long, "left"), crossings_right=threshold_crossings(long, "right"))
