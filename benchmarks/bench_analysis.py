"""How long the server takes to recompute each analysis page for the 12 clock lights (budget: 300 ms).

Each row is one page's recompute after a control change, as its callback runs
it, with every simulation a cache miss (the run caches are cleared before
each repeat):

* Rainclouds: the paper's five solutions, each in its own condition, to T = 50
  (the window 20 ≤ t ≤ 50), the raincloud figure and the statistics table;
* Lesions: the squared solution intact and without left interference to
  T = 1000 (sim.trace, decimated), two arena figures and the per-light table;
* Probes: the squared solution on the 12 clock lights (light 12 shown) under
  two conditions to T = 20 (sim.simulate, every variable), and the time series.

Parts: "runs" is the page's state builder (checks plus simulations), "figures"
the callback with the runs cached (figures, tables, text), "JSON" the
encoding of the callback's outputs for the browser. Median and max over the
repeats; exit status 1 if a median total is over the budget.

    python benchmarks/bench_analysis.py [--repeats 15]

Needs the shipped solutions (data/populations). Numba is warmed up first, as
the app does at start-up. Run it on a quiet machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import checkout  # noqa: F401 - puts this checkout first on sys.path, for `import pages`
import plotly.io.json as pio_json

BUDGET_MS = 300.0
FIVE = ["ancestor", "control", "sigmoid", "squared", "sinusoidal"]


def _cases():
    """(label, build the runs, run the callback) for each page, with the arguments its controls give."""
    from pages import lesions, probes, rainclouds
    from pages._lesions_state import build_lesions
    from pages._probes_state import build_probes
    from pages._rainclouds_state import build_rainclouds

    rain = (FIVE, 20, 50, 0, "own", 0.5)
    lesion = ("squared", ["interference-left"], 1000, 0.5, "own", 0.5)
    probe = ("squared", "12", "right", "spike-and-plateau", 8, 0.5, 1, [], ["interference-left"], 20, "own",
             0.5)
    return [
        ("rainclouds: 5 solutions x 12 lights, T = 50", lambda: build_rainclouds(*rain),
         lambda: rainclouds.update(*rain)),
        ("lesions: intact + lesioned x 12 lights, T = 1000", lambda: build_lesions(*lesion),
         lambda: lesions.update(*lesion)),
        ("probes: 2 conditions x 12 lights, T = 20", lambda: build_probes(*probe),
         lambda: probes.update(*probe)),
    ]


def _clear_caches() -> None:
    from pages._analysis_common import clear_trace_cache
    from selfcause.library import clear_run_cache

    clear_run_cache()
    clear_trace_cache()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=15)
    args = parser.parse_args(argv)

    import app as shell

    shell.create_app(warm_up=True)  # registers the pages (their callbacks) and compiles the kernels
    rows = []
    for label, build, callback in _cases():
        parts: dict[str, list[float]] = {k: [] for k in ("runs", "figures", "json", "total")}
        size = 0
        for i in range(args.repeats + 2):
            _clear_caches()
            t0 = time.perf_counter()
            build()
            t1 = time.perf_counter()
            outputs = callback()  # the runs are cached now: this is the figures, tables and text
            t2 = time.perf_counter()
            payload = pio_json.to_json_plotly(outputs)  # {output name: value}, as Dash sends it
            t3 = time.perf_counter()
            if outputs["message"] is not None:  # each page's message box: something failed
                raise SystemExit(f"{label}: the callback reported a problem: {outputs['message']}")
            if i < 2:  # the first calls warm plotly's and numpy's caches
                continue
            size = len(payload)
            for key, value in zip(parts, (t1 - t0, t2 - t1, t3 - t2, t3 - t0), strict=True):
                parts[key].append(1e3 * value)
        rows.append((label, parts, size))

    print(f"Analysis pages: one recompute each, every run a cache miss, {args.repeats} repeats "
          f"(median / max ms)")
    print(f"{'page':<50} {'runs':>13} {'figures':>13} {'JSON':>13} {'total':>13} {'kB':>6}")
    print("-" * 113)
    over = False
    for label, parts, size in rows:
        cells = [f"{statistics.median(v):6.1f} /{max(v):5.0f}" for v in parts.values()]
        print(f"{label:<50} " + " ".join(f"{c:>13}" for c in cells) + f" {size / 1e3:6.0f}")
        over |= statistics.median(parts["total"]) > BUDGET_MS
    print("-" * 113)
    print(f"budget {BUDGET_MS:g} ms per page: every median total is "
          f"{'OVER' if over else 'within'} budget")
    return 1 if over else 0


if __name__ == "__main__":
    sys.exit(main())
