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
import errno
import logging
import os
import re
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import dash
from dash import Dash, dcc, html

ROOT = Path(__file__).resolve().parent
"""This file's folder, with pages/ and assets/: a checkout's root, or selfcause/web in a wheel."""
INSTALLED = __package__ == "selfcause.web"
"""True when this is the copy an installed wheel carries (selfcause.core.paths decides where things are)."""
if not INSTALLED and str(ROOT) not in sys.path:  # `python /path/to/app.py` finds selfcause beside it
    sys.path.insert(0, str(ROOT))
# Dash names each page module after its folder under the app's package: a checkout's top-level
# `pages` package; in a wheel `selfcause.web.pages` (selfcause.web has no __init__, so Dash is told
# the package is `selfcause` and finds the pages at web/pages under it).
_DASH_NAME = "selfcause" if INSTALLED else __name__

TITLE = "selfcause: coping with self-caused stimuli"


def nav_links() -> list[tuple[str, str]]:
    """(label, path) of every registered page, in its ``order``: each page names itself in register_page."""
    pages = sorted(dash.page_registry.values(), key=lambda page: page["order"])
    return [(page["name"], page["path"]) for page in pages]


def _navbar() -> html.Nav:
    return html.Nav(className="navbar", children=[
        html.Span("selfcause", className="brand"),
        html.Span("Garner & Egbert (2022): a light-seeking robot whose motors leak into its sensors",
                  className="tagline"),
        html.Div(className="nav-links", children=[
            dcc.Link(label, href=href, className="nav-link", id=f"nav-{href.strip('/') or 'model'}")
            for label, href in nav_links()
        ]),
    ])


def create_app(warm_up: bool = True, hosts=None) -> Dash:
    """A new app with every page of ``pages/`` registered (call once per process).

    ``warm_up`` compiles Numba's kernels (or loads them from its cache) first, so that no user's
    first click waits for them, and warms the pages (:func:`warm_pages`). ``hosts`` is the
    :class:`~selfcause.host_allowlist.HostAllowlist` of the Host headers it answers (default:
    loopback names and ``$SELFCAUSE_ALLOW_HOSTS``, as under gunicorn).
    """
    if warm_up:
        from selfcause.model.sim import warm_up as compile_kernels

        compile_kernels()
    from selfcause.core.paths import PLOTLY_BUNDLE

    app = Dash(
        _DASH_NAME,
        use_pages=True,
        pages_folder=str(ROOT / "pages"),
        assets_folder=str(ROOT / "assets"),
        title=TITLE,
        suppress_callback_exceptions=True,
        update_title=None,
        assets_ignore=re.escape(PLOTLY_BUNDLE),  # not a <script> on every page: served lazily, below
        assets_path_ignore=["^plotly-build$"],  # the bundle's recipe (and its node_modules when built)
    )
    app.layout = html.Div(className="shell", children=[
        _navbar(),
        html.Main(dash.page_container, className="page"),
    ])
    limit_hosts(app, hosts)
    limit_requests(app)
    serve_plotly_bundle(app)
    drop_dash_polyfill(app)
    if warm_up:
        warm_pages()
    return app


def warm_pages() -> None:
    """Call each registered page module's ``warm_up()``, if it has one: a page's first view (Explore's,
    Rainclouds', Lesions', Probes' and Beyond's runs and figures, Paper's Figure 1; Strategies' census
    verdicts) computed before the first visitor comes, not during their page load (0.03-0.5 s each here;
    about 1.1 s in all at start)."""
    for page in dash.page_registry.values():
        warm = getattr(sys.modules.get(page["module"]), "warm_up", None)
        if not callable(warm):
            continue
        try:
            warm()
        except Exception as exc:  # the page still works: its first visit computes what failed here
            logging.getLogger("selfcause").warning("warming %s failed (%s): its first visit computes it",
                                                   page["path"], exc)


PLOTLY_JS_PATH = "_dash-component-suites/plotly/package_data/plotly.min.js"
"""Where dcc.Graph fetches plotly.js, once, when the first figure of a visit appears (Dash's renderer
fixes this path when it serves its files itself, as here)."""


