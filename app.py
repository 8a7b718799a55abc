"""The selfcause explorer: a multipage Dash app (the shell; no numerics here).

    python app.py                      # http://127.0.0.1:8050
    python app.py --port 8077 --host 0.0.0.0 --debug

Pages (one module each in pages/): Model (``/``), Explore (``/explore``),
Library (``/library``). Solutions come from ``data/populations`` (or
``$SELFCAUSE_DATA``); uploaded and evolved ones are kept under ``var/`` (or
``$SELFCAUSE_HOME``). Numba's kernels are compiled (or loaded from its cache)
before the server starts, so no click waits for them.

``main(argv)`` is the command (``selfcause serve`` calls it); ``create_app()``
builds the app for tests and WSGI servers (``server = create_app().server``).
"""

from __future__ import annotations

import argparse
import logging
import os
import sys
from pathlib import Path

import dash
from dash import Dash, dcc, html

ROOT = Path(__file__).resolve().parent
if str(ROOT) not in sys.path:  # so `python /path/to/app.py` finds the selfcause package beside it
    sys.path.insert(0, str(ROOT))

NAV = (("Model", "/"), ("Explore", "/explore"), ("Library", "/library"))
TITLE = "selfcause: coping with self-caused stimuli"


def _navbar() -> html.Nav:
    return html.Nav(className="navbar", children=[
        html.Span("selfcause", className="brand"),
        html.Span("Garner & Egbert (2022): a light-seeking robot whose motors leak into its sensors",
                  className="tagline"),
        html.Div(className="nav-links", children=[
            dcc.Link(label, href=href, className="nav-link", id=f"nav-{label.lower()}") for label, href in NAV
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
        __name__,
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
        description="Serve the selfcause explorer (Model, Explore and Library pages) in the browser.")
    parser.add_argument("--host", default="127.0.0.1",
                        help="address to listen on (default 127.0.0.1: this computer only; "
                             "0.0.0.0 opens it to the network)")
    parser.add_argument("--port", type=int, default=8050, help="port (default 8050)")
    parser.add_argument("--debug", action="store_true",
                        help="Dash debug mode: reload on code changes, error pop-ups in the page")
    return parser


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Parse ``argv`` (``--host``, ``--port``, ``--debug``), warm up Numba, serve until interrupted.

    ``prog`` names the command in ``--help`` (``selfcause serve`` when the CLI calls this).
    """
    args = build_parser(prog).parse_args(argv)
    logging.getLogger("werkzeug").setLevel(logging.WARNING)
    print("selfcause: compiling the simulation kernels (cached after the first time)...", flush=True)
    app = create_app(warm_up=True)
    host = "127.0.0.1" if args.host == "0.0.0.0" else args.host
    print(f"selfcause: open http://{host}:{args.port}/ (the model) or http://{host}:{args.port}/explore",
          flush=True)
    app.run(host=args.host, port=args.port, debug=args.debug)
    return 0


if __name__ == "__main__":
    sys.exit(main())
