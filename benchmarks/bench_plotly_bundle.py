"""How long a browser takes to load and run plotly.js, and to draw a first figure, per bundle.

    python benchmarks/bench_plotly_bundle.py [--reps 6] [--bundle PATH ...]

The bundles: plotly.py's full one (what dcc.Graph would load) and the app's own
(``assets/plotly-selfcause-*.min.js``, see assets/plotly-build/README.md), and any given with
``--bundle``. Each is served over HTTP from a temporary folder to headless Chromium at 1280×800, the
cache cleared before every load, in turns (full, app's, full, ...) so that the machine's drift
falls on all of them alike. A page times, with ``performance.now()``, the script element from
before it to after it (fetch, parse and run) and then ``Plotly.newPlot`` of 3000 scatter markers.
Run it alone: anything else on the machine skews it.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import http.server
import shutil
import statistics
import tempfile
import threading
import time
from pathlib import Path

import checkout  # noqa: F401  (this tree's selfcause first)
from chromium import headless_chromium

from selfcause.core.paths import plotly_bundle

PAGE = """<!DOCTYPE html><html><body><div id="g" style="width:600px;height:400px"></div>
<script>window.t0 = performance.now();</script><script src="{name}"></script>
<script>window.t1 = performance.now();
const x = [], y = [];
for (let i = 0; i < 3000; i++) {{ x.push(Math.sin(i) * i); y.push(Math.cos(i * 1.3) * i); }}
Plotly.newPlot('g', [{{type: 'scatter', mode: 'markers', x: x, y: y, marker: {{size: 3}}}}])
  .then(function () {{ window.t2 = performance.now(); }});</script></body></html>
"""


@contextlib.contextmanager
def serving(folder: Path):
    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(folder))
    handler.log_message = lambda *args: None
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{server.server_address[1]}"
    finally:
        server.shutdown()
        server.server_close()


def measure(bundles: dict[str, Path], reps: int) -> dict[str, list[tuple[float, float]]]:
    times = {label: [] for label in bundles}
    with tempfile.TemporaryDirectory() as folder, serving(Path(folder)) as base, headless_chromium() as br:
        for i, path in enumerate(bundles.values()):
            shutil.copy(path, Path(folder) / f"bundle{i}.js")
            (Path(folder) / f"page{i}.html").write_text(PAGE.format(name=f"bundle{i}.js"))
        driver = br.driver
        for _ in range(reps):
            for i, label in enumerate(bundles):
                driver.get("about:blank")
                driver.execute_cdp_cmd("Network.enable", {})
                driver.execute_cdp_cmd("Network.clearBrowserCache", {})
                driver.get(f"{base}/page{i}.html")
                deadline = time.monotonic() + 60
                while not driver.execute_script("return window.t2 || 0"):
                    if time.monotonic() > deadline:
                        raise TimeoutError(f"{label}: the figure was not drawn")
                    time.sleep(0.01)
                t0, t1, t2 = driver.execute_script("return [window.t0, window.t1, window.t2];")
                times[label].append((t1 - t0, t2 - t1))
    return times


def _spread(values: list[float]) -> str:
    return f"{statistics.median(values):.0f} ({min(values):.0f}-{max(values):.0f})"


def main() -> None:
    from plotly.offline import get_plotlyjs_version

    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--reps", type=int, default=6, help="loads of each bundle (default 6)")
    parser.add_argument("--bundle", type=Path, action="append", default=[], metavar="PATH",
                        help="another plotly.js file to compare (repeatable)")
    args = parser.parse_args()
    import plotly

    full = Path(plotly.__file__).parent / "package_data" / "plotly.min.js"
    bundles = {f"plotly.py's full bundle (plotly.js {get_plotlyjs_version()})": full,
               f"the app's ({plotly_bundle().name})": plotly_bundle()}
    bundles.update({str(path): path for path in args.bundle})
    times = measure(bundles, args.reps)
    print(f"ms, median of {args.reps} loads each (cache cleared), in turns; min-max in brackets")
    print()
    print("| bundle | size | load and run | first figure (3000 markers) |")
    print("|---|---|---|---|")
    for label, values in times.items():
        load, draw = ([v[k] for v in values] for k in (0, 1))
        size = bundles[label].stat().st_size / 1e6
        print(f"| {label} | {size:.1f} MB | {_spread(load)} | {_spread(draw)} |")


if __name__ == "__main__":
    main()
