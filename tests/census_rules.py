"""The census's measures and labels of one row, recomputed from its genome by the README's rules (written
out here again rather than taken from selfcause.census): for the shipped census's and study's tests."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from selfcause.analysis.paper import orbit_types
from selfcause.genomes.files import load_genome
from selfcause.model.sim import Condition, Replay, simulate


def recompute(row, folder: Path) -> dict:
    """Every measure of one row from its genome (beside its table in ``folder``), from the README's
    definitions."""
    genome = load_genome(folder / row["genome_file"], int(row["genome_index"]))
    own = Condition(row["interference"], float(row["lam"]), float(row["duration"]))

    def reached(lesions=()):
        run = simulate(genome, "clock", own.with_(lesions=frozenset(lesions)))
        return int(np.sum(run.final_distance < 0.5)), run.mean_fitness

    intact, fitness = reached()
    long = simulate(genome, "clock", own.with_(duration=50.0))
    window = (long.t >= 20 - 1e-9) & (long.t <= 50 + 1e-9)
    out = {"fitness": fitness, "reached": intact,
           "reached_without_left": reached(["interference-left"])[0],
           "reached_without_right": reached(["interference-right"])[0],
           "bias_0": float(genome.bias[0]), "bias_1": float(genome.bias[1])}
    for side in ("left", "right"):
        out[f"below_threshold_{side}"] = float(np.mean(np.abs(long.column(f"motor_{side}")[:, window]) < 0.5))
        out[f"psi_{side}"] = float(long.column(f"psi_{side}")[:, window].mean())
    types = orbit_types(long)
    for code, name in enumerate(("orbit_none", "orbit_type1", "orbit_type2", "orbit_backwards")):
        out[name] = int(np.sum(types == code))
    # the mean replay, built here light by light as a constant ψ: each light its own mean
    run = simulate(genome, "clock", own)
    for i, side in enumerate(("left", "right")):
        means = run.column(f"psi_{side}").mean(axis=1)
        ends = [simulate(genome, [light], own.with_(replays=(Replay(side, "constant", value=float(v)),)))
                .final_distance[0] for light, v in zip(run.lights, means, strict=True)]
        out[f"reached_mean_{side}"] = int(np.sum(np.array(ends) < 0.5))
        out[f"expected_shift_{i}"] = -float(row["lam"]) * 5.0 * float(run.column(f"psi_{side}").mean())
        above = np.abs(long.column(f"motor_{side}")[:, window]) >= 0.5
        out[f"crossings_{side}"] = float(np.mean(np.sum(above[:, 1:] != above[:, :-1], axis=1)) / 30.0)
    return out


def labels(m: dict, ancestor_bias) -> list[str]:
    out = [f"avoids-{s}" for s in ("left", "right") if m[f"below_threshold_{s}"] >= 0.99]
    needs = [s for s in ("left", "right") if m["reached"] >= 10 and m[f"reached_without_{s}"] <= 6]
    out += [f"needs-interference-{s}" for s in needs]
    out += [f"needs-only-mean-{s}" for s in needs if m[f"reached_mean_{s}"] >= 10]
    raised = ancestor_bias is not None and all(m[f"bias_{i}"] >= ancestor_bias[i] + 1.0 for i in (0, 1))
    if raised:
        out.append("raised-input-biases")
    if sum(m[c] >= 2 for c in ("orbit_type1", "orbit_type2", "orbit_backwards")) >= 2:
        out.append("two-orbit-types")
    return out
