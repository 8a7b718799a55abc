"""The app under a burst of concurrent heavy requests: peak memory and latency.

    python benchmarks/bench_load.py [--requests 50] [--duration 200] [--timeout 600]

Starts the real app (``python app.py --no-worker``) on 127.0.0.1 at a free port, with a
temporary $SELFCAUSE_HOME, and fires ``--requests`` Rainclouds updates at once (eight shipped
solutions on the 12 clock lights up to T = ``--duration``, each with its own λ so none is served
from the run cache: the request the issue measured at 9.5 GB for 25). Loopback only, bounded in
count and time. Meanwhile it fetches a page every 0.2 s. It prints the peak resident memory of the
app and its children, how many requests were drawn or told the server is busy, the latency
percentiles of each kind, and the latency of the pages fetched during the burst.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import tempfile
import threading
import time
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

from running_app import callback_output, dash_post, rss_tree, running_app

SOLUTIONS = ["ancestor", "control", "sigmoid", "squared", "sinusoidal", "control-r1", "sigmoid-r1",
             "squared-r1"]


def post(url: str, output: str, k: int, duration: float, timeout: float):
    inputs = {"rc-solutions.value": SOLUTIONS, "rc-t0.value": 0, "rc-t1.value": duration,
              "rc-psi.value": False, "rc-interference.value": "squared",
              "rc-lam.value": round(0.2 + 0.01 * k, 2)}  # its own λ: never served from the run cache
    started = time.perf_counter()
    try:
        status, reply = dash_post(url, output, inputs, timeout=timeout)
    except OSError as exc:
        return f"error {type(exc).__name__}", time.perf_counter() - started
    text = json.dumps(reply)
    if status != 200:
        kind = "error HTTPError"
    else:
        kind = "drawn" if '"rc-graph"' in text else ("busy" if "server is busy" in text else "other")
    return kind, time.perf_counter() - started


def percentile(values, q):
    if not values:
        return float("nan")
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, round(q / 100 * (len(ordered) - 1)))]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--requests", type=int, default=50)
    parser.add_argument("--duration", type=float, default=200.0)
    parser.add_argument("--timeout", type=float, default=600.0)
    args = parser.parse_args()
    if not 1 <= args.requests <= 200:
        parser.error("--requests: 1 to 200")
    with (tempfile.TemporaryDirectory() as folder,
          running_app(Path(folder), "--no-worker", startup=180) as (url, app)):
        output = callback_output(url, "rc-graph.figure")
        idle = rss_tree(app.pid)
        peak, pages, done = [idle], [], threading.Event()

        def watch():
            while not done.is_set():
                peak[0] = max(peak[0], rss_tree(app.pid))
                started = time.perf_counter()
                try:
                    with urllib.request.urlopen(url + "/rainclouds", timeout=60) as page:
                        page.read()
                        pages.append((page.status, time.perf_counter() - started))
                except OSError:
                    pages.append((None, time.perf_counter() - started))
                done.wait(0.2)

        watcher = threading.Thread(target=watch, daemon=True)
        watcher.start()
        started = time.perf_counter()
        with ThreadPoolExecutor(args.requests) as pool:
            results = list(pool.map(lambda k: post(url, output, k, args.duration, args.timeout),
                                    range(args.requests)))
        wall = time.perf_counter() - started
        done.set()
        watcher.join()
        after = rss_tree(app.pid)
    kinds = sorted({kind for kind, _ in results})
    print(f"load: {args.requests} concurrent Rainclouds requests, {len(SOLUTIONS)} solutions, "
          f"T = {args.duration:g}; burst {wall:.1f} s; load average {os.getloadavg()[0]:.2f}")
    print(f"memory (app + children): idle {idle / 2**20:.0f} MB, peak {peak[0] / 2**20:.0f} MB, "
          f"after {after / 2**20:.0f} MB")
    print(f"{'kind':>10} {'count':>6} {'p50 s':>8} {'p90 s':>8} {'p99 s':>8} {'max s':>8}")
    groups = {kind: [t for k, t in results if k == kind] for kind in kinds}
    groups["all"] = [t for _, t in results]
    for kind, times in groups.items():
        print(f"{kind:>10} {len(times):6d} {percentile(times, 50):8.2f} {percentile(times, 90):8.2f} "
              f"{percentile(times, 99):8.2f} {max(times):8.2f}")
    answered = [t for status, t in pages if status == 200]
    print(f"pages during the burst: {len(answered)}/{len(pages)} answered, p50 "
          f"{statistics.median(answered) if answered else float('nan'):.2f} s, max "
          f"{max(answered) if answered else float('nan'):.2f} s")


if __name__ == "__main__":
    main()