def serve_plotly_bundle(app: Dash) -> None:
    """Answer dcc.Graph's request for plotly.js with :func:`~selfcause.core.paths.plotly_bundle`, which
    has only the traces the pages draw, instead of the full bundle (maps, 3D, WebGL): a first page load
    parses and runs 1.2 MB of it, not 4.8 MB. It is still fetched only once a page shows a figure, as
    Dash fetches its own."""
    import flask

    from selfcause.core.paths import plotly_bundle

    path = app.config.requests_pathname_prefix + PLOTLY_JS_PATH

    @app.server.before_request
    def plotly_js():
        if flask.request.path != path:
            return None
        return flask.send_file(plotly_bundle(), mimetype="text/javascript", conditional=True, max_age=0)


DASH_POLYFILL = re.compile(r'<script src="[^"]*/polyfill@[^"]*"></script>\s*')
"""The script tag of Dash's @babel/polyfill 7 (core-js 2 and regenerator-runtime) in a page."""


def drop_dash_polyfill(app: Dash) -> None:
    """Serve pages without Dash's @babel/polyfill; ``assets/regenerator-runtime-0.14.1.js`` keeps the one
    part of it Dash's code calls (``regeneratorRuntime``, in the loaders of its lazy components).

    The polyfill fills in what browsers from before 2017 lacked (Internet Explorer's kind, which Dash's
    React 18 does not run on anyway). On current browsers it was 100 KB run first on every first load
    (70-110 ms of the main thread here), and it did harm: core-js 2 counts U+180E as white space, which
    Unicode stopped doing in 2013, so its feature tests fail and it swaps in its own parseFloat, parseInt
    and trim, written with regular expressions, 20 to 180 times slower than the browser's own in the
    page; plotly.js calls them for every number and label it draws. Raises at the first page served if
    Dash's page has no such tag any more (a new Dash: look again at what it loads).
    """
    interpolate = app.interpolate_index

    def interpolate_index(**parts):
        scripts, found = DASH_POLYFILL.subn("", parts["scripts"])
        if found != 1:
            raise RuntimeError(f"expected one polyfill <script> in Dash's page, found {found}")
        return interpolate(**{**parts, "scripts": scripts})

    app.interpolate_index = interpolate_index


def limit_hosts(app: Dash, hosts=None) -> None:
    """Answer only requests whose Host header the allowlist allows; any other gets 403 and one line
    (before anything else reads the request: a DNS-rebinding page must drive nothing)."""
    import flask

    from selfcause.host_allowlist import HostAllowlist

    hosts = hosts if hosts is not None else HostAllowlist()

    @app.server.before_request
    def refuse_other_hosts():
        header = flask.request.headers.get("Host") or flask.request.host
        if hosts.allows(header):
            return None
        response = flask.Response(hosts.refusal(header), status=403, mimetype="text/plain")
        response.headers["X-Content-Type-Options"] = "nosniff"
        response.headers["Connection"] = "close"
        return response


def _request_limit() -> int:
    from selfcause.library import MAX_UPLOAD_BYTES

    return (MAX_UPLOAD_BYTES * 4) // 3 + 1_000_000  # the largest upload, base64-encoded, and its callback


def limit_requests(app: Dash) -> None:
    """Refuse a request body above :func:`_request_limit` before reading it.

    Flask's MAX_CONTENT_LENGTH makes an oversize body a 413 instead of gigabytes in memory. A
    callback's 413 would show nothing in the page, so an oversize callback request (an upload too
    big) is answered with a message in that callback's ``*-message`` output, found in the first
    bytes of the body (Dash sends the output ids first); the rest is read and discarded, never kept.
    """
    import json
    import re

    import flask
    import plotly.utils

    limit = _request_limit()
    app.server.config["MAX_CONTENT_LENGTH"] = limit

    @app.server.before_request
    def refuse_oversize():
        request = flask.request
        size = request.content_length
        if size is None or size <= limit:
            return None
        stream = request.environ["wsgi.input"]  # not request.stream, which raises at once for this size
        head = stream.read(4096).decode("utf-8", "replace")
        _discard(stream, min(size, DRAIN_LIMIT) - 4096)
        found = re.search(r'"output"\s*:\s*"([^"]*)"', head)
        targets = re.findall(r"([A-Za-z0-9_-]+-message)\.children", found.group(1)) if found else []
        if not request.path.endswith("_dash-update-component") or not targets:
            return flask.Response(f"request too large ({size:,} bytes; the limit is {limit:,})\n", status=413,
                                  mimetype="text/plain")
        from pages._common import message
        from selfcause.library import MAX_UPLOAD_BYTES

        note = message(f"Not stored: file too large (about {size * 3 // 4:,} bytes; "
                       f"the limit is {MAX_UPLOAD_BYTES:,})")
        body = {"multi": True, "response": {targets[0]: {"children": note}}}
        response = flask.Response(json.dumps(body, cls=plotly.utils.PlotlyJSONEncoder),
                                  mimetype="application/json")
        response.headers["Connection"] = "close"
        return response


