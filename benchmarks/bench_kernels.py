"""Speed of the scoring kernel against the straightforward baseline.

    python benchmarks/bench_kernels.py [--duration T] [--population-size P] [--whole-process]

Prints ns per trial-step (one trial = one genome on one light; one step = one
Euler update) for the baseline (benchmarks/baseline_kernel.py: prange over
trials, scalar loop, libm exp) and for selfcause.kernels.score_trials (trials
batched in SIMD lanes, vectorised exp and sin/cos), on one thread and on all
of Numba's threads, and their largest relative difference in fitness.

--whole-process also times, as whole processes with start-up included,
`selfcause evaluate` against the baseline's own script on a population of P
over the 12 clock lights (the issue's judged case: P = 100, T = 1000).
Run it alone: anything else on the machine skews both columns.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numba
import numpy as np
from baseline_kernel import baseline_score_trials  # beside this script (sys.path[0])

from selfcause import kernels
from selfcause.core.params import BIAS_BOUNDS, DEFAULT_PARAMS, TAU_BOUNDS, WEIGHT_BOUNDS, n_updates
from selfcause.genomes.files import save_population
from selfcause.genomes.types import Genome, Population
from selfcause.model.lights import clock_lights


def random_population(size: int, seed: int = 2022) -> Population:
    rng = np.random.default_rng(seed)
    genomes = []
    for _ in range(size):
        weights = rng.uniform(*WEIGHT_BOUNDS, (10, 10))
        weights[:2] = 0
        genomes.append(Genome.from_arrays(rng.uniform(*TAU_BOUNDS, 10), rng.uniform(*BIAS_BOUNDS, 10),
                                          weights))
    return Population(tuple(genomes), {"provenance": f"benchmarks/bench_kernels.py seed {seed}"})


def best_of(fn, repeats):
    best = float("inf")
    for _ in range(repeats):
        start = time.perf_counter()
        result = fn()
        best = min(best, time.perf_counter() - start)
    return best, result


def in_process(population: Population, duration: float, kind: int, repeats: int) -> None:
    tau, bias, weights = population.arrays()
    n_pop = tau.shape[0]
    genome_of_trial = np.repeat(np.arange(n_pop), 12)
    lights = np.ascontiguousarray(np.tile(clock_lights(), (n_pop, 1)))
    gains = np.ones(2)
    n_steps = n_updates(duration)
    work = genome_of_trial.size * n_steps

    def run(kernel, steps=n_steps):
        return kernel(tau, bias, weights, genome_of_trial, lights, kind, 0.5, steps, gains, gains,
                      DEFAULT_PARAMS)

    for kernel in (baseline_score_trials, kernels.score_trials):  # compile or load from cache
        run(kernel, 10)
    threads_all = numba.config.NUMBA_NUM_THREADS
    print(f"population {n_pop} x 12 clock lights, T = {duration:g} ({work / 1e6:.1f} M trial-steps), "
          f"interference code {kind}, best of {repeats}")
    print(f"{'threads':>7} | {'baseline ns/trial-step':>22} | {'selfcause ns/trial-step':>23} | "
          f"{'speed-up':>8} | {'max rel diff':>12}")
    print("-" * 86)
    for threads in sorted({1, threads_all}):
        numba.set_num_threads(threads)
        t_base, f_base = best_of(lambda: run(baseline_score_trials), repeats)
        t_fast, f_fast = best_of(lambda: run(kernels.score_trials), repeats)
        diff = float(np.max(np.abs(f_fast / f_base - 1)))
        print(f"{threads:>7} | {t_base / work * 1e9:>22.1f} | {t_fast / work * 1e9:>23.1f} | "
              f"{t_base / t_fast:>7.2f}x | {diff:>12.1e}")
    numba.set_num_threads(threads_all)


def whole_process(population: Population, duration: float, repeats: int, kind: int) -> None:
    from selfcause.core.params import INTERFERENCE_KINDS

    name, lam = INTERFERENCE_KINDS[kind], ("0" if kind == 0 else "0.5")
    here = Path(__file__).resolve().parent
    with tempfile.TemporaryDirectory() as tmp:
        pop_path = str(Path(tmp) / "population.json")
        save_population(pop_path, population)
        fast_out, base_out = Path(tmp) / "fast.json", Path(tmp) / "base.json"
        commands = {
            "baseline": [sys.executable, str(here / "baseline_kernel.py"), pop_path, str(duration),
                         base_out, name, lam],
            "selfcause evaluate": ["selfcause", "evaluate", "--population", pop_path, "--clock",
                                   "--interference", name, "--lam", lam, "--duration", str(duration),
                                   "--out", fast_out],
        }
        times = {}
        for label, command in commands.items():
            subprocess.run(command, check=True)  # warm Numba's cache
            times[label] = best_of(lambda c=command: subprocess.run(c, check=True), repeats)[0]
        fast = np.array(json.loads(fast_out.read_text())["fitness"])
        base = np.array(json.loads(base_out.read_text())["fitness"])
    print(f"\nwhole process, population {len(population)} x 12 clock lights, T = {duration:g}, "
          f"interference {name}, lambda {lam}, best of {repeats} (start-up included)")
    print(f"{'command':>20} | {'seconds':>8}")
    print("-" * 32)
    for command, seconds in times.items():
        print(f"{command:>20} | {seconds:>8.2f}")
    rel = np.abs(fast / base - 1)
    print(f"speed-up {times['baseline'] / times['selfcause evaluate']:.2f}x; mean fitness per genome: "
          f"max rel diff {rel.max():.1e}, {np.mean(rel <= 1e-9):.0%} of genomes within 1e-9")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=100.0)
    parser.add_argument("--population-size", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--interference", type=int, default=2, help="kernel code: 0 none .. 3 sinusoidal")
    parser.add_argument("--whole-process", action="store_true")
    parser.add_argument("--population", metavar="FILE", default=None,
                        help="a population file to time instead of random genomes (repeated to the size)")
    args = parser.parse_args()
    population = random_population(args.population_size)
    if args.population:
        from selfcause.genomes.files import load_population

        members = load_population(args.population).genomes
        population = Population(tuple(members[i % len(members)] for i in range(args.population_size)))
    in_process(population, args.duration, args.interference, args.repeats)
    if args.whole_process:
        whole_process(population, args.duration, args.repeats, args.interference)


if __name__ == "__main__":
    main()
