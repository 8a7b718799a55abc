"""Generations per second of the microbial GA, population 50, four lights a generation.

    python benchmarks/bench_ga.py [--generations 300]

Two numbers per trial duration T: ``ga.step`` alone (scoring 200 trials with
the batched kernel, tournaments and mutation), and ``evolve.evolve``, the run
loop with its checkpoints (every 50 generations, fsync'd) and the final
clock-light sorting, which is what ``selfcause evolve`` does.

Measured on the development machine (2 shared cores), see the table in
data/populations/README.md ("Speed"), where the wall time of
``selfcause reproduce`` is also given.
"""

from __future__ import annotations

import argparse
import tempfile
import time

from selfcause.evolution.evolve import EvolveConfig, condition_score, evolve
from selfcause.evolution.ga import random_state, step
from selfcause.model.sim import Condition, warm_up


def bench_step(duration: float, generations: int) -> float:
    condition = condition_score(Condition("squared", 0.5, duration))
    state = random_state(1, 50)
    step(state, condition)
    start = time.perf_counter()
    for _ in range(generations):
        step(state, condition)
    return generations / (time.perf_counter() - start)


def bench_evolve(duration: float, generations: int) -> float:
    config = EvolveConfig("squared", 0.5, duration, generations, 1, 50)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        evolve(config, folder + "/run")
        return generations / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=300, help="generations timed per row")
    args = parser.parse_args()
    warm_up()
    print(f"{'T':>4} {'steps/trial':>11} {'ga.step gen/s':>14} {'evolve gen/s':>13}")
    for duration in (10.0, 20.0):
        rate_step = bench_step(duration, args.generations)
        rate_evolve = bench_evolve(duration, args.generations)
        print(f"{duration:>4g} {round(duration / 0.01):>11d} {rate_step:>14.1f} {rate_evolve:>13.1f}")


if __name__ == "__main__":
    main()
