"""Analyses over simulation results: rainclouds, lesions, probes and orbit types.

Pure functions of arrays and `Trajectories`; the pages and the command line
call them, and tests check them on constructed data.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .params import DEFAULT_PARAMS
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

ORBIT_LABELS = {1: "Type 1", 2: "Type 2", 3: "circling backwards", 0: "no orbit"}
"""Short names of the orbit classes that :func:`classify_orbit` returns."""
ORBIT_MEANINGS = {
    1: "forward and backward passes near the light (the ancestor's orbit in the paper)",
    2: "circles the light while driving forwards",
    3: "circles the light while driving backwards (not a type the paper names)",
    0: "not near the light, standing still, or none of the above",
}
"""One line per orbit class, for keys and captions."""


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


# --- orbit types -------------------------------------------------------------------------------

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
    start = int(speed.size * (1 - ORBIT_WINDOW_FRACTION))
    speed, distance = speed[start:], distance[start:]
    if distance.mean() >= ORBIT_NEAR:
        return 0
    forward = float(np.mean(speed > 0))
    backward = float(np.mean(speed < 0))
    if forward >= ORBIT_TYPE2_FORWARD:
        return 2
    if backward >= ORBIT_TYPE2_FORWARD:
        return 3
    if forward >= ORBIT_TYPE1_MIN and backward >= ORBIT_TYPE1_MIN:
        return 1
    return 0


def orbit_types(run: Trajectories) -> np.ndarray:
    """(n_lights,) orbit type (0, 1, 2, 3) of every trajectory of a run."""
    speed = run.column("motor_left") + run.column("motor_right")
    distance = run.distance()
    return np.array([classify_orbit(speed[i], distance[i]) for i in range(speed.shape[0])])


def orbit_rule() -> list[str]:
    """The orbit rule in words, with the thresholds the code uses (one source for pages and docs)."""
    tail = int(round(100 * ORBIT_WINDOW_FRACTION))
    one_way = int(round(100 * ORBIT_TYPE2_FORWARD))
    both = int(round(100 * ORBIT_TYPE1_MIN))
    return [
        f"Read from the last {tail}% of the run (the orbit phase; the approach is left out), from the net "
        "motor activity m_L + m_R (its sign says forwards or backwards) and the distance to the light.",
        f"No orbit: the mean distance there is {ORBIT_NEAR:g} or more.",
        f"Type 2: drives forwards (m_L + m_R > 0) in at least {one_way}% of the samples: it circles the "
        "light.",
        f"Circling backwards: m_L + m_R < 0 in at least {one_way}% of the samples (not one of the paper's "
        "types; the shipped ancestor does this).",
        f"Type 1: drives forwards at least {both}% and backwards at least {both}% of the time: forward and "
        "backward passes near the light.",
    ]


def describe_lights(labels) -> str:
    """Light labels as short ranges: [1, 2, 3, 5, 7, 8] -> '1-3, 5, 7-8'."""
    values = sorted(int(v) for v in labels)
    if not values:
        return "none"
    parts, start, prev = [], values[0], values[0]
    for v in values[1:] + [None]:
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


def motor_frame(runs: dict, window=RAINCLOUD_WINDOW, squared: bool = False):
    """A pandas DataFrame of the samples behind a raincloud: solution, light, t, m_L, m_R (and ψ = m²).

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
        if squared:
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


# --- strategy measures (the census) -----------------------------------------------------------

STRATEGY_WINDOW = RAINCLOUD_WINDOW
"""Window of the motor and ψ measures: 20 ≤ t ≤ 50, as the paper's rainclouds."""
THRESHOLD = DEFAULT_PARAMS.sigmoid_p
"""|m| = 0.5: the sigmoid interference's threshold p, below which ψ is close to 0."""
ORBIT_CLASSES = (1, 2, 3)
"""The orbit classes that count as orbits (0, "no orbit", does not)."""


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
    mask = _window_or_error(run, window)
    motor = run.column(f"motor_{side}")[:, mask]
    return float(np.mean(np.abs(motor) < threshold))


def mean_psi(run: Trajectories, side: str, window=STRATEGY_WINDOW) -> float:
    """Mean interference ψ on ``side`` within ``window``, pooled over lights (after lesions)."""
    mask = _window_or_error(run, window)
    return float(run.column(f"psi_{side}")[:, mask].mean())


def orbit_counts(run: Trajectories) -> tuple[int, int, int, int]:
    """Lights of a run in each orbit class, in the order (no orbit, Type 1, Type 2, circling backwards)."""
    types = orbit_types(run)
    return tuple(int(np.count_nonzero(types == code)) for code in (0, 1, 2, 3))


def _window_or_error(run: Trajectories, window) -> np.ndarray:
    mask = window_mask(run.t, window)
    if not mask.any():
        raise ValueError(f"window: no samples between {window[0]:g} and {window[1]:g} "
                         f"(the run lasts {run.t[-1]:g})")
    return mask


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


# --- beyond the paper: replayed interference and neuron lesions ---------------------------------

REPLAY_DELAYS = (0.1, 0.5, 1.0)
"""Delays δ (time units) of the delayed replays in :func:`replay_table`."""
YOKED_OFFSET = 6
"""Yoked replays in :func:`replay_table` take the recording of the opposite clock light (h + 6)."""


