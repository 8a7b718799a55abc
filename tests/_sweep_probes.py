"""Functions test_sweep runs inside Dask workers. This module imports nothing heavy, so that what a
probe sees in the worker (numba not imported yet, say) is the worker's own state and not its import."""

from __future__ import annotations

import multiprocessing
import os
import sys
from pathlib import Path

ANCESTOR = str(Path(__file__).resolve().parent.parent / "data" / "populations" / "ancestor.json")


def worker_facts() -> dict:
    """What a worker process holds before it ran any task: a forked one would hold its parent's modules."""
    return {"numba_imported": "numba" in sys.modules, "kernels_imported": "selfcause.kernels" in sys.modules,
            "spawned_child": multiprocessing.parent_process() is not None,
            "env": os.environ.get("NUMBA_NUM_THREADS")}


def task_threads(threads: int) -> tuple[int, int, int]:
    """(the worker's NUMBA_NUM_THREADS, the threads this task's kernels use, genomes scored)."""
    from selfcause.sweeps.run import use_numba_threads

    use_numba_threads(threads)
    import numba

    from selfcause import evaluate, load_population

    fitness = evaluate(load_population(ANCESTOR), "clock", duration=1.0)
    return numba.config.NUMBA_NUM_THREADS, numba.get_num_threads(), len(fitness)
