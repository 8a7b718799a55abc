"""Cost per generation of a long run, near its start and near its end (it must not grow).

    python benchmarks/bench_long_run.py [--generations 100000] [--duration 0.01] [--window 5000]

At T = 0.01 a generation's trials are one Euler step, so what is left is the run loop's
own bookkeeping: the history, the checkpoint every 50 generations (fsync'd), the hook. The
table gives the mean wall time per generation over the ``window`` generations after the first
thousand and over the last ``window``, each with the checkpoint writes that fell inside it, the
ratio end/start (wall time, and this process's CPU time, which a loaded machine disturbs
less), and the size of checkpoint.json and history.csv at the end. A run loop whose cost
grows with the history (the whole history rewritten at every checkpoint) shows a ratio well above 1.
"""

from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from selfcause.evolution.evolve import EvolveConfig, evolve
from selfcause.model.sim import warm_up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--generations", type=int, default=100_000)
    parser.add_argument("--duration", type=float, default=0.01)
    parser.add_argument("--window", type=int, default=5000)
    args = parser.parse_args()
    if args.generations < 1000 + 2 * args.window:
        parser.error("--generations must be at least 1000 + 2 × --window")
    warm_up()
    stamps = [0.0] * (args.generations + 1)
    cpu = [0.0] * (args.generations + 1)

    def hook(stats, _state):
        stamps[stats.generation] = time.perf_counter()
        cpu[stats.generation] = time.process_time()

    config = EvolveConfig("squared", 0.5, args.duration, args.generations, 1, 50)
    with tempfile.TemporaryDirectory() as folder:
        run = Path(folder) / "run"
        started = time.perf_counter()
        evolve(config, run, hook=hook)
        total = time.perf_counter() - started
        sizes = {name: (run / name).stat().st_size
                 for name in ("checkpoint.json", "history.csv")}

    def per_generation(clock, first: int, last: int) -> float:  # clock[g] is read after generation g
        return (clock[last] - clock[first]) / (last - first)

    n, w = args.generations, args.window
    windows = ((1000, 1000 + w), (n - w, n))
    wall = [per_generation(stamps, *span) for span in windows]
    busy = [per_generation(cpu, *span) for span in windows]
    print(f"long run: {n} generations, population 50, T = {args.duration:g}, checkpoint every 50 "
          f"(wall {total:.1f} s, load average at the end {os.getloadavg()[0]:.2f})")
    print(f"{'window':>24}  {'wall ms / generation':>20}  {'CPU ms / generation':>20}")
    for (first, last), wall_ms, cpu_ms in zip(windows, wall, busy, strict=True):
        print(f"{f'generations {first}-{last}':>24}  {1000 * wall_ms:20.4f}  {1000 * cpu_ms:20.4f}")
    print(f"{'end / start':>24}  {wall[1] / wall[0]:20.2f}  {busy[1] / busy[0]:20.2f}")
    print(f"checkpoint.json {sizes['checkpoint.json']:,} bytes, history.csv {sizes['history.csv']:,} bytes")


if __name__ == "__main__":
    main()