def replay_conditions(condition: Condition, delays=REPLAY_DELAYS, offset: int = YOKED_OFFSET) -> dict:
    """{name: condition} for the reafference test, both sides replayed: intact, own, yoked, delayed δ."""
    from .sim import Replay

    def both(mode, **kw):
        return condition.with_(replays=(Replay("left", mode, **kw), Replay("right", mode, **kw)))

    out = {"intact": condition, "own": both("own"), f"yoked +{offset}": both("yoked", offset=offset)}
    for delay in delays:
        out[f"delayed {delay:g}"] = both("delayed", delay=delay)
    return out


def run_summary(run: Trajectories, threshold: float = REACH_THRESHOLD) -> dict:
    """Lights reached (distance at T below threshold), of how many, and the mean fitness."""
    reached = run.final_distance < threshold
    return {"reached": int(reached.sum()), "lights": int(reached.size), "fitness": float(run.fitness.mean())}


def replay_table(genome, condition: Condition, lights="clock", delays=REPLAY_DELAYS,
                 offset: int = YOKED_OFFSET, threshold: float = REACH_THRESHOLD) -> list[dict]:
    """One row per replay (intact, own, yoked, delayed δ): lights reached and mean fitness.

    A controller that needs its interference to be its own should fail the yoked and
    delayed replays; one that avoids or ignores interference should not care.
    """
    return [{"replay": name, **run_summary(simulate(genome, lights, cond, record_every=100), threshold)}
            for name, cond in replay_conditions(condition, delays, offset).items()]


def neuron_lesion_table(genome, condition: Condition, value="mean", onset: float = 0.0, lights="clock",
                        threshold: float = REACH_THRESHOLD) -> list[dict]:
    """Lights reached and mean fitness intact and with each single neuron's output clamped.

    value: 'mean' (its mean over the intact run of each light) or a number in [0, 1];
    clamped from time onset on, on top of the condition's own lesions.
    """
    rows = [{"neuron": "intact", **run_summary(simulate(genome, lights, condition, record_every=100),
                                              threshold)}]
    spelled = value if value == "mean" else f"{float(value):g}"
    for i in range(10):
        text = f"neuron:{i}={spelled}" + (f"@{onset:g}" if onset else "")
        cond = condition.with_(lesions=frozenset(condition.lesions) | {text})
        rows.append({"neuron": i, **run_summary(simulate(genome, lights, cond, record_every=100), threshold)})
    return rows


# --- λ robustness --------------------------------------------------------------------------------

ROBUSTNESS_LAMS = tuple(round(0.05 * i, 2) for i in range(21))
"""λ = 0, 0.05, ..., 1."""


@dataclass(frozen=True)
class Robustness:
    """Fitness and lights reached of each genome at each λ: fitness, reached (n_genomes, n_lams)."""

    lams: np.ndarray
    fitness: np.ndarray
    reached: np.ndarray
    n_lights: int
    condition: Condition

    def rows(self, names) -> list[dict]:
        """One row per genome and λ: solution, lam, fitness, reached, lights."""
        return [{"solution": name, "lam": float(lam), "fitness": float(self.fitness[g, i]),
                 "reached": int(self.reached[g, i]), "lights": self.n_lights}
                for g, name in enumerate(names) for i, lam in enumerate(self.lams)]


def robustness(population, condition: Condition, lams=ROBUSTNESS_LAMS, lights="clock",
               threshold: float = REACH_THRESHOLD) -> Robustness:
    """Each genome at every λ in its condition's interference function, in one batch of the scoring kernel.

    population: a Genome, a Population or arrays (tau, bias, weights), as for sim.fitness_table;
    condition gives the interference, duration and lesions (its own λ is replaced by each of lams).
    Fitness is the mean over the lights; reached counts the lights closer than threshold at T.
    """
    from . import kernels
    from .sim import _lanes, _population_arrays, as_lights

    if not np.isfinite(threshold) or threshold <= 0:
        raise ValueError(f"threshold: must be a positive number, got {threshold}")
    lam_values = np.array([Condition(lam=lam).lam for lam in lams], dtype=float)  # each checked
    if lam_values.size == 0:
        raise ValueError("lams: give at least one λ")
    if condition.probes or condition.needs_recording:
        raise ValueError("robustness: probes, replays and neuron lesions need simulate(); leave them out")
    tau, bias, weights = _population_arrays(population)
    xy, _ = as_lights(lights)
    n_genomes, n_lams, n_lights = tau.shape[0], lam_values.size, xy.shape[0]
    genome_of_trial = np.repeat(np.arange(n_genomes), n_lams * n_lights)
    lam_of_trial = np.tile(np.repeat(lam_values, n_lights), n_genomes)
    trial_lights = np.ascontiguousarray(np.tile(xy, (n_genomes * n_lams, 1)))
    n = condition.n_steps
    fitness, trace = kernels.trace_trials(tau, bias, weights, genome_of_trial, trial_lights,
                                          condition.kind_code, lam_of_trial, n, n, condition.env_gain(),
                                          condition.psi_gain(), condition.params,
                                          _lanes(genome_of_trial.size), psi_table=condition.psi_table())
    end = trace[:, -1, :2]
    near = np.hypot(end[:, 0] - trial_lights[:, 0], end[:, 1] - trial_lights[:, 1]) < threshold
    shape = (n_genomes, n_lams, n_lights)
    return Robustness(lam_values, fitness.reshape(shape).mean(axis=2), near.reshape(shape).sum(axis=2),
                      n_lights, condition)
