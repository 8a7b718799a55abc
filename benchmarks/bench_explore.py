"""How long the server takes to recompute the Explore view (budget: 100 ms).

A change of λ, the interference function or the duration on the Explore page
costs one simulation of the 12 clock lights (T = 50 by default) plus the two
figures and their JSON for the browser. This times each part, without the
run cache (every repeat is a cache miss), and prints median and max:

    python benchmarks/bench_explore.py [--repeats 30] [--duration 50] [--genome FILE]

The genome is data/populations/ancestor.json's first member when it exists,
else a fixed random one (the cost does not depend on the weights). Numba is
warmed up first, as the app does at start-up. Exit status 1 if the median
total is over the budget. Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np
from checkout import ROOT  # first, before selfcause: this checkout's code
from plotly.io.json import to_json_plotly

from selfcause import figures
from selfcause.core.params import INPUT_NEURONS
from selfcause.genomes.files import load_genome
from selfcause.genomes.types import Genome
from selfcause.model.sim import Condition, simulate, warm_up

BUDGET_MS = 100.0


def _genome(path: str | None) -> tuple[Genome, str]:
    candidate = Path(path) if path else ROOT / "data" / "populations" / "ancestor.json"
    if candidate.is_file():
        return load_genome(candidate), str(candidate.relative_to(ROOT) if not path else candidate)
    rng = np.random.default_rng(0)
    weights = rng.uniform(-5, 5, (10, 10))
    weights[list(INPUT_NEURONS)] = 0.0
    genome = Genome.from_arrays(rng.uniform(0.2, 3, 10), np.clip(-0.5 * weights.sum(1), -5, 5), weights)
    return genome, "a random genome (no ancestor.json yet)"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=30)
    parser.add_argument("--duration", type=float, default=50.0)
    parser.add_argument("--genome", default=None, help="a genome or population file")
    args = parser.parse_args(argv)

    genome, source = _genome(args.genome)
    warm_up()
    condition = Condition("squared", 0.5, args.duration)
    parts: dict[str, list[float]] = {k: [] for k in ("simulate", "arena", "series", "json", "total")}
    for i in range(args.repeats + 2):
        cond = condition.with_(lam=0.5 + 1e-6 * i)  # a new condition each time, as a user's change is
        t0 = time.perf_counter()
        run = simulate(genome, "clock", cond)
        t1 = time.perf_counter()
        # as the page builds them (pages/explore.py): dicts, the robot as shapes
        arena = figures.arena_figure(run, star_time=10.0, t=10.0, focus=11, robot_shapes_=True,
                                     dragmode="zoom", as_dict=True)
        t2 = time.perf_counter()
        series = figures.timeseries_figure(run, 11, genome=genome, t=10.0, as_dict=True)
        t3 = time.perf_counter()
        payload = to_json_plotly(arena) + to_json_plotly(series)  # what Dash sends them with
        t4 = time.perf_counter()
        if i < 2:  # the first calls warm plotly's caches
            continue
        for key, value in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t4 - t3, t4 - t0), strict=True):
            parts[key].append(1e3 * value)

    labels = {
        "simulate": f"simulate 12 lights, T = {args.duration:g} ({run.t.size} samples each)",
        "arena": "arena figure",
        "series": "time-series figure",
        "json": f"JSON for the browser ({len(payload) / 1e3:.0f} kB)",
        "total": "total: one Explore recompute",
    }
    print(f"Explore recompute, {args.repeats} repeats, genome: {source}")
    print(f"{'part':<52} {'median ms':>10} {'max ms':>9}")
    print("-" * 73)
    for key, values in parts.items():
        print(f"{labels[key]:<52} {statistics.median(values):>10.1f} {max(values):>9.1f}")
    median_total = statistics.median(parts["total"])
    verdict = "within" if median_total <= BUDGET_MS else "OVER"
    print("-" * 73)
    print(f"budget {BUDGET_MS:g} ms: median total {median_total:.1f} ms is {verdict} budget")
    return 0 if median_total <= BUDGET_MS else 1


if __name__ == "__main__":
    sys.exit(main())
