"""The selfcause explorer: a multipage Dash app (the shell; no numerics here).

    python app.py                      # http://127.0.0.1:8050
    python app.py --port 8077 --host 0.0.0.0 --debug

Pages (one module each in pages/): Model (``/``), Explore (``/explore``),
Rainclouds, Lesions, Probes, Paper figures (``/paper``), Evolve (``/evolve``,
fed by one background GA worker this starts) and Library (``/library``).
Solutions come from ``data/populations`` (or
``$SELFCAUSE_DATA``); uploaded and evolved ones are kept under ``var/`` (or
``$SELFCAUSE_HOME``). Numba's kernels are compiled (or loaded from its cache)
before the server starts, so no click waits for them.

``main(argv)`` is the command (``selfcause serve`` calls it); ``create_app()``
builds the app for tests; ``app.server`` is the Flask app for WSGI servers
(``gunicorn app:server`` in a checkout, ``selfcause.web.app:server`` installed).
"""

from __future__ import annotations

import argparse
import atexit
import logging
import os
import signal
import subprocess
import sys
from pathlib import Path

import dash
from dash import Dash, dcc, html

ROOT = Path(__file__).resolve().parent
"""This file's folder, with pages/ and assets/: a checkout's root, or selfcause/web in a wheel."""
INSTALLED = __package__ == "selfcause.web"
"""True when this is the copy an installed wheel carries (selfcause.paths decides where things are)."""
if not INSTALLED and str(ROOT) not in sys.path:  # `python /path/to/app.py` finds selfcause beside it
    sys.path.insert(0, str(ROOT))
# Dash names each page module after its folder under the app's package: a checkout's top-level
# `pages` package; in a wheel `selfcause.web.pages` (selfcause.web has no __init__, so Dash is told
# the package is `selfcause` and finds the pages at web/pages under it).
_DASH_NAME = "selfcause" if INSTALLED else __name__

NAV = (("Model", "/"), ("Explore", "/explore"), ("Rainclouds", "/rainclouds"), ("Lesions", "/lesions"),
       ("Probes", "/probes"), ("Paper figures", "/paper"), ("Strategies", "/strategies"),
       ("Beyond", "/beyond"), ("Evolve", "/evolve"), ("Library", "/library"))
TITLE = "selfcause: coping with self-caused stimuli"


def _navbar() -> html.Nav:
    return html.Nav(className="navbar", children=[
        html.Span("selfcause", className="brand"),
        html.Span("Garner & Egbert (2022): a light-seeking robot whose motors leak into its sensors",
                  className="tagline"),
        html.Div(className="nav-links", children=[
            dcc.Link(label, href=href, className="nav-link", id=f"nav-{href.strip('/') or 'model'}")
            for label, href in NAV
        ]),
    ])


def create_app(warm_up: bool = True) -> Dash:
    """A new app with every page of ``pages/`` registered (call once per process).

    ``warm_up`` compiles Numba's kernels (or loads them from its cache) first,
    so that no user's first click waits for them.
    """
    if warm_up:
        from selfcause.sim import warm_up as compile_kernels

        compile_kernels()
    app = Dash(
        _DASH_NAME,
        use_pages=True,
        pages_folder=str(ROOT / "pages"),
        assets_folder=str(ROOT / "assets"),
        title=TITLE,
        suppress_callback_exceptions=True,
        update_title=None,
    )
    app.layout = html.Div(className="shell", children=[
        _navbar(),
        html.Main(dash.page_container, className="page"),
    ])
    return app


def build_parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=prog or ("app.py" if os.path.basename(sys.argv[0]) == "app.py" else "selfcause serve"),
        description="Serve the selfcause explorer in the browser (Model, Explore, Rainclouds, Lesions, "
                    "Probes, Paper figures, Evolve, Library), with one background GA worker.")
    parser.add_argument("--host", default=None,
                        help="address to listen on (default $HOST, else 127.0.0.1: this computer only; "
                             "0.0.0.0 opens it to the network)")
    parser.add_argument("--port", type=int, default=None, help="port (default $PORT, else 8050)")
    parser.add_argument("--debug", action="store_true",
                        help="Dash debug mode: reload on code changes, error pop-ups in the page")
    parser.add_argument("--no-worker", action="store_true",
                        help="do not start the background GA worker (run `selfcause worker` yourself)")
    return parser


def address(args: argparse.Namespace, parser: argparse.ArgumentParser) -> tuple[str, int]:
    """(host, port): the flags, else Dash's own HOST and PORT environment variables, else 127.0.0.1:8050."""
    host = args.host or os.environ.get("HOST") or "127.0.0.1"
    if args.port is not None:
        return host, args.port
    try:
        port = int(os.environ.get("PORT") or 8050)
    except ValueError:
        parser.error(f"$PORT: expected a port number, got {os.environ['PORT']!r}")
    return host, port


WORKER_THREADS = os.cpu_count() or 1
"""One worker with every core: a GA generation is one parallel batch of trials, so one job runs
fastest with all cores; a second worker would halve each job's speed, not add throughput."""


def start_worker() -> subprocess.Popen:
    """One `selfcause worker` in a fresh process (not a fork: the parent already runs OpenMP threads).

    It serves the same queue as `selfcause jobs` ($SELFCAUSE_HOME/jobs) and exits if this app
    process dies; stopping the app stops it, leaving its job queued to resume from its checkpoint.
    """
    env = dict(os.environ, NUMBA_NUM_THREADS=str(WORKER_THREADS))
    # From a checkout, run in its root so `-m selfcause.cli` finds this selfcause even if not installed.
    worker = subprocess.Popen([sys.executable, "-m", "selfcause.cli", "worker", "--threads",
                               str(WORKER_THREADS), "--parent-pid", str(os.getpid())], env=env,
                              cwd=None if INSTALLED else ROOT)

    def stop():
        if worker.poll() is None:
            worker.terminate()
            try:
                worker.wait(timeout=30)
            except subprocess.TimeoutExpired:
                worker.kill()

    atexit.register(stop)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # run atexit on a plain kill too
    return worker


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Parse ``argv`` (``--host``, ``--port``, ``--debug``), warm up Numba, serve until interrupted.

    ``prog`` names the command in ``--help`` (``selfcause serve`` when the CLI calls this).
    """
    parser = build_parser(prog)
    args = parser.parse_args(argv)
    args.host, args.port = address(args, parser)
    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    print("selfcause: compiling the simulation kernels (cached after the first time)...", flush=True)
    app = create_app(warm_up=True)  # warm Numba's cache before the worker loads it
    # Under --debug the reloader runs this twice; only its serving child starts a worker.
    if not args.no_worker and (not args.debug or os.environ.get("WERKZEUG_RUN_MAIN") == "true"):
        start_worker()
    host = "127.0.0.1" if args.host == "0.0.0.0" else args.host
    print(f"selfcause: open http://{host}:{args.port}/ (the model) or http://{host}:{args.port}/explore",
          flush=True)
    app.run(host=args.host, port=args.port, debug=args.debug)
    return 0


def __getattr__(name: str):
    """``app.server``: the Flask app for a WSGI server (``gunicorn app:server``), built on first use.

    Each WSGI worker process builds its own (and warms Numba itself): never gunicorn's
    --preload, which would start Numba's threads in the master before it forks the workers.
    No GA worker is started here; run ``selfcause worker`` as its own process.
    """
    if name == "server":
        global server
        server = create_app(warm_up=True).server
        return server
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    sys.exit(main())
