"""λ robustness: 21 λ × 12 clock lights in one batch of the scoring kernel, per shipped solution.

    python benchmarks/bench_robustness.py [--duration 20] [--repeats 5]

For each of the five paper solutions (each in its own interference function): the best of
`repeats` timings of ``analysis.robustness`` (252 trials, one kernel call), and for
comparison the same 21 λ as 21 separate ``fitness_table`` calls (12 trials each).
The last row: all five solutions in one batch (1260 trials).
"""

from __future__ import annotations

import argparse
import time

from selfcause import Condition, Population, load_genome
from selfcause.analysis.paper import ROBUSTNESS_LAMS, robustness
from selfcause.model.sim import fitness_table, warm_up

SOLUTIONS = ("ancestor", "control", "sigmoid", "squared", "sinusoidal")
OWN = {"ancestor": "none", "control": "none", "sigmoid": "sigmoid", "squared": "squared",
       "sinusoidal": "sinusoidal"}


def best_of(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=20.0)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    warm_up()
    genomes = {name: load_genome(f"data/populations/{name}.json") for name in SOLUTIONS}
    print(f"21 lambda x 12 clock lights, T = {args.duration:g}, best of {args.repeats}")
    print("solution   | one batch (252 trials) ms | 21 separate calls ms | lights reached at each lambda")
    print("-" * 100)
    for name, genome in genomes.items():
        cond = Condition(OWN[name], 0.0, args.duration)
        robustness(genome, cond)  # compile or load
        batch = best_of(lambda g=genome, c=cond: robustness(g, c), args.repeats)
        separate = best_of(lambda g=genome, c=cond: [fitness_table(g, "clock", c.with_(lam=lam))
                                                      for lam in ROBUSTNESS_LAMS], args.repeats)
        reached = robustness(genome, cond).reached[0]
        print(f"{name:10s} | {batch * 1e3:24.1f} | {separate * 1e3:20.1f} | {' '.join(map(str, reached))}")
    population = Population(tuple(genomes.values()))
    cond = Condition("squared", 0.0, args.duration)
    both = best_of(lambda: robustness(population, cond), args.repeats)
    print(f"all five, squared, one batch of 1260 trials: {both * 1e3:.1f} ms")


if __name__ == "__main__":
    main()