DRAIN_LIMIT = 1 << 30
"""An oversize body is read and thrown away (1 MB at a time, never held) up to this many bytes, so
the browser, still sending, gets the answer instead of a broken connection."""


def _discard(stream, count: int) -> None:
    while count > 0:
        chunk = stream.read(min(count, 1 << 20))
        if not chunk:
            return
        count -= len(chunk)


class _OneLineParser(argparse.ArgumentParser):
    def error(self, message):  # one line and exit status 2, not argparse's usage block
        print(f"{self.prog}: error: {message}", file=sys.stderr)
        raise SystemExit(2)

    def parse_args(self, args=None, namespace=None):
        """argparse's, after a misspelled flag is named with the closest one (``--prot``: ``--port``)."""
        from selfcause.cli.common import UsageError, check_spelling

        try:
            check_spelling(self, list(sys.argv[1:] if args is None else args), self.prog)
        except UsageError as exc:
            self.error(str(exc))
        return super().parse_args(args, namespace)


def _port(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if not 1 <= value <= 65535:
        raise argparse.ArgumentTypeError(f"must be from 1 to 65535, got {value}")
    return value


def build_parser(prog: str | None = None) -> argparse.ArgumentParser:
    parser = _OneLineParser(
        prog=prog or ("app.py" if Path(sys.argv[0]).name == "app.py" else "selfcause serve"),
        description="Serve the selfcause explorer in the browser (Model, Explore, Rainclouds, Lesions, "
                    "Probes, Paper figures, Evolve, Library), with one background GA worker.")
    parser.add_argument("--host", default=None,
                        help="address to listen on (default $HOST, else 127.0.0.1: this computer only; "
                             "0.0.0.0 opens it to the network)")
    parser.add_argument("--port", type=_port, default=None, help="port (default $PORT, else 8050)")
    parser.add_argument("--debug", action="store_true",
                        help="Dash debug mode: reload on code changes, error pop-ups in the page")
    parser.add_argument("--no-worker", action="store_true",
                        help="do not start the background GA worker (run `selfcause worker` yourself)")
    parser.add_argument("--allow-host", action="append", default=[], metavar="NAME",
                        help="also answer requests for this host name (repeatable, comma separated, "
                             "'*' for any; $SELFCAUSE_ALLOW_HOSTS adds more): by default only localhost, "
                             "loopback addresses and the --host are answered, a guard against DNS rebinding")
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


def check_port_free(host: str, port: int) -> str | None:
    """Why the app could not listen on (host, port), or None if it can: a socket is bound there and
    closed again, the way the server binds its own (SO_REUSEADDR: a port in TIME_WAIT is free)."""
    import socket

    try:
        family, kind, proto, _, where = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0]
    except OSError as exc:
        return f"--host: cannot listen on {host!r} ({exc.strerror or exc})"
    with socket.socket(family, kind, proto) as probe:
        probe.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            probe.bind(where)
        except OSError as exc:
            if exc.errno == errno.EADDRINUSE:
                return f"port {port} on {host} is in use (another app?); choose another with --port"
            return f"cannot listen on {host}:{port} ({exc.strerror or exc})"
    return None


WORKER_THREADS = os.cpu_count() or 1
"""One worker with every core: a GA generation is one parallel batch of trials, so one job runs
fastest with all cores; a second worker would halve each job's speed, not add throughput."""


