"""Analyses beyond the paper: replayed interference (the reafference test), single-neuron lesions and
robustness to λ, as tables of lights reached and fitness."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from selfcause import kernels
from selfcause.analysis.windows import REACH_THRESHOLD
from selfcause.model.sim import (
    Condition,
    Replay,
    Trajectories,
    _lanes,
    _population_arrays,
    as_lights,
    simulate,
)

REPLAY_DELAYS = (0.1, 0.5, 1.0)
"""Delays δ (time units) of the delayed replays in :func:`replay_table`."""
YOKED_OFFSET = 6
"""Yoked replays in :func:`replay_table` take the recording of the opposite clock light (h + 6)."""


def replay_conditions(condition: Condition, delays=REPLAY_DELAYS, offset: int = YOKED_OFFSET) -> dict:
    """{name: condition} for the reafference test, both sides replayed: intact, own, yoked, delayed δ,
    mean (each light's own mean ψ, a constant) and removed (ψ = 0, the interference lesion)."""
    def both(mode, **kw):
        return condition.with_(replays=(Replay("left", mode, **kw), Replay("right", mode, **kw)))

    out = {"intact": condition, "own": both("own"), f"yoked +{offset}": both("yoked", offset=offset)}
    for delay in delays:
        out[f"delayed {delay:g}"] = both("delayed", delay=delay)
    out["mean"] = both("mean")
    out["removed"] = both("constant", value=0.0)
    return out


def mean_reading(rows: list[dict], enough: int = 10) -> str:
    """'Needs only its mean?' read from a :func:`replay_table`: the mean replay against intact and removed.

    The mean is enough when the mean replay still reaches ``enough`` lights (the census's
    needs-interference threshold, 10 of 12 on the clock); it stands in for ψ when, besides, removing ψ
    loses lights the mean keeps.
    """
    by = {r["replay"]: r for r in rows}
    intact, mean, removed = by["intact"], by["mean"], by["removed"]
    n = intact["lights"]
    counts = (f"with ψ replaced by its mean on both sides it reaches {mean['reached']} of {n} lights "
              f"(intact {intact['reached']}, ψ removed {removed['reached']})")
    if mean["reached"] >= min(enough, n) and removed["reached"] < mean["reached"]:
        return f"Needs only its mean: yes. {counts[0].upper()}{counts[1:]}: a constant does what its ψ does."
    if mean["reached"] >= min(enough, n):
        return f"Needs only its mean: it does not need ψ at all. {counts[0].upper()}{counts[1:]}."
    return (f"Needs only its mean: no. {counts[0].upper()}{counts[1:]}: it uses how its ψ changes, "
            f"not only how much there is.")


def run_summary(run: Trajectories, threshold: float = REACH_THRESHOLD) -> dict:
    """Lights reached (distance at T below threshold), of how many, and the mean fitness."""
    reached = run.final_distance < threshold
    return {"reached": int(reached.sum()), "lights": int(reached.size), "fitness": float(run.fitness.mean())}


def replay_table(genome, condition: Condition, lights="clock", delays=REPLAY_DELAYS,
                 offset: int = YOKED_OFFSET, threshold: float = REACH_THRESHOLD,
                 simulator=simulate) -> list[dict]:
    """One row per replay (intact, own, yoked, delayed δ, mean, removed): lights reached and mean fitness.

    A controller that needs its interference to be its own should fail the yoked and
    delayed replays; one that avoids or ignores interference should not care. ``simulator``: what
    simulates, with ``simulate``'s signature (a page passes its cache of runs).
    """
    return [{"replay": name,
             **run_summary(simulator(genome, lights, cond, record_every=100), threshold)}
            for name, cond in replay_conditions(condition, delays, offset).items()]


def neuron_lesion_table(genome, condition: Condition, value="mean", onset: float = 0.0, lights="clock",
                        threshold: float = REACH_THRESHOLD, simulator=simulate) -> list[dict]:
    """Lights reached and mean fitness intact and with each single neuron's output clamped.

    value: 'mean' (its mean over the intact run of each light) or a number in [0, 1];
    clamped from time onset on, on top of the condition's own lesions. A row's ``neuron`` is the index
    0..9 (``neuron:I`` lesions, columns n0..n9): the paper's neuron ``neuron`` + 1. ``simulator``:
    as in :func:`replay_table`.
    """
    rows = [{"neuron": "intact", **run_summary(simulator(genome, lights, condition, record_every=100),
                                              threshold)}]
    spelled = value if value == "mean" else f"{float(value):g}"
    for i in range(10):
        text = f"neuron:{i}={spelled}" + (f"@{onset:g}" if onset else "")
        cond = condition.with_(lesions=frozenset(condition.lesions) | {text})
        run = simulator(genome, lights, cond, record_every=100)
        rows.append({"neuron": i, **run_summary(run, threshold)})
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
