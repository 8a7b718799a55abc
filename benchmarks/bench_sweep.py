"""Runs per minute: `selfcause sweep` on a LocalCluster against the same runs one after another.

    python benchmarks/bench_sweep.py [--generations 500] [--workers N]

Eight runs (none and sigmoid, λ 0.5, seeds 1-4, T = 10, from
data/populations/ancestor.json). Sequential: eight `selfcause evolve` commands one after
another, each on all cores (Numba's default thread count). Sweep: one `selfcause sweep`
command, a LocalCluster of one single-threaded worker per core. Wall times are of the whole
commands, start-up included, as a user waits for them; both write the same files (checked).
CPU s/run (user + system of all the processes, workers included) tells overhead apart from
a machine shared with other work, where wall times mislead.
The target is a sweep no slower than 0.9x the sequential runs.
"""

from __future__ import annotations

import argparse
import filecmp
import os
import resource
import subprocess
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
ANCESTOR = str(ROOT / "data" / "populations" / "ancestor.json")
KINDS, LAM, DURATION, SEEDS = ("none", "sigmoid"), "0.5", "10", (1, 2, 3, 4)
FILES = ("population.json", "history.csv", "best.json", "checkpoint.json")


def cpu_seconds() -> float:
    """CPU time of every finished descendant (a sweep's reaped workers included)."""
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def run(command: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(command, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def sequential(folder: str, generations: int) -> float:
    total = 0.0
    for seed in SEEDS:
        for kind in KINDS:
            total += run(["selfcause", "evolve", "--interference", kind, "--lam", LAM, "--duration", DURATION,
                          "--generations", str(generations), "--seed", str(seed), "--from", ANCESTOR,
                          "--out", str(Path(folder) / f"{kind}-lam{LAM}-T{DURATION}-s{seed}")])
    return total


def sweep(folder: str, generations: int, workers: int | None) -> float:
    command = ["selfcause", "sweep", "--interference", ",".join(KINDS), "--lam", LAM, "--duration", DURATION,
               "--generations", str(generations), "--seeds", f"{SEEDS[0]}..{SEEDS[-1]}", "--from", ANCESTOR,
               "--out", folder]
    return run(command + (["--workers", str(workers)] if workers else []))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=500, help="generations of each run")
    parser.add_argument("--workers", type=int, help="sweep workers (default: one per core)")
    args = parser.parse_args()
    runs = len(KINDS) * len(SEEDS)
    with tempfile.TemporaryDirectory() as tmp:
        seq_dir, sweep_dir = Path(tmp) / "sequential", Path(tmp) / "sweep"
        # warm Numba's cache first, so neither side pays for compiling
        run(["selfcause", "evolve", "--interference", "none", "--lam", "0", "--duration", "0.1",
             "--generations", "1", "--seed", "0", "--out", str(Path(tmp) / "warm")])
        cpu0 = cpu_seconds()
        t_seq = sequential(seq_dir, args.generations)
        cpu1 = cpu_seconds()
        t_sweep = sweep(sweep_dir, args.generations, args.workers)
        cpu_seq, cpu_sweep = cpu1 - cpu0, cpu_seconds() - cpu1
        for run_folder in seq_dir.iterdir():
            name = run_folder.name
            _match, mismatch, errors = filecmp.cmpfiles(run_folder, sweep_dir / "runs" / name, FILES,
                                                        shallow=False)
            if mismatch or errors:
                raise SystemExit(f"{name}: the sweep's {mismatch + errors} differ from selfcause evolve's")
    rate_seq, rate_sweep = runs / t_seq * 60, runs / t_sweep * 60
    print(f"{runs} runs, T = {DURATION}, {args.generations} generations, from ancestor.json, "
          f"{os.cpu_count()} cores")
    print(f"{'mode':<44} {'wall s':>8} {'runs/min':>9} {'CPU s/run':>10}")
    for mode, wall, rate, cpu in (("selfcause evolve x8, one after another", t_seq, rate_seq, cpu_seq),
                                  ("selfcause sweep (LocalCluster)", t_sweep, rate_sweep, cpu_sweep)):
        print(f"{mode:<44} {wall:>8.1f} {rate:>9.2f} {cpu / runs:>10.2f}")
    print(f"sweep / sequential throughput: {rate_sweep / rate_seq:.2f}x (target >= 0.9x)")


if __name__ == "__main__":
    main()
