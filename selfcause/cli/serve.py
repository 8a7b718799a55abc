"""The `selfcause serve` command: the explorer and its GA worker (the same as `python app.py`).

Its flags are app.py's own (--host, --port, --allow-host, ...): the command takes its arguments unparsed.
"""

from __future__ import annotations

import os
import sys


def register(sub) -> None:
    # `serve` hands its flags to app.py's own parser (main() routes it before parsing).
    serve = sub.add_parser("serve", help="open the explorer and its GA worker (the same as python app.py)",
                           add_help=False)
    serve.set_defaults(handler=cmd_serve, raw_argv=True)


def cmd_serve(app_args: list[str]) -> None:
    """Hand over to app.py's own argument parser (--host, --port, ...)."""
    import importlib

    from selfcause.core.paths import source_checkout

    root = source_checkout()
    if root is None:  # an installed wheel carries app.py as selfcause/web/app.py
        module = importlib.import_module("selfcause.web.app")
    else:
        # Dash names a checkout's page modules after their folder relative to the app's folder.
        os.chdir(root)
        sys.path.insert(0, str(root))
        module = importlib.import_module("app")
    status = module.main(app_args, prog="selfcause serve")
    if status:
        raise SystemExit(status)