class WorkerSupervisor:
    """The app's one `selfcause worker`: started in a fresh process, reaped and replaced when it dies.

    A thread waits on the process, so a worker that dies (SIGKILL, a crash) is reaped at once (no
    zombie that looks alive to the queue) and a new one is started; the new worker requeues the dead
    one's job and continues it from its checkpoint. A worker that keeps dying right after its start
    is restarted after a growing pause (up to a minute), not in a tight loop.
    """

    QUICK_DEATH = 10.0
    MAX_PAUSE = 60.0

    def __init__(self):
        self.stopping = threading.Event()
        self.process = self._spawn()
        self.restarts = 0
        self.thread = threading.Thread(target=self._watch, name="worker-supervisor", daemon=True)
        self.thread.start()

    @staticmethod
    def _spawn() -> subprocess.Popen:
        env = dict(os.environ, NUMBA_NUM_THREADS=str(WORKER_THREADS))
        return subprocess.Popen([sys.executable, "-m", "selfcause.cli", "worker", "--threads",
                                 str(WORKER_THREADS), "--parent-pid", str(os.getpid())], env=env,
                                # from a checkout, its root, so `-m selfcause.cli` finds this selfcause
                                cwd=None if INSTALLED else ROOT)

    def _watch(self) -> None:
        failures = 0
        while True:
            started = time.monotonic()
            status = self.process.wait()  # reaps it
            if self.stopping.is_set():
                return
            failures = failures + 1 if time.monotonic() - started < self.QUICK_DEATH else 0
            pause = min(self.MAX_PAUSE, 2.0 ** failures - 1)
            print(f"selfcause: the GA worker (pid {self.process.pid}) exited with status {status}; "
                  f"starting a new one" + (f" in {pause:.0f} s" if pause else ""),
                  file=sys.stderr, flush=True)
            if self.stopping.wait(pause):
                return
            self.process = self._spawn()
            self.restarts += 1

    def stop(self) -> None:
        self.stopping.set()
        worker = self.process
        if worker.poll() is None:
            worker.terminate()
            try:
                worker.wait(timeout=30)
            except subprocess.TimeoutExpired:
                worker.kill()


def start_worker() -> WorkerSupervisor:
    """One `selfcause worker` in a fresh process (not a fork: the parent already runs OpenMP threads).

    It serves the same queue as `selfcause jobs` ($SELFCAUSE_HOME/jobs) and exits if this app
    process dies; stopping the app stops it, leaving its job queued to resume from its checkpoint.
    If it dies while the app runs, the app starts another (see :class:`WorkerSupervisor`).
    """
    supervisor = WorkerSupervisor()
    atexit.register(supervisor.stop)
    signal.signal(signal.SIGTERM, lambda *_: sys.exit(0))  # run atexit on a plain kill too
    return supervisor


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Parse ``argv`` (``--host``, ``--port``, ``--allow-host``, ``--debug``), warm up Numba, serve until
    interrupted.

    ``prog`` names the command in ``--help`` (``selfcause serve`` when the CLI calls this).
    """
    from selfcause.host_allowlist import HostAllowlist

    parser = build_parser(prog)
    args = parser.parse_args(argv)
    args.host, args.port = address(args, parser)
    try:
        hosts = HostAllowlist(args.host, args.allow_host)
    except ValueError as exc:
        parser.error(f"--allow-host: {exc}")
    # before the kernels compile and before 'open http://...' is printed; under --debug the
    # reloader's serving child finds the port held by its parent, which checked it
    if os.environ.get("WERKZEUG_RUN_MAIN") != "true":
        busy = check_port_free(args.host, args.port)
        if busy:
            parser.error(busy)
    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    print("selfcause: compiling the simulation kernels (cached after the first time)...", flush=True)
    app = create_app(warm_up=True, hosts=hosts)  # warm Numba's cache before the worker loads it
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
    No GA worker is started here; run ``selfcause worker`` as its own process. It answers only
    loopback hosts and those in ``$SELFCAUSE_ALLOW_HOSTS`` (gunicorn's --bind is not known here).
    """
    if name == "server":
        global server
        server = create_app(warm_up=True).server
        return server
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


if __name__ == "__main__":
    sys.exit(main())
